"""The run harness: one attempt of a tree in a simulated world, scored as the course would.

It wires the simulator (through :class:`~mazebt.simulator.SimRobot`, the robot protocol) to the
supervisor, records ground truth for the pictures and the score, and writes the run's files. The
robot software never sees what the harness sees.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import py_trees

from mazebt.bt import display, keys
from mazebt.bt.leaf import tree_reads
from mazebt.bt.loader import build, load_tree
from mazebt.motion.config import load_motion_config
from mazebt.robot.config import RobotConfig, load_robot_config
from mazebt.shipped import DATA, resolve
from mazebt.simulator import SimRobot, Simulator, World, load_sim_config, load_world, resolve_world
from mazebt.simulator.config import SimConfig
from mazebt.supervisor import Supervisor, SupervisorLog
from mazebt.vision import Vision, load_vision_config
from mazebt.world_model.model import WorldModel, load_world_model_config

TREES_DIR = DATA / "trees"
DEFAULT_TREE = "maze"


def resolve_tree(name_or_path: str | None) -> Path:
    """A tree file's path from a path or a shipped tree's name (``trees/NAME.yaml``)."""
    return resolve(name_or_path or DEFAULT_TREE, TREES_DIR, "tree")


@dataclass
class RunResult:
    summary: dict
    trajectory: np.ndarray            # (N, 4): t, x, y, theta (ground truth, per tick)
    odometry: np.ndarray              # (N, 3)
    log: SupervisorLog
    estimate: np.ndarray | None = None         # (N, 3): the robot's pose estimate (map frame)
    wall_map: object = None                    # the localiser's wall map (map frame), if any
    graph: object = None                       # the robot's junction graph (its map frame)
    occupancy: object = None                   # the robot's occupancy grid (map frame), if any
    map_to_world: tuple[float, float, float] = (0.0, 0.0, 0.0)  # map frame pose in the world
    files: dict[str, Path] = field(default_factory=dict)


def run(
    world: str | Path | World | None = None,
    tree: str | Path | None = None,
    seed: int = 0,
    out: str | Path | None = None,
    robot_config: RobotConfig | None = None,
    sim_config: SimConfig | None = None,
    progress: Callable[[str], None] | None = None,
    pictures: bool = True,
    snapshots: bool = True,
) -> RunResult:
    """Run one attempt and (when ``out`` is given) write its files.

    Args:
        world: a world file, a shipped world name (default: the 2015 maze) or a World.
        tree: a tree file or shipped tree name (default: ``maze``).
        seed: seeds the simulator's noise.
        out: folder for summary.json, pictures, tree dumps and logs (None: write nothing).
        robot_config, sim_config: configurations (default: the packaged ones).
        progress: called with a one-line status now and then (simulated time, active behaviour).
        pictures: draw the trajectory picture and render the tree.
        snapshots: keep a tree snapshot at each change of the active behaviour.

    Returns:
        The summary, trajectory and the supervisor's log.

    Raises:
        UserError: a bad world or tree file.
    """
    robot_config = robot_config or load_robot_config()
    sim_config = sim_config or load_sim_config()
    if isinstance(world, World):
        w, world_path = world, f"<generated {world.name}>"
    else:
        world_path = resolve_world(str(world) if world else None)
        w = load_world(world_path, robot_config.footprint)
    tree_path = resolve_tree(str(tree) if tree else None)
    spec = load_tree(tree_path)
    sim = Simulator(w, robot_config, sim_config, seed)
    robot = SimRobot(sim)
    py_trees.blackboard.Blackboard.clear()
    root = build(spec, clock=robot.now)
    vision_config = load_vision_config()
    # The occupancy grid (and its door candidates) only for trees that read it.
    world_model = WorldModel(dataclasses.replace(load_world_model_config(),
                                                 occupancy=tree_reads(root, keys.OCCUPANCY)))
    supervisor = Supervisor(robot, root, Vision(vision_config),
                            robot_config, load_motion_config(), world_model=world_model,
                            snapshot=snapshots)
    traj: list[tuple[float, float, float, float]] = []
    odo: list[tuple[float, float, float]] = []
    last_report = [-1e9]
    wall_start = time.perf_counter()

    est: list[tuple[float, float, float]] = []

    def on_tick(record) -> None:
        traj.append((sim.time, *sim.pose))
        odo.append(sim.odom)
        est.append(world_model.pose if world_model.pose is not None else (math.nan,) * 3)
        if progress is not None and sim.time - last_report[0] >= 5.0:
            last_report[0] = sim.time
            progress(f"t={sim.time:6.1f} s  {record.active.split('/')[-1] or '-':<22} "
                     f"distance {sim.distance:5.1f} m")

    error = None
    try:
        log = supervisor.run(on_tick=on_tick)
    except Exception as exc:  # a bug in robot software: the attempt ends as "error"
        error = "".join(traceback.format_exception(exc))
        log = supervisor.log
    wall = time.perf_counter() - wall_start
    # The course's outcomes come from the simulator; a tree that ended the attempt itself
    # (no way out) is "no_exit".
    outcome = "error" if error else (sim.outcome or log.finished or "timeout")
    summary = _summary(w, world_path, tree_path, seed, sim, log, outcome, wall, robot_config,
                       sim_config)
    if error:
        summary["error"] = error.strip().splitlines()[-1]
    result = RunResult(summary, np.array(traj).reshape(-1, 4), np.array(odo).reshape(-1, 3), log,
                       graph=world_model.graph, map_to_world=_map_to_world(w, world_model),
                       estimate=np.array(est).reshape(-1, 3),
                       wall_map=getattr(world_model.localiser, "wall_map", None),
                       occupancy=world_model.occupancy)
    summary.update(_pose_errors(result, w))
    if out is not None:
        result.files = write_run(result, w, root, Path(out), error, pictures)
    return result


def _map_to_world(world, world_model) -> tuple[float, float, float]:
    """Where the robot's map frame lies in the world (for pictures only: ground truth).

    Odometry starts at the start pose; the map frame is odometry turned by the world model's
    ``turn``, so world = start (+) R(-turn) map.
    """
    x, y, th = world.start
    return (x, y, th - getattr(world_model, "turn", 0.0))


def _to_world(frame: tuple[float, float, float], poses: np.ndarray) -> np.ndarray:
    """Poses (N, 3) given in ``frame`` expressed in the world."""
    x, y, th = frame
    c, s = math.cos(th), math.sin(th)
    return np.column_stack((x + c * poses[:, 0] - s * poses[:, 1],
                            y + s * poses[:, 0] + c * poses[:, 1], poses[:, 2] + th))


def _pose_errors(result: RunResult, world) -> dict:
    """Estimate and plain odometry against ground truth (harness only: the robot never sees it)."""
    truth = result.trajectory[:, 1:4]
    if not len(truth):
        return {}
    est = _to_world(result.map_to_world, result.estimate)
    odo = _to_world(world.start, result.odometry)
    e = np.hypot(est[:, 0] - truth[:, 0], est[:, 1] - truth[:, 1])
    h = np.abs((est[:, 2] - truth[:, 2] + math.pi) % (2 * math.pi) - math.pi)
    o = np.hypot(odo[:, 0] - truth[:, 0], odo[:, 1] - truth[:, 1])
    oh = np.abs((odo[:, 2] - truth[:, 2] + math.pi) % (2 * math.pi) - math.pi)
    ok = np.isfinite(e)
    return {
        "pose_error_m_mean": round(float(e[ok].mean()), 4) if ok.any() else None,
        "pose_error_m_max": round(float(e[ok].max()), 4) if ok.any() else None,
        "heading_error_deg_max": round(float(np.degrees(h[ok].max())), 3) if ok.any() else None,
        "odometry_error_m_max": round(float(o.max()), 4),
        "odometry_heading_error_deg_max": round(float(np.degrees(oh.max())), 3),
    }


def _summary(world, world_path, tree_path, seed, sim, log, outcome, wall, robot_config,
             sim_config) -> dict:
    from mazebt.simulator.oracle import oracle

    o = oracle(world, robot_config, sim_config)
    oracle_time = o.time_s if o.length_m is not None else None
    ms = log.tick_ms()
    return {
        "world": world.name,
        "world_file": str(world_path),
        "tree": str(tree_path),
        "seed": seed,
        "outcome": outcome,
        "success": outcome == "exit",
        "time_s": round(sim.time, 3),
        "oracle_time_s": None if oracle_time is None else round(oracle_time, 3),
        "time_ratio": None if oracle_time in (None, 0) or outcome != "exit"
        else round(sim.time / oracle_time, 3),
        "distance_m": round(sim.distance, 3),
        "oracle_length_m": None if o.length_m is None else round(o.length_m, 3),
        "collisions": sim.collisions,
        "min_clearance_m": round(sim.min_clearance, 4) if math.isfinite(sim.min_clearance) else None,
        "door_requests": sim.door_requests,
        "ticks": len(log.ticks),
        "tick_ms_mean": round(float(ms.mean()), 4),
        "tick_ms_p99": round(float(np.percentile(ms, 99)), 4),
        "wall_time_s": round(wall, 3),
        "realtime_factor": round(sim.time / wall, 1) if wall > 0 else None,
    }


def write_run(result: RunResult, world, root, out: Path, error: str | None, pictures: bool
              ) -> dict[str, Path]:
    """Write summary.json, trajectory.png, the tree dumps, ticks.log, ticks.csv and
    snapshots.txt."""
    out.mkdir(parents=True, exist_ok=True)
    files: dict[str, Path] = {}
    files["summary"] = out / "summary.json"
    files["summary"].write_text(json.dumps(result.summary, indent=2) + "\n")
    with open(out / "ticks.log", "w") as f:
        f.write("# tick time_s node old -> new\n")
        for c in result.log.changes:
            f.write(f"{c.tick:5d} {c.time:8.2f} {c.node}: {c.old} -> {c.new}\n")
    files["ticks"] = out / "ticks.log"
    with open(out / "ticks.csv", "w", newline="") as f:
        # Per tick: the active behaviour, what the task asked, what the guard let through (the
        # difference is the guard holding the base) and the active leaf's feedback.
        w = csv.writer(f)
        w.writerow(["tick", "t", "active", "req_vx", "req_vy", "req_omega", "vx", "vy", "omega",
                    "feedback"])
        for r in result.log.ticks:
            q, c = r.request, r.command
            w.writerow([r.tick, f"{r.time:.2f}", r.active.split("/")[-1],
                        *(f"{v:.4f}" for v in (q.vx, q.vy, q.omega, c.vx, c.vy, c.omega)),
                        r.feedback])
    files["ticks_csv"] = out / "ticks.csv"
    with open(out / "snapshots.txt", "w") as f:
        for tick, t, active, text in result.log.snapshots:
            f.write(f"=== tick {tick}  t={t:.2f} s  active: {active or '-'}\n{text}\n")
    files["snapshots"] = out / "snapshots.txt"
    if error:
        (out / "error.txt").write_text(error)
        files["error"] = out / "error.txt"
    np.savetxt(out / "trajectory.csv",
               np.column_stack((result.trajectory, result.odometry, result.estimate))
               if len(result.trajectory) else np.zeros((0, 10)), delimiter=",",
               header="t,x,y,theta,odom_x,odom_y,odom_a,est_x,est_y,est_a", comments="",
               fmt="%.4f")
    if result.wall_map is not None:
        (out / "wall_map.json").write_text(json.dumps(result.wall_map.to_json(), indent=1))
        files["wall_map"] = out / "wall_map.json"
    files["trajectory_csv"] = out / "trajectory.csv"
    if result.graph is not None:
        result.graph.save(out / "graph.json")
        result.graph.write_graphml(out / "graph.graphml")
        files["graph"] = out / "graph.json"
    if pictures:
        files.update({f"tree_{k}": v for k, v in
                      display.write_dumps(root, out, stem="tree", title=world.name).items()})
        files["picture"] = draw_run(result, world, out / "trajectory.png")
    return files


def draw_run(result: RunResult, world, path: Path) -> Path:
    """The trajectory over the true walls, coloured by time, with the outcome in the title."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mazebt.simulator.render import draw_world

    x0, y0, x1, y1 = world.bounds()
    w, h = max(x1 - x0, 1.0), max(y1 - y0, 1.0)
    scale = min(9.0 / w, 7.5 / h, 1.6)
    fig, ax = plt.subplots(figsize=(max(4.5, w * scale) + 1.8, max(3.0, h * scale) + 0.8))
    try:
        draw_world(ax, world)
        if result.occupancy is not None:
            _draw_occupancy(ax, result.occupancy, result.map_to_world)
        tr = result.trajectory
        if len(tr):
            sc = ax.scatter(tr[:, 1], tr[:, 2], c=tr[:, 0], s=4, cmap="viridis", zorder=5)
            fig.colorbar(sc, ax=ax, label="time [s]", shrink=0.5, orientation="horizontal",
                         pad=0.16, aspect=40)
        if result.wall_map is not None and len(result.wall_map):
            t = result.map_to_world
            for k, (a, b) in enumerate(result.wall_map.segments()):
                pts = _to_world(t, np.array([[a[0], a[1], 0.0], [b[0], b[1], 0.0]]))
                ax.plot(pts[:, 0], pts[:, 1], color="tab:purple", lw=1.0, alpha=0.8, zorder=4,
                        label="wall map (EKF)" if k == 0 else None)
            ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
        if result.graph is not None and len(result.graph):
            _draw_graph(ax, result.graph, result.map_to_world)
        s = result.summary
        ratio = f", {s['time_ratio']:.2f} x oracle" if s.get("time_ratio") else ""
        ax.set_title(f"{s['world']}: {s['outcome']} in {s['time_s']:.1f} s{ratio}, "
                     f"{s['distance_m']:.1f} m, min clearance {s['min_clearance_m']} m",
                     fontsize=9)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)
    return path


def _draw_occupancy(ax, grid, pose) -> None:
    """The occupancy grid (robot's map frame) under everything else, in the world frame."""
    from matplotlib.transforms import Affine2D

    before = list(ax.images)
    grid.draw(ax)
    t = Affine2D().rotate(pose[2]).translate(pose[0], pose[1]) + ax.transData
    for im in [a for a in ax.images if a not in before]:
        im.set_transform(t)


def _draw_graph(ax, graph, pose) -> None:
    """The junction graph (robot's map frame) drawn in the world frame of the picture."""
    from matplotlib.transforms import Affine2D

    before = (list(ax.lines), list(ax.collections), list(ax.texts))
    graph.draw(ax)
    t = Affine2D().rotate(pose[2]).translate(pose[0], pose[1])
    for line in [a for a in ax.lines if a not in before[0]]:
        line.set_data(*t.transform(np.column_stack(line.get_data())).T)
    for coll in [a for a in ax.collections if a not in before[1]]:
        coll.set_offsets(t.transform(coll.get_offsets()))
    for text in [a for a in ax.texts if a not in before[2]]:
        x, y = getattr(text, "xy", text.get_position())
        wx, wy = t.transform((x, y))
        if hasattr(text, "xy"):
            text.xy = (wx, wy)
        else:
            text.set_position((wx, wy))


def print_progress(line: str) -> None:
    print(line, file=sys.stderr, flush=True)
