"""How well `head_out_square` places its way out: for every run of a suite's generated worlds,
each path the leaf fixed, against the true exit.

    .venv/bin/python benchmarks/exit_paths.py SUITE [--first N] [--json OUT.json]

The leaf plans, in the map frame, a path that meets the outline square at the gap's middle.
The map frame is the odometry frame, whose origin is the start pose, so the exit area's centre
is moved into it by the start pose (the EKF's error, a few cm, stays in the figure). The offset
is the exit centre's distance from the path's line, across it: what the body has to spare
is the gap's width less 0.4 m, so more than 0.15 m puts a wall end in the way in narrow gaps.
Prints per run the outcome, the time ratio and the offsets of the leaf's paths, then the count
of runs whose first path is more than 0.15 m off. The runs are the suite's own (same settings,
the default tree), made one after another in this process (about 4 minutes per 100 runs).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from mazebt import bench
from mazebt.bt.leaves import leaving
from mazebt.errors import UserError
from mazebt.simulator.generator import generate_world

OFF_M = 0.15


def offsets(world, paths: list[np.ndarray | None]) -> list[float | None]:
    """Across-offsets [m] of the exit area's centre from each path's line (map frame)."""
    x0, y0, th = world.start
    cx, cy = np.asarray(world.exit, dtype=float).mean(axis=0)
    dx, dy = cx - x0, cy - y0
    c = np.array([math.cos(th) * dx + math.sin(th) * dy, -math.sin(th) * dx + math.cos(th) * dy])
    out = []
    for p in paths:
        if p is None:
            out.append(None)
            continue
        d = p[1] - p[0]
        d = d / np.linalg.norm(d)
        v = c - (p[0] + p[1]) / 2
        out.append(round(float(abs(v[0] * d[1] - v[1] * d[0])), 3))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("suite", help="suite YAML file or shipped suite name")
    ap.add_argument("--first", type=int, default=None, help="only the first N generated runs")
    ap.add_argument("--json", help="also write the rows to this file")
    args = ap.parse_args()
    try:
        suite = bench.load_suite(bench.resolve_suite(args.suite))
    except UserError as exc:
        print(f"exit_paths: {exc}", file=sys.stderr)
        return 2
    runs = [r for r in suite.runs if not isinstance(r.world, str)][:args.first]
    if not runs:
        print(f"exit_paths: {args.suite} has no generated worlds", file=sys.stderr)
        return 2
    fixed: list[np.ndarray | None] = []
    plain = leaving.square_exit_path

    def logged(*a, **k):
        p = plain(*a, **k)
        fixed.append(None if p is None else np.array(p))
        return p

    leaving.square_exit_path = logged
    rows = []
    try:
        for spec in runs:
            fixed.clear()
            row = bench.run_one(spec)
            off = offsets(generate_world(**spec.world), fixed)
            rows.append({"world": spec.world_label, "seed": spec.seed, "outcome": row["outcome"],
                         "time_ratio": row.get("time_ratio"), "offsets_m": off})
            print(f"{spec.world_label:14s} s{spec.seed} {row['outcome']:8s} "
                  f"{row.get('time_ratio')!s:>6s}  {off}", flush=True)
    finally:
        leaving.square_exit_path = plain
    first = [r["offsets_m"][0] for r in rows if r["offsets_m"] and r["offsets_m"][0] is not None]
    bad = sum(1 for v in first if v > OFF_M)
    print(f"{len(rows)} runs, {len(first)} reached the leaf; first path more than {OFF_M} m off: "
          f"{bad}" + (f" (largest {max(first):.2f} m)" if first else ""))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
