"""Trémaux's algorithm on the junction graph: marks on passage ends; no passage walked more than
twice, so the walk always ends (at the exit, or back at the start with everything marked twice).

A passage end's marks are its opening's passes (``departures + arrivals``), counted by
:meth:`~mazebt.world_model.junction_graph.JunctionGraph.traverse`. Rules at a node reached with
heading h through the entrance e = opposite(h):

1. At the exit: nothing to decide.
2. ``take_seen_exit``: an opening through which the exit is visible is taken.
3. A dead end (only the entrance): turn around.
4. The robot came in through a new passage (e has one mark) to a node it already knew (another
   opening has marks): treat the passage as a dead end and turn around (marking it twice).
5. Otherwise take an unmarked opening (right-hand order among right, front, left); failing that
   the opening with fewest marks, never one with two or more (the entrance counts too).
6. Every usable passage marked twice: no way out.
"""

from __future__ import annotations

from mazebt.solving.base import Decision, LocalRuleOptions, at_exit, right_hand_order, usable
from mazebt.world_model.junction_graph import Direction, JunctionGraph, OpeningState, as_direction

NAME = "tremaux"


# The local rules share their options (``solving.yaml``).
Options = LocalRuleOptions


def decide(graph: JunctionGraph, node: str, heading: Direction | float,
           options: Options | None = None) -> Decision:
    """Trémaux's choice at ``node``.

    Args:
        graph: the junction graph (its pass counts are the marks).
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
    h = as_direction(heading)
    entrance = h.opposite
    recs = graph.openings(node)
    order = right_hand_order(h)
    candidates = [d for d in order if usable(graph, node, d, options.skip_dead_ends)]
    if options.take_seen_exit:
        for d in candidates:
            if recs[d].state is OpeningState.EXIT:
                return Decision.take(d, h, f"{node}: exit visible to the {d.value}")
    came_in = entrance in recs and recs[entrance].arrivals > 0
    others = [d for d in candidates if d != entrance]
    if came_in and not others and entrance in candidates:
        return Decision.take(entrance, h, f"{node}: dead end, turn around")
    known_before = any(r.marks > 0 for d, r in recs.items() if d != entrance)
    if came_in and recs[entrance].marks == 1 and known_before and entrance in candidates:
        return Decision.take(entrance, h,
                             f"{node}: known node reached by a new passage; go back (loop)")
    unmarked = [d for d in others if recs[d].marks == 0]
    if unmarked:
        return Decision.take(unmarked[0], h, f"{node}: unmarked passage")
    once = [d for d in candidates if recs[d].marks < 2]
    if once:
        best = min(once, key=lambda d: (recs[d].marks, order.index(d)))
        return Decision.take(best, h, f"{node}: passage marked once")
    return Decision.no_way_out(f"{node}: every passage walked twice; no exit reachable")
