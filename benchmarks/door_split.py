"""Before and after the door: how much of a maze run is the search for the door?

    .venv/bin/mazebt bench SUITE --keep-runs --out DIR
    .venv/bin/python benchmarks/door_split.py SUITE DIR [--show 10]

For every run of the suite that exited through a world with one door, the run is cut where the
robot (true pose, from the run's `trajectory.csv`) first comes within 0.15 m of the door's
middle, and the oracle's path where it passes nearest that point. Each part's time is set
against the oracle's for the same part:

    before = t_door / (L_door / v_max),      after = (T - t_door) / (T_oracle - L_door / v_max)

where L_door is the oracle path's length to the door (its request and opening time fall in the
"after" part). In the generated mazes of `sim/suites/maze.yaml` the door is on the only way
out, so "before" is the search of the near side for the door and "after" the way from it to
the exit. Prints the medians, the sums, and the runs whose parts went slowest.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from mazebt.bench import load_suite, run_folder
from mazebt.robot.config import load_robot_config
from mazebt.simulator.generator import generate_world
from mazebt.simulator.oracle import oracle
from mazebt.simulator.world import load_world

NEAR_DOOR_M = 0.15


def along(path: np.ndarray, point: tuple[float, float]) -> float:
    """The arc length of ``path`` (N, 2) at its point nearest ``point``."""
    best, s_best, s = math.inf, 0.0, 0.0
    for p, q in zip(path[:-1], path[1:]):
        v = q - p
        length = float(np.hypot(*v))
        f = 0.0 if length == 0 else float(np.clip(np.dot(np.asarray(point) - p, v) / length ** 2,
                                                  0.0, 1.0))
        d = float(np.hypot(*(p + f * v - point)))
        if d < best:
            best, s_best = d, s + f * length
        s += length
    return s_best


def door_time(trajectory: Path, point: tuple[float, float]) -> float:
    """When the robot first came within NEAR_DOOR_M of ``point`` (else its nearest approach)."""
    rows = list(csv.DictReader(trajectory.open()))
    dist = [math.hypot(float(r["x"]) - point[0], float(r["y"]) - point[1]) for r in rows]
    hit = next((i for i, d in enumerate(dist) if d < NEAR_DOOR_M), int(np.argmin(dist)))
    return float(rows[hit]["t"])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("suite", help="the suite YAML the runs came from")
    ap.add_argument("out", help="the --out folder of `mazebt bench SUITE --keep-runs`")
    ap.add_argument("--show", type=int, default=10, help="slowest runs shown")
    args = ap.parse_args(argv)
    suite = load_suite(args.suite)
    v_max = load_robot_config().limits.v_max
    rows = []
    worlds: dict[str, tuple] = {}      # by label: (world, oracle), once for all trees and seeds
    for spec in suite.runs:
        folder = Path(args.out) / "runs" / run_folder(spec)
        if not (folder / "summary.json").is_file():
            continue
        summary = json.loads((folder / "summary.json").read_text())
        if summary.get("outcome") != "exit":
            continue
        if spec.world_label not in worlds:
            world = generate_world(**spec.world) if isinstance(spec.world, dict) \
                else load_world(spec.world)
            worlds[spec.world_label] = (world, oracle(world) if len(world.doors) == 1 else None)
        world, o = worlds[spec.world_label]
        if o is None:
            continue
        (ax, ay), (bx, by) = world.doors[0].segment
        mid = ((ax + bx) / 2, (ay + by) / 2)
        o_before = along(np.asarray(o.path), mid) / v_max
        t_door = door_time(folder / "trajectory.csv", mid)
        total = float(summary["time_s"])
        rows.append((spec.world_label, spec.seed, total / o.time_s, t_door / o_before,
                     (total - t_door) / max(o.time_s - o_before, 1e-6), t_door, o_before,
                     total - t_door, o.time_s - o_before))
    if not rows:
        sys.exit("door_split.py: no exiting run with one door found: was the suite run with "
                 "--keep-runs into that folder?")
    a = np.array([r[2:] for r in rows])
    print(f"{len(rows)} exits through a world with one door")
    print(f"median time ratio {np.median(a[:, 0]):.2f}: before the door {np.median(a[:, 1]):.2f},"
          f" after it {np.median(a[:, 2]):.2f}")
    print(f"sums: before the door {a[:, 3].sum():.0f} s (oracle {a[:, 4].sum():.0f} s), after it "
          f"{a[:, 5].sum():.0f} s (oracle {a[:, 6].sum():.0f} s); "
          f"{a[:, 3].sum() / (a[:, 3].sum() + a[:, 5].sum()):.0%} of the time is before the door")
    for r in sorted(rows, key=lambda r: -r[2])[:args.show]:
        print(f"  {r[0]} s{r[1]}: {r[2]:.2f} x oracle; before the door {r[5]:.0f} s against "
              f"{r[6]:.0f} s, after it {r[7]:.0f} s against {r[8]:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
