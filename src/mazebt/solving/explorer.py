"""The time-minimising solver (the default): plan over everything the laser has seen.

The laser sees up to 10 m, so the graph holds openings the robot never drove: some already known
to be dead ends (skipped: never a target, never passable), some showing the exit, some ending in a
possible door. At a node reached with heading h, with route cost = corridor lengths + turn costs
(``turn_90_m`` per quarter turn, ``turn_180_m`` for turning round; see
:meth:`~mazebt.world_model.junction_graph.JunctionGraph.route`):

1. At the exit: nothing to decide.
2. If the exit is visible through any known opening, take the cheapest route to it.
3. Otherwise take the cheapest route to an unexplored opening (the nearest frontier).
4. Otherwise (every cheaper option spent) the cheapest route to a door candidate.
5. Otherwise: no way out.

Blocked corridors and openings are not passable, so marking one blocked and deciding again
replans around it. Only the first step of the route is returned; the robot decides again at
the next node with what it has seen by then.
"""

from __future__ import annotations

from dataclasses import dataclass

from mazebt.solving.base import Decision, at_exit
from mazebt.world_model.junction_graph import Direction, JunctionGraph, OpeningState

NAME = "explorer"

#: What the explorer looks for, best first, and how it explains it.
_GOALS = (
    (OpeningState.EXIT, "exit visible"),
    (OpeningState.UNEXPLORED, "nearest unexplored opening"),
    (OpeningState.DOOR, "cheaper options spent: door candidate"),
)


@dataclass(frozen=True)
class Options:
    """See ``solving.yaml``.

    Args:
        turn_90_m: cost of a quarter turn as equivalent driving distance [m].
        turn_180_m: cost of turning round [m].
    """

    turn_90_m: float
    turn_180_m: float


def decide(graph: JunctionGraph, node: str, heading: Direction | float | None,
           options: Options | None = None) -> Decision:
    """The explorer's choice at ``node``.

    Args:
        graph: the junction graph.
        node: where the robot is.
        heading: its heading (a Direction or an angle [rad]).
        options: the solver options; the ``solving.yaml`` defaults when None.

    Returns:
        The first step of the cheapest route to the best goal, with the route and its cost.
    """
    if options is None:
        from mazebt.solving.base import solver_options
        options = solver_options(NAME)
    if at_exit(graph, node):
        return Decision.at_exit()
    found = graph.route_first(node, heading, [[state] for state, _ in _GOALS],
                              options.turn_90_m, options.turn_180_m)
    if found is not None:
        goal, route = found
        tn, td = route.target
        reason = (f"{node}: {_GOALS[goal][1]} at {tn} {td.value}, cost {route.cost:.1f} m, "
                  f"leave {route.first.value}")
        return Decision.take(route.first, heading if heading is not None else route.first,
                             reason, route.nodes)
    return Decision.no_way_out(f"{node}: no exit seen, nothing unexplored, no door left")
