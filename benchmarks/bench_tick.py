"""Per-tick compute and whole-run speed of the robot software (issue 4's speed targets).

For each world: one run of the tree in the simulator; per tick the supervisor's own wall-clock
split (vision, world model, tree, act) and, around the whole tick, the process CPU time (robust
on a shared machine); per run the simulated time over the CPU time of the whole run (the
real-time factor, simulator included).

Targets: vision + world model + tree + control <= 5 ms at p99 per tick; a run >= 50 x real time.

    python benchmarks/bench_tick.py [--worlds corridor_left maze_simple ...] [--repeat N] [--json FILE]

With ``--repeat N`` every world runs N times and each figure is the median over the runs (the
runs are deterministic, only the timings vary); ``realtime_x_wall_max`` is the best run's. On a
shared machine, compare two versions by running them alternately in one session.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import numpy as np

from mazebt import harness, supervisor


def measure(world: str, tree: str, seed: int) -> dict:
    cpu_ticks: list[float] = []
    original = supervisor.Supervisor.tick

    def timed(self):
        t0 = time.process_time()
        record = original(self)
        cpu_ticks.append((time.process_time() - t0) * 1e3)
        return record

    supervisor.Supervisor.tick = timed
    try:
        t0 = time.process_time()
        result = harness.run(world, tree, seed, None, pictures=False, snapshots=False)
        cpu_run = time.process_time() - t0
    finally:
        supervisor.Supervisor.tick = original
    ms = {k: np.array([t.ms[k] for t in result.log.ticks]) for k in result.log.ticks[0].ms}
    compute = ms["vision"] + ms["world_model"] + ms["tree"] + ms["act"]
    cpu = np.array(cpu_ticks)
    s = result.summary
    return {
        "world": world, "tree": tree, "outcome": s["outcome"], "sim_time_s": s["time_s"],
        "ticks": s["ticks"],
        "vision_ms_p50": round(float(np.median(ms["vision"])), 3),
        "tree_ms_p50": round(float(np.median(ms["tree"])), 3),
        "compute_ms_p50": round(float(np.median(compute)), 3),
        "compute_ms_p99": round(float(np.percentile(compute, 99)), 3),
        "tick_cpu_ms_p50": round(float(np.median(cpu)), 3),
        "tick_cpu_ms_p99": round(float(np.percentile(cpu, 99)), 3),
        "realtime_x_cpu": round(s["time_s"] / cpu_run, 1),
        "realtime_x_wall": s["realtime_factor"],
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", nargs="*", default=["corridor_left", "corridor_right_narrow",
                                                    "maze_simple", "maze_dynamic"])
    ap.add_argument("--repeat", type=int, default=1, help="runs per world (median figures)")
    ap.add_argument("--json", help="also write the rows to this file")
    ap.add_argument("--maze-trees", nargs="*", default=["maze"],
                    help="trees run on the maze worlds (default: the default tree)")
    args = ap.parse_args()
    rows = []
    load0 = os.getloadavg()[0]
    pairs = [(w, t) for w in args.worlds
             for t in (["corridor"] if w.startswith("corridor") else args.maze_trees)]
    for w, tree in pairs:
        runs = [measure(w, tree, 0) for _ in range(max(1, args.repeat))]
        row = {k: (type(v)(round(float(np.median([r[k] for r in runs])), 3))
                   if isinstance(v, (int, float)) and not isinstance(v, bool) else v)
               for k, v in runs[0].items()}
        row["realtime_x_wall_max"] = max(r["realtime_x_wall"] for r in runs)
        rows.append(row)
        print(json.dumps(rows[-1]), flush=True)
    cols = list(rows[0])
    print("\n| " + " | ".join(cols) + " |\n|" + "---|" * len(cols))
    for r in rows:
        print("| " + " | ".join(str(r[c]) for c in cols) + " |")
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print(f"\n{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; {os.cpu_count()} cores, {cpu}; "
          f"Python {platform.python_version()}, numpy {np.__version__}; "
          f"load {load0:.1f} before, {os.getloadavg()[0]:.1f} after; {args.repeat} run(s) per world")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
