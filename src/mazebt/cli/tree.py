"""``mazebt tree``: check, render, format tree files and list the leaf types.

- ``mazebt tree check FILE...``: validate (and build, without ticking); exit 0 if all are right,
  2 with one line per problem otherwise.
- ``mazebt tree render FILE -o DIR``: write tree.txt, tree.dot, and tree.svg/tree.png where the
  graphviz ``dot`` program is installed; without ``-o`` print the text picture.
- ``mazebt tree format FILE``: print the file in canonical form (what the writer produces).
- ``mazebt tree leaves``: print the leaf catalogue (``--write`` regenerates docs/leaves.md).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import py_trees

from mazebt.errors import Problem, UserError


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("tree", help="check, render and format behaviour-tree files",
                                   description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="tree_command", metavar="ACTION")
    parser.set_defaults(func=lambda args: (parser.print_help(), 2)[1])

    check = sub.add_parser("check", help="validate tree files; exit 0 if right, 2 if not")
    check.add_argument("files", nargs="+", metavar="FILE")
    check.set_defaults(func=_check)

    render = sub.add_parser("render", help="write the tree's pictures without running it")
    render.add_argument("file", metavar="FILE")
    render.add_argument("-o", "--out", metavar="DIR", help="folder for tree.txt/.dot/.svg/.png")
    render.set_defaults(func=_render)

    fmt = sub.add_parser("format", help="print the file in canonical form")
    fmt.add_argument("file", metavar="FILE")
    fmt.set_defaults(func=_format)

    leaves = sub.add_parser("leaves", help="print the leaf catalogue")
    leaves.add_argument("--write", action="store_true", help="regenerate docs/leaves.md instead")
    leaves.set_defaults(func=_leaves)


def _check(args: argparse.Namespace) -> int:
    from mazebt.bt.loader import build, load_tree

    problems: list[Problem | str] = []
    for name in args.files:
        try:
            spec = load_tree(name)
            if spec.tree is None:
                print(f"{name}: ok (library: {len(spec.subtrees)} subtrees, no tree)")
                continue
            root = build(spec)
        except UserError as exc:
            problems.extend(exc.problems)
            continue
        finally:
            py_trees.blackboard.Blackboard.clear()  # each file on its own, fresh blackboard
        count = sum(1 for _ in root.iterate())
        print(f"{name}: ok ({count} nodes, {len(spec.all_subtrees())} subtrees)")
    if problems:
        raise UserError(problems)
    return 0


def _render(args: argparse.Namespace) -> int:
    from mazebt.bt import display
    from mazebt.bt.loader import build, load_tree

    root = build(load_tree(args.file))
    if not args.out:
        sys.stdout.write(display.text(root, status=False))
        return 0
    written = display.write_dumps(root, args.out, status=False, title=Path(args.file).name)
    for fmt, path in written.items():
        print(f"wrote {path}")
    if "svg" not in written and "png" not in written:
        print("no svg/png: the graphviz 'dot' program is not installed (e.g. apt install graphviz)")
    return 0


def _format(args: argparse.Namespace) -> int:
    from mazebt.bt.loader import load_tree
    from mazebt.bt.writer import write_tree

    sys.stdout.write(write_tree(load_tree(args.file)))
    return 0


def _leaves(args: argparse.Namespace) -> int:
    from mazebt.bt import catalogue

    if args.write:
        return catalogue.main([])
    sys.stdout.write(catalogue.generate())
    return 0
