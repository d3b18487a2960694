"""A :class:`~mazebt.bt.loader.TreeSpec` -> YAML text in the canonical form of ``docs/trees.md``.

The output loads back to an equal spec: ``load(write(load(f))) == load(f)``. Comments and key
order of the original file are not kept; node options, parameters, arguments and remaps are
written as one-line mappings (``{ticks: 3}``), children and subtrees as blocks.
"""

from __future__ import annotations

import enum
import os
from pathlib import Path
from typing import Any

import yaml

from mazebt.bt.loader import CompositeNode, DecoratorNode, LeafNode, Node, SubtreeNode, TreeSpec


class _Flow(dict):
    """A mapping written on one line."""


class _Dumper(yaml.SafeDumper):
    def increase_indent(self, flow: bool = False, indentless: bool = False) -> None:
        # Indent list items under their key ("children:\n  - leaf: ..."), as people write them.
        return super().increase_indent(flow, False)


def _flow(dumper: yaml.SafeDumper, data: _Flow) -> yaml.Node:
    return dumper.represent_mapping("tag:yaml.org,2002:map", data.items(), flow_style=True)


def _block_text(dumper: yaml.SafeDumper, data: str) -> yaml.Node:
    style = ">" if len(data) > 80 and "\n" not in data.rstrip("\n") else None
    if "\n" in data.rstrip("\n"):
        style = "|"
    return dumper.represent_scalar("tag:yaml.org,2002:str", data, style=style)


_Dumper.add_representer(_Flow, _flow)
_Dumper.add_representer(str, _block_text)


def _plain(value: Any) -> Any:
    """Values as YAML can write them (enum members by value, tuples as lists)."""
    if isinstance(value, enum.Enum):
        return _plain(value.value)
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    return value


def node_data(node: Node) -> dict[str, Any]:
    """One node as the plain data of its YAML form."""
    out: dict[str, Any] = {}
    if isinstance(node, LeafNode):
        out["leaf"] = node.type
        if node.name:
            out["name"] = node.name
        if node.params:
            out["params"] = _Flow(_plain(node.params))
    elif isinstance(node, SubtreeNode):
        out["subtree"] = node.subtree
        if node.name:
            out["name"] = node.name
    elif isinstance(node, DecoratorNode):
        out["decorator"] = node.type
        if node.name:
            out["name"] = node.name
        if node.args:
            out["args"] = _Flow(_plain(node.args))
    elif isinstance(node, CompositeNode):
        options = _Flow()
        if node.name:
            options["name"] = node.name
        if node.memory is not None:
            options["memory"] = node.memory
        if node.policy is not None:
            options["policy"] = node.policy
        if node.synchronise is not None:
            options["synchronise"] = node.synchronise
        if node.selected is not None:
            options["selected"] = list(node.selected)
        out[node.kind] = options
    else:
        raise TypeError(f"not a tree node: {node!r}")
    if node.remap:
        out["remap"] = _Flow(node.remap)
    if isinstance(node, DecoratorNode):
        out["child"] = node_data(node.child)
    elif isinstance(node, CompositeNode):
        out["children"] = [node_data(c) for c in node.children]
    return out


def spec_data(spec: TreeSpec, base_dir: str | Path | None = None) -> dict[str, Any]:
    """A spec as plain data.

    Args:
        spec: the spec.
        base_dir: if given, include paths are rewritten relative to this folder (for writing the
            file somewhere else than the original); otherwise they are kept as written.
    """
    out: dict[str, Any] = {}
    if spec.description is not None:
        out["description"] = spec.description
    if spec.includes:
        paths = []
        for inc in spec.includes:
            if base_dir is None:
                paths.append(inc.path)
            else:
                paths.append(Path(os.path.relpath(inc.resolved, Path(base_dir).resolve())).as_posix())
        out["include"] = paths
    if spec.tree is not None:
        out["tree"] = node_data(spec.tree)
    if spec.subtrees:
        out["subtrees"] = {name: node_data(node) for name, node in spec.subtrees.items()}
    return out


def write_tree(spec: TreeSpec, base_dir: str | Path | None = None) -> str:
    """YAML text for a spec; loading it gives an equal spec.

    Args:
        spec: the spec to write.
        base_dir: the folder the text will be saved in, if not the original file's (include paths
            are then rewritten relative to it).

    Returns:
        the YAML text.
    """
    text = yaml.dump(spec_data(spec, base_dir), Dumper=_Dumper, sort_keys=False,
                     default_flow_style=False, allow_unicode=True, width=100, indent=2)
    return text
