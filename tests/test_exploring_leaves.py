"""The frontier solver's leaves (explore, door_tried) on a blackboard fixture with hand-painted
occupancy grids (no simulator)."""

from __future__ import annotations

import math

import py_trees
import pytest
from py_trees.common import Access, Status

from gridkit import OCC_L, corridor_x, grid, paint
from leafkit import Board, tick
from mazebt.bt.leaves.exploring import DoorTried, Explore, door_sites
from mazebt.solving.frontier import DoorSite, Target
from mazebt.robot.messages import STOP
from mazebt.vision.perception import JunctionKind as K
from mazebt.world_model.junction_graph import Direction as D
from mazebt.world_model.junction_graph import JunctionGraph, OpeningState as S

KEYS = ("occupancy", "pose", "graph", "target")


class World(Board):
    def __init__(self, occupancy=None, pose=(0.0, 0.0, 0.0), graph=None):
        super().__init__()
        self.w = py_trees.blackboard.Client(name="test-world-model")
        for k in KEYS:
            self.w.register_key(key=k, access=Access.WRITE, remap_to="/" + k)
        self.w.occupancy, self.w.pose = occupancy, pose
        self.w.graph = graph if graph is not None else JunctionGraph()
        self.w.target = None


def _open_corridor():
    g = grid()
    corridor_x(g, -1.0, 2.0, 0.0, 1.0)
    paint(g, -1.05, -0.55, -1.0, 0.55, OCC_L)
    return g


def _closed_corridor():
    g = _open_corridor()
    paint(g, 2.0, -0.55, 2.05, 0.55, OCC_L)
    return g


def test_running_toward_the_frontier_with_a_forward_command():
    w = World(_open_corridor())
    leaf = Explore()
    assert tick(leaf) == Status.RUNNING
    assert w.c.command.vx > 0.3 and abs(w.c.command.vy) < 0.1
    assert w.w.target.kind == "frontier" and w.w.target.xy[0] > 1.5


def test_waits_for_the_map_running_and_still():
    w = World(None)
    assert tick(Explore()) == Status.RUNNING and w.c.command == STOP


def test_nothing_left_fails_after_the_grace_period_and_stays_failed_when_reentered():
    w = World(_closed_corridor())
    leaf = Explore(give_up_s=1.0)
    assert tick(leaf) == Status.RUNNING and w.c.command == STOP
    w.put(time=1.5)
    assert tick(leaf) == Status.FAILURE
    w.put(time=1.6)
    assert tick(leaf) == Status.FAILURE      # re-entered by the tree: no new grace period


def test_a_door_candidate_is_driven_to_then_faced_then_success():
    g = JunctionGraph()
    node = g.add_node(1.6, 0.0, K.DEAD_END, {D.E: S.DOOR})
    w = World(_closed_corridor(), pose=(0.0, 0.0, 0.0), graph=g)
    leaf = Explore(door_ask_m=0.0)            # asking from farther is tested below
    assert tick(leaf) == Status.RUNNING and w.w.target.kind == "door"
    w.w.pose = (1.6, 0.0, 0.5)                # arrived, not yet facing the end wall
    assert tick(leaf) == Status.RUNNING
    assert w.c.command.vx == 0.0 and w.c.command.omega < 0.0
    w.w.pose = (1.6, 0.0, 0.02)
    assert tick(leaf) == Status.SUCCESS and w.c.command == STOP
    assert w.w.target.door.node == node


def test_preempted_it_leaves_a_stop_behind():
    w = World(_open_corridor())
    leaf = Explore()
    tick(leaf)
    leaf.stop(Status.INVALID)
    assert w.c.command == STOP


def test_door_tried_marks_the_door_node():
    g = JunctionGraph()
    g.add_node(1.6, 0.0, K.DEAD_END, {D.E: S.DOOR})
    w = World(_closed_corridor(), graph=g)
    (site,) = door_sites(g)
    w.w.target = type("T", (), {"door": site})()
    assert tick(DoorTried(opened=False)) == Status.SUCCESS
    assert g.opening(site.node, D.E).state is S.DEAD_END and door_sites(g) == ()
    g.mark(site.node, D.E, S.DOOR)
    assert tick(DoorTried(opened=True)) == Status.SUCCESS
    assert g.opening(site.node, D.E).state is S.EXPLORED


def test_a_wait_that_saw_nothing_leaves_a_door_the_world_model_saw_open_opened():
    # Asked in passing, the door slid open before the try: the wait had nothing left to see.
    g = JunctionGraph()
    node = g.add_node(1.6, 0.0, K.DEAD_END, {D.E: S.EXPLORED})
    w = World(_closed_corridor(), graph=g)
    w.w.target = Target("door", (1.6, 0.0), 0.0, door=DoorSite(node, (1.6, 0.0), 0.0))
    assert tick(DoorTried(opened=False)) == Status.SUCCESS
    assert g.opening(node, D.E).state is S.EXPLORED


def test_door_tried_without_a_door_target_fails():
    World(_closed_corridor())
    assert tick(DoorTried(opened=True)) == Status.FAILURE


def test_stuck_on_a_goal_it_plans_another_and_keeps_away_from_the_first():
    g = grid()
    corridor_x(g, -2.0, 2.0, 0.0, 1.0)              # frontiers at both ends
    w = World(g, pose=(0.0, 0.0, 0.0))
    leaf = Explore(stuck_s=2.0, avoid_s=30.0, replan_s=0.5)
    tick(leaf)
    first = w.w.target.xy
    for k in range(1, 30):                           # the guard holds the base: no progress
        w.put(time=0.1 * k)
        tick(leaf)
    assert math.dist(w.w.target.xy, first) > 3.0     # the other end now
    w.w.pose = (-0.3, 0.0, math.pi)                  # driving there: progress
    w.put(time=3.5)
    tick(leaf)
    assert math.dist(w.w.target.xy, first) > 3.0     # the first stays avoided while avoid_s lasts


def test_at_a_door_a_turn_the_guard_stops_still_counts_as_facing_it():
    g = JunctionGraph()
    g.add_node(1.6, 0.0, K.DEAD_END, {D.E: S.DOOR})
    w = World(_closed_corridor(), pose=(1.6, 0.0, 0.5), graph=g)
    leaf = Explore(face_tolerance=0.08, face_blocked=0.7, door_ask_m=0.0)
    statuses = []
    for k in range(8):                          # the heading does not change: the turn is held
        w.put(time=0.1 * k)
        statuses.append(tick(leaf))
    assert statuses[:5] == [Status.RUNNING] * 5 and statuses[5] == Status.SUCCESS
    w2 = World(_closed_corridor(), pose=(1.6, 0.0, 1.0), graph=g)   # too far off to count
    leaf2 = Explore(face_tolerance=0.08, face_blocked=0.7, door_ask_m=0.0)
    for k in range(8):
        w2.put(time=0.1 * k)
        assert tick(leaf2) == Status.RUNNING


def test_when_only_avoided_goals_are_left_they_are_tried_again():
    w = World(_open_corridor())
    leaf = Explore()
    tick(leaf)
    leaf._avoid = [(100.0, w.w.target.xy)]    # as if the robot had got stuck on it
    leaf._planned_at = -1e9
    assert tick(leaf) == Status.RUNNING and w.w.target is not None and leaf._avoid == []


def test_a_turn_the_guard_holds_gives_way_to_driving_unturned():
    # The way on lies behind; the corridor is too narrow to turn: after the turn makes no
    # headway for half a second the robot drives the path slowly without facing it.
    g = grid()
    corridor_x(g, -2.0, 1.0, 0.0, 1.0)
    paint(g, 1.0, -0.55, 1.05, 0.55, OCC_L)         # closed ahead, open behind
    w = World(g, pose=(0.5, 0.0, 0.0))
    leaf = Explore(unturned_s=3.0, unturned_speed=0.2)
    tick(leaf)
    assert (w.c.command.vx, w.c.command.vy) == (0.0, 0.0) and abs(w.c.command.omega) > 0.5
    for k in range(1, 8):                           # heading held by the guard
        w.put(time=0.1 * k)
        tick(leaf)
    assert w.c.command.vx < -0.1                     # backing along the path
    assert math.hypot(w.c.command.vx, w.c.command.vy) <= 0.2 + 1e-9
    # Still within the spell, the heading comes round: with the way on ahead the plain command
    # drives at speed (the spell's 0.2 m/s only stands in for turning on the spot).
    w.w.pose = (0.5, 0.0, math.pi)
    w.put(time=0.9)
    tick(leaf)
    assert w.c.command.vx > 0.4


def test_facing_a_door_candidate_turns_no_slower_than_face_rate():
    g = JunctionGraph()
    g.add_node(1.6, 0.0, K.DEAD_END, {D.E: S.DOOR})
    for heading, rate in ((0.15, 0.5), (0.5, 1.0), (1.0, 1.2)):   # k_z err, at least face_rate
        w = World(_closed_corridor(), pose=(1.6, 0.0, heading), graph=g)
        leaf = Explore(door_ask_m=0.0, face_rate=0.5)
        assert tick(leaf) == Status.RUNNING
        assert w.c.command.omega == pytest.approx(-rate)
        assert (w.c.command.vx, w.c.command.vy) == (0.0, 0.0)


def _stuck_beside(points) -> tuple[Explore, World]:
    """Explore in a corridor, the robot 0.25 m left of its axis, the guard seeing ``points``,
    run without progress for longer than its ``stuck_s``."""
    g = grid()
    corridor_x(g, -2.0, 2.0, 0.0, 1.0)
    w = World(g, pose=(0.0, 0.25, 0.0))
    guard = py_trees.blackboard.Client(name="test-guard")
    guard.register_key(key="guard_points", access=Access.WRITE, remap_to="/guard_points")
    guard.guard_points = points
    leaf = Explore(stuck_s=1.0, escape_s=1.0, escape_speed=0.1)
    for k in range(12):                               # no progress for more than stuck_s
        w.put(time=0.1 * k)
        tick(leaf)
    return leaf, w


def test_stuck_it_first_edges_away_from_the_walls_with_a_move_the_guard_allows():
    import numpy as np

    xs = np.linspace(-1.0, 1.0, 201)
    leaf, w = _stuck_beside(np.column_stack([xs, np.full_like(xs, 0.24)]))   # a wall 0.24 m left
    assert leaf.feedback_message.startswith("stuck")
    cmd = w.c.command
    assert cmd.vy < -0.05 and math.hypot(cmd.vx, cmd.vy) == pytest.approx(0.1)


def test_stuck_with_nothing_near_it_steps_straight_ahead():
    import numpy as np

    xs = np.linspace(-1.0, 1.0, 201)
    leaf, w = _stuck_beside(np.column_stack([xs, np.full_like(xs, 0.8)]))    # a wall 0.8 m left
    assert leaf.feedback_message.startswith("stuck")
    cmd = w.c.command
    assert cmd.vx == pytest.approx(0.1) and abs(cmd.vy) < 1e-9


def test_stuck_nose_first_in_a_gap_it_backs_out_when_nothing_ahead_is_clear():
    import numpy as np

    ys = np.linspace(-0.3, 0.3, 61)
    xs = np.linspace(-0.05, 0.14, 20)
    leaf, w = _stuck_beside(np.vstack([np.column_stack([np.full_like(ys, 0.13), ys]),   # ahead
                                       np.column_stack([xs, np.full_like(xs, 0.225)]),  # left
                                       np.column_stack([xs, np.full_like(xs, -0.225)])]))  # right
    assert leaf.feedback_message.startswith("stuck")
    cmd = w.c.command
    assert cmd.vx < -0.05        # straight-ish back, the only way out


def test_held_short_of_a_door_candidate_it_asks_from_where_it_stands():
    g = JunctionGraph()
    g.add_node(1.6, 0.0, K.DEAD_END, {D.E: S.DOOR})

    def run(pose, seconds=1.5, **params):
        w = World(_closed_corridor(), pose=pose, graph=g)
        leaf = Explore(door_reach_m=0.5, door_hold_s=1.0, door_ask_m=0.0, **params)
        out = []
        for k in range(int(seconds * 10) + 1):   # the guard holds the base: the pose stays
            w.put(time=0.1 * k)
            out.append(tick(leaf))
            if out[-1] == Status.SUCCESS:
                break
        return out, w

    out, w = run((1.25, 0.1, 0.3))               # 0.36 m short, door 0.3 rad off the heading
    assert out[:10] == [Status.RUNNING] * 10 and out[-1] == Status.SUCCESS
    assert w.c.command == STOP
    out, _ = run((0.7, 0.0, 0.0))                # farther than door_reach_m: keeps driving
    assert Status.SUCCESS not in out
    out, _ = run((1.25, 0.1, 2.5))               # the door behind the robot: asks all the same
    assert out[-1] == Status.SUCCESS
    out, _ = run((1.25, 0.1, 2.5), door_held_view=math.pi / 2)   # ... unless told to face it
    assert Status.SUCCESS not in out


def test_a_weak_door_candidate_is_tried_only_when_nothing_else_is_left():
    g = JunctionGraph()
    weak = g.add_node(1.6, 0.0, K.DEAD_END, {D.E: S.DOOR})
    w = World(_closed_corridor(), graph=g)
    w.w.register_key(key="weak_doors", access=Access.WRITE, remap_to="/weak_doors")
    w.w.weak_doors = frozenset({weak})
    leaf = Explore()
    assert tick(leaf) == Status.RUNNING             # nothing else: the weak one is driven to
    assert w.w.target.kind == "door" and w.w.target.door.node == weak
    # With a frontier left the weak candidate waits.
    w2 = World(_open_corridor(), graph=g)
    w2.w.register_key(key="weak_doors", access=Access.WRITE, remap_to="/weak_doors")
    w2.w.weak_doors = frozenset({weak})
    leaf = Explore()
    tick(leaf)
    assert w2.w.target.kind == "frontier"
    assert [s.node for s in door_sites(g, exclude=frozenset({weak}))] == []


def test_a_weak_door_candidate_comes_before_a_goal_given_up_is_tried_again():
    # gen_maze_11 (seed 0) stood 200 s beside a frontier it could not reach: every 4 s it gave
    # the frontier up, found nothing else, took it back, and the weak candidate never came up.
    g = JunctionGraph()
    weak = g.add_node(-0.6, 0.0, K.DEAD_END, {D.W: S.DOOR})
    w = World(_open_corridor(), graph=g)
    w.w.register_key(key="weak_doors", access=Access.WRITE, remap_to="/weak_doors")
    w.w.weak_doors = frozenset({weak})
    leaf = Explore(stuck_s=4.0)
    tick(leaf)
    assert w.w.target.kind == "frontier"
    w.put(time=4.5)                                 # held where it stands: stuck
    tick(leaf)
    assert w.w.target.kind == "door" and w.w.target.door.node == weak


def _dead_end_behind_frontier():
    g = grid()
    corridor_x(g, -0.3, 2.0, 0.0, 1.0)           # unknown beyond the near end only
    paint(g, 2.0, -0.55, 2.05, 0.55, OCC_L)
    return g


def test_cornered_on_a_frontier_whose_unknown_lies_behind_it_turns_to_look():
    # gen_maze_70 (seed 0) stood 200 s on a frontier whose unknown side lay in the blind cone:
    # given up, nothing else left, taken back, given up again.
    w = World(_dead_end_behind_frontier(), pose=(-0.2, 0.0, 0.0))   # on it, facing away
    leaf = Explore()
    tick(leaf)
    assert w.w.target.kind == "frontier" and w.w.target.xy[0] < 0.0
    tick(leaf)                                   # reached, still there, nothing else: it is
    assert not leaf.feedback_message.startswith("looking at the unknown")    # taken back at first
    w.put(time=2.5)
    tick(leaf)                                   # standing there 2 s: look first
    assert leaf.feedback_message.startswith("looking at the unknown")
    assert w.c.command.vx == 0.0 and w.c.command.vy == 0.0 and w.c.command.omega > 0.5
    w.w.pose = (-0.2, 0.0, 3.1)                  # facing it now: the look is over
    tick(leaf)
    assert not leaf.feedback_message.startswith("looking at the unknown")


def test_a_look_the_guard_holds_steps_away_from_the_unknown_then_turns_again():
    # gen_maze_90 (seed 1, 5 % drift) stood 300 s in a corridor's bend: the turn to look swept
    # through the unknown it meant to see, and the guard held it.
    w = World(_dead_end_behind_frontier(), pose=(-0.2, 0.0, 0.0))
    leaf = Explore()
    for t in (0.0, 0.1, 2.5, 2.8):
        w.put(time=t)
        tick(leaf)
    assert leaf.feedback_message.startswith("looking at the unknown")    # held, but not for long
    w.put(time=3.1)
    tick(leaf)                                   # the turn held 0.5 s: step away, ahead here
    assert leaf.feedback_message.startswith("stepping away")
    assert w.c.command.vx > 0.1 and abs(w.c.command.vy) < 0.01 and w.c.command.omega == 0.0
    w.w.pose = (-0.05, 0.0, 0.0)
    w.put(time=4.2)
    tick(leaf)                                   # stepped: turn again
    assert leaf.feedback_message.startswith("looking at the unknown") and w.c.command.omega > 0.5


def test_held_short_of_a_frontier_whose_unknown_lies_behind_it_looks_before_giving_it_up():
    # gen_maze_73 (both seeds) drove to and fro between two frontiers at narrow bends, each
    # given up 0.2 m short when the guard held the turn into the bend.
    w = World(_dead_end_behind_frontier(), pose=(0.05, 0.0, 0.0))
    leaf = Explore(stuck_s=4.0)
    tick(leaf)
    assert w.w.target.kind == "frontier" and w.w.target.xy[0] < 0.0
    w.put(time=4.5)                              # held where it stands: stuck
    tick(leaf)
    assert leaf.feedback_message.startswith("looking at the unknown")
    assert w.c.command.vx == 0.0 and w.c.command.vy == 0.0 and abs(w.c.command.omega) > 0.5


def test_cornered_on_a_frontier_whose_unknown_is_in_view_it_does_not_look():
    w = World(_dead_end_behind_frontier(), pose=(-0.2, 0.0, 3.1))
    leaf = Explore()
    tick(leaf)
    tick(leaf)
    w.put(time=2.5)
    tick(leaf)
    assert not leaf.feedback_message.startswith("looking at the unknown")


def test_in_reach_of_a_door_candidate_it_stops_and_asks_without_driving_in_or_turning():
    g = JunctionGraph()
    g.add_node(1.6, 0.0, K.DEAD_END, {D.E: S.DOOR})   # the stand point, 0.4 m before the wall

    def first(pose):
        w = World(_closed_corridor(), pose=pose, graph=g)
        status = tick(Explore(door_ask_m=0.45, door_view=1.0))
        return status, w

    status, w = first((1.25, 0.1, 0.6))              # 0.36 m short, door 0.6 rad off
    assert status == Status.SUCCESS and w.c.command == STOP
    status, w = first((1.0, 0.0, 0.0))               # 0.6 m short: drives on
    assert status == Status.RUNNING and w.c.command.vx > 0.1
    status, _ = first((1.25, 0.1, 1.4))              # in reach, but the door 1.4 rad off
    assert status == Status.RUNNING


def test_once_a_door_opened_the_other_candidates_wait_until_nothing_else_is_left():
    g = JunctionGraph()
    g.add_node(-1.0, 0.0, K.DEAD_END, {D.W: S.EXPLORED})     # the door that opened
    other = g.add_node(1.6, 0.0, K.DEAD_END, {D.E: S.DOOR})
    assert [s.node for s in door_sites(g, state=S.EXPLORED)] != [other]
    w = World(_closed_corridor(), graph=g)
    tick(Explore())                                # nothing else: the other one is driven to
    assert w.w.target.kind == "door" and w.w.target.door.node == other
    w2 = World(_open_corridor(), graph=g)
    tick(Explore(door_cost_m=0.0))                 # a frontier left: it comes first
    assert w2.w.target.kind == "frontier"
    w3 = World(_open_corridor(), graph=g)
    tick(Explore(door_cost_m=0.0, one_door=False))
    assert w3.w.target.kind == "door"


def test_the_way_out_given_up_comes_back_into_the_plans_soon():
    from mazebt.solving.frontier import Target
    leaf = Explore()
    out = Target("frontier", (1.0, 0.0), -10.0, cells=3, outside=True)
    inner = Target("frontier", (1.0, 0.0), 1.0, cells=3)
    assert leaf._avoid_for(out) == pytest.approx(3.0)
    assert leaf._avoid_for(inner) == pytest.approx(30.0)
