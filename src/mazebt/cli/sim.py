"""``mazebt sim drive``: replay a velocity schedule in a world and print what happened.

Anyone can check the simulator's physics with it: a CSV schedule with the header
``t,vx,vy,omega,door`` (seconds, m/s, m/s, rad/s, 0 or 1) drives the simulated base, and one JSON
object reports the outcome, the true pose, the odometry, the distance, collisions, door requests
and door states.

Schedule semantics:

- Row ``i`` takes effect at the first physics instant at or after ``t_i``; its velocity reference
  holds until the next row (the base keeps the last reference, as the real one does).
- ``door = 1`` sends an open-door request at ``t_i``, after that row's velocity is commanded. The
  course's rule applies: a request only works when the commanded velocity is zero, so a schedule
  stops (a row with zero velocity) and asks in that row or a later one.
- The run ends at the last row's time or at an outcome; the last row's velocity never acts (its
  door request, if any, is still sent).
- Blank lines and lines starting with ``#`` are ignored; extra columns are ignored.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mazebt.cli.args import seed
from mazebt.errors import Problem, UserError, read_text

COLUMNS = ("t", "vx", "vy", "omega", "door")
TIME_TOL = 1e-9  # [s] a row due at t is applied at the physics instant that reaches t
DIGITS = 6  # decimals in the JSON report (micrometres, microradians)


@dataclass(frozen=True)
class Row:
    """One schedule row: from time ``t`` [s] command (vx, vy, omega); ``door`` asks for a door."""

    t: float
    vx: float
    vy: float
    omega: float
    door: bool
    line: int


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sim", help="drive the simulator directly (check its physics)",
                       description="Drive the simulated robot without robot software.")
    inner = p.add_subparsers(dest="sim_command", metavar="SUBCOMMAND")
    d = inner.add_parser(
        "drive", help="replay a CSV velocity schedule and print the result as JSON",
        description="Replay a CSV schedule (header t,vx,vy,omega,door; each row's velocity holds "
        "until the next row; door=1 sends an open-door request, which only works while the "
        "commanded velocity is zero) and print one JSON object: outcome, time_s, pose, odometry, "
        "distance_m, collisions, door_requests, doors.")
    d.add_argument("world", help="world file or shipped world name")
    d.add_argument("--commands", required=True, metavar="FILE.csv", help="the schedule")
    d.add_argument("--seed", type=seed, default=0, help="seed of the simulator's noise (default 0)")
    d.add_argument("--sim", metavar="SIM.yaml", help="simulator settings (default: packaged)")
    d.add_argument("--robot", metavar="ROBOT.yaml", help="robot configuration (default: packaged)")
    # One handler on the parent that dispatches: parent and sub-parser defaults for the same key
    # have taken precedence differently across Python versions.
    p.set_defaults(func=lambda args: _dispatch(args, p))


def _dispatch(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    if args.sim_command == "drive":
        return _drive(args)
    parser.print_help(sys.stderr)
    return 2


def _drive(args: argparse.Namespace) -> int:
    from mazebt.robot.config import load_robot_config
    from mazebt.simulator.config import load_sim_config
    from mazebt.simulator.worlds import make

    rows = read_schedule(args.commands)
    robot = load_robot_config(args.robot)
    config = load_sim_config(args.sim)
    sim = make(args.world, seed=args.seed, robot=robot, config=config)
    print(format_report(replay(sim, rows)))
    return 0


def format_report(report: dict[str, Any]) -> str:
    """The report as one JSON object, one key per line (lists kept on their key's line)."""
    body = ",\n".join(f"  {json.dumps(k)}: {json.dumps(v)}" for k, v in report.items())
    return "{\n" + body + "\n}"


def read_schedule(path: str | Path) -> list[Row]:
    """Read and validate a schedule CSV.

    Args:
        path: the CSV file.

    Returns:
        The rows in file order (times strictly increasing).

    Raises:
        UserError: every problem, each with file, line and column.
    """
    return parse_schedule(read_text(path, "CSV", "no such schedule file"), str(Path(path)))


def parse_schedule(text: str, name: str = "<schedule>") -> list[Row]:
    """Parse schedule CSV text (see :func:`read_schedule`); ``name`` labels the problems."""
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise UserError(Problem(name, "", "empty schedule: expected a header row "
                                f"'{','.join(COLUMNS)}' and at least one row"))
    records = list(csv.reader(io.StringIO("\n".join(ln for _, ln in lines))))
    header_line = lines[0][0]
    header = [h.strip() for h in records[0]]
    problems: list[Problem] = []
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        from mazebt.errors import closest

        hints = "".join(closest(m, [h for h in header if h not in COLUMNS]) for m in missing)
        raise UserError(Problem(name, "header", f"missing column(s) {', '.join(missing)}{hints}; "
                                f"the header must name {','.join(COLUMNS)}", header_line))
    dup = sorted({h for h in header if header.count(h) > 1 and h in COLUMNS})
    if dup:
        raise UserError(Problem(name, "header", f"column(s) named twice: {', '.join(dup)}",
                                header_line))
    index = {c: header.index(c) for c in COLUMNS}
    rows: list[Row] = []
    last_t: float | None = None
    for (line, _), cells in zip(lines[1:], records[1:]):
        if len(cells) < len(header):
            problems.append(Problem(name, "", f"expected {len(header)} cells like the header, "
                                    f"got {len(cells)}", line))
            continue
        vals: dict[str, float] = {}
        for col in COLUMNS:
            raw = cells[index[col]].strip()
            try:
                v = float(raw)
            except ValueError:
                problems.append(Problem(name, f"column {col}",
                                        f"expected a number, got {raw!r}", line))
                continue
            if not math.isfinite(v):
                problems.append(Problem(name, f"column {col}",
                                        f"expected a finite number, got {raw!r}", line))
                continue
            vals[col] = v
        if "door" in vals and vals["door"] not in (0.0, 1.0):
            problems.append(Problem(name, "column door",
                                    f"expected 0 or 1, got {cells[index['door']].strip()!r}", line))
            del vals["door"]
        if "t" in vals:
            t = vals["t"]
            if t < 0.0:
                problems.append(Problem(name, "column t", f"time must not be negative, got {t}",
                                        line))
            elif last_t is not None and t <= last_t:
                problems.append(Problem(name, "column t", f"times must increase: {t} after "
                                        f"{last_t}", line))
            last_t = t if last_t is None else max(last_t, t)
        if len(vals) == len(COLUMNS):
            rows.append(Row(vals["t"], vals["vx"], vals["vy"], vals["omega"],
                            vals["door"] == 1.0, line))
    if not problems and not rows:
        problems.append(Problem(name, "", "no rows after the header", header_line))
    if problems:
        raise UserError(problems)
    return rows


def replay(sim: Any, rows: list[Row]) -> dict[str, Any]:
    """Drive ``sim`` through the schedule and report the end state.

    Args:
        sim: a :class:`~mazebt.simulator.simulator.Simulator` at time 0.
        rows: a validated schedule.

    Returns:
        The report: ``outcome`` (None if the attempt has not ended), ``time_s``, ``pose``
        ([x, y, theta], ground truth), ``odometry`` ([x, y, a]), ``distance_m``, ``collisions``,
        ``door_requests`` and ``doors`` (id -> closed/opening/open/closing).
    """
    from mazebt.robot.messages import BaseReference

    for row in rows:
        while sim.time < row.t - TIME_TOL and sim.outcome is None:
            sim.step()
        if sim.outcome is not None:
            break
        # At the last row the run ends: its command is set but never moves the robot, and its
        # door request (if any) is counted and may start a door.
        sim.command(BaseReference(row.vx, row.vy, row.omega))
        if row.door:
            sim.request_door()
    o = sim.odometry()
    return {
        "outcome": sim.outcome,
        "time_s": _num(sim.time),
        "pose": [_num(v) for v in sim.pose],
        "odometry": [_num(v) for v in (o.x, o.y, o.a)],
        "distance_m": _num(sim.distance),
        "collisions": sim.collisions,
        "door_requests": sim.door_requests,
        "doors": sim.door_status(),
    }


def _num(v: float) -> float:
    """A float for the report: rounded, and never ``-0.0``."""
    return round(float(v), DIGITS) + 0.0
