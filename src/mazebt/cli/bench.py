"""``mazebt bench``: a suite of runs in parallel, with tables and a comparison picture."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="run a benchmark suite in parallel and tabulate it",
                       description="Run every (world, tree, seed) of a suite in parallel processes "
                       "and write runs.csv/md, summary.csv/md and comparison.png.")
    p.add_argument("suite", help="suite YAML file or shipped suite name (sim/suites/NAME.yaml)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--out", default=None, help="output folder (default out/bench/SUITE)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--keep-runs", action="store_true",
                   help="also write every run's files (trajectory picture, logs) to OUT/runs/")
    p.set_defaults(func=_bench)


def _bench(args: argparse.Namespace) -> int:
    from mazebt.bench import _markdown, load_suite, resolve_suite, run_suite
    from mazebt.errors import UserError

    if args.workers is not None and args.workers < 1:
        raise UserError("--workers: must be at least 1")
    suite = load_suite(resolve_suite(args.suite))
    out = Path(args.out or f"out/bench/{suite.name}")
    print(f"mazebt bench: {suite.name}: {len(suite.runs)} runs", file=sys.stderr)
    rows, agg = run_suite(suite, args.workers, out, progress=not args.quiet,
                          keep_runs=args.keep_runs)
    print(_markdown(agg, list(agg[0]) if agg else ["tree"]))
    print(f"mazebt bench: tables and comparison.png in {out}/", file=sys.stderr)
    return 0
