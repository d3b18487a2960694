"""Where a suite's time goes: from `mazebt bench SUITE --keep-runs --out DIR`, split each exiting
run's time ratio into distance and speed, and class every tick.

    .venv/bin/python benchmarks/time_split.py DIR [--generated]

time ratio = (distance / oracle distance) x (oracle's mean speed / mean speed); the oracle's
mean speed is its path length over its time, which includes its door's request and opening.
Each tick of an exiting run (`ticks.csv` and `trajectory.csv` of the run's folder) is classed by
the active leaf, `explore`'s target (its feedback), whether the safety guard held the request
(sent less than half the asked translation, or of a spot turn's rate) and the true speed (> 0.3
m/s fast, 0.03 to 0.3 slow, below that a spot turn or standing). The held ticks are then split
by why: a translation past the guard's blind bearing, a spot turn refused, a translation scaled
or stopped. Last, `explore`'s asks by the bearing of the asked translation (where the carrot
lies off the heading): the share of the time and the mean speed asked in each band, which shows
whether slowness is asked by the path follower or imposed by the guard (session 6: facing
square across narrow paths, 7.6 % of the time asked 0.15 m/s with the carrot 1.65-1.75 rad off).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

BLIND_BEARING = 1.85   # motion.yaml safety.blind_bearing (only used to label the held ticks)
DOOR_LEAVES = ("StandStill", "Ring", "WaitOpen", "NoteOpened", "NoteNoDoor")
LEAVING_LEAVES = ("HeadOutSquare", "DriveOut")


def tick_class(row: dict, speed: float, turn_rate: float) -> tuple[str, str | None]:
    """The tick's class and, when the guard held the request, why."""
    active, fb = row["active"], row["feedback"]
    if active in LEAVING_LEAVES:
        return "leaving", None
    if active in DOOR_LEAVES:
        return "door wait", None
    if active != "Explore":
        return f"other ({active or '-'})", None
    if fb.startswith("stuck"):
        return "escape (stuck)", None
    kind = "door" if "door" in fb else "frontier" if fb.startswith("to frontier") else "other"
    rvx, rvy, rom = (float(row[k]) for k in ("req_vx", "req_vy", "req_omega"))
    vx, vy, om = (float(row[k]) for k in ("vx", "vy", "omega"))
    rv, sv = math.hypot(rvx, rvy), math.hypot(vx, vy)
    why = None
    if rv > 0.05 and sv < 0.5 * rv:
        if abs(math.atan2(rvy, rvx)) > BLIND_BEARING:
            why = "translation past the blind bearing"
        elif sv < 0.01:
            why = "translation stopped"
        else:
            why = "translation scaled below half"
    elif rv <= 0.05 and abs(rom) > 0.2 and abs(om) < 0.5 * abs(rom):
        why = "spot turn refused"
    if why is not None:
        return f"{kind}: guard holding", why
    if speed > 0.3:
        return f"{kind}: fast", None
    if speed > 0.03:
        return f"{kind}: slow", None
    return (f"{kind}: spot turn" if turn_rate > 0.1 else f"{kind}: standing"), None


BANDS = (0.0, 0.5, 1.0, 1.4, 1.57, 1.65, 1.75, 1.85, 2.5, math.pi + 1e-9)   # [rad]


def ask_band(row: dict, asks: dict) -> None:
    """Count an `explore` tick that asked a translation in its bearing band (ticks, speed sum)."""
    if row["active"] != "Explore" or row["feedback"].startswith("stuck"):
        return
    rvx, rvy = float(row["req_vx"]), float(row["req_vy"])
    v = math.hypot(rvx, rvy)
    if v < 0.02:
        band = "spot turn or stop"
    else:
        b = abs(math.atan2(rvy, rvx))
        k = next(i for i in range(len(BANDS) - 1) if b < BANDS[i + 1])
        band = f"{BANDS[k]:.2f}-{min(BANDS[k + 1], math.pi):.2f} rad"
    n, total = asks.get(band, (0, 0.0))
    asks[band] = (n + 1, total + v)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, help="the bench's --out folder (run with --keep-runs)")
    ap.add_argument("--generated", action="store_true", help="only the generated mazes")
    args = ap.parse_args()
    runs = sorted((args.out / "runs").glob("*"))
    if not runs:
        raise SystemExit(f"{args.out}/runs: no run folders (run the bench with --keep-runs)")
    rows, classes, held, asks = [], {}, {}, {}
    for d in runs:
        s = json.loads((d / "summary.json").read_text())
        if args.generated and "gen" not in s["world"]:
            continue
        rows.append(s)
        if s["outcome"] != "exit" or not (d / "ticks.csv").exists():
            continue
        tr = np.loadtxt(d / "trajectory.csv", delimiter=",", skiprows=1, ndmin=2)
        dt = np.diff(tr[:, 0])
        speed = np.r_[np.hypot(np.diff(tr[:, 1]), np.diff(tr[:, 2])) / dt, 0.0]
        turn = np.r_[np.abs(np.remainder(np.diff(tr[:, 3]) + math.pi, math.tau) - math.pi) / dt,
                     0.0]
        with open(d / "ticks.csv") as f:
            for i, row in enumerate(csv.DictReader(f)):
                if i >= len(speed):
                    break
                c, why = tick_class(row, speed[i], turn[i])
                ask_band(row, asks)
                classes[c] = classes.get(c, 0) + 1
                if why is not None:
                    held[why] = held.get(why, 0) + 1
    ex = [r for r in rows if r["outcome"] == "exit"]
    print(f"{len(rows)} runs, {len(ex)} exits; failing: "
          + (", ".join(f"{r['world']} ({r['outcome']})" for r in rows if r not in ex) or "none"))
    if not ex:
        return
    ratio = np.array([r["time_ratio"] for r in ex])
    dist = np.array([r["distance_m"] / r["oracle_length_m"] for r in ex])
    speed_ratio = ratio / dist
    print(f"time ratio      median {np.median(ratio):.2f}  p90 {np.percentile(ratio, 90):.2f}")
    print(f"distance ratio  median {np.median(dist):.2f}  p90 {np.percentile(dist, 90):.2f}  "
          f"(total {sum(r['distance_m'] for r in ex) / sum(r['oracle_length_m'] for r in ex):.2f})")
    print(f"speed ratio     median {np.median(speed_ratio):.2f}  p90 "
          f"{np.percentile(speed_ratio, 90):.2f}  (mean speed median "
          f"{np.median([r['distance_m'] / r['time_s'] for r in ex]):.3f} m/s, the oracle's "
          f"{np.median([r['oracle_length_m'] / r['oracle_time_s'] for r in ex]):.3f})")
    total = sum(classes.values())
    print(f"ticks of the {len(ex)} exits ({total / 10:.0f} s):")
    for c, n in sorted(classes.items(), key=lambda kv: -kv[1]):
        print(f"  {c:26s} {100 * n / total:5.1f} %  {n / 10 / len(ex):6.1f} s a run")
    total_held = sum(held.values())
    if total_held:
        print(f"the guard holding ({total_held / 10:.0f} s), by why:")
        for w, n in sorted(held.items(), key=lambda kv: -kv[1]):
            print(f"  {w:36s} {100 * n / total_held:5.1f} %")
    if asks:
        print("explore's asks by the carrot's bearing (share of all the time, mean speed asked):")
        for band, (n, v) in sorted(asks.items()):
            print(f"  {band:20s} {100 * n / total:5.1f} %  {v / n:.2f} m/s")


if __name__ == "__main__":
    main()
