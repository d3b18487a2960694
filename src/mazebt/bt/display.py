"""Pictures of a (running) tree: text with status marks, graphviz dot, svg/png.

The supervisor calls these every time the active behaviour changes, so they are plain string
building over the tree (no pydot, no subprocess) except :func:`render_image`, which runs the
graphviz ``dot`` program when it is installed. :class:`StatusTracker` reports, per tick, which
nodes changed status, cheaply enough to run on every tick.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import py_trees
from py_trees.common import Status

_MARKS_ASCII = {Status.SUCCESS: "o", Status.FAILURE: "x", Status.RUNNING: "*", Status.INVALID: "-"}
_MARKS_UNICODE = {Status.SUCCESS: "✓", Status.FAILURE: "✕", Status.RUNNING: "*", Status.INVALID: "-"}
# Status -> outline colour in dot pictures; INVALID (not ticked) keeps the default outline.
_DOT_STATUS = {Status.SUCCESS: "forestgreen", Status.FAILURE: "red3", Status.RUNNING: "blue2"}


def kind_of(b: py_trees.behaviour.Behaviour) -> str:
    """``sequence``/``selector``/``parallel``, a decorator or leaf type, or the class name."""
    kind = getattr(b, "spec_kind", None) or getattr(b, "TYPE", None)
    if kind:
        return kind
    if isinstance(b, py_trees.composites.Sequence):
        return "sequence"
    if isinstance(b, py_trees.composites.Selector):
        return "selector"
    if isinstance(b, py_trees.composites.Parallel):
        return "parallel"
    return type(b).__name__


def _shape_mark(b: py_trees.behaviour.Behaviour) -> str:
    """py_trees' own ascii glyphs, so the dumps read like py_trees' console output."""
    if isinstance(b, py_trees.composites.Sequence):
        return "{-}" if b.memory else "[-]"
    if isinstance(b, py_trees.composites.Selector):
        return "{o}" if b.memory else "[o]"
    if isinstance(b, py_trees.composites.Parallel):
        return "/_/"
    if isinstance(b, py_trees.decorators.Decorator):
        return "-^-"
    return "-->"


def text(root: py_trees.behaviour.Behaviour, status: bool = True, unicode: bool = False) -> str:
    """The tree as indented text, one node per line.

    A line is ``<shape> <name> (<type>) [<status>] -- <feedback>``; the type is shown when it
    differs from the name, ``<<`` marks the tip: the leaf where the last tick ended (the active
    leaf while the tree is RUNNING).
    Shapes: ``{-}``/``[-]`` sequence with/without memory, ``{o}``/``[o]`` selector, ``/_/``
    parallel, ``-^-`` decorator, ``-->`` leaf.

    Args:
        root: the tree.
        status: show each node's status and feedback message.
        unicode: use ✓/✕ instead of o/x for SUCCESS/FAILURE.

    Returns:
        the text, ending with a newline.
    """
    return _status_text(_static_lines(root), root, status, unicode)


def _static_lines(root: py_trees.behaviour.Behaviour) -> list[tuple[py_trees.behaviour.Behaviour, str]]:
    """Each node with the part of its text line that does not change while the tree runs."""
    out: list[tuple[py_trees.behaviour.Behaviour, str]] = []

    def visit(b: py_trees.behaviour.Behaviour, depth: int) -> None:
        kind = kind_of(b)
        line = "    " * depth + _shape_mark(b) + " " + b.name.replace("\n", " ")
        if kind != b.name:
            line += f" ({kind})"
        out.append((b, line))
        for child in b.children:
            visit(child, depth + 1)

    visit(root, 0)
    return out


def _status_text(static: list[tuple[py_trees.behaviour.Behaviour, str]], root: py_trees.behaviour.Behaviour,
                 status: bool, unicode: bool) -> str:
    if not status:
        return "\n".join(line for _, line in static) + "\n"
    marks = _MARKS_UNICODE if unicode else _MARKS_ASCII
    tip = root.tip()
    lines = []
    for b, line in static:
        line = f"{line} [{marks[b.status]}]"
        if b.feedback_message:
            line += " -- " + b.feedback_message
        if b is tip and not b.children:
            line += " <<"
        lines.append(line)
    return "\n".join(lines) + "\n"


def _quote(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _dot_style(b: py_trees.behaviour.Behaviour) -> tuple[str, str, str]:
    """(shape, fill colour, second label line) in py_trees' colour scheme."""
    if isinstance(b, py_trees.composites.Selector):
        return "octagon", "cyan", "selector" + (" (memory)" if b.memory else "")
    if isinstance(b, py_trees.composites.Sequence):
        return "box", "orange", "sequence" + (" (memory)" if b.memory else "")
    if isinstance(b, py_trees.composites.Parallel):
        policy = type(b.policy).__name__
        selected = getattr(b.policy, "children", None)
        if selected:
            policy += "(" + ", ".join(c.name for c in selected) + ")"
        if getattr(b.policy, "synchronise", False):
            policy += " sync"
        return "parallelogram", "gold", policy
    if isinstance(b, py_trees.decorators.Decorator):
        return "ellipse", "ghostwhite", kind_of(b)
    return "ellipse", "gray85", kind_of(b)


def dot(root: py_trees.behaviour.Behaviour, status: bool = True, title: str | None = None) -> str:
    """The tree as graphviz dot text.

    Node ids are ``n0, n1, ...`` in depth-first order, so equal names never collide. Each node
    shows its name and its kind; with ``status`` the outline shows the status (green SUCCESS,
    red FAILURE, blue RUNNING, thick for the active branch).

    Args:
        root: the tree.
        status: colour the outlines by status.
        title: a graph label (e.g. the tree file and the tick).

    Returns:
        the dot text.
    """
    out = [
        "digraph tree {",
        "  graph [ordering=out, fontname=Helvetica, fontsize=10"
        + (f", label={_quote(title)}, labelloc=t" if title else "") + "];",
        "  node [fontname=Helvetica, fontsize=9, style=filled];",
        "  edge [arrowsize=0.6];",
    ]
    counter = 0

    def visit(b: py_trees.behaviour.Behaviour) -> str:
        nonlocal counter
        ident = f"n{counter}"
        counter += 1
        shape, fill, second = _dot_style(b)
        label = b.name if second == b.name else f"{b.name}\n{second}"
        attrs = [f"label={_quote(label)}", f"shape={shape}", f"fillcolor={fill}"]
        if status and b.status in _DOT_STATUS:
            attrs.append(f"color={_DOT_STATUS[b.status]}")
            attrs.append("penwidth=3" if b.status == Status.RUNNING else "penwidth=2")
        out.append(f"  {ident} [{', '.join(attrs)}];")
        for child in b.children:
            out.append(f"  {ident} -> {visit(child)};")
        return ident

    visit(root)
    out.append("}")
    return "\n".join(out) + "\n"


def graphviz_available() -> bool:
    """Whether the graphviz ``dot`` program is on the PATH (needed for svg and png)."""
    return shutil.which("dot") is not None


def render_image(dot_text: str, path: str | Path, fmt: str | None = None) -> Path | None:
    """Render dot text to an image with graphviz.

    Args:
        dot_text: from :func:`dot`.
        path: the output file.
        fmt: ``svg`` or ``png``; default from the file's suffix.

    Returns:
        the path written, or None when graphviz is not installed or fails.
    """
    exe = shutil.which("dot")
    if exe is None:
        return None
    path = Path(path)
    fmt = fmt or path.suffix.lstrip(".") or "svg"
    try:
        subprocess.run([exe, f"-T{fmt}", "-o", str(path)], input=dot_text.encode("utf-8"),
                       check=True, capture_output=True, timeout=60)
    except (OSError, subprocess.SubprocessError):
        return None
    return path if path.exists() else None


def write_dumps(
    root: py_trees.behaviour.Behaviour,
    out_dir: str | Path,
    stem: str = "tree",
    status: bool = True,
    images: tuple[str, ...] = ("svg", "png"),
    title: str | None = None,
) -> dict[str, Path]:
    """Write ``<stem>.txt`` and ``<stem>.dot`` always, and images where graphviz is installed.

    Args:
        root: the tree.
        out_dir: the folder (created if missing).
        stem: the file name without suffix.
        status: include status marks and colours.
        images: image formats to try.
        title: graph label for the dot picture.

    Returns:
        format (``txt``, ``dot``, ``svg``, ``png``) -> path, for the files written.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written: dict[str, Path] = {}
    txt = out_dir / f"{stem}.txt"
    txt.write_text(text(root, status=status, unicode=True), encoding="utf-8")
    written["txt"] = txt
    dot_text = dot(root, status=status, title=title)
    dot_path = out_dir / f"{stem}.dot"
    dot_path.write_text(dot_text, encoding="utf-8")
    written["dot"] = dot_path
    if graphviz_available():
        for fmt in images:
            image = render_image(dot_text, out_dir / f"{stem}.{fmt}", fmt)
            if image is not None:
                written[fmt] = image
    return written


class StatusTracker:
    """Per-tick status changes of a tree, for logs.

    The nodes and their paths (names joined by ``/`` from the root) are listed once; each call to
    :meth:`changes` compares the current statuses with the previous call's.

    Args:
        root: the tree.
    """

    def __init__(self, root: py_trees.behaviour.Behaviour):
        self.root = root
        self.nodes: list[tuple[py_trees.behaviour.Behaviour, str]] = []

        def visit(b: py_trees.behaviour.Behaviour, prefix: str) -> None:
            path = f"{prefix}/{b.name}" if prefix else b.name
            self.nodes.append((b, path))
            for child in b.children:
                visit(child, path)

        visit(root, "")
        self.paths = {id(b): p for b, p in self.nodes}
        self.previous = [b.status for b, _ in self.nodes]
        self._static = _static_lines(root)

    def text(self, status: bool = True, unicode: bool = False) -> str:
        """Same as :func:`text` for this tree, with the unchanging part of each line prepared once."""
        return _status_text(self._static, self.root, status, unicode)

    def changes(self) -> list[tuple[str, Status, Status]]:
        """``(node path, old status, new status)`` for every node whose status changed."""
        out = []
        for i, (b, path) in enumerate(self.nodes):
            new = b.status
            if new is not self.previous[i]:
                out.append((path, self.previous[i], new))
                self.previous[i] = new
        return out

    def active(self) -> str | None:
        """Path of the active leaf (the tip of the running branch), None if nothing ran."""
        tip = self.root.tip()
        return None if tip is None else self.paths.get(id(tip))
