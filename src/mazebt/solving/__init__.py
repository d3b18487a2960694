"""Maze solvers: pure decision functions over the junction graph, chosen by name.

``get_solver(name)`` returns one of ``right_hand``, ``tremaux`` or ``explorer`` (the default);
each has ``decide(graph, node, heading, options) -> Decision``. See docs/solving.md.
"""

from mazebt.solving.base import (  # noqa: F401
    SOLVER_NAMES, Action, Decision, Solver, default_solver_name, get_solver, solver_options,
)
