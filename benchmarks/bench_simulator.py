"""Simulator speed: mazebt against IR-SIM 2.12 on the same maze, and how the step cost scales.

Run from the repository root with the project's Python::

    /tmp/v/bin/python benchmarks/bench_simulator.py            # full run (3 to 6 minutes)
    /tmp/v/bin/python benchmarks/bench_simulator.py --quick    # fewer rounds, a smoke test
    /tmp/v/bin/python benchmarks/bench_simulator.py --no-irsim # mazebt only
    /tmp/v/bin/python benchmarks/bench_simulator.py --check    # ray caster and clearance against
                                                               # a brute-force reference

IR-SIM is installed on first use into ``benchmarks/.venv-irsim`` (a plain venv with
``ir-sim==2.12.0`` and its dependencies from PyPI) and runs in a worker subprocess of that venv;
mazebt runs in this process. Both are timed alternately, round by round, in the same run.

The scene (the same for both simulators):

* a maze of 8 x 8 cells of 1 m, carved by a seeded depth-first search with a few extra openings
  (loops), made of exactly 75 unit wall segments (IR-SIM: 75 static ``linestring`` obstacles);
* one holonomic robot, 0.2 m x 0.4 m rectangle, in a cell next to the maze centre, driving with a
  constant velocity command of 0.1 m/s along +x into the open neighbouring cell;
* a 2D laser of 1000 beams over -2..2 rad, range 0.01..10 m, Gaussian range noise 0.01 m;
* a step of 1/30 s (mazebt's physics rate; IR-SIM's ``step_time`` is set to the same).

Figures are steps per CPU second of the process that simulates (``time.process_time``; the wall
clock is recorded too): on a shared 2-core machine other work inflates wall-clock times far more
than CPU times. Each figure is the median over the rounds; the ratio is the median of the per-round
ratios, since the two simulators of one round run back to back under the same load.

One mazebt step is ``Simulator.step()`` (motion, acceleration limits, collision check, odometry,
events, judging) plus ``Simulator.scan()`` (all 1000 beams; the time advances every step, so the
scan cache never serves it). One IR-SIM step is ``env.step([vx, vy])`` (kinematics, collision
check, lidar).

Scaling: the maze is tiled 2 x 2 and 4 x 4 (4x and 16x the walls at the same density, 300 and 1200
segments), with the robot in a central tile.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
IRSIM_VENV = HERE / ".venv-irsim"
IRSIM_REQUIREMENT = "ir-sim==2.12.0"

CELLS = 8            # maze cells per side
CELL = 1.0           # cell size [m]
TARGET_WALLS = 75    # unit wall segments in the base maze
MAZE_SEED = 7
SPEED = 0.1          # constant command along +x [m/s]
DT = 1.0 / 30.0      # step period [s]
STEPS = 240          # steps per timed round: 0.8 m of driving, inside the open neighbour cell
BEAMS = 1000
ANGLE_MIN, ANGLE_MAX = -2.0, 2.0
RANGE_MIN, RANGE_MAX = 0.01, 10.0
NOISE_SIGMA = 0.01
FOOTPRINT = (0.2, 0.4)  # length along x, width along y [m]


# ---- the scene -------------------------------------------------------------------------------
def base_maze(seed: int = MAZE_SEED) -> tuple[list[tuple[float, float, float, float]], tuple]:
    """A closed ``CELLS`` x ``CELLS`` maze of exactly ``TARGET_WALLS`` unit segments.

    A depth-first search carves a spanning tree (a perfect maze has ``2 n (n + 1) - (n^2 - 1)``
    wall segments: 81 for n = 8); extra interior walls are then removed at random to add loops
    until ``TARGET_WALLS`` remain.

    Returns:
        (segments as (x1, y1, x2, y2), start cell (i, j)) where the start cell's +x neighbour is
        open and the cell lies next to the maze centre.
    """
    rng = random.Random(seed)
    n = CELLS
    # Interior walls: ("v", i, j) between cells (i, j) and (i + 1, j); ("h", i, j) between
    # (i, j) and (i, j + 1).
    walls = {("v", i, j) for i in range(n - 1) for j in range(n)}
    walls |= {("h", i, j) for i in range(n) for j in range(n - 1)}
    seen = {(0, 0)}
    stack = [(0, 0)]
    while stack:
        i, j = stack[-1]
        options = [(di, dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
                   if 0 <= i + di < n and 0 <= j + dj < n and (i + di, j + dj) not in seen]
        if not options:
            stack.pop()
            continue
        di, dj = rng.choice(options)
        ni, nj = i + di, j + dj
        walls.discard(("v", min(i, ni), j) if di else ("h", i, min(j, nj)))
        seen.add((ni, nj))
        stack.append((ni, nj))
    start = (n // 2 - 1, n // 2 - 1)
    walls.discard(("v",) + start)  # the robot drives from the start cell into its +x neighbour
    boundary = 4 * n
    extra = sorted(walls)
    rng.shuffle(extra)
    while len(walls) + boundary > TARGET_WALLS:
        walls.discard(extra.pop())
    segs = []
    for kind, i, j in sorted(walls):
        if kind == "v":
            segs.append(((i + 1) * CELL, j * CELL, (i + 1) * CELL, (j + 1) * CELL))
        else:
            segs.append((i * CELL, (j + 1) * CELL, (i + 1) * CELL, (j + 1) * CELL))
    side = n * CELL
    for k in range(n):
        a, b = k * CELL, (k + 1) * CELL
        segs += [(a, 0.0, b, 0.0), (a, side, b, side), (0.0, a, 0.0, b), (side, a, side, b)]
    assert len(segs) == TARGET_WALLS, len(segs)
    return segs, start


def scene(tiles: int) -> dict:
    """The base maze tiled ``tiles`` x ``tiles`` (``tiles^2`` times the walls, same density).

    Returns:
        ``{"walls": [[x1, y1, x2, y2], ...], "start": [x, y, theta], "size": side length}``.
    """
    segs, (ci, cj) = base_maze()
    side = CELLS * CELL
    out = [[x1 + a * side, y1 + b * side, x2 + a * side, y2 + b * side]
           for a in range(tiles) for b in range(tiles) for x1, y1, x2, y2 in segs]
    t = tiles // 2  # a central tile, so the laser's reach holds as many walls as it can
    start = [t * side + (ci + 0.5) * CELL, t * side + (cj + 0.5) * CELL, 0.0]
    return {"walls": out, "start": start, "size": tiles * side}


# ---- mazebt ----------------------------------------------------------------------------------
def mazebt_simulator(sc: dict, seed: int = 1):
    """A mazebt Simulator on the scene, with the default robot (footprint, laser) and noise."""
    from mazebt.robot.messages import BaseReference
    from mazebt.simulator.simulator import Simulator
    from mazebt.simulator.world import parse_world

    far = -10.0  # an exit polygon the robot never reaches: the run must not end
    data = {
        "name": "bench_maze",
        "robot": {"start": sc["start"]},
        "walls": [[[x1, y1], [x2, y2]] for x1, y1, x2, y2 in sc["walls"]],
        "exit": [[far, far], [far + 1, far], [far + 1, far + 1], [far, far + 1]],
    }
    sim = Simulator(parse_world(data), seed=seed)
    spec = sim.robot.laser
    assert (spec.beams, spec.angle_min, spec.angle_max, spec.range_max) == (
        BEAMS, ANGLE_MIN, ANGLE_MAX, RANGE_MAX), "robot.yaml laser differs from the benchmark's"
    assert abs(sim.dt - DT) < 1e-12 and sim.config.laser.noise_sigma == NOISE_SIGMA
    assert (sim.robot.footprint.length, sim.robot.footprint.width) == FOOTPRINT
    sim.command(BaseReference(vx=SPEED))
    return sim


def time_mazebt(sc: dict, steps: int, lidar: bool) -> dict:
    """Steps per second of mazebt for ``steps`` steps from a fresh simulator (set-up not timed)."""
    sim = mazebt_simulator(sc)
    step, scan = sim.step, sim.scan
    t0, c0 = time.perf_counter(), time.process_time()
    if lidar:
        for _ in range(steps):
            step()
            scan()
    else:
        for _ in range(steps):
            step()
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    assert sim.outcome is None, f"the benchmark drive ended early: {sim.outcome}"
    return {"steps_per_s": steps / cpu, "wall_steps_per_s": steps / wall,
            "x": sim.pose[0] - sc["start"][0]}


# ---- IR-SIM (runs in the worker subprocess, inside benchmarks/.venv-irsim) --------------------
def irsim_yaml(sc: dict, lidar: bool) -> dict:
    """The IR-SIM world description of the scene."""
    robot = {
        "kinematics": {"name": "omni"},
        "shape": {"name": "rectangle", "length": FOOTPRINT[0], "width": FOOTPRINT[1]},
        "state": sc["start"],
        "vel_max": [0.5, 0.5],
    }
    if lidar:
        robot["sensors"] = [{
            "type": "lidar2d", "range_min": RANGE_MIN, "range_max": RANGE_MAX,
            "angle_range": ANGLE_MAX - ANGLE_MIN, "number": BEAMS,
            "noise": True, "std": NOISE_SIGMA,
        }]
    return {
        "world": {"height": sc["size"] + 2, "width": sc["size"] + 2, "offset": [-1, -1],
                  "step_time": DT, "collision_mode": "stop"},
        "robot": [robot],
        "obstacle": [{"kinematics": {"name": "static"}, "state": [0, 0, 0],
                      "shape": {"name": "linestring", "vertices": [[x1, y1], [x2, y2]]}}
                     for x1, y1, x2, y2 in sc["walls"]],
    }


def irsim_worker() -> None:
    """Answer one JSON request per stdin line with one JSON line: a timed IR-SIM round."""
    # Replies go to the original stdout; anything the libraries print goes to stderr.
    replies = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    import numpy as np
    import yaml

    # IR-SIM announces on import, on stderr, each GUI backend it could not load; silence that.
    saved = os.dup(2)
    os.dup2(os.open(os.devnull, os.O_WRONLY), 2)
    try:
        import irsim
    finally:
        os.dup2(saved, 2)

    envs: dict = {}
    tmp = tempfile.mkdtemp(prefix="bench_irsim_")
    for line in sys.stdin:
        req = json.loads(line)
        if req.get("cmd") == "versions":
            import shapely
            print(json.dumps({"irsim": irsim.__version__, "numpy": np.__version__,
                              "shapely": shapely.__version__,
                              "python": platform.python_version()}), file=replies, flush=True)
            continue
        key = (req["tiles"], req["lidar"])
        if key not in envs:
            path = os.path.join(tmp, f"world_{key[0]}_{int(key[1])}.yaml")
            with open(path, "w") as f:
                yaml.safe_dump(irsim_yaml(req["scene"], req["lidar"]), f)
            envs[key] = irsim.make(path, headless=True, log_level="ERROR", seed=1)
        env = envs[key]
        env.reset()
        action = np.array([[SPEED], [0.0]])
        x0 = float(env.robot.state[0, 0])
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(req["steps"]):
            env.step(action)
        cpu, wall = time.process_time() - c0, time.perf_counter() - t0
        state = env.robot.state[:3, 0]
        reply = {"steps_per_s": req["steps"] / cpu, "wall_steps_per_s": req["steps"] / wall,
                 "x": float(state[0]) - x0,
                 "state": [float(v) for v in state], "collision": bool(env.robot.collision)}
        if req["lidar"]:
            ranges = np.asarray(env.get_lidar_scan()["ranges"], dtype=float)
            reply["ranges"] = ranges.tolist()
        print(json.dumps(reply), file=replies, flush=True)


class IrsimWorker:
    """The IR-SIM worker subprocess (created with its venv on first use)."""

    def __init__(self):
        py = IRSIM_VENV / "bin" / "python"
        ready = py.exists() and subprocess.run([str(py), "-c", "import irsim, yaml"],
                                               capture_output=True).returncode == 0
        if not ready:
            print(f"installing {IRSIM_REQUIREMENT} into {IRSIM_VENV} ...", file=sys.stderr)
            if not py.exists():
                subprocess.run([sys.executable, "-m", "venv", str(IRSIM_VENV)], check=True)
            got = subprocess.run([str(py), "-m", "pip", "install", "-q", IRSIM_REQUIREMENT,
                                  "pyyaml"], capture_output=True, text=True)
            if got.returncode != 0:
                raise RuntimeError(f"pip could not install {IRSIM_REQUIREMENT}: "
                                   + (got.stderr.strip().splitlines() or ["no message"])[-1])
        env = dict(os.environ, MPLBACKEND="Agg")
        self.proc = subprocess.Popen([str(py), str(Path(__file__).resolve()), "--irsim-worker"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                     env=env)

    def ask(self, req: dict) -> dict:
        self.proc.stdin.write(json.dumps(req) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError("the IR-SIM worker died (see its messages above)")
        return json.loads(line)

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait(timeout=30)


# ---- the run ---------------------------------------------------------------------------------
def machine() -> dict:
    import numpy

    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        load = Path("/proc/loadavg").read_text().split()[0]  # other work on the machine
    except OSError:
        load = "unknown"
    return {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "nproc": os.cpu_count(),
            "cpu": cpu, "python": platform.python_version(), "numpy": numpy.__version__,
            "loadavg_1min": load}


def cross_check(sc: dict, reply: dict) -> float:
    """RMS of IR-SIM's ranges minus mazebt's exact ray cast from IR-SIM's final pose [m].

    Both see the same maze, so this should equal IR-SIM's range noise (sigma = 0.01 m).
    """
    import numpy as np

    from mazebt.simulator.geometry import raycast

    x, y, th = reply["state"]
    inc = (ANGLE_MAX - ANGLE_MIN) / (BEAMS - 1)
    exact = raycast(np.array(sc["walls"], dtype=float), x, y, th + ANGLE_MIN, inc, BEAMS,
                    RANGE_MAX)
    theirs = np.asarray(reply["ranges"])
    both = np.isfinite(exact) & (theirs < RANGE_MAX - 1e-6)
    return float(np.sqrt(np.mean((theirs[both] - exact[both]) ** 2)))


def run(rounds: int, use_irsim: bool) -> dict:
    results = {"machine": machine(), "rows": []}
    worker = None
    if use_irsim:
        try:
            worker = IrsimWorker()
            results["irsim_env"] = worker.ask({"cmd": "versions"})
        except (OSError, RuntimeError, subprocess.CalledProcessError) as e:
            print(f"IR-SIM is not available ({e}); measuring mazebt alone and comparing with "
                  "the anchor figure", flush=True)
            results["irsim_error"] = str(e)
            worker = None
    try:
        for lidar in (True, False):
            for tiles in (1, 2, 4):
                sc = scene(tiles)
                time_mazebt(sc, 20, lidar)  # warm-up (imports, caches)
                mz, ir, mz_wall, ir_wall = [], [], [], []
                last = None
                for _ in range(rounds):
                    mine = time_mazebt(sc, STEPS, lidar)
                    mz.append(mine["steps_per_s"])
                    mz_wall.append(mine["wall_steps_per_s"])
                    if worker:
                        last = worker.ask({"scene": sc, "tiles": tiles, "lidar": lidar,
                                           "steps": STEPS})
                        if last["collision"]:
                            raise RuntimeError("IR-SIM reports a collision: the scene is wrong")
                        ir.append(last["steps_per_s"])
                        ir_wall.append(last["wall_steps_per_s"])
                row = {"walls": len(sc["walls"]), "lidar": lidar,
                       "mazebt": statistics.median(mz), "mazebt_all": mz,
                       "mazebt_wall": statistics.median(mz_wall),
                       "mazebt_travel_m": mine["x"]}
                if worker:
                    row.update(irsim=statistics.median(ir), irsim_all=ir,
                               irsim_wall=statistics.median(ir_wall),
                               ratio=statistics.median(mz) / statistics.median(ir),
                               ratio_paired=statistics.median(a / b for a, b in zip(mz, ir)),
                               irsim_travel_m=last["x"])
                    if lidar and last is not None:
                        row["range_rms_vs_irsim_m"] = cross_check(sc, last)
                results["rows"].append(row)
                print(format_row(row), flush=True)
    finally:
        if worker:
            worker.close()
    return results


def format_row(row: dict) -> str:
    s = (f"walls {row['walls']:5d}  laser {'1000 beams' if row['lidar'] else 'off       '}  "
         f"mazebt {row['mazebt']:6.0f}")
    if "irsim" in row:
        s += f"  IR-SIM {row['irsim']:5.0f}  ratio {row['ratio_paired']:5.1f}x"
    s += f"   (wall clock: mazebt {row['mazebt_wall']:.0f}"
    if "irsim" in row:
        s += f", IR-SIM {row['irsim_wall']:.0f}"
    s += ")"
    if "range_rms_vs_irsim_m" in row:
        s += f"  IR-SIM ranges vs exact: rms {row['range_rms_vs_irsim_m'] * 1000:.1f} mm"
    return s


def summary(results: dict) -> str:
    rows = {(r["walls"], r["lidar"]): r for r in results["rows"]}
    base = rows[(TARGET_WALLS, True)]
    lines = []
    if "irsim" in base:
        lines.append(f"75 walls, 1000 beams: mazebt {base['mazebt']:.0f} steps/s, IR-SIM "
                     f"{base['irsim']:.0f} steps/s, ratio {base['ratio_paired']:.1f}x")
    else:
        lines.append(f"75 walls, 1000 beams: mazebt {base['mazebt']:.0f} steps/s "
                     f"(IR-SIM anchor 200-275 steps/s: {base['mazebt'] / 275:.1f}x to "
                     f"{base['mazebt'] / 200:.1f}x)")
    for lidar in (True, False):
        cost = [1.0 / rows[(TARGET_WALLS * k * k, lidar)]["mazebt"] for k in (1, 2, 4)]
        lines.append(f"mazebt step cost {'with' if lidar else 'without'} the laser at "
                     "1x/4x/16x walls: " + " / ".join(f"{c / cost[0]:.2f}" for c in cost)
                     + " (relative to 1x)")
    return "\n".join(lines)


# ---- correctness check of the geometry kernels ------------------------------------------------
def brute_raycast(segs, x, y, angle0, inc, beams, max_range):
    """Reference: every beam against every segment, one at a time (slow and obvious)."""
    out = []
    for k in range(beams):
        ux, uy = math.cos(angle0 + k * inc), math.sin(angle0 + k * inc)
        best = math.inf
        for x1, y1, x2, y2 in segs:
            ex, ey = x2 - x1, y2 - y1
            den = ux * ey - uy * ex  # p + t u = a + s e, solved by Cramer's rule
            if abs(den) < 1e-15:
                continue
            t = ((x1 - x) * ey - (y1 - y) * ex) / den
            s = ((x1 - x) * uy - (y1 - y) * ux) / den
            if t >= 0 and -1e-12 <= s <= 1 + 1e-12:
                best = min(best, t)
        out.append(best if best <= max_range else math.inf)
    return out


def check(samples: int) -> int:
    """Compare mazebt's kernels with brute force at random poses in the tiled maze."""
    import numpy as np
    from shapely.geometry import LineString

    from mazebt.simulator.geometry import footprint_polygon, raycast, rectangle_clearance
    from mazebt.robot.config import load_robot_config

    fp = load_robot_config().footprint
    sc = scene(2)
    # Rotated a little (as the course's mazes may be), so no formula is exact by accident.
    c, s = math.cos(0.3), math.sin(0.3)
    segs = np.array([[c * a - s * b, s * a + c * b, c * d - s * e, s * d + c * e]
                     for a, b, d, e in sc["walls"]], dtype=float)
    rng = np.random.default_rng(3)
    worst_ray, worst_clear = 0.0, 0.0
    inc = (ANGLE_MAX - ANGLE_MIN) / (BEAMS - 1)
    for _ in range(samples):
        u, v = rng.uniform(0.05, sc["size"] - 0.05, 2)
        x, y = c * u - s * v, s * u + c * v
        th = rng.uniform(-math.pi, math.pi)
        got = raycast(segs, x, y, th + ANGLE_MIN, inc, BEAMS, RANGE_MAX)
        want = np.array(brute_raycast(segs, x, y, th + ANGLE_MIN, inc, BEAMS, RANGE_MAX))
        same_inf = np.isinf(got) == np.isinf(want)
        fin = np.isfinite(want) & np.isfinite(got)
        # Beams that graze a segment's end point may legitimately go either way.
        bad = int((~same_inf).sum())
        if bad > 2:
            print(f"raycast: {bad} beams differ in hit/miss at {(x, y, th)}")
            return 1
        worst_ray = max(worst_ray, float(np.max(np.abs(got[fin] - want[fin]), initial=0.0)))
        body = footprint_polygon(fp, (x, y, th))
        exact = min(body.distance(LineString([(a, b), (c, d)])) for a, b, c, d in segs)
        clear = rectangle_clearance(segs, (x, y, th), fp.length / 2, fp.width / 2, 1.0)
        worst_clear = max(worst_clear, abs(clear - min(exact, 1.0)))
    print(f"checked {samples} poses: worst ray difference {worst_ray:.2e} m, "
          f"worst clearance difference {worst_clear:.2e} m")
    return 0 if worst_ray < 1e-9 and worst_clear < 1e-9 else 1


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=7, help="timed rounds per row (median reported)")
    ap.add_argument("--quick", action="store_true", help="3 rounds")
    ap.add_argument("--no-irsim", action="store_true", help="measure mazebt only")
    ap.add_argument("--json", help="also write the figures to this JSON file")
    ap.add_argument("--check", action="store_true", help="check the geometry kernels and exit")
    ap.add_argument("--irsim-worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.irsim_worker:
        irsim_worker()
        return 0
    if args.check:
        return check(40)
    m = machine()
    print("steps per CPU second of the simulating process (median over rounds); ratio = median "
          "of the per-round ratios")
    print(f"{m['date']}  nproc {m['nproc']}  {m['cpu']}  python {m['python']}  "
          f"numpy {m['numpy']}  load {m['loadavg_1min']}", flush=True)
    results = run(3 if args.quick else args.rounds, not args.no_irsim)
    if "irsim_env" in results:
        e = results["irsim_env"]
        print(f"IR-SIM {e['irsim']} (python {e['python']}, numpy {e['numpy']}, "
              f"shapely {e['shapely']}), headless")
    print(summary(results))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
