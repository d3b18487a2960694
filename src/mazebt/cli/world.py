"""``mazebt world``: check, generate, solve (oracle) and draw world files.

    mazebt world check FILE               validate; exit 0 with a summary or 2 with each problem
    mazebt world generate --seed N [-o F] a random maze or corridor (YAML on stdout without -o)
    mazebt world oracle FILE              the known-map lower bound as JSON
    mazebt world show FILE -o world.png   a picture with the oracle path
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from mazebt.errors import Problem, UserError


def register(subparsers) -> None:
    p = subparsers.add_parser("world", help="check, generate, solve and draw world files",
                              description=__doc__.splitlines()[0].replace("``", ""))
    sub = p.add_subparsers(dest="world_command", metavar="ACTION", parser_class=type(p))
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])

    c = sub.add_parser("check", help="validate a world file")
    c.add_argument("file", help="world file or shipped world name")
    c.set_defaults(func=cmd_check)

    g = sub.add_parser("generate", help="generate a random maze (or corridor) world")
    g.add_argument("--seed", type=int, default=0, metavar="N", help="random seed (default 0)")
    g.add_argument("-o", "--output", metavar="FILE", help="YAML file to write (default: stdout)")
    g.add_argument("--kind", choices=("maze", "corridor"), help="maze (default) or corridor")
    g.add_argument("--name", help="world name (default generated_<kind>_<seed>)")
    g.add_argument("--rows", type=int, metavar="N", help="maze: grid rows")
    g.add_argument("--cols", type=int, metavar="N", help="maze: grid columns")
    g.add_argument("--loops", type=int, metavar="N", help="maze: extra openings that close loops")
    g.add_argument("--door", action=argparse.BooleanOptionalAction, default=None,
                   help="maze: one door at a dead end")
    g.add_argument("--door-required", action=argparse.BooleanOptionalAction, default=None,
                   help="maze: the door lies on the only way out")
    g.add_argument("--open-space", action=argparse.BooleanOptionalAction, default=None,
                   help="maze: a block of cells without interior walls")
    g.add_argument("--open-space-rows", type=int, metavar="N", help="maze: open space rows (cells)")
    g.add_argument("--open-space-cols", type=int, metavar="N",
                   help="maze: open space columns (cells)")
    g.add_argument("--middle-wall", action=argparse.BooleanOptionalAction, default=None,
                   help="maze: a free-standing wall in the open space")
    g.add_argument("--rotation", type=float, dest="rotation_deg", metavar="DEG",
                   help="maze: rotate the whole maze by DEG degrees")
    g.add_argument("--min-width", type=float, metavar="M", help="narrowest corridor [m] (>= 0.5)")
    g.add_argument("--max-width", type=float, metavar="M", help="widest corridor [m]")
    g.add_argument("--min-exit-distance", type=float, metavar="M",
                   help="corridor: side exit at least this far [m]")
    g.add_argument("--max-exit-distance", type=float, metavar="M",
                   help="corridor: side exit at most this far [m]")
    g.add_argument("--max-skew", type=float, dest="max_skew_deg", metavar="DEG",
                   help="corridor: largest wall tilt [deg]")
    g.set_defaults(func=cmd_generate)

    o = sub.add_parser("oracle", help="shortest way out and its time (JSON)")
    _world_args(o)
    o.add_argument("--events", choices=("final", "initial"),
                   help="plan after every event (default) or in the initial world")
    o.add_argument("--no-path", action="store_true", help="leave the path out of the JSON")
    o.set_defaults(func=cmd_oracle)

    s = sub.add_parser("show", help="draw a world with its oracle path")
    _world_args(s)
    s.add_argument("-o", "--output", default="world.png", help="PNG to write (default world.png)")
    s.add_argument("--no-oracle", action="store_true", help="do not compute or draw the path")
    s.set_defaults(func=cmd_show)


def _world_args(p) -> None:
    p.add_argument("file", help="world file or shipped world name")
    p.add_argument("--robot", help="robot configuration YAML (default: packaged robot.yaml)")
    p.add_argument("--sim", help="simulator settings YAML (default: packaged sim.yaml)")


def _load(args):
    from mazebt.robot.config import load_robot_config
    from mazebt.simulator.config import load_sim_config
    from mazebt.simulator.world import load_world
    from mazebt.simulator.worlds import resolve_world

    robot = load_robot_config(getattr(args, "robot", None))
    sim = load_sim_config(getattr(args, "sim", None))
    path = resolve_world(args.file)
    return load_world(path, robot.footprint), robot, sim, path


def _oracle(world, robot, sim, events=None):
    from dataclasses import replace

    from mazebt.simulator.oracle import load_oracle_params, oracle

    params = load_oracle_params()
    if events:
        params = replace(params, events=events)
    return oracle(world, robot, sim, params)


def cmd_check(args) -> int:
    world, _, _, path = _load(args)
    from shapely.geometry import Polygon

    ids = sum(1 for w in world.walls if w.id)
    x, y, th = world.start
    print(f"{path}: OK: '{world.name}', {_n(len(world.walls), 'wall')} ({ids} with ids), "
          f"{_n(len(world.doors), 'door')}, {_n(len(world.events), 'event')}, exit area "
          f"{Polygon(world.exit).area:.2f} m2, start ({x:g}, {y:g}, {th:g})")
    return 0


def _n(count: int, noun: str) -> str:
    return f"{count} {noun}" + ("" if count == 1 else "s")


def cmd_generate(args) -> int:
    from mazebt.robot.config import load_robot_config
    from mazebt.simulator.config import load_sim_config
    from mazebt.simulator.generator import generate_world, world_to_yaml
    from mazebt.simulator.world import parse_world

    names = ("rows", "cols", "loops", "door", "door_required", "open_space", "open_space_rows",
             "open_space_cols", "middle_wall", "rotation_deg", "min_width", "max_width",
             "min_exit_distance", "max_exit_distance", "max_skew_deg")
    options = {k: getattr(args, k) for k in names if getattr(args, k) is not None}
    world = generate_world(args.seed, kind=args.kind, name=args.name, **options)
    robot = load_robot_config()
    world = parse_world(world.to_dict(), footprint=robot.footprint, default_name=world.name)
    result = _oracle(world, robot, load_sim_config())
    if not result.solvable:  # a generator bug, not a user mistake: say so plainly
        print(f"mazebt: generated world (seed {args.seed}) has no way out: {result.reason}; "
              "please report this seed", file=sys.stderr)
        return 1
    header = (f"Generated by `mazebt world generate --seed {args.seed}"
              + "".join(_flag(k, v) for k, v in options.items()) + "`\n"
              f"oracle: {result.length_m:.2f} m, {result.time_s:.1f} s"
              + (f" through {', '.join(result.through_doors)}" if result.through_doors else ""))
    text = world_to_yaml(world, header)
    if args.output:
        out = Path(args.output)
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_text(text, encoding="utf-8")
        except OSError as exc:
            raise UserError(Problem(str(out), "", f"cannot write: {exc.strerror or exc}")) from None
        print(f"wrote {out}: {_n(len(world.walls), 'wall')}, {_n(len(world.doors), 'door')}; "
              f"oracle {result.length_m:.2f} m, {result.time_s:.1f} s", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


def _flag(key: str, value) -> str:
    flag = {"rotation_deg": "rotation", "max_skew_deg": "max_skew"}.get(key, key).replace("_", "-")
    if isinstance(value, bool):
        return f" --{flag}" if value else f" --no-{flag}"
    return f" --{flag} {value}"


def cmd_oracle(args) -> int:
    world, robot, sim, path = _load(args)
    result = _oracle(world, robot, sim, args.events)
    out = {"world": world.name, **result.as_dict()}
    if args.no_path:
        out.pop("path", None)
    print(json.dumps(out))
    if not result.solvable:
        print(f"mazebt: {path}: no way out: {result.reason}", file=sys.stderr)
        return 1
    return 0


def cmd_show(args) -> int:
    from mazebt.simulator.render import save_world_picture

    world, robot, sim, path = _load(args)
    result = None if args.no_oracle else _oracle(world, robot, sim)
    try:
        out = save_world_picture(world, args.output, result, robot.footprint)
    except OSError as exc:
        raise UserError(Problem(args.output, "", f"cannot write: {exc.strerror or exc}")) from None
    summary = "" if result is None else (
        f"; oracle {result.length_m:.2f} m, {result.time_s:.1f} s" if result.solvable
        else "; no way out")
    print(f"wrote {out}{summary}", file=sys.stderr)
    return 0
