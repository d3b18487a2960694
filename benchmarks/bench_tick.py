"""Per-tick compute and whole-run speed of the robot software (issue 4's speed targets).

For each world: one run of the tree in the simulator; per tick the supervisor's own wall-clock
split (vision, world model, tree, act) and, around the whole tick, the process CPU time (robust
on a shared machine); per run the simulated time over the CPU time of the whole run (the
real-time factor, simulator included).

Targets: vision + world model + tree + control <= 5 ms at p99 per tick; a run >= 50 x real time.

    python benchmarks/bench_tick.py [--worlds corridor_left maze_simple ...] [--repeat N]
                                    [--json FILE] [--plot FILE.png]

With ``--repeat N`` every world runs N times and each figure is the median over the runs (the
runs are deterministic, only the timings vary); ``realtime_x_wall_max`` is the best run's.
``realtime_x_best`` and ``compute_ms_p99_best`` take each tick's minimum over the runs first
(simulated time over the sum of the minima of every pass of the loop, simulator included): on a
shared machine other load only ever adds time, so this is the nearest to a quiet machine's
figure. Compare two versions by running them alternately in one session.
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
    loop_s: list[float] = []          # wall time of each pass of the loop, simulator included
    original = supervisor.Supervisor.tick
    original_run = supervisor.Supervisor.run

    def timed(self):
        t0 = time.process_time()
        record = original(self)
        cpu_ticks.append((time.process_time() - t0) * 1e3)
        return record

    def run(self, max_ticks=None, on_tick=None):
        last = [time.perf_counter()]

        def passed(record):
            if on_tick is not None:
                on_tick(record)
            now = time.perf_counter()
            loop_s.append(now - last[0])
            last[0] = now
        return original_run(self, max_ticks, passed)

    supervisor.Supervisor.tick = timed
    supervisor.Supervisor.run = run
    try:
        t0 = time.process_time()
        result = harness.run(world, tree, seed, None, pictures=False, snapshots=False)
        cpu_run = time.process_time() - t0
    finally:
        supervisor.Supervisor.tick = original
        supervisor.Supervisor.run = original_run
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
        "_loop_s": loop_s, "_compute_ms": compute.tolist(),
        "_stages_ms": {k: ms[k].tolist() for k in STAGES},
    }


STAGES = ("io", "vision", "world_model", "tree", "act")


def best_of(runs: list[dict]) -> dict:
    """Figures of the per-tick minimum over repeated runs (the runs are deterministic: tick i
    does the same work in each): what a quiet machine gives, robust to other load."""
    n = min(len(r["_loop_s"]) for r in runs)
    loop = np.min([r["_loop_s"][:n] for r in runs], axis=0)
    compute = np.min([r["_compute_ms"][:n] for r in runs], axis=0)
    stages = {k: float(np.min([r["_stages_ms"][k][:n] for r in runs], axis=0).mean())
              for k in STAGES}
    # The rest of a pass: the simulator's stepping, the supervisor's log, the harness's record.
    stages["simulator_and_rest"] = max(0.0, float(loop.mean()) * 1e3 - sum(stages.values()))
    return {"compute_ms_p99_best": round(float(np.percentile(compute, 99)), 3),
            "realtime_x_best": round(runs[0]["sim_time_s"] * n / len(runs[0]["_loop_s"])
                                     / float(loop.sum()), 1),
            "_stages_best_ms": stages}


def plot(rows: list[dict], path: str, period_s: float = 0.1) -> None:
    """Where a pass of the loop goes, per world and tree: stacked bars of each stage's mean
    (per-tick minimum over the repeats), against the 50 x line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(rows[0]["_stages_best_ms"])
    fig, ax = plt.subplots(figsize=(9.5, 0.55 * len(rows) + 1.6))
    labels = [f"{r['world']} / {r['tree']}" for r in rows]
    left = np.zeros(len(rows))
    for name in names:
        vals = np.array([r["_stages_best_ms"][name] for r in rows])
        label = {"io": "io (read laser and odometry)"}.get(name, name.replace("_", " "))
        ax.barh(labels, vals, left=left, label=label)
        left += vals
    budget = period_s * 1e3 / 50.0
    ax.axvline(budget, color="k", ls="--", lw=1)
    ax.text(budget, len(rows) - 0.4, " 50 x real time", va="bottom", fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("mean time per control tick [ms] (per-tick minimum over the repeats)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title("Where a control tick goes (simulator included)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", nargs="*", default=["corridor_left", "corridor_right_narrow",
                                                    "maze_simple", "maze_dynamic"])
    ap.add_argument("--repeat", type=int, default=1, help="runs per world (median figures)")
    ap.add_argument("--json", help="also write the rows to this file")
    ap.add_argument("--plot", help="also draw where a tick goes, per world and tree (PNG)")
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
               for k, v in runs[0].items() if not k.startswith("_")}
        row["realtime_x_wall_max"] = max(r["realtime_x_wall"] for r in runs)
        row.update(best_of(runs))
        row.update({f"{k}_ms_best": round(v, 3) for k, v in row["_stages_best_ms"].items()})
        rows.append(row)
        print(json.dumps({k: v for k, v in rows[-1].items() if not k.startswith("_")}), flush=True)
    if args.plot:
        plot(rows, args.plot)
    rows = [{k: v for k, v in r.items() if not k.startswith("_")} for r in rows]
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
