"""The solver interface: a decision at a node of the junction graph, and how solvers are found.

A solver is a pure function of the graph (which carries all memory: opening states, pass counts,
visits) and the robot's place and heading::

    decide(graph, node, heading, options) -> Decision

so the behaviour tree can call it again at any time (after a replan, a blocked corridor, a
failed door) and get the same answer for the same graph.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import importlib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Mapping, Protocol

from mazebt import yamlsource
from mazebt.errors import UserError, closest
from mazebt.validate import Checker
from mazebt.vision.perception import JunctionKind, Opening
from mazebt.world_model.junction_graph import (
    Direction, JunctionGraph, OpeningState, as_direction, to_relative,
)
from mazebt.yamlsource import KeyPath, Source

DEFAULT_PATH = Path(str(resources.files("mazebt.solving") / "solving.yaml"))

#: Solver names and the module that implements each.
SOLVER_NAMES = ("right_hand", "tremaux", "explorer")
_MODULES = {"right_hand": "mazebt.solving.right_hand", "tremaux": "mazebt.solving.tremaux",
            "explorer": "mazebt.solving.explorer"}


@dataclass(frozen=True)
class LocalRuleOptions:
    """Options of the rules that decide from the current node alone (right_hand, tremaux).

    Args:
        skip_dead_ends: never enter an opening the laser saw to be a dead end.
        take_seen_exit: take an opening at this node through which the exit is visible.
    """

    skip_dead_ends: bool
    take_seen_exit: bool


class Action(str, enum.Enum):
    GO = "go"                    # drive out through ``direction`` (front, left or right)
    TURN_AROUND = "turn_around"  # ``direction`` is behind the robot: turn round, then drive
    NO_WAY_OUT = "no_way_out"    # nothing left to try: the maze has no (reachable) exit
    AT_EXIT = "at_exit"          # the robot is at the exit: nothing to decide


@dataclass(frozen=True)
class Decision:
    """What to do at a node.

    Args:
        action: see :class:`Action`.
        direction: the world direction to leave by (GO, TURN_AROUND), else None.
        opening: the same as a robot-relative opening for GO; None when turning round.
        reason: one line for the log, saying which rule decided.
        route: nodes of the planned route, when the solver planned one.
    """

    action: Action
    direction: Direction | None = None
    opening: Opening | None = None
    reason: str = ""
    route: tuple[str, ...] = ()

    @staticmethod
    def take(direction: Direction, heading: Direction | float, reason: str,
             route: tuple[str, ...] = ()) -> "Decision":
        """Leave by a world direction: GO with its relative opening, or TURN_AROUND if behind."""
        opening = to_relative(direction, heading)
        action = Action.GO if opening is not None else Action.TURN_AROUND
        return Decision(action, direction, opening, reason, route)

    @staticmethod
    def no_way_out(reason: str) -> "Decision":
        return Decision(Action.NO_WAY_OUT, reason=reason)

    @staticmethod
    def at_exit(reason: str = "at the exit") -> "Decision":
        return Decision(Action.AT_EXIT, reason=reason)


class Solver(Protocol):
    """What every solver module provides (as module attributes)."""

    NAME: str
    Options: type

    def decide(self, graph: JunctionGraph, node: str, heading: Direction | float,
               options: Any = None) -> Decision: ...


def get_solver(name: str) -> Solver:
    """The solver module of that name.

    Raises:
        UserError: for an unknown name, with the known ones.
    """
    if name not in _MODULES:
        raise UserError(f"unknown solver '{name}'{closest(name, SOLVER_NAMES)}; "
                        f"known solvers: {', '.join(SOLVER_NAMES)}")
    return importlib.import_module(_MODULES[name])  # type: ignore[return-value]


def default_solver_name() -> str:
    """The solver named by ``default`` in ``solving.yaml``."""
    return _defaults()[0]


def solver_options(name: str, overrides: Mapping | None = None, source: Source | None = None,
                   path: KeyPath = ()) -> Any:
    """A solver's options: the ``solving.yaml`` defaults with ``overrides`` applied.

    Args:
        name: solver name.
        overrides: option values from a tree file (may be None).
        source, path: where ``overrides`` came from, for problem messages.

    Returns:
        The solver's ``Options`` value.

    Raises:
        UserError: for an unknown solver, unknown option or bad value (with line and key path).
    """
    solver = get_solver(name)
    merged = dict(_defaults()[1][name])
    if overrides:
        checker = Checker(source or Source("<options>"))
        _parse_options(checker, path, solver.Options, overrides, partial=True)
        checker.raise_if_any()
        merged.update(overrides)
    checker = Checker(source or Source("<options>"))
    opts = _parse_options(checker, path, solver.Options, merged)
    checker.raise_if_any()
    return opts


@functools.lru_cache(maxsize=1)
def _defaults() -> tuple[str, dict[str, dict]]:
    data, source = yamlsource.load(DEFAULT_PATH)
    c = Checker(source)
    top = c.mapping((), data, ["default", *SOLVER_NAMES])
    c.raise_if_any()
    default = c.string(("default",), top["default"])
    if default is not None and default not in SOLVER_NAMES:
        c.fail(("default",), f"unknown solver '{default}'{closest(default, SOLVER_NAMES)}")
    for name in SOLVER_NAMES:
        _parse_options(c, (name,), get_solver(name).Options, top[name])
    c.raise_if_any()
    return default, {name: dict(top[name]) for name in SOLVER_NAMES}


def _parse_options(c: Checker, path: KeyPath, cls: type, raw: Any, partial: bool = False):
    """Check a mapping against an options dataclass: booleans and non-negative numbers."""
    fields = {f.name: f for f in dataclasses.fields(cls)}
    m = c.mapping(path, raw, required=() if partial else list(fields), optional=list(fields))
    if m is None:
        return None
    values = {}
    for key, value in m.items():
        if key not in fields:
            continue
        if fields[key].type in (bool, "bool"):
            if not isinstance(value, bool):
                c.fail(path + (key,), f"expected true or false, got {value!r}")
                continue
            values[key] = value
        else:
            v = c.number(path + (key,), value, minimum=0.0)
            if v is not None:
                values[key] = v
    if partial or len(values) != len(fields):
        return None
    return cls(**values)


# ---- helpers shared by the solvers ---------------------------------------------------------


def right_hand_order(heading: Direction | float) -> list[Direction]:
    """Right, front, left, back relative to ``heading``."""
    h = as_direction(heading)
    return [h.right, h, h.left, h.opposite]


def usable(graph: JunctionGraph, node: str, direction: Direction, skip_dead_ends: bool) -> bool:
    """The robot can leave ``node`` by ``direction``: the opening exists, is not blocked, is not
    a dead end when ``skip_dead_ends`` (nor ever the end wall of a dead-end node), and its known
    corridor, if any, is passable."""
    rec = graph.opening(node, direction)
    if rec is None or rec.state is OpeningState.BLOCKED:
        return False
    if rec.state is OpeningState.DEAD_END and (
            skip_dead_ends or graph.kind(node) is JunctionKind.DEAD_END):
        # at a dead end itself, a DEAD_END opening is its end wall (e.g. a door that stayed
        # shut): nobody drives into that
        return False
    return rec.edge is None or graph.passable(node, direction) or (
        not skip_dead_ends and rec.state is OpeningState.DEAD_END
        and not graph.edge(rec.edge)["blocked"])


def at_exit(graph: JunctionGraph, node: str) -> bool:
    return graph.kind(node) is JunctionKind.EXIT
