"""``mazebt run``: the robot in a simulated world, with its pictures and logs."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from mazebt.cli.args import seed


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run a tree in a simulated world and write its pictures",
                       description="Run the robot (a behaviour tree) in a simulated world. With no "
                       "arguments: the default maze tree in the default world (the 2015 maze).")
    p.add_argument("world", nargs="?", help="world file or shipped world name (default: maze_2015)")
    p.add_argument("--tree", help="tree file or shipped tree name (default: maze)")
    p.add_argument("--seed", type=seed, default=0, help="seed of the simulator's noise (default 0)")
    p.add_argument("--out", default="out/run", help="folder for the run's files (default out/run)")
    p.add_argument("--robot", help="robot configuration YAML (default: packaged robot.yaml)")
    p.add_argument("--sim", help="simulator settings YAML (default: packaged sim.yaml)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from mazebt.harness import print_progress, run
    from mazebt.robot.config import load_robot_config
    from mazebt.simulator.config import load_sim_config

    robot = load_robot_config(args.robot)
    sim = load_sim_config(args.sim)
    result = run(args.world, args.tree, args.seed, args.out, robot, sim,
                 progress=None if args.quiet else print_progress)
    s = result.summary
    json.dump(s, sys.stdout, indent=2)
    print()
    out = Path(args.out)
    pics = [str(p) for k, p in result.files.items() if k in ("picture", "tree_svg", "tree_png")]
    print(f"mazebt: {s['outcome']} after {s['time_s']:.1f} s "
          f"({s['time_ratio'] or '-'} x oracle); files in {out}/: {', '.join(Path(p).name for p in pics)}",
          file=sys.stderr)
    return 0 if s["outcome"] != "error" else 1
