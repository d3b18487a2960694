"""Benchmark: EKF localisation on wall landmarks against dead reckoning over long drifting runs.

The harness drives the simulated robot around a ring of corridors (an in-code world) with a
scripted controller that steers on ground truth, keeping it on the corridor centre line; the
:class:`~mazebt.world_model.localisation.Localiser` only sees odometry and the landmarks extracted
from each scan. Errors are measured in the map frame (the start pose), where dead reckoning lives
too.

Run::

    /tmp/v/bin/python benchmarks/bench_localisation.py      # 2 % and 5 % drift, seeds 1-3, 108 m
    /tmp/v/bin/python benchmarks/bench_localisation.py --laps 1 --drift 0.05 --seeds 4
    /tmp/v/bin/python benchmarks/bench_localisation.py --extractor standin
    /tmp/v/bin/python benchmarks/bench_localisation.py --baseline HEAD~1   # before / after
    /tmp/v/bin/python benchmarks/bench_localisation.py --laps 1 --grid-walls 200 --baseline REV

Prints position error p95/max [m] and heading error p95/max [deg] for the estimate and for
dead reckoning, per drift setting, and the CPU time of ``Localiser.step`` per tick (median, p99;
``time.process_time``). Each run is recorded first (simulation and extraction), then replayed into
the localiser(s): the controller steers on ground truth, so a baseline replayed on the same stream
sees exactly the same run.
"""

from __future__ import annotations

import argparse
import math
import platform
import time

import numpy as np

from mazebt.robot.config import load_robot_config
from mazebt.robot.messages import BaseReference, LaserScan
from mazebt.simulator import Simulator, load_sim_config
from mazebt.simulator.world import parse_world
from mazebt.vision.perception import WallLine
from mazebt.world_model.frames import relative
from mazebt.world_model.localisation import Localiser
from mazebt.world_model.motion_model import wrap_angle

# ---- the world: a 1 m wide ring of corridors with a few alcoves --------------------------------
OUTER = (0.0, 0.0, 12.0, 8.0)
INNER = (1.0, 1.0, 11.0, 7.0)
CENTRE_LINE = [(0.5, 0.5), (11.5, 0.5), (11.5, 7.5), (0.5, 7.5)]


def ring_world() -> dict:
    """World data: outer and inner boxes, with alcoves (0.8 m wide, 0.6 m deep) in the outer
    wall so long corridors have features along them."""
    x0, y0, x1, y1 = OUTER
    walls = []
    # bottom outer wall with two alcoves at x = 3.5..4.3 and 7.5..8.3
    xs = [x0, 3.5, 4.3, 7.5, 8.3, x1]
    walls += [[[xs[0], y0], [xs[1], y0]], [[xs[2], y0], [xs[3], y0]], [[xs[4], y0], [xs[5], y0]]]
    for a, b in ((3.5, 4.3), (7.5, 8.3)):
        walls += [[[a, y0], [a, y0 - 0.6]], [[a, y0 - 0.6], [b, y0 - 0.6]], [[b, y0 - 0.6], [b, y0]]]
    # top outer wall with one alcove at x = 5.6..6.4
    walls += [[[x0, y1], [5.6, y1]], [[6.4, y1], [x1, y1]],
              [[5.6, y1], [5.6, y1 + 0.6]], [[5.6, y1 + 0.6], [6.4, y1 + 0.6]],
              [[6.4, y1 + 0.6], [6.4, y1]]]
    # left and right outer walls; the right one with an alcove at y = 3.6..4.4
    walls += [[[x0, y0], [x0, y1]], [[x1, y0], [x1, 3.6]], [[x1, 4.4], [x1, y1]],
              [[x1, 3.6], [x1 + 0.6, 3.6]], [[x1 + 0.6, 3.6], [x1 + 0.6, 4.4]],
              [[x1 + 0.6, 4.4], [x1, 4.4]]]
    ix0, iy0, ix1, iy1 = INNER
    walls += [[[ix0, iy0], [ix1, iy0]], [[ix1, iy0], [ix1, iy1]], [[ix1, iy1], [ix0, iy1]],
              [[ix0, iy1], [ix0, iy0]]]
    return {"name": "ring", "robot": {"start": [2.0, 0.5, 0.0]}, "walls": walls,
            "exit": [[30.0, 30.0], [31.0, 30.0], [31.0, 31.0], [30.0, 31.0]]}


# ---- scripted controller on ground truth (the harness may read it; the Localiser may not) -----
def control(pose: tuple[float, float, float], speed: float) -> BaseReference:
    """Follow the ring's centre line anticlockwise: pursuit of a point 0.6 m ahead on the path."""
    x, y, th = pose
    pts = np.array(CENTRE_LINE + CENTRE_LINE[:1])
    best = (math.inf, 0, 0.0)
    for i in range(4):
        a, b = pts[i], pts[i + 1]
        ab = b - a
        t = float(np.clip(np.dot([x, y] - a, ab) / np.dot(ab, ab), 0.0, 1.0))
        d = float(np.hypot(*(a + t * ab - [x, y])))
        if d < best[0]:
            best = (d, i, t)
    _, i, t = best
    ahead = 0.6
    a, b = pts[i], pts[i + 1]
    seg_len = float(np.hypot(*(b - a)))
    s = t * seg_len + ahead
    while s > seg_len:
        s -= seg_len
        i = (i + 1) % 4
        a, b = pts[i], pts[i + 1]
        seg_len = float(np.hypot(*(b - a)))
    target = a + (b - a) * (s / seg_len)
    v = target - [x, y]
    v = v / max(np.hypot(*v), 1e-9) * speed
    heading = math.atan2(v[1], v[0])
    c, sn = math.cos(th), math.sin(th)
    return BaseReference(c * v[0] + sn * v[1], -sn * v[0] + c * v[1],
                         float(np.clip(2.5 * wrap_angle(heading - th), -1.2, 1.2)))


# ---- landmark extraction -------------------------------------------------------------------
# STAND-IN: a small split-and-merge extractor used only until mazebt.vision offers one.
def standin_extract(scan: LaserScan, split_m: float = 0.03, break_m: float = 0.15,
                    min_points: int = 15, min_length: float = 0.3) -> list[WallLine]:
    """Split-and-merge plus a total-least-squares fit per segment (benchmark stand-in)."""
    ok = scan.valid
    ang = scan.angles[ok]
    r = scan.ranges[ok]
    pts = np.column_stack((r * np.cos(ang), r * np.sin(ang)))
    if len(pts) < min_points:
        return []
    gaps = np.hypot(*np.diff(pts, axis=0).T) > break_m
    cuts = np.flatnonzero(gaps) + 1
    out: list[WallLine] = []
    stack = [(a, b) for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(pts)])]
    while stack:
        a, b = stack.pop()
        if b - a < min_points:
            continue
        p, q = pts[a], pts[b - 1]
        d = q - p
        n = np.array([-d[1], d[0]]) / max(np.hypot(*d), 1e-9)
        dist = np.abs((pts[a:b] - p) @ n)
        k = int(np.argmax(dist))
        if dist[k] > split_m and 2 < k < b - a - 2:
            stack += [(a, a + k + 1), (a + k, b)]
            continue
        seg = pts[a:b]
        c = seg.mean(axis=0)
        _, sv, vt = np.linalg.svd(seg - c, full_matrices=False)
        normal = vt[1]
        p_ = float(c @ normal)
        if p_ < 0:
            normal, p_ = -normal, -p_
        alpha = math.atan2(normal[1], normal[0])
        tang = np.array([-normal[1], normal[0]])
        s = (seg - c) @ tang
        length = float(s.max() - s.min())
        if length < min_length:
            continue
        m = len(seg)
        res = float(sv[1] / math.sqrt(max(m - 2, 1)))
        sig_a = res / (length * math.sqrt(m / 12.0))
        sig_p = res / math.sqrt(m)  # about the centroid, as mazebt.vision reports it
        st, en = c + s.min() * tang, c + s.max() * tang
        out.append(WallLine(alpha, p_, (float(st[0]), float(st[1])), (float(en[0]), float(en[1])),
                            m, sig_a, sig_p))
    return out


def extractor(which: str = "auto"):
    """The landmark extractor: laser vision's (``mazebt.vision.perceive(scan).landmarks``) when
    the package provides it, else the stand-in above.

    Args:
        which: ``vision``, ``standin`` or ``auto`` (vision when available).
    """
    if which in ("auto", "vision"):
        try:
            from mazebt.vision import load_vision_config, perceive
            cfg = load_vision_config()
            return (lambda scan: perceive(scan, cfg).landmarks), \
                f"mazebt.vision.perceive ({cfg.landmarks.method})"
        except ImportError:
            if which == "vision":
                raise
    return standin_extract, "stand-in split-and-merge (benchmark only)"


# ---- one run: record the sensor stream, then replay it into a localiser -----------------------
def record(drift: float, laps: float, seed: int, speed: float, which: str = "auto") -> dict:
    """Drive ``laps`` rounds of the ring with distance drift ``drift`` and a heading drift.

    The controller steers on ground truth, so the stream (odometry, landmarks, true pose per
    tick) does not depend on the localiser: every localiser replayed on it sees the same run.
    """
    robot = load_robot_config()
    config = load_sim_config(overrides={"odometry": {
        "distance_scale_error": drift, "heading_scale_error": drift / 2,
        "heading_drift_rad_per_m": 0.01, "noise_sigma": 0.002}})
    sim = Simulator(parse_world(ring_world()), robot, config, seed=seed)
    start = sim.pose
    extract, ext_name = extractor(which)
    perimeter = 2 * (11.0 + 7.0)
    ticks: list[tuple] = []
    t0 = time.perf_counter()
    while sim.distance < laps * perimeter and sim.outcome is None:
        scan, odom = sim.scan(), sim.odometry()
        ticks.append((odom, extract(scan), relative(start, sim.pose)))
        sim.command(control(sim.pose, speed))
        sim.run_for(robot.period)
    return {"drift": drift, "seed": seed, "distance_m": sim.distance, "outcome": sim.outcome,
            "extractor": ext_name, "ticks": ticks,
            "ms_per_tick_sim": 1000 * (time.perf_counter() - t0) / max(len(ticks), 1),
            "truth_walls": [relative_segment(start, w.segment) for w in sim.world.walls]}


def replay(stream: dict, make_localiser) -> dict:
    """Run a localiser on a recorded stream; errors against ground truth, CPU time per step.

    Args:
        stream: from :func:`record`.
        make_localiser: zero-argument factory of the localiser to test.

    Returns:
        Error percentiles, CPU time of ``step`` per tick (median, p99, mean) and the map.
    """
    loc = make_localiser()
    pos_e, head_e, pos_o, head_o, nees, cpu = [], [], [], [], [], []
    paths: list[tuple[float, ...]] = []
    clock = time.process_time
    for odom, landmarks, truth in stream["ticks"]:
        t1 = clock()
        est = loc.step(odom, landmarks)
        cpu.append(clock() - t1)
        e = np.array([est.pose[0] - truth[0], est.pose[1] - truth[1],
                      wrap_angle(est.pose[2] - truth[2])])
        paths.append((*truth[:2], *est.pose[:2], odom.x, odom.y))
        pos_e.append(math.hypot(e[0], e[1]))
        head_e.append(abs(math.degrees(e[2])))
        pos_o.append(math.hypot(odom.x - truth[0], odom.y - truth[1]))
        head_o.append(abs(math.degrees(wrap_angle(odom.a - truth[2]))))
        nees.append(float(e @ np.linalg.solve(est.covariance, e)))
    p = lambda v, q: float(np.percentile(v, q))  # noqa: E731
    ms = 1000 * np.array(cpu)
    return {"drift": stream["drift"], "distance_m": stream["distance_m"],
            "outcome": stream["outcome"], "ticks": len(stream["ticks"]),
            "walls": len(loc.wall_map), "extractor": stream["extractor"],
            "pos_p95": p(pos_e, 95), "pos_max": max(pos_e), "head_p95": p(head_e, 95),
            "head_max": max(head_e), "odo_pos_p95": p(pos_o, 95), "odo_pos_max": max(pos_o),
            "odo_head_p95": p(head_o, 95), "odo_head_max": max(head_o),
            "nees_mean": float(np.mean(nees)), "ms_per_tick": stream["ms_per_tick_sim"],
            "loc_ms_median": float(np.median(ms)), "loc_ms_p99": p(ms, 99),
            "loc_ms_mean": float(ms.mean()),
            "landmarks_per_tick": float(np.mean([len(t[1]) for t in stream["ticks"]])),
            "paths": np.array(paths), "map": loc.wall_map.segments(),
            "truth_walls": stream["truth_walls"]}


def run(drift: float, laps: float, seed: int, speed: float, which: str = "auto") -> dict:
    """Record one run and replay it into the current :class:`Localiser`."""
    return replay(record(drift, laps, seed, speed, which), Localiser)


def grid_walls(n: int, seed: int = 0) -> list:
    """``n`` unit walls of a 1 m grid maze far from the ring (x 20..40 m), to time the
    localiser with a bigger map: axis-parallel like the ring's, many collinear, never seen."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        x, y = 20 + int(rng.integers(0, 20)), -10 + int(rng.integers(0, 20))
        out.append(((x, y), (x + 1, y)) if i % 2 else ((x, y), (x, y + 1)))
    return out


def factory(localiser_cls, wall_map_cls, extra: list):
    """A zero-argument localiser factory, its map seeded with ``extra`` walls when given."""
    if not extra:
        return localiser_cls
    from mazebt.world_model.localisation import load_localisation_config

    cfg = load_localisation_config().map
    return lambda: localiser_cls(wall_map=wall_map_cls.from_segments(cfg, extra, 0.001, 0.002))


def baseline_localiser(rev: str):
    """The ``Localiser`` class as it was at git revision ``rev`` (with that revision's wall map),
    loaded from ``git show`` into private modules, for before/after comparisons in one process.

    Returns:
        That revision's ``(Localiser, WallMap)`` classes.
    """
    import importlib.util
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]

    def load(name: str, path: str):
        src = subprocess.run(["git", "-C", str(root), "show", f"{rev}:{path}"], check=True,
                             capture_output=True, text=True).stdout
        spec = importlib.util.spec_from_loader(name, loader=None)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod   # dataclasses look their module up there
        exec(compile(src, f"{rev}:{path}", "exec"), mod.__dict__)
        return mod

    wm = load("_baseline_wall_map", "src/mazebt/world_model/wall_map.py")
    key = "mazebt.world_model.wall_map"
    saved = sys.modules[key]
    sys.modules[key] = wm   # the old localiser's "from ...wall_map import" sees the old map
    try:
        lm = load("_baseline_localisation", "src/mazebt/world_model/localisation.py")
    finally:
        sys.modules[key] = saved
    return lm.Localiser, wm.WallMap


def relative_segment(start, seg) -> tuple:
    """A world segment in the map frame (the start pose)."""
    a, b = (relative(start, (x, y, 0.0))[:2] for x, y in seg)
    return a, b


def plot(r: dict, path: str) -> None:
    """True walls, mapped walls and the three paths of one run, in the map frame."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 6.5))
    for i, (a, b) in enumerate(r["truth_walls"]):
        ax.plot([a[0], b[0]], [a[1], b[1]], color="0.75", lw=6, solid_capstyle="butt",
                label="true walls" if i == 0 else None)
    for i, (a, b) in enumerate(r["map"]):
        ax.plot([a[0], b[0]], [a[1], b[1]], color="tab:blue", lw=1.5,
                label="mapped walls" if i == 0 else None)
    p = r["paths"]
    ax.plot(p[:, 4], p[:, 5], color="tab:red", lw=0.8, label="dead reckoning")
    ax.plot(p[:, 0], p[:, 1], color="k", lw=0.8, label="true path")
    ax.plot(p[:, 2], p[:, 3], color="tab:green", lw=0.8, ls="--", label="estimate")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (map frame = start pose)")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{r['distance_m']:.0f} m, odometry drift {100 * r['drift']:.0f} %: "
                 f"estimate p95 {r['pos_p95']:.3f} m, dead reckoning p95 {r['odo_pos_p95']:.2f} m")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"picture: {path}")


def machine() -> str:
    cpu = "unknown cpu"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import os
    return f"{os.cpu_count()} cores, {cpu}, Python {platform.python_version()}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--drift", type=float, nargs="+", default=[0.02, 0.05],
                    help="odometry distance scale errors to run (heading scale error is half)")
    ap.add_argument("--laps", type=float, default=3.0, help="rounds of the 36 m ring")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--speed", type=float, default=0.45)
    ap.add_argument("--plot", metavar="PNG", help="draw the first run's map and paths here")
    ap.add_argument("--extractor", choices=["auto", "vision", "standin"], default="auto",
                    help="landmarks from mazebt.vision (auto: when available) or the stand-in")
    ap.add_argument("--baseline", metavar="REV",
                    help="also replay each run into the Localiser of git revision REV (before/after"
                         " side by side: accuracy and CPU time per step on the same streams)")
    ap.add_argument("--grid-walls", type=int, default=0, metavar="N",
                    help="start every localiser with N far-away grid walls in its map (timing"
                         " with a bigger map; they are never seen)")
    args = ap.parse_args()
    print(f"# bench_localisation  {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}  {machine()}")
    from mazebt.world_model.wall_map import WallMap

    extra = grid_walls(args.grid_walls)
    new = factory(Localiser, WallMap, extra)
    old = factory(*baseline_localiser(args.baseline), extra) if args.baseline else None
    rows = []
    for d in args.drift:
        for seed in args.seeds:
            stream = record(d, args.laps, seed, args.speed, args.extractor)
            r = replay(stream, new)
            b = replay(stream, old) if old else None
            rows.append((d, seed, r, b))
            if args.plot and len(rows) == 1:
                plot(r, args.plot)
            print(f"drift {100 * d:.0f} % + 0.01 rad/m, seed {seed}: {r['distance_m']:.1f} m, "
                  f"{r['ticks']} ticks, outcome {r['outcome']}, {r['walls']} walls mapped, "
                  f"{r['landmarks_per_tick']:.1f} landmarks per tick, extractor: {r['extractor']}")
            for tag, x in (("estimate", r), (f"baseline {args.baseline}", b)):
                if x is None:
                    continue
                print(f"  {tag} : position p95 {x['pos_p95']:.3f} m  max {x['pos_max']:.3f} m | "
                      f"heading p95 {x['head_p95']:.2f} deg  max {x['head_max']:.2f} deg | "
                      f"mean NEES {x['nees_mean']:.0f} | step CPU median {x['loc_ms_median']:.3f}"
                      f" ms, p99 {x['loc_ms_p99']:.3f} ms, mean {x['loc_ms_mean']:.3f} ms")
            print(f"  odometry : position p95 {r['odo_pos_p95']:.3f} m  max {r['odo_pos_max']:.3f} m"
                  f" | heading p95 {r['odo_head_p95']:.2f} deg  max {r['odo_head_max']:.2f} deg")
            print(f"  cost     : {r['ms_per_tick']:.2f} ms per tick for simulation and extraction")
    print("\n| drift | seed | estimate position p95 / max [m] | estimate heading p95 / max [deg] "
          "| dead reckoning position p95 / max [m] | dead reckoning heading p95 / max [deg] "
          "| walls |\n|---|---|---|---|---|---|---|")
    for d, seed, r, _ in rows:
        print(f"| {100 * d:.0f} % | {seed} | {r['pos_p95']:.3f} / {r['pos_max']:.3f} | "
              f"{r['head_p95']:.2f} / {r['head_max']:.2f} | {r['odo_pos_p95']:.2f} / "
              f"{r['odo_pos_max']:.2f} | {r['odo_head_p95']:.1f} / {r['odo_head_max']:.1f} | "
              f"{r['walls']} |")
    if old:
        print(f"\nbefore ({args.baseline}) / after (working tree), same streams:\n\n"
              "| drift | seed | position p95 [m] | heading p95 [deg] | walls "
              "| step CPU median [ms] | step CPU p99 [ms] |\n|---|---|---|---|---|---|---|")
        for d, seed, r, b in rows:
            print(f"| {100 * d:.0f} % | {seed} | {b['pos_p95']:.3f} / {r['pos_p95']:.3f} | "
                  f"{b['head_p95']:.2f} / {r['head_p95']:.2f} | {b['walls']} / {r['walls']} | "
                  f"{b['loc_ms_median']:.3f} / {r['loc_ms_median']:.3f} | "
                  f"{b['loc_ms_p99']:.3f} / {r['loc_ms_p99']:.3f} |")


if __name__ == "__main__":
    main()
