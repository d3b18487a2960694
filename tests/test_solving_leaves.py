"""Maze-solving leaves on a blackboard fixture with hand-built junction graphs (no simulator).

Map frame: x east, y north; pose (x, y, a) with a = 0 facing east. Graph nodes are built with
``JunctionGraph.add_node`` (no merging) unless a test is about ``record_junction``'s merging.
"""

from __future__ import annotations

import math

import py_trees
import pytest
from py_trees.common import Access, Status

from leafkit import Board, perception, tick
from mazebt.bt.leaves.solving import (Decide, DecisionIs, MarkOpening, NewDecisionPoint,
                                      RecordJunction)
from mazebt.errors import UserError
from mazebt.solving.base import Action, Decision
from mazebt.vision.perception import JunctionKind as K
from mazebt.vision.perception import Opening
from mazebt.world_model.junction_graph import Direction as D
from mazebt.world_model.junction_graph import JunctionGraph, OpeningState as S

E, N, W, SO = D.E, D.N, D.W, D.S
EAST, NORTH = 0.0, math.pi / 2
SOLVING_KEYS = ("pose", "graph", "current_node", "odometry_m", "departure", "decision")


class World(Board):
    """The supervisor's keys plus the world model's and the solving leaves' own."""

    def __init__(self, graph: JunctionGraph | None = None, pose=(0.0, 0.0, EAST)):
        super().__init__()
        self.w = py_trees.blackboard.Client(name="test-world-model")
        for k in SOLVING_KEYS:
            self.w.register_key(key=k, access=Access.WRITE, remap_to="/" + k)
        self.w.graph = graph if graph is not None else JunctionGraph()
        self.w.pose = pose
        self.w.odometry_m = 0.0
        self.w.current_node = None

    def set(self, **kw):
        for k, v in kw.items():
            setattr(self.w if k in SOLVING_KEYS else self.c, k, v)

    def read(self, key):
        try:
            return getattr(self.w if key in SOLVING_KEYS else self.c, key)
        except KeyError:
            return None


def junction(kind=K.JUNCTION, openings=(), distance=0.5, door=False):
    return perception(kind, openings=openings, distance=distance, door=door)


# ---- new_decision_point -----------------------------------------------------------------------


@pytest.mark.parametrize("kind,distance,expected", [
    (K.JUNCTION, 0.5, Status.SUCCESS),
    (K.JUNCTION, 1.0, Status.SUCCESS),      # exactly at reach
    (K.JUNCTION, 1.2, Status.FAILURE),      # beyond reach
    (K.OPEN_SPACE, 0.8, Status.SUCCESS),
    (K.OPEN_SPACE, 1.3, Status.FAILURE),
    (K.DEAD_END, 1.4, Status.SUCCESS),      # dead ends count from farther away
    (K.DEAD_END, 1.6, Status.FAILURE),
    (K.CORRIDOR, 0.0, Status.FAILURE),      # nothing to decide
    (K.EXIT, 0.0, Status.FAILURE),          # the exit is the leave leaves' business
])
def test_new_decision_point_by_kind_and_reach(kind, distance, expected):
    World().put(perception=junction(kind, (Opening.LEFT,), distance))
    assert tick(NewDecisionPoint()) == expected


def test_new_decision_point_reach_is_a_parameter():
    World().put(perception=junction(K.JUNCTION, (Opening.LEFT,), 1.8))
    assert tick(NewDecisionPoint()) == Status.FAILURE
    assert tick(NewDecisionPoint(junction_distance=2.0)) == Status.SUCCESS
    World().put(perception=junction(K.DEAD_END, (), 1.4))
    assert tick(NewDecisionPoint(dead_end_distance=1.0)) == Status.FAILURE


def test_not_again_at_the_node_just_decided_at():
    g = JunctionGraph()
    n0 = g.add_node(0.5, 0.0, K.JUNCTION, [N, W, E])
    b = World(g)
    b.set(current_node=n0)
    b.put(perception=junction(K.JUNCTION, (Opening.LEFT,), 0.5))   # (0.5, 0): n0 itself
    leaf = NewDecisionPoint()
    assert tick(leaf) == Status.FAILURE
    assert n0 in leaf.feedback_message
    # Still n0 when it is placed a little off (0.7 m < same_node_radius 0.8 m).
    b.set(pose=(-0.2, 0.0, EAST))
    assert tick(leaf) == Status.FAILURE
    # The next junction, 1.3 m farther on, is a new decision point.
    b.set(pose=(1.5, 0.0, EAST))
    b.put(perception=junction(K.JUNCTION, (Opening.RIGHT,), 0.3))
    assert tick(leaf) == Status.SUCCESS


def test_the_decision_point_lies_along_the_snapped_heading():
    g = JunctionGraph()
    n0 = g.add_node(0.5, 0.0, K.JUNCTION, [N, W, E])
    b = World(g, pose=(0.0, 0.0, NORTH + 0.1))   # facing (nearly) north
    b.set(current_node=n0)
    b.put(perception=junction(K.JUNCTION, (Opening.LEFT,), 1.0))   # (0, 1): 1.12 m from n0
    assert tick(NewDecisionPoint()) == Status.SUCCESS
    b.set(pose=(0.0, 0.0, EAST + 0.1))                              # (1, 0): 0.5 m from n0
    assert tick(NewDecisionPoint()) == Status.FAILURE
    assert tick(NewDecisionPoint(same_node_radius=0.4)) == Status.SUCCESS


def test_a_forgotten_or_unknown_current_node_does_not_block():
    b = World()
    b.put(perception=junction())
    b.set(current_node="n42")            # not in the graph
    assert tick(NewDecisionPoint()) == Status.SUCCESS


def test_new_decision_point_needs_perception_and_pose():
    b = World()
    b.put(perception=None)
    assert tick(NewDecisionPoint()) == Status.FAILURE
    b.put(perception=junction())
    b.set(pose=None)
    assert tick(NewDecisionPoint()) == Status.FAILURE


# ---- record_junction ---------------------------------------------------------------------------


def test_record_creates_a_node_ahead_with_its_world_openings():
    b = World()
    b.put(perception=junction(K.JUNCTION, (Opening.LEFT, Opening.FRONT), 0.5))
    assert tick(RecordJunction()) == Status.SUCCESS
    g = b.read("graph")
    node = b.read("current_node")
    assert len(g) == 1 and node in g
    assert g.position(node) == pytest.approx((0.5, 0.0))
    # Facing east: left is north, front east. At the start the laser has not looked behind, so
    # the way behind (west) is a way to try as well.
    assert set(g.openings(node)) == {N, E, W}
    assert all(r.state is S.UNEXPLORED for r in g.openings(node).values())
    assert g.kind(node) is K.JUNCTION


def test_record_counts_the_way_behind_once_the_robot_came_along_it():
    g = JunctionGraph()
    n0 = g.add_node(-2.0, 0.0, K.JUNCTION, [E, N])
    b = World(g)
    b.set(departure=(n0, E, 0.0), odometry_m=2.0)
    b.put(perception=junction(K.JUNCTION, (Opening.LEFT, Opening.FRONT), 0.5))
    tick(RecordJunction())
    node = b.read("current_node")
    assert node != n0
    assert set(g.openings(node)) == {N, E, W}
    assert g.opening(node, W).state is S.EXPLORED      # the corridor just driven


def test_record_merges_a_revisit_into_the_known_node():
    g = JunctionGraph()
    n0 = g.add_node(-2.0, 0.0, K.JUNCTION, [E])
    b = World(g)
    b.set(departure=(n0, E, 0.0), odometry_m=2.0)
    b.put(perception=junction(K.JUNCTION, (Opening.LEFT,), 0.5))
    tick(RecordJunction())
    first = b.read("current_node")
    assert set(g.openings(first)) == {N, W}
    # Seen again from a little farther on, with the far side's opening now visible too.
    b.set(pose=(0.2, 0.05, EAST), odometry_m=2.2)
    b.put(perception=junction(K.JUNCTION, (Opening.LEFT, Opening.RIGHT), 0.3))
    leaf = RecordJunction()
    assert tick(leaf) == Status.SUCCESS
    assert b.read("current_node") == first and len(g) == 2
    assert "known" in leaf.feedback_message
    assert set(g.openings(first)) == {N, SO, W}
    assert g.graph.number_of_edges() == 1              # the same corridor, not a second one


def test_record_notes_the_corridor_driven_from_the_departure():
    g = JunctionGraph()
    n0 = g.add_node(0.0, 0.0, K.JUNCTION, [N, E, W])
    b = World(g, pose=(2.5, 0.0, EAST))
    b.set(departure=(n0, E, 1.0), odometry_m=3.0, current_node=n0)
    b.put(perception=junction(K.JUNCTION, (Opening.RIGHT,), 0.5))
    assert tick(RecordJunction()) == Status.SUCCESS
    n1 = b.read("current_node")
    assert n1 != n0 and g.position(n1) == pytest.approx((3.0, 0.0))
    assert g.follow(n0, E) == (n1, W)
    out, inn = g.opening(n0, E), g.opening(n1, W)
    assert out.state is S.EXPLORED and out.departures == 1
    assert inn.state is S.EXPLORED and inn.arrivals == 1
    assert g.edge(out.edge)["length"] == pytest.approx(2.0)     # odometry 3.0 - 1.0
    assert g.edge(out.edge)["traversals"] == 1
    # Untouched openings stay unexplored.
    assert g.opening(n0, N).state is S.UNEXPLORED


def test_record_takes_the_arrival_port_from_the_heading_on_arrival():
    """A bent corridor: left n0 eastwards, arrived heading north, so n1 was entered from S."""
    g = JunctionGraph()
    n0 = g.add_node(0.0, 0.0, K.JUNCTION, [N, E, W])
    b = World(g, pose=(2.0, 1.5, NORTH))
    b.set(departure=(n0, E, 0.0), odometry_m=3.5)
    b.put(perception=junction(K.JUNCTION, (Opening.LEFT,), 0.5))
    tick(RecordJunction())
    n1 = b.read("current_node")
    assert g.position(n1) == pytest.approx((2.0, 2.0))
    assert g.follow(n0, E) == (n1, SO)
    assert g.opening(n1, SO).state is S.EXPLORED


def test_record_does_not_link_a_node_to_itself():
    g = JunctionGraph()
    n0 = g.add_node(0.5, 0.0, K.JUNCTION, [N, E, W])
    b = World(g)
    b.set(departure=(n0, E, 0.0), odometry_m=0.3)
    b.put(perception=junction(K.JUNCTION, (Opening.LEFT, Opening.FRONT), 0.5))
    tick(RecordJunction())
    assert b.read("current_node") == n0
    assert g.graph.number_of_edges() == 0
    assert g.opening(n0, E).state is S.UNEXPLORED


def test_record_keeps_a_corridor_length_positive():
    g = JunctionGraph()
    n0 = g.add_node(0.0, 0.0, K.JUNCTION, [E, W])
    b = World(g, pose=(2.5, 0.0, EAST))
    b.set(departure=(n0, E, 5.0), odometry_m=5.0)    # no odometry progress (e.g. reset)
    b.put(perception=junction(K.DEAD_END, (), 0.5))
    tick(RecordJunction())
    assert g.edge(g.opening(n0, E).edge)["length"] == pytest.approx(0.05)


def test_record_marks_a_door_candidate_ahead():
    b = World()
    b.put(perception=junction(K.DEAD_END, (), 0.6, door=True))
    tick(RecordJunction())
    g, node = b.read("graph"), b.read("current_node")
    assert g.opening(node, E).state is S.DOOR
    assert g.kind(node) is K.DEAD_END


def test_record_needs_a_graph():
    b = World()
    b.set(graph=None)
    b.put(perception=junction())
    assert tick(RecordJunction()) == Status.FAILURE
    assert b.read("current_node") is None


# ---- decide ------------------------------------------------------------------------------------


def board_at(openings, heading=EAST, kind=K.JUNCTION, odometry_m=4.0):
    g = JunctionGraph()
    n0 = g.add_node(0.0, 0.0, kind, openings)
    b = World(g, pose=(0.0, 0.0, heading))
    b.set(current_node=n0, odometry_m=odometry_m)
    return b, g, n0


def test_decide_goes_ahead_by_the_right_hand_rule():
    b, g, n0 = board_at([N, E, W])          # facing east: no right turn (south), so straight on
    leaf = Decide(solver="right_hand")
    assert tick(leaf) == Status.SUCCESS
    d = b.read("decision")
    assert d.action is Action.GO and d.direction is E
    assert b.read("chosen_opening") is Opening.FRONT
    assert b.read("departure") == (n0, E, 4.0)
    assert "right_hand" in leaf.feedback_message


def test_decide_turns_into_the_right_opening_seen_from_the_heading():
    b, g, n0 = board_at([N, E, SO], heading=NORTH)   # facing north: right is east
    assert tick(Decide(solver="right_hand")) == Status.SUCCESS
    assert b.read("decision").direction is E
    assert b.read("chosen_opening") is Opening.RIGHT
    assert b.read("departure")[:2] == (n0, E)


def test_decide_turns_around_when_only_the_way_back_is_open():
    b, g, n0 = board_at([W], kind=K.DEAD_END)
    b.put(chosen_opening=Opening.LEFT)           # from an earlier junction
    assert tick(Decide(solver="right_hand")) == Status.SUCCESS
    d = b.read("decision")
    assert d.action is Action.TURN_AROUND and d.direction is W
    assert b.read("chosen_opening") is None
    assert b.read("departure")[:2] == (n0, W)


@pytest.mark.parametrize("solver", ["right_hand", "tremaux", "explorer"])
def test_decide_fails_when_there_is_no_way_out(solver):
    b, g, n0 = board_at({W: S.BLOCKED, E: S.BLOCKED})
    before = (n0, W, 1.0)
    b.set(departure=before)
    b.put(chosen_opening=Opening.LEFT)
    leaf = Decide(solver=solver)
    assert tick(leaf) == Status.FAILURE
    assert b.read("decision").action is Action.NO_WAY_OUT
    # Nothing to carry out: the previous departure and opening are left alone.
    assert b.read("departure") == before
    assert b.read("chosen_opening") is Opening.LEFT
    assert "no_way_out" in leaf.feedback_message


def test_decide_fails_at_the_exit():
    b, g, n0 = board_at([W, E], kind=K.EXIT)
    assert tick(Decide(solver="right_hand")) == Status.FAILURE
    assert b.read("decision").action is Action.AT_EXIT


def test_decide_needs_a_node():
    b, g, n0 = board_at([E, W])
    b.set(current_node=None)
    leaf = Decide(solver="right_hand")
    assert tick(leaf) == Status.FAILURE
    assert b.read("decision") is None


def test_decide_uses_the_default_solver_and_goes_somewhere_open():
    b, g, n0 = board_at({E: S.DEAD_END, N: S.UNEXPLORED, W: S.EXPLORED})
    leaf = Decide()
    assert tick(leaf) == Status.SUCCESS
    assert leaf._name == "explorer"
    assert b.read("decision").direction is N       # the only unexplored way
    assert b.read("chosen_opening") is Opening.LEFT


def test_decide_refuses_an_unknown_solver_or_option():
    with pytest.raises(ValueError, match="right_hand"):
        Decide(solver="left_hand")
    with pytest.raises(UserError, match="skip_dead_end"):
        Decide(solver="right_hand", options={"skip_dead_end": True})


def test_decide_passes_its_options_to_the_solver():
    # Right is a seen dead end: the plain rule enters it, skip_dead_ends goes straight on.
    b, g, n0 = board_at({SO: S.DEAD_END, E: S.UNEXPLORED, W: S.UNEXPLORED})
    tick(Decide(solver="right_hand"))
    assert b.read("decision").direction is SO
    tick(Decide(solver="right_hand", options={"skip_dead_ends": True}))
    assert b.read("decision").direction is E


# ---- decision_is -------------------------------------------------------------------------------


@pytest.mark.parametrize("decision,action,expected", [
    (Decision(Action.GO, E, Opening.FRONT), "go", Status.SUCCESS),
    (Decision(Action.GO, E, Opening.FRONT), "turn_around", Status.FAILURE),
    (Decision(Action.TURN_AROUND, W), "turn_around", Status.SUCCESS),
    (Decision(Action.TURN_AROUND, W), "go", Status.FAILURE),
    (Decision(Action.NO_WAY_OUT), "no_way_out", Status.SUCCESS),
    (Decision(Action.AT_EXIT), "at_exit", Status.SUCCESS),
    (Decision(Action.AT_EXIT), "no_way_out", Status.FAILURE),
    (None, "go", Status.FAILURE),
])
def test_decision_is(decision, action, expected):
    b, g, n0 = board_at([E, W])
    b.set(decision=decision)
    assert tick(DecisionIs(action=action)) == expected


def test_decision_is_door_only_for_going_into_a_door():
    b, g, n0 = board_at({E: S.DOOR, N: S.UNEXPLORED, W: S.EXPLORED})
    b.set(decision=Decision(Action.GO, E, Opening.FRONT))
    assert tick(DecisionIs(action="door")) == Status.SUCCESS
    assert tick(DecisionIs(action="go")) == Status.SUCCESS
    b.set(decision=Decision(Action.GO, N, Opening.LEFT))
    assert tick(DecisionIs(action="door")) == Status.FAILURE
    b.set(decision=Decision(Action.TURN_AROUND, W))
    assert tick(DecisionIs(action="door")) == Status.FAILURE
    b.set(decision=Decision(Action.GO, E, Opening.FRONT), current_node=None)
    assert tick(DecisionIs(action="door")) == Status.FAILURE


def test_decision_is_refuses_an_unknown_action():
    with pytest.raises(ValueError, match="turn_around"):
        DecisionIs(action="turn_round")


# ---- mark_opening ------------------------------------------------------------------------------


def test_mark_the_departure_a_dead_end():
    b, g, n0 = board_at({E: S.DOOR, W: S.EXPLORED})
    b.set(departure=(n0, E, 4.0))
    leaf = MarkOpening(state="dead_end")
    assert tick(leaf) == Status.SUCCESS
    assert g.opening(n0, E).state is S.DEAD_END
    assert b.read("current_node") == n0          # not forgotten by default
    assert "dead_end" in leaf.feedback_message


def test_mark_blocked_closes_the_corridor_from_both_ends_and_forgets_the_node():
    g = JunctionGraph()
    n0 = g.add_node(0.0, 0.0, K.JUNCTION, [N, E, W])
    n1 = g.add_node(2.0, 0.0, K.JUNCTION, [N, W])
    g.traverse(n0, E, n1, 2.0)
    b = World(g)
    b.set(departure=(n0, E, 0.0), current_node=n0)
    assert tick(MarkOpening(state="blocked", forget_node=True)) == Status.SUCCESS
    assert g.opening(n0, E).state is S.BLOCKED
    assert g.opening(n1, W).state is S.BLOCKED
    assert g.edge(g.opening(n0, E).edge)["blocked"] is True
    assert not g.passable(n0, E) and not g.passable(n1, W)
    assert b.read("current_node") is None
    # Forgotten: arriving at n0 again is a new decision point.
    b.put(perception=junction(K.JUNCTION, (Opening.LEFT,), 0.0))
    assert tick(NewDecisionPoint()) == Status.SUCCESS


def test_mark_fails_without_a_departure():
    b, g, n0 = board_at([E, W])
    assert tick(MarkOpening(state="blocked")) == Status.FAILURE
    b.set(departure=("n99", E, 0.0))               # a node the graph does not have
    assert tick(MarkOpening(state="blocked", forget_node=True)) == Status.FAILURE
    assert b.read("current_node") == n0


def test_mark_refuses_an_unknown_state():
    with pytest.raises(ValueError, match="dead_end"):
        MarkOpening(state="closed")


# ---- together: the maze tree's decision sequence --------------------------------------------


def test_record_decide_mark_round_trip_on_a_t_junction():
    """Arrive at a T along a corridor, record it, decide (right-hand: right), find the way
    blocked, mark it, decide again: the solver now picks the other side."""
    g = JunctionGraph()
    n0 = g.add_node(-3.0, 0.0, K.JUNCTION, [E])
    b = World(g)
    b.set(departure=(n0, E, 0.0), odometry_m=3.0)
    b.put(perception=junction(K.JUNCTION, (Opening.LEFT, Opening.RIGHT), 0.4))
    assert tick(NewDecisionPoint()) == Status.SUCCESS
    assert tick(RecordJunction()) == Status.SUCCESS
    assert tick(Decide(solver="right_hand")) == Status.SUCCESS
    node = b.read("current_node")
    assert set(g.openings(node)) == {N, SO, W}
    assert b.read("decision").direction is SO and b.read("chosen_opening") is Opening.RIGHT
    assert b.read("departure") == (node, SO, 3.0)
    assert tick(NewDecisionPoint()) == Status.FAILURE        # decided here already
    assert tick(MarkOpening(state="blocked")) == Status.SUCCESS
    assert g.opening(node, SO).state is S.BLOCKED
    # Still facing east into the T: right is closed now, there is no front, so left.
    assert tick(Decide(solver="right_hand")) == Status.SUCCESS
    assert b.read("decision").direction is N
    assert b.read("chosen_opening") is Opening.LEFT
    assert b.read("departure")[:2] == (node, N)
    # Facing south (the robot had begun the right turn): right of south is the way back.
    b.set(pose=(0.4, 0.0, -math.pi / 2))
    assert tick(Decide(solver="right_hand")) == Status.SUCCESS
    assert b.read("decision").direction is W


@pytest.mark.parametrize("solver", ["explorer", "tremaux", "right_hand"])
def test_decide_does_not_depend_on_the_order_openings_were_recorded(solver):
    """A symmetric T (left and right unexplored, same cost): which side is taken is the solver's
    choice, but it must be the same however the graph stored the openings."""
    chosen = []
    for order in ([N, SO], [SO, N]):
        py_trees.blackboard.Blackboard.clear()
        b, g, n0 = board_at(order)
        assert tick(Decide(solver=solver)) == Status.SUCCESS
        chosen.append(b.read("decision").direction)
    assert chosen[0] is chosen[1]



def test_record_at_the_node_closes_openings_the_laser_sees_closed():
    """Standing at a known node, a recorded opening the scan shows closed becomes a dead end."""
    g = JunctionGraph()
    n0 = g.add_node(0.0, 0.0, K.JUNCTION, [E, N, W])
    b = World(g)
    b.set(current_node=None)
    # Back at n0 heading west: only the right (north) is open; west (ahead) is a wall.
    b.set(pose=(0.0, 0.0, math.pi))
    b.put(perception=junction(K.JUNCTION, (Opening.RIGHT,), 0.0))
    assert tick(RecordJunction()) == Status.SUCCESS
    assert b.read("current_node") == n0
    assert g.opening(n0, W).state is S.DEAD_END
    assert g.opening(n0, N).state is S.UNEXPLORED
    # Seen from 1 m away the same scan closes nothing (the node may lie beyond what it shows).
    g2 = JunctionGraph()
    m0 = g2.add_node(-1.0, 0.0, K.JUNCTION, [E, N, W])
    b2 = World(g2)
    b2.set(pose=(0.0, 0.0, math.pi))
    b2.put(perception=junction(K.JUNCTION, (Opening.RIGHT,), 1.0))
    tick(RecordJunction())
    assert g2.opening(m0, W).state is S.UNEXPLORED
