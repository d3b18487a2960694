"""The right-hand rule with loop detection (the 2015 seed team's fallback; the baseline).

Rules, in order, at a node reached with heading h:

1. At the exit: nothing to decide.
2. ``take_seen_exit``: an opening through which the exit is visible is taken.
3. The candidates are the usable openings in right-hand order: right, front, left, back.
   The first is taken (a wall follower keeping its right hand on the wall).
4. Loop detection: if that opening was already left by before and this node has been visited
   before, the robot is going round a loop; take instead the first candidate never left by, or,
   when every candidate was, the one left by least often (right-hand order breaks ties).
5. No usable opening at all: no way out.

Without rule 4 a wall follower circles forever round a loop that does not touch the outer wall;
with it the robot leaves the loop by its first unused branch.
"""

from __future__ import annotations

from mazebt.solving.base import Decision, LocalRuleOptions, at_exit, right_hand_order, usable
from mazebt.world_model.junction_graph import Direction, JunctionGraph, OpeningState

NAME = "right_hand"


# The local rules share their options (``solving.yaml``).
Options = LocalRuleOptions


def decide(graph: JunctionGraph, node: str, heading: Direction | float,
           options: Options | None = None) -> Decision:
    """The right-hand rule's choice at ``node``.

    Args:
        graph: the junction graph (its pass counts are the rule's memory).
        node: where the robot is.
        heading: its heading (a Direction or an angle [rad]).
        options: the solver options; the ``solving.yaml`` defaults when None.

    Returns:
        The decision with the rule that made it.
    """
    if options is None:
        from mazebt.solving.base import solver_options
        options = solver_options(NAME)
    if at_exit(graph, node):
        return Decision.at_exit()
    order = right_hand_order(heading)
    recs = graph.openings(node)
    candidates = [d for d in order if usable(graph, node, d, options.skip_dead_ends)]
    if not candidates:
        return Decision.no_way_out(f"{node}: every opening is closed")
    if options.take_seen_exit:
        for d in candidates:
            if recs[d].state is OpeningState.EXIT:
                return Decision.take(d, heading, f"{node}: exit visible to the {d.value}")
    first = candidates[0]
    if recs[first].departures == 0 or graph.visits(node) <= 1:
        return Decision.take(first, heading, f"{node}: right-hand rule, rightmost way")
    fresh = [d for d in candidates if recs[d].departures == 0]
    if fresh:
        return Decision.take(fresh[0], heading,
                             f"{node}: loop detected (left by {first.value} before); "
                             f"first unused way")
    least = min(candidates, key=lambda d: (recs[d].departures, candidates.index(d)))
    return Decision.take(least, heading,
                         f"{node}: loop detected, every way used; least used way")
