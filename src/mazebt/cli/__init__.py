"""The ``mazebt`` command line.

Each sub-command lives in its own module with a ``register(subparsers)`` function. A user's
mistake raises :class:`~mazebt.errors.UserError`, printed as one line per problem with exit 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from mazebt import __version__
from mazebt.errors import UserError

COMMANDS = ("world", "sim", "perceive", "tree", "run", "bench")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # exit 2 with a usage hint, as argparse does
        self.print_usage(sys.stderr)
        sys.stderr.write(f"mazebt: error: {message}\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="mazebt", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"mazebt {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"mazebt.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"mazebt.cli.{name}":
                continue  # command not built yet
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error already printed
        return int(exc.code or 0)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        for problem in exc.problems:
            print(f"mazebt: {problem}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mazebt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into head and the like
        return 0


if __name__ == "__main__":
    sys.exit(main())
