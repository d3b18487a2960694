"""Maze-solving skills: keep the junction graph up to date and decide where to go.

At each new decision point the tree records the junction in the graph (merging a revisit into
the known node, which is how loops are detected), notes the corridor just driven, and asks the
solver named in the tree for a decision. The robot-relative opening it writes to
``chosen_opening`` is what ``take_turn`` drives into.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from mazebt.bt import keys
from mazebt.bt.leaf import Leaf, Param
from mazebt.bt.registry import register
from mazebt.solving.base import SOLVER_NAMES, Action, get_solver, solver_options
from mazebt.vision.perception import JunctionKind, Opening
from mazebt.world_model.junction_graph import Direction, OpeningState, to_world

_DECISION_KINDS = (JunctionKind.JUNCTION, JunctionKind.DEAD_END, JunctionKind.OPEN_SPACE)


def _place(pose, distance: float) -> tuple[float, float]:
    """Where a decision point ``distance`` ahead lies in the map frame (along the snapped heading)."""
    ux, uy = Direction.from_angle(pose[2]).unit
    return pose[0] + distance * ux, pose[1] + distance * uy


@register
class NewDecisionPoint(Leaf):
    """A decision point within reach that is not the node the robot last decided at.

    Junctions and open spaces count from ``junction_distance`` on; a dead end is decided on as
    soon as it is seen within ``dead_end_distance``, so the robot need not drive into it.
    """

    TYPE = "new_decision_point"
    READS = (keys.PERCEPTION, keys.POSE, keys.GRAPH, keys.CURRENT_NODE)
    PARAMS = (
        Param("junction_distance", float, 1.0, "reach for junctions and open spaces [m]",
              minimum=0.0),
        Param("dead_end_distance", float, 1.5, "reach for dead ends [m]", minimum=0.0),
        Param("same_node_radius", float, 0.8, "closer to the last node than this is the same "
              "decision point [m]", minimum=0.0),
    )

    def update(self) -> Status:
        perception, pose = self.get("perception"), self.get("pose")
        if perception is None or pose is None:
            return Status.FAILURE
        j = perception.junction
        if j.kind not in _DECISION_KINDS:
            return Status.FAILURE
        reach = self.p.dead_end_distance if j.kind is JunctionKind.DEAD_END \
            else self.p.junction_distance
        if j.distance_m > reach:
            return Status.FAILURE
        node, graph = self.get("current_node"), self.get("graph")
        if node is not None and graph is not None and node in graph:
            px, py = _place(pose, j.distance_m)
            nx_, ny_ = graph.position(node)
            if math.hypot(px - nx_, py - ny_) < self.p.same_node_radius:
                self.feedback_message = f"still at {node}"
                return Status.FAILURE
        self.feedback_message = f"{j.kind.value} {j.distance_m:.2f} m ahead"
        return Status.SUCCESS


@register
class RecordJunction(Leaf):
    """Put the decision point ahead into the junction graph and note the corridor driven to it."""

    TYPE = "record_junction"
    READS = (keys.PERCEPTION, keys.POSE, keys.GRAPH, keys.ODOMETRY_M, keys.DEPARTURE)
    WRITES = (keys.CURRENT_NODE,)
    PARAMS = (Param("close_m", float, 0.4, "within this distance of the node, a way ahead the "
                    "laser sees closed is marked a dead end [m]", minimum=0.0),)

    def update(self) -> Status:
        perception, pose, graph = self.get("perception"), self.get("pose"), self.get("graph")
        if perception is None or pose is None or graph is None:
            self.feedback_message = "no perception, pose or graph"
            return Status.FAILURE
        travelled = self.get("odometry_m", 0.0)
        departure = self.get("departure")
        j = perception.junction
        # Behind the robot is open or unknown (at the start the laser has not looked there):
        # either way it is a way to try.
        obs = graph.observe(pose, j, door_candidate=perception.door_candidate,
                            odometry_m=travelled)
        if j.distance_m <= self.p.close_m and Opening.FRONT not in j.openings \
                and not perception.door_candidate:
            # Standing at the node the laser sees straight ahead reliably: a way recorded
            # earlier (from farther away or from the other side) that is closed now leads
            # nowhere. Side openings beside the robot can be missed, so only the front counts.
            direction = to_world(Opening.FRONT, Direction.from_angle(pose[2]))
            rec = graph.opening(obs.node, direction)
            if rec is not None and rec.state is OpeningState.UNEXPLORED:
                graph.mark(obs.node, direction, OpeningState.DEAD_END)
        if departure is not None:
            node, direction, at_m = departure
            if node in graph and node != obs.node:
                arrival = Direction.from_angle(pose[2])
                graph.traverse(node, direction, obs.node, max(0.05, travelled - at_m), arrival)
        self.set("current_node", obs.node)
        self.feedback_message = f"{'new' if obs.created else 'known'} node {obs.node}"
        return Status.SUCCESS


@register
class Decide(Leaf):
    """Ask the maze solver where to go from the current node.

    Writes the decision and, for a turn into a side or front opening, ``chosen_opening``.
    SUCCESS for a way to go; FAILURE when the solver finds no way out (or the robot is at the
    exit), with the solver's reason as feedback.
    """

    TYPE = "decide"
    READS = (keys.GRAPH, keys.CURRENT_NODE, keys.POSE, keys.ODOMETRY_M)
    WRITES = (keys.DECISION, keys.CHOSEN_OPENING, keys.DEPARTURE)
    PARAMS = (
        Param("solver", str, None, "maze solver (default: solving.yaml's default)",
              choices=(None,) + tuple(SOLVER_NAMES)),
        Param("options", dict, {}, "solver options overriding solving.yaml"),
    )

    def __init__(self, name: str | None = None, remap: dict | None = None, **params) -> None:
        super().__init__(name, remap, **params)
        from mazebt.solving.base import default_solver_name

        self._name = self.p.solver or default_solver_name()
        self._solver = get_solver(self._name)
        self._options = solver_options(self._name, self.p.options)

    def update(self) -> Status:
        graph, node, pose = self.get("graph"), self.get("current_node"), self.get("pose")
        if graph is None or node is None or pose is None:
            self.feedback_message = "no graph node to decide at"
            return Status.FAILURE
        decision = self._solver.decide(graph, node, pose[2], self._options)
        self.set("decision", decision)
        self.feedback_message = f"{self._name}: {decision.action.value} " \
                                f"{decision.direction.value if decision.direction else ''} ({decision.reason})"
        if decision.action in (Action.GO, Action.TURN_AROUND):
            self.set("chosen_opening", decision.opening)
            self.set("departure", (node, decision.direction, self.get("odometry_m", 0.0)))
            return Status.SUCCESS
        return Status.FAILURE


@register
class DecisionIs(Leaf):
    """The last decision is of the given action (``door``: going into a door candidate)."""

    TYPE = "decision_is"
    READS = (keys.DECISION, keys.GRAPH, keys.CURRENT_NODE)
    PARAMS = (Param("action", str, doc="go, turn_around, door, no_way_out or at_exit",
                    choices=("go", "turn_around", "door", "no_way_out", "at_exit")),)

    def update(self) -> Status:
        d = self.get("decision")
        if d is None:
            return Status.FAILURE
        if self.p.action == "door":
            graph, node = self.get("graph"), self.get("current_node")
            if d.action is not Action.GO or graph is None or node not in graph:
                return Status.FAILURE
            rec = graph.opening(node, d.direction)
            return Status.SUCCESS if rec is not None and rec.state is OpeningState.DOOR \
                else Status.FAILURE
        return Status.SUCCESS if d.action.value == self.p.action else Status.FAILURE


@register
class MarkOpening(Leaf):
    """Mark the opening the robot last left by (e.g. a door that stayed shut: ``dead_end``).

    With ``forget_node`` the robot no longer counts as being at that node, so arriving there
    again is a new decision point (after turning back from a blocked corridor).
    """

    TYPE = "mark_opening"
    READS = (keys.GRAPH, keys.DEPARTURE)
    WRITES = (keys.CURRENT_NODE,)
    PARAMS = (
        Param("state", str, doc="dead_end, blocked, door or explored",
              choices=("dead_end", "blocked", "door", "explored")),
        Param("forget_node", bool, False, "forget the current node"),
    )

    def update(self) -> Status:
        graph, departure = self.get("graph"), self.get("departure")
        if graph is None or departure is None or departure[0] not in graph:
            self.feedback_message = "no departure to mark"
            return Status.FAILURE
        node, direction, _ = departure
        graph.mark(node, direction, OpeningState(self.p.state))
        if self.p.forget_node:
            self.set("current_node", None)
        self.feedback_message = f"{node} {direction.value}: {self.p.state}"
        return Status.SUCCESS

