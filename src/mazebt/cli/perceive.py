"""``mazebt perceive WORLD --pose X Y THETA``: one simulated scan through laser vision, as JSON.

Places the simulated robot at the pose (overriding the world's start), takes one scan and prints
``Perception.to_json()`` as one JSON object. ``--plot FILE.png`` draws the scan, the minimap, the
detected openings and the landmark lines over the true walls.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import replace

from mazebt.cli.args import seed
from mazebt.errors import Problem, UserError


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "perceive", help="run laser vision on one simulated scan and print the perception",
        description="Place the simulated robot at a pose, take one laser scan, run laser vision "
                    "on it and print the perception record as one JSON object.")
    p.add_argument("world", metavar="WORLD", help="a world file or a shipped world's name")
    p.add_argument("--pose", nargs=3, type=float, metavar=("X", "Y", "THETA"), required=True,
                   help="robot pose in the world [m, m, rad]")
    p.add_argument("--seed", type=seed, default=0, help="seed of the laser noise (default 0)")
    p.add_argument("--noise", type=float, default=None, metavar="SIGMA",
                   help="range noise sigma [m] (default: the simulator's, 0.01)")
    p.add_argument("--dropout", type=float, default=None, metavar="FRACTION",
                   help="fraction of beams dropped (default: the simulator's)")
    p.add_argument("--vision", default=None, metavar="FILE",
                   help="vision settings YAML (default: the packaged vision.yaml)")
    p.add_argument("--plot", default=None, metavar="FILE.png", help="draw the result to a PNG")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from mazebt.robot.config import load_robot_config
    from mazebt.simulator import Simulator, load_sim_config, load_world, resolve_world
    from mazebt.simulator.geometry import rectangle_clearance
    from mazebt.vision import load_vision_config, perceive_detailed

    x, y, theta = args.pose
    if not all(math.isfinite(v) for v in (x, y, theta)):
        raise UserError(Problem("--pose", "", f"expected finite numbers, got {x} {y} {theta}"))
    robot = load_robot_config()
    world = load_world(resolve_world(args.world), robot.footprint)
    world = replace(world, start=(x, y, theta))
    laser: dict = {}
    if args.noise is not None:
        if not (args.noise >= 0 and math.isfinite(args.noise)):
            raise UserError(Problem("--noise", "", f"must be a sigma >= 0 in metres, "
                                    f"got {args.noise}"))
        laser["noise_sigma"] = args.noise
    if args.dropout is not None:
        if not 0 <= args.dropout <= 1:
            raise UserError(Problem("--dropout", "", f"must be a fraction in [0, 1], "
                                    f"got {args.dropout}"))
        laser["dropout_rate"] = args.dropout
    sim_cfg = load_sim_config(overrides={"laser": laser}) if laser else load_sim_config()
    vision_cfg = load_vision_config(args.vision)
    sim = Simulator(world, robot, sim_cfg, seed=args.seed)
    fp = robot.footprint
    if rectangle_clearance(sim.segments(), (x, y, theta), fp.length / 2, fp.width / 2,
                           1.0) <= 0.0:
        raise UserError(Problem(
            "--pose", "", f"the robot's {fp.length} x {fp.width} m footprint at ({x}, {y}, "
            f"{theta}) touches or crosses a wall of {world.name}; choose a pose in free space "
            f"(`mazebt world` shows the walls)"))
    scan = sim.scan()
    perception, mm, analysis = perceive_detailed(scan, vision_cfg)
    print(json.dumps(perception.to_json()))
    if args.plot:
        _plot(args.plot, world, sim, scan, perception, mm, analysis)
    return 0


def _plot(path, world, sim, scan, perception, mm, analysis) -> None:
    """Two panels: the world with scan, landmarks and openings; the minimap with the runs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from mazebt.simulator.geometry import footprint_corners
    from mazebt.vision.minimap import FREE, OCCUPIED

    x, y, th = sim.pose
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 6.2))
    for seg in sim.segments():
        ax.plot([seg[0], seg[2]], [seg[1], seg[3]], color="0.35", lw=2.5, zorder=1)
    ok = scan.valid
    a = scan.angles[ok] + th
    r = scan.ranges[ok]
    ax.scatter(x + r * np.cos(a), y + r * np.sin(a), s=2, color="tab:blue", zorder=2,
               label="scan points")
    c, s = math.cos(th), math.sin(th)
    for k, wl in enumerate(perception.landmarks):
        (sx, sy), (ex, ey) = wl.start, wl.end
        ax.plot([x + c * sx - s * sy, x + c * ex - s * ey], [y + s * sx + c * sy,
                y + s * ex + c * ey], color="tab:red", lw=1.5, zorder=3,
                label="landmark lines" if k == 0 else None)
    body = footprint_corners(sim.robot.footprint.length / 2, sim.robot.footprint.width / 2,
                             sim.pose)
    ax.fill(body[:, 0], body[:, 1], color="tab:green", alpha=0.5, zorder=4)
    ax.arrow(x, y, 0.3 * c, 0.3 * s, width=0.015, color="tab:green", zorder=5)
    j = perception.junction
    # Openings as arrows from the decision point, in the aligned frame turned to the world.
    e_z = perception.misalignment_rad or 0.0
    h = th + e_z                       # heading of the aligned frame's x axis in the world
    ch, sh = math.cos(h), math.sin(h)
    dp = (x + j.distance_m * ch, y + j.distance_m * sh)
    dirs = {"front": 0.0, "left": math.pi / 2, "right": -math.pi / 2}
    for o in j.openings:
        d = h + dirs[o.value]
        ax.arrow(dp[0], dp[1], 0.6 * math.cos(d), 0.6 * math.sin(d), width=0.03,
                 color="tab:orange", alpha=0.9, zorder=6)
    ax.plot(*dp, "o", color="tab:orange", ms=8, zorder=6, label="decision point, openings")
    ax.set_aspect("equal")
    ax.set_xlim(x - 3, x + 3)
    ax.set_ylim(y - 3, y + 3)
    ax.legend(loc="upper left", fontsize=8)
    door = ", door candidate" if perception.door_candidate else ""
    ez = "n/a" if perception.misalignment_rad is None else \
        f"{math.degrees(perception.misalignment_rad):.2f} deg"
    ey = "n/a" if perception.centre_error_m is None else f"{perception.centre_error_m:.3f} m"
    ax.set_title(f"{world.name}: {j.kind.value} {sorted(o.value for o in j.openings)} at "
                 f"{j.distance_m:.2f} m{door}\ne_z {ez}, e_y {ey}", fontsize=10)
    if mm is not None:
        img = np.zeros(mm.grid.shape + (3,))
        img[mm.grid == FREE] = (1.0, 1.0, 1.0)
        img[mm.grid == OCCUPIED] = (0.1, 0.1, 0.1)
        img[mm.grid == 0] = (0.75, 0.75, 0.8)
        xs, ys = mm.xs, mm.ys
        # Show the aligned frame with x (the robot's heading) up and y (left) to the left.
        bx.imshow(img, origin="lower", extent=(ys[0] - mm.cell / 2, ys[-1] + mm.cell / 2,
                                               xs[0] - mm.cell / 2, xs[-1] + mm.cell / 2),
                  interpolation="nearest")
        bx.invert_xaxis()
        bx.plot(0, 0, "s", color="tab:green", ms=8)
        if analysis is not None:
            for run in analysis.runs:
                sign = 1 if run.side.value == "left" else -1
                bx.fill_betweenx([run.x_near, run.x_far], sign * run.lateral,
                                 sign * (run.lateral + 0.3), color="tab:orange", alpha=0.5)
            for wall, sign in ((analysis.wall_left, 1), (analysis.wall_right, -1)):
                if wall is not None:
                    bx.axvline(sign * wall, color="tab:red", lw=1, ls="--")
        bx.set_xlabel("y, aligned frame [m] (left is left)")
        bx.set_ylabel("x, aligned frame [m] (ahead)")
        bx.set_title("minimap (white free, black occupied, grey unknown),\n"
                     "orange: side openings, red dashed: corridor walls", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
