"""User-facing errors: what is wrong, where, and how to fix it.

Every mistake in a user's input (a world file, a tree file, a command-line value) is raised as a
:class:`UserError` carrying one :class:`Problem` per finding. The command line prints them one per
line and exits with status 2; it never shows a traceback for them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable


@dataclass(frozen=True)
class Problem:
    """One finding in a user's input.

    Args:
        source: the file (or other input) the problem is in.
        path: the key path inside it, e.g. ``walls[3][1]``; empty for the whole input.
        message: what is wrong and, where it helps, how to fix it.
        line: 1-based line number in ``source`` when known.
    """

    source: str
    path: str
    message: str
    line: int | None = None

    def __str__(self) -> str:
        where = self.source
        if self.line is not None:
            where += f":{self.line}"
        if self.path:
            where += f": {self.path}"
        return f"{where}: {self.message}"


class UserError(Exception):
    """One or more problems in a user's input; shown without a traceback."""

    def __init__(self, problems: Iterable[Problem] | Problem | str):
        if isinstance(problems, (Problem, str)):
            problems = [problems]
        self.problems: list[Problem | str] = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


def closest(name: str, known: Iterable[str]) -> str:
    """A ``did you mean`` hint for an unknown name, or an empty string."""
    import difflib

    match = difflib.get_close_matches(name, list(known), n=3, cutoff=0.5)
    return f" (did you mean {', '.join(repr(m) for m in match)}?)" if match else ""


def read_text(path, kind: str, missing: str = "no such file") -> str:
    """A user's text file, or a :class:`UserError` saying why it cannot be read.

    Args:
        path: the file.
        kind: the expected kind of file, for a folder given instead (``YAML``, ``CSV``).
        missing: the message for a file that does not exist.
    """
    from pathlib import Path

    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UserError(Problem(str(path), "", missing)) from None
    except IsADirectoryError:
        raise UserError(Problem(str(path), "", f"is a folder, expected a {kind} file")) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(Problem(str(path), "", f"cannot read: {exc}")) from None
