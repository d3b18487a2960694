"""The time-minimising solver (the default): plan over everything the laser has seen.

The laser sees up to 10 m, so the graph holds openings the robot never drove: some already known
to be dead ends (skipped: never a target, never passable), some showing the exit, some ending in a
possible door. At a node reached with heading h, with route cost = corridor lengths + turn costs
(``turn_90_m`` per quarter turn, ``turn_180_m`` for turning round; see
:meth:`~mazebt.world_model.junction_graph.JunctionGraph.route`):

1. At the exit: nothing to decide.
2. If the exit is visible through any known opening, take the cheapest route to it.
3. Otherwise take the cheapest route to an unexplored opening (the nearest frontier) or to a door
   candidate, a door costing ``door_cost_m`` extra (its stop-request-wait and the chance that it
   is only a dead end): a door is tried only when no unexplored way is cheaper.
4. Otherwise (no unexplored way reachable) the cheapest route to a door candidate.
5. Otherwise: no way out.

Blocked corridors and openings are not passable, so marking one blocked and deciding again
replans around it. Only the first step of the route is returned; the robot decides again at
the next node with what it has seen by then.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mazebt.solving.base import Decision, at_exit
from mazebt.world_model.junction_graph import Direction, JunctionGraph, OpeningState

NAME = "explorer"

_WHY = {
    OpeningState.EXIT: "exit visible",
    OpeningState.UNEXPLORED: "nearest unexplored opening",
    OpeningState.DOOR: "door candidate (no cheaper way left)",
}


@dataclass(frozen=True)
class Options:
    """See ``solving.yaml``.

    Args:
        turn_90_m: cost of a quarter turn as equivalent driving distance [m].
        turn_180_m: cost of turning round [m].
        door_cost_m: extra cost of trying a door candidate instead of an unexplored opening [m].
        outward_bias: metres of route cost one metre farther from the start is worth.
    """

    turn_90_m: float
    turn_180_m: float
    door_cost_m: float
    outward_bias: float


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
    goals = [{OpeningState.EXIT: 0.0},
             {OpeningState.UNEXPLORED: 0.0, OpeningState.DOOR: options.door_cost_m},
             {OpeningState.DOOR: 0.0}]
    found = graph.route_first(node, heading, goals, options.turn_90_m, options.turn_180_m,
                              _outward_extra(graph, options.outward_bias))
    if found is None:
        return Decision.no_way_out(f"{node}: no exit seen, nothing unexplored, no door left")
    _, route = found
    tn, td = route.target
    reason = (f"{node}: {_WHY[graph.opening(tn, td).state]} at {tn} {td.value}, "
              f"cost {route.cost:.1f} m, leave {route.first.value}")
    return Decision.take(route.first, heading if heading is not None else route.first,
                         reason, route.nodes)


def _outward_extra(graph: JunctionGraph, bias: float) -> dict[str, float]:
    """Per-node extra cost ``bias * (D - |p_n - p_start|)``, D the largest such distance: targets
    farther from the start are cheaper (the exit lies on the maze's boundary), and every extra
    stays >= 0 so the search can stop at the first goal it pops."""
    if bias <= 0 or graph.start is None:
        return {}
    sx, sy = graph.position(graph.start)
    far = {n: math.hypot(x - sx, y - sy) for n in graph.nodes for x, y in [graph.position(n)]}
    top = max(far.values())
    return {n: bias * (top - d) for n, d in far.items()}
