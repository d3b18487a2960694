"""Two `mazebt bench` results compared run for run: is B faster than A?

    .venv/bin/python benchmarks/paired.py A_DIR[,A_DIR2 ...] B_DIR[,B_DIR2 ...] [--show 6]

Each argument is one or more bench output folders (their `runs.csv`), joined with commas: one
seed per folder, say. Runs are matched by (world, tree, seed). Over the pairs where both exit,
the change is the geometric mean of the time ratios B / A,

    r = exp(mean_i log(t_B,i / t_A,i)),   s.e. = r * std(log ratios) / sqrt(n),

so a world twice as fast counts as much as one twice as slow. Why paired: a change to the robot
software moves every run's trajectory, and the time ratios of two whole suites scatter by a few
per cent from that alone; matched run for run, the same worlds and seeds on both sides, the
noise of the comparison is the spread of the per-run changes divided by sqrt(n). Outcomes that
differ (an exit lost or gained) and collisions are listed apart, and the runs that changed most
either way are shown so they can be looked at.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from mazebt.bench import read_runs
from mazebt.errors import UserError


def load_runs(arg: str) -> dict[tuple[str, str, str], dict]:
    """The rows of one or more bench folders' `runs.csv` (comma-separated), by (world, tree,
    seed). Exits with a clear message when a folder has no `runs.csv`."""
    try:
        rows = read_runs(arg.split(","))
    except UserError as exc:
        sys.exit(f"paired.py: {exc}")
    return {(row["world"], row["tree"], row["seed"]): row for row in rows}


def paired_ratio(a: dict, b: dict) -> tuple[float, float, list[tuple[float, tuple]]]:
    """The geometric mean of B's time over A's for the runs both exit, its standard error and
    the per-run ratios (ratio, key), sorted."""
    both = [k for k in a if k in b and a[k]["outcome"] == "exit" and b[k]["outcome"] == "exit"]
    if len(both) < 2:
        return math.nan, math.nan, []
    logs = np.array([math.log(float(b[k]["time_s"]) / float(a[k]["time_s"])) for k in both])
    r = math.exp(float(logs.mean()))
    se = r * float(logs.std(ddof=1)) / math.sqrt(len(logs))
    return r, se, sorted(zip(np.exp(logs).tolist(), both))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a", help="the reference: bench folder(s), comma-separated")
    ap.add_argument("b", help="the change: bench folder(s), comma-separated")
    ap.add_argument("--show", type=int, default=6, help="runs shown that changed most each way")
    args = ap.parse_args(argv)
    a, b = load_runs(args.a), load_runs(args.b)
    common = [k for k in a if k in b]
    if not common:
        sys.exit("paired.py: no (world, tree, seed) in common: were they runs of the same suite?")
    r, se, per_run = paired_ratio(a, b)
    print(f"{len(common)} runs in common; both exit in {len(per_run)}")
    if per_run:
        print(f"time B / A, run for run: {r:.3f} +- {se:.3f} (geometric mean +- s.e.)")
    else:
        print("fewer than two runs exit on both sides: no ratio")
    for name, rows in (("A", a), ("B", b)):
        lost = [k for k in common if rows[k]["outcome"] != "exit"]
        coll = sum(int(rows[k]["collisions"] or 0) for k in common)
        print(f"{name}: {len(common) - len(lost)} exits, {coll} collisions; not exited: "
              + (", ".join(f"{w} s{s} ({rows[(w, t, s)]['outcome']})" for w, t, s in lost)
                 or "none"))

    def label(item: tuple[float, tuple]) -> str:
        ratio, (w, t, s) = item
        return f"{w} s{s}: {a[(w, t, s)]['time_ratio']} -> {b[(w, t, s)]['time_ratio']} x oracle"
    if per_run and args.show > 0:
        print("faster most: " + "; ".join(label(x) for x in per_run[:args.show]))
        print("slower most: " + "; ".join(label(x) for x in per_run[::-1][:args.show]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
