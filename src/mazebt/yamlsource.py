"""YAML loading that remembers where each value came from.

Both world files and tree files report problems with a line number and a key path, so they are
loaded through :func:`load`, which returns plain Python data plus a :class:`Source` that maps a key
path (a tuple of keys and indices) to its line in the file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from mazebt.errors import Problem, UserError, read_text

KeyPath = tuple

# libyaml's parser gives the same nodes, marks and data as the pure-Python one, about 7 x faster
# (it is most of a run's start-up); PyYAML built without libyaml falls back to the latter.
_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def format_path(path: KeyPath) -> str:
    """``("walls", 3, 1)`` -> ``walls[3][1]``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


@dataclass
class Source:
    """Where the values of one loaded YAML document stand."""

    name: str
    lines: dict[KeyPath, int] = field(default_factory=dict)

    def line(self, path: KeyPath) -> int | None:
        """Line of ``path`` or of its nearest enclosing key."""
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get((), None)

    def problem(self, path: KeyPath, message: str) -> Problem:
        return Problem(self.name, format_path(path), message, self.line(path))


def _walk(node: yaml.Node, path: KeyPath, lines: dict[KeyPath, int]) -> None:
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            if isinstance(key, yaml.ScalarNode):
                lines[path + (key.value,)] = key.start_mark.line + 1
                _walk(value, path + (key.value,), lines)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _walk(item, path + (i,), lines)


def loads(text: str, name: str = "<string>") -> tuple[Any, Source]:
    """Parse YAML text; malformed YAML becomes a :class:`UserError` with its line."""
    source = Source(name)
    loader = _Loader(text)
    try:
        # Compose once; the same node tree gives both the data and the line numbers.
        node = loader.get_single_node()
        data = loader.construct_document(node) if node is not None else None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        raise UserError(Problem(name, "", f"malformed YAML: {exc.problem or exc}", line)) from None
    except yaml.YAMLError as exc:
        raise UserError(Problem(name, "", f"malformed YAML: {exc}")) from None
    finally:
        loader.dispose()
    if node is not None:
        _walk(node, (), source.lines)
    return data, source


def load(path: str | Path) -> tuple[Any, Source]:
    """Read and parse a YAML file; a missing or unreadable file is a :class:`UserError`."""
    return loads(read_text(path, "YAML"), str(Path(path)))
