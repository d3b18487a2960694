"""Laser-vision benchmark: a matrix of simulated situations, scored against the built worlds.

Situations: straight corridors, dead ends (all door candidates by the course rule), L turns left
and right, the three T shapes, crossings, the parallel-wall-offset junction (the corridor after a
side arm shifted sideways, so the arm's far wall and the main walls do not line up), the 2015
maze's wall step (one wall steps out by 0.2 to 0.4 m: a widening with no way out, where the seed
team's robot saw a side path), a staggered crossing (right arm shifted along x), open space (a 4 x
4 m room) and the exit (beyond an open corridor end). Corridor widths 0.5 to 1.5 m, misalignment
-15..+15 degrees, off-centre positions, range noise sigma 0.01 to 0.03 m, 0 to 5 % dropouts.

Run:  /tmp/v/bin/python benchmarks/bench_vision.py [--n 150] [--seed 1] [--failures]
      /tmp/v/bin/python benchmarks/bench_vision.py --against REV [--n 60] [--reps 1]

``--against REV`` times ``perceive`` of the vision package at git revision REV and of the working
tree side by side on the same scans (interleaved scan by scan, so both see the same machine load)
and prints both p50/p99 and how many records differ.

Prints a confusion matrix (kind), the situation accuracy (kind and openings), compass error
percentiles, landmark errors for both extractors and the time per scan for all vision steps.
"""

from __future__ import annotations

import argparse
import datetime
import math
import platform
import subprocess
import sys
import time
from collections import Counter, defaultdict
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from test_vision_scenes import (  # noqa: E402
    junction_world, open_end_world, room_world, step_world)

from mazebt.errors import UserError  # noqa: E402
from mazebt.simulator import Simulator, load_sim_config  # noqa: E402
from mazebt.simulator.world import World, parse_world  # noqa: E402
from mazebt.vision import load_vision_config, perceive  # noqa: E402
from mazebt.vision.landmarks import extract  # noqa: E402
from mazebt.vision.points import beams_from_scan  # noqa: E402

J = 2.0
SHAPES = {
    "L_left": {"left"}, "L_right": {"right"}, "T_left_right": {"left", "right"},
    "T_left_front": {"left", "front"}, "T_right_front": {"right", "front"},
    "crossing": {"left", "right", "front"},
}


@dataclass
class Case:
    family: str
    world: World
    pose: tuple
    kind: str
    openings: frozenset
    distance: float | None
    band: str            # in / near (0-0.5 m) / mid (0.5-1.0) / far (1.0-1.5) / -
    door: bool | None = None


def _rand_pose(rng, x, w, margin=0.25):
    half = max(w / 2 - margin, 0.0)
    return (x, float(rng.uniform(-half, half)), math.radians(float(rng.uniform(-15, 15))))


def build_cases(n: int, seed: int) -> list[Case]:
    """``n`` cases per family, drawn reproducibly."""
    rng = np.random.default_rng(seed)
    cases: list[Case] = []
    widths = lambda: float(rng.choice([0.5, 0.75, 1.0, 1.25, 1.5]))  # noqa: E731
    for fam, shape in list(SHAPES.items()) + [("offset_jog", None), ("staggered", None)]:
        for k in range(n):
            w, ws = widths(), widths()
            mirror = bool(rng.random() < 0.5)
            if fam == "offset_jog":
                shape_k, jog, stag = {"left", "front"}, float(rng.choice([0.1, 0.15, 0.2])), 0.0
                world = junction_world(shape_k, w, ws, J, jog=jog, mirror=mirror)
            elif fam == "staggered":
                shape_k, jog, stag = {"left", "right", "front"}, 0.0, float(rng.uniform(0.1, 0.3))
                ws = max(ws, 0.75)
                world = junction_world(shape_k, w, ws, J, stagger=stag, mirror=mirror)
            else:
                shape_k, jog, stag = shape, 0.0, 0.0
                world = junction_world(shape_k, w, ws, J, mirror=mirror and False)
                mirror = False
            band = ["in", "near", "mid", "far"][k % 4]
            far_hi = 1.5 - stag   # both staggered arms within reach
            if band == "in":
                x = J + float(rng.uniform(0.15, max(ws - 0.15, 0.16)))
            else:
                lo = {"near": 0.0, "mid": 0.5, "far": 1.0}[band]
                hi = min(lo + 0.5, far_hi) if band == "far" else lo + 0.5
                x = J - float(rng.uniform(lo + 0.02, hi))
            sides = set(shape_k)
            if mirror:
                sides = {{"left": "right", "right": "left"}.get(s, s) for s in sides}
            cases.append(Case(fam, world, _rand_pose(rng, x, w + (jog if band == "in" else 0)),
                              "junction", frozenset(sides), max(0.0, J - x), band))
    for k in range(n):
        w = widths()
        cases.append(Case("corridor", junction_world({"front"}, w, w, J),
                          _rand_pose(rng, float(rng.uniform(-2.0, 4.0)), w), "corridor",
                          frozenset({"front"}), 0.0, "-"))
        # The 2015 maze's offset: one wall steps out by 0.2 to 0.4 m; the robot before, at or
        # after the step must see a plain corridor.
        step = min(float(rng.uniform(0.2, 0.4)), 1.5 - w)   # keep the widened part <= 1.5 m
        if step < 0.15:
            w, step = 1.0, float(rng.uniform(0.2, 0.4))
        cases.append(Case("wall_step", step_world(w, step, J, mirror=bool(rng.random() < 0.5)),
                          _rand_pose(rng, J + float(rng.uniform(-1.5, 1.0)), w), "corridor",
                          frozenset({"front"}), 0.0, "-"))
        end = J + w
        d = float(rng.uniform(0.4, 1.4))
        cases.append(Case("dead_end_door", junction_world(set(), w, w, J),
                          _rand_pose(rng, end - d, w), "dead_end", frozenset(),
                          max(0.0, d - 0.3), "-", door=True))
        room = room_world(4.0, 1.0)
        # Anywhere in the room at least 0.9 m from its walls, facing within 45 degrees of the
        # room's centre (a robot drives into a room; facing a wall from 0.9 m it sees a dead end).
        rx, ry = float(rng.uniform(0.9, 3.1)), float(rng.uniform(0.9, 3.1))
        face = math.atan2(2.0 - ry, 2.0 - rx) if math.hypot(2 - rx, 2 - ry) > 0.3 else 0.0
        cases.append(Case("open_space", room,
                          (rx, ry, face + math.radians(float(rng.uniform(-45, 45)))),
                          "open_space", None, 0.0, "-"))
        cases.append(Case("exit", open_end_world(w),
                          (float(rng.uniform(0.8, 2.5)), float(rng.uniform(-0.5, 0.5)),
                           math.radians(float(rng.uniform(-15, 15)))),
                          "exit", frozenset(), None, "-"))
    return cases


def _sim_config(rng):
    sigma = float(rng.uniform(0.01, 0.03))
    drop = float(rng.choice([0.0, 0.01, 0.02, 0.05]))
    return load_sim_config(overrides={"laser": {"noise_sigma": sigma, "dropout_rate": drop}})


def _true_lines(world: World, pose) -> np.ndarray:
    """(alpha, p) of every wall's line in the robot frame, and its segment in the robot frame."""
    x, y, th = pose
    out = []
    for wl in world.walls:
        (x1, y1), (x2, y2) = wl.segment
        c, s = math.cos(th), math.sin(th)
        a = (c * (x1 - x) + s * (y1 - y), -s * (x1 - x) + c * (y1 - y))
        b = (c * (x2 - x) + s * (y2 - y), -s * (x2 - x) + c * (y2 - y))
        ex, ey = b[0] - a[0], b[1] - a[1]
        nx, ny = -ey, ex
        nn = math.hypot(nx, ny)
        nx, ny = nx / nn, ny / nn
        p = nx * a[0] + ny * a[1]
        if p < 0:
            nx, ny, p = -nx, -ny, -p
        out.append((math.atan2(ny, nx), p, a[0], a[1], b[0], b[1]))
    return np.array(out)


def _line_errors(lines, truth: np.ndarray) -> list[tuple[float, float]]:
    """(|d alpha| deg, |d p| m) of each extracted line against the true wall it lies on."""
    errs = []
    for ln in lines:
        mx = 0.5 * (ln.start[0] + ln.end[0])
        my = 0.5 * (ln.start[1] + ln.end[1])
        best = None
        for a, p, x1, y1, x2, y2 in truth:
            ex, ey = x2 - x1, y2 - y1
            u = np.clip(((mx - x1) * ex + (my - y1) * ey) / (ex * ex + ey * ey), 0, 1)
            d = math.hypot(x1 + u * ex - mx, y1 + u * ey - my)
            if best is None or d < best[0]:
                best = (d, a, p)
        _, a, p = best
        da = abs(math.remainder(ln.alpha - a, math.pi))
        # Same normal direction: compare p; opposite normal (p near 0 cases): compare with -p.
        dp = abs(ln.p - p) if abs(math.remainder(ln.alpha - a, 2 * math.pi)) < 1 else abs(ln.p + p)
        errs.append((math.degrees(da), dp))
    return errs


def run(n: int, seed: int, debug: int | None = None) -> dict:
    """Score every case; with ``debug`` set, return that case's world, scan and settings."""
    cfg = load_vision_config()
    rng = np.random.default_rng(seed + 1000)
    cases = build_cases(n, seed)
    confusion: dict[str, Counter] = defaultdict(Counter)
    per_family: dict[str, list[bool]] = defaultdict(list)
    per_band: dict[str, list[bool]] = defaultdict(list)
    failures = []
    compass_err, times, wall_times, dist_err = [], [], [], []
    door_right, door_false_pos = [], []
    lm = {m: {"err": [], "time": [], "count": []} for m in ("split_merge", "hough")}
    skipped = 0
    compass_none = 0
    door_fail: list[int] = []
    compass_outliers: list[tuple] = []
    for i, c in enumerate(cases):
        try:
            world = replace(c.world, start=c.pose)
            # Check the pose like a world file's start (footprint clear of every wall).
            parse_world(world.to_dict())
        except UserError:
            skipped += 1
            continue
        sim_cfg = _sim_config(rng)
        sim = Simulator(world, config=sim_cfg, seed=seed * 7919 + i)
        if debug is not None and i == debug:
            return dict(world=world, scan=sim.scan(), sim_cfg=sim_cfg)
        scan = sim.scan()
        perceive(scan, cfg)  # warm caches
        # CPU time of this process (other jobs on a loaded machine do not count) and wall time;
        # the best of three runs of the same scan removes one-off cache and scheduler noise.
        best_cpu = best_wall = math.inf
        for _ in range(3):
            t0, c0 = time.perf_counter(), time.process_time()
            p = perceive(scan, cfg)
            best_wall = min(best_wall, time.perf_counter() - t0)
            best_cpu = min(best_cpu, time.process_time() - c0)
        times.append(best_cpu)
        wall_times.append(best_wall)
        j = p.junction
        got_kind = j.kind.value
        confusion[c.kind][got_kind] += 1
        ok = got_kind == c.kind
        if ok and c.openings is not None:
            ok = {o.value for o in j.openings} == set(c.openings)
        per_family[c.family].append(ok)
        if c.band != "-":
            per_band[c.band].append(ok)
        if not ok:
            failures.append((i, c.family, c.band, round(c.pose[0], 2), round(c.pose[1], 2),
                             round(math.degrees(c.pose[2]), 1), got_kind,
                             sorted(o.value for o in j.openings),
                             sorted(c.openings) if c.openings is not None else None))
        if ok and c.distance is not None and c.kind in ("junction", "dead_end"):
            dist_err.append(abs(j.distance_m - c.distance))
        if c.kind == "dead_end":
            door_right.append(p.door_candidate == c.door)
            if p.door_candidate != c.door:
                door_fail.append(i)
        elif c.kind != "dead_end":
            door_false_pos.append(p.door_candidate)
        true = math.remainder(-c.pose[2], math.pi / 2)
        if c.family != "exit" and abs(true) <= math.radians(15.0):
            if p.misalignment_rad is None:
                compass_none += 1
            else:
                err = abs(math.remainder(p.misalignment_rad - true, math.pi / 2))
                compass_err.append(math.degrees(err))
                if math.degrees(err) > 1.0:
                    compass_outliers.append((i, c.family, round(math.degrees(err), 2)))
        if c.family in ("exit",):
            continue
        truth = _true_lines(world, c.pose)
        beams = beams_from_scan(scan, cfg.scan)
        for m in lm:
            t0 = time.perf_counter()
            lines = extract(beams, p.misalignment_rad, math.pi / 2, cfg.landmarks, method=m)
            lm[m]["time"].append(time.perf_counter() - t0)
            lm[m]["err"] += _line_errors(lines, truth)
            lm[m]["count"].append(len(lines))
    try:
        load = Path("/proc/loadavg").read_text().split()[0]
    except OSError:
        load = "n/a"
    decision = [ok for f, v in per_family.items() if f not in ("corridor", "exit", "wall_step")
                for ok in v]
    return dict(confusion=confusion, per_family=per_family, per_band=per_band,
                failures=failures, compass=np.array(compass_err), times=np.array(times),
                wall_times=np.array(wall_times),
                dist=np.array(dist_err), door_right=door_right, door_fp=door_false_pos,
                lm=lm, decision=decision, skipped=skipped, compass_none=compass_none,
                door_fail=door_fail, compass_outliers=compass_outliers, load=load,
                cases=len(cases), n=n, seed=seed)


def _pct(a, q):
    return float(np.percentile(a, q)) if len(a) else float("nan")


def report(r: dict) -> str:
    kinds = ["corridor", "dead_end", "junction", "open_space", "exit"]
    out = []
    out.append(f"cases: {r['cases'] - r['skipped']} scored ({r['skipped']} poses rejected as "
               f"touching a wall), {r['n']} drawn per family, seed {r['seed']}")
    out.append("")
    out.append("Confusion matrix (rows: truth, columns: reported kind)")
    out.append("")
    out.append("| truth \\ got | " + " | ".join(kinds) + " |")
    out.append("|---|" + "---|" * len(kinds))
    for k in kinds:
        row = r["confusion"].get(k, Counter())
        out.append(f"| {k} | " + " | ".join(str(row.get(g, 0)) for g in kinds) + " |")
    out.append("")
    out.append("Situations right (kind and openings; open space: kind only)")
    out.append("")
    out.append("| family | right | of | % |")
    out.append("|---|---|---|---|")
    for f, v in sorted(r["per_family"].items()):
        out.append(f"| {f} | {sum(v)} | {len(v)} | {100 * np.mean(v):.1f} |")
    d = r["decision"]
    out.append(f"| **decision points (all but corridor, wall_step, exit)** | {sum(d)} | {len(d)} | "
               f"**{100 * np.mean(d):.1f}** |")
    out.append("")
    out.append("Junction situations by the robot's distance to the decision point")
    out.append("")
    out.append("| distance | right | of | % |")
    out.append("|---|---|---|---|")
    names = {"in": "in it (0 m)", "near": "0-0.5 m ahead", "mid": "0.5-1.0 m ahead",
             "far": "1.0-1.5 m ahead"}
    for b in ("in", "near", "mid", "far"):
        v = r["per_band"].get(b, [])
        if v:
            out.append(f"| {names[b]} | {sum(v)} | {len(v)} | {100 * np.mean(v):.1f} |")
    out.append("")
    ce = r["compass"]
    out.append(f"Compass error |e_z - true| over {len(ce)} scans with |misalignment| <= 15 deg: "
               f"p50 {_pct(ce, 50):.3f} deg, p95 {_pct(ce, 95):.3f} deg, max {ce.max():.3f} deg"
               f" ({r['compass_none']} such scans without a compass answer)")
    de = r["dist"]
    out.append(f"distance_m error (correct junctions and dead ends): p50 {_pct(de, 50):.3f} m, "
               f"p95 {_pct(de, 95):.3f} m")
    out.append(f"Door candidate right on dead ends: {sum(r['door_right'])}/{len(r['door_right'])};"
               f" false door candidates elsewhere: {sum(r['door_fp'])}/{len(r['door_fp'])}")
    t = r["times"] * 1e3
    tw = r["wall_times"] * 1e3
    out.append(f"Time per 1000-beam scan, all vision steps (perceive), CPU time: p50 "
               f"{_pct(t, 50):.3f} ms, p99 {_pct(t, 99):.3f} ms, max {t.max():.3f} ms; wall time: "
               f"p50 {_pct(tw, 50):.3f} ms, p99 {_pct(tw, 99):.3f} ms (load average during the "
               f"run: {r['load']})")
    out.append("")
    out.append("Wall landmarks (each extracted line against the true wall nearest its midpoint)")
    out.append("")
    out.append("| method | lines/scan | angle p50 (deg) | angle p95 | p p50 (mm) | p p95 (mm) | "
               "off > 5 cm or 3 deg | time p50 (ms) | time p99 |")
    out.append("|---|---|---|---|---|---|---|---|---|")
    for m, v in r["lm"].items():
        e = np.array(v["err"]) if v["err"] else np.zeros((0, 2))
        bad = float(np.mean((e[:, 1] > 0.05) | (e[:, 0] > 3))) * 100 if len(e) else 0
        tt = np.array(v["time"]) * 1e3
        out.append(f"| {m} | {np.mean(v['count']):.1f} | {_pct(e[:, 0], 50):.3f} | "
                   f"{_pct(e[:, 0], 95):.3f} | {1e3 * _pct(e[:, 1], 50):.1f} | "
                   f"{1e3 * _pct(e[:, 1], 95):.1f} | {bad:.1f} % | {_pct(tt, 50):.3f} | "
                   f"{_pct(tt, 99):.3f} |")
    return "\n".join(out)


def machine() -> str:
    cpu = "unknown cpu"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    nproc = subprocess.run(["nproc"], capture_output=True, text=True).stdout.strip()
    return (f"{datetime.date.today().isoformat()}, {cpu}, nproc {nproc}, "
            f"Python {platform.python_version()}, numpy {np.__version__}")


def _vision_at(rev: str):
    """The vision package as it was at git revision ``rev``, imported under another name."""
    import importlib
    import io
    import re
    import tarfile
    import tempfile

    tar = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "src/mazebt/vision"],
                         capture_output=True, check=True).stdout
    tmp = Path(tempfile.mkdtemp(prefix="vision_at_"))
    with tarfile.open(fileobj=io.BytesIO(tar)) as tf:
        tf.extractall(tmp, filter="data")
    pkg = tmp / "vision_before"
    (tmp / "src" / "mazebt" / "vision").rename(pkg)
    for f in pkg.glob("*.py"):
        f.write_text(re.sub(r"\bmazebt\.vision\b", "vision_before", f.read_text()))
    sys.path.insert(0, str(tmp))
    return importlib.import_module("vision_before")


def compare(rev: str, n: int, seed: int, reps: int) -> str:
    """CPU time per scan of ``perceive`` at ``rev`` and now, interleaved on the same scans."""
    before = _vision_at(rev)
    cfg_b, cfg_a = before.load_vision_config(), load_vision_config()
    rng = np.random.default_rng(seed + 1000)
    tb, ta, differ = [], [], 0
    for i, c in enumerate(build_cases(n, seed)):
        try:
            world = replace(c.world, start=c.pose)
            parse_world(world.to_dict())
        except UserError:
            continue
        scan = Simulator(world, config=_sim_config(rng), seed=seed * 7919 + i).scan()
        pb, pa = before.perceive(scan, cfg_b), perceive(scan, cfg_a)   # warm caches
        differ += (pb.junction.kind.value, sorted(o.value for o in pb.junction.openings)) != \
            (pa.junction.kind.value, sorted(o.value for o in pa.junction.openings))
        bb = ba = math.inf
        for _ in range(reps):
            c0 = time.process_time()
            before.perceive(scan, cfg_b)
            bb = min(bb, time.process_time() - c0)
            c0 = time.process_time()
            perceive(scan, cfg_a)
            ba = min(ba, time.process_time() - c0)
        tb.append(bb)
        ta.append(ba)
    tb, ta = np.array(tb) * 1e3, np.array(ta) * 1e3
    load = Path("/proc/loadavg").read_text().split()[0]
    return (f"{len(ta)} scans, CPU time per perceive, best of {reps}, load {load}\n"
            f"{rev}: p50 {_pct(tb, 50):.3f} ms, p99 {_pct(tb, 99):.3f} ms, max {tb.max():.3f} ms\n"
            f"now: p50 {_pct(ta, 50):.3f} ms, p99 {_pct(ta, 99):.3f} ms, max {ta.max():.3f} ms\n"
            f"junction kind or openings differ on {differ} scans")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=60, help="cases per family")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--failures", action="store_true", help="list the misclassified cases")
    ap.add_argument("--against", metavar="REV", default=None,
                    help="time perceive at git revision REV and now side by side, then stop")
    ap.add_argument("--reps", type=int, default=1, help="with --against: best of this many runs")
    args = ap.parse_args()
    if args.against:
        print(f"machine: {machine()}")
        print(compare(args.against, args.n, args.seed, args.reps))
        return 0
    r = run(args.n, args.seed)
    print(f"machine: {machine()}")
    print(report(r))
    if args.failures:
        for f in r["failures"]:
            print("FAIL", f)
        print("door candidate wrong on cases", r["door_fail"])
        print("compass error > 1 deg (case, family, deg):", r["compass_outliers"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
