"""head_out_square: the path square through the gap in the outline, and the leaf's statuses
(hand-painted occupancy grids, no simulator)."""

from __future__ import annotations

import math

import numpy as np
import py_trees
from py_trees.common import Access, Status

from gridkit import FREE_L, OCC_L, grid, paint
from leafkit import Board, perception, tick
from mazebt.bt.leaves.leaving import HeadOutSquare, square_exit_path
from mazebt.robot.messages import STOP
from mazebt.vision.perception import WayOut


def _box_with_gap():
    """Walls round [-2, 2] x [-1.5, 1.5] with a 0.6 m gap in the north wall at x 0.3..0.9."""
    g = grid(8.0)
    paint(g, -2.0, -1.5, 2.0, 1.5, FREE_L)
    paint(g, -2.05, -1.55, 2.05, -1.5, OCC_L)
    paint(g, -2.05, 1.5, 0.3, 1.55, OCC_L)
    paint(g, 0.9, 1.5, 2.05, 1.55, OCC_L)
    paint(g, -2.05, -1.55, -2.0, 1.55, OCC_L)
    paint(g, 2.0, -1.55, 2.05, 1.55, OCC_L)
    return g


class World(Board):
    def __init__(self, occupancy, pose):
        super().__init__()
        self.w = py_trees.blackboard.Client(name="test-world-model")
        for k in ("occupancy", "pose"):
            self.w.register_key(key=k, access=Access.WRITE, remap_to="/" + k)
        self.w.occupancy, self.w.pose = occupancy, pose


def test_the_path_meets_the_gap_middle_square_to_the_outline():
    # Seen from the side the mouth's midpoint is off the middle; the path is not.
    path = square_exit_path(_box_with_gap(), (0.75, 1.5), in_m=0.5, out_m=0.55)
    assert path.shape == (2, 2)
    assert abs(path[0, 0] - 0.6) < 0.06 and abs(path[1, 0] - 0.6) < 0.06
    assert abs(path[0, 1] - 1.0) < 0.06 and abs(path[1, 1] - 2.05) < 0.06


def test_no_walls_no_path():
    g = grid(4.0)
    paint(g, -1.0, -1.0, 1.0, 1.0, FREE_L)
    assert square_exit_path(g, (0.0, 1.0), 0.5, 0.55) is None


def _seen_gap(pose, mouth):
    dx, dy = mouth[0] - pose[0], mouth[1] - pose[1]
    p = perception()
    return p.__class__(**{**p.__dict__, "way_out": WayOut(
        math.remainder(math.atan2(dy, dx) - pose[2], math.tau), math.hypot(dx, dy), 0.6)})


def test_running_toward_the_gap_then_standing_beyond_it_then_failure():
    pose = (-0.5, 0.2, 0.0)
    w = World(_box_with_gap(), pose)
    w.put(perception=_seen_gap(pose, (0.6, 1.5)))
    leaf = HeadOutSquare(settle_s=1.0)
    assert tick(leaf) == Status.RUNNING
    assert w.c.command.vx > 0.1 and w.c.command.omega > 0.0   # toward the gap, turning left
    w.put(perception=perception())             # in the mouth the gap is not framed: carry on
    w.w.pose = (0.6, 1.0, math.pi / 2)
    assert tick(leaf) == Status.RUNNING and w.c.command.vx > 0.1 and abs(w.c.command.vy) < 0.05
    w.w.pose = (0.6, 2.05, math.pi / 2)        # at the end: stand still
    assert tick(leaf) == Status.RUNNING and w.c.command == STOP
    w.put(time=1.5)                            # and the run did not end: that was no exit
    assert tick(leaf) == Status.FAILURE and w.c.command == STOP


def test_failure_without_a_gap_in_sight():
    w = World(_box_with_gap(), (0.0, 0.0, 0.0))
    assert tick(HeadOutSquare()) == Status.FAILURE and w.c.command == STOP


def test_terminate_stops_the_base():
    pose = (-0.5, 0.2, 0.0)
    w = World(_box_with_gap(), pose)
    w.put(perception=_seen_gap(pose, (0.6, 1.5)))
    leaf = HeadOutSquare()
    assert tick(leaf) == Status.RUNNING and w.c.command != STOP
    leaf.stop(Status.INVALID)
    assert w.c.command == STOP


def test_a_mouth_seen_on_the_wall_beside_the_gap_still_finds_its_middle():
    path = square_exit_path(_box_with_gap(), (1.05, 1.52), in_m=0.5, out_m=0.55)
    assert abs(path[0, 0] - 0.6) < 0.06 and abs(path[1, 1] - 2.05) < 0.06


def test_held_on_the_way_fails():
    pose = (-0.5, 0.2, 0.0)
    w = World(_box_with_gap(), pose)
    w.put(perception=_seen_gap(pose, (0.6, 1.5)))
    leaf = HeadOutSquare(stuck_s=2.0, retry_s=10.0)
    assert tick(leaf) == Status.RUNNING
    w.put(time=1.0)
    assert tick(leaf) == Status.RUNNING          # the guard holds it: pose unchanged
    w.put(time=2.5)
    assert tick(leaf) == Status.FAILURE and w.c.command == STOP
    w.put(time=5.0)                              # re-entered soon after: fails at once
    assert tick(leaf) == Status.FAILURE
    w.put(time=13.0)                             # later it tries again
    assert tick(leaf) == Status.RUNNING


def test_the_way_to_the_gap_goes_round_a_wall_in_between():
    # A wall from the east side to x = 0.0 at y = 0.8: from the south-east the straight line to
    # the point inside the gap crosses it; the path goes round its west end.
    g = _box_with_gap()
    paint(g, 0.0, 0.75, 2.0, 0.8, OCC_L)
    pose = (1.2, 0.2, math.pi / 2)
    w = World(g, pose)
    w.put(perception=_seen_gap(pose, (0.6, 1.5)))
    leaf = HeadOutSquare()
    assert tick(leaf) == Status.RUNNING
    assert min(leaf._path[:, 0]) < -0.05         # round the wall's west end
    assert abs(leaf._path[-1, 1] - 2.05) < 0.06


def test_no_headway_along_the_path_fails_even_while_the_base_moves():
    # The guard lets the base turn to and fro but not go on: never still, never nearer.
    pose = (-0.5, 0.2, 0.0)
    w = World(_box_with_gap(), pose)
    w.put(perception=_seen_gap(pose, (0.6, 1.5)))
    leaf = HeadOutSquare(stuck_s=4.0, gain_s=3.0, retry_s=10.0)
    for k in range(30):
        w.put(time=0.1 * k)
        w.w.pose = (-0.5, 0.2, 0.3 * (k % 2))      # turning back and forth in place
        assert tick(leaf) == Status.RUNNING
    w.put(time=3.1)
    assert tick(leaf) == Status.FAILURE and w.c.command == STOP


def _box_seen_through_gap(unseen_wall: bool = False, corner: bool = False):
    """The box of ``_box_with_gap`` with the outside seen through its gap (free cells beyond
    it); ``unseen_wall``: the north wall west of the gap never marked (seen edge-on);
    ``corner``: the gap at the box's north-east corner instead (x 1.4..2.0)."""
    g = grid(8.0)
    paint(g, -2.0, -1.5, 2.0, 1.5, FREE_L)
    paint(g, -2.05, -1.55, 2.05, -1.5, OCC_L)
    paint(g, -2.05, -1.55, -2.0, 1.55, OCC_L)
    if corner:
        paint(g, -2.05, 1.5, 1.4, 1.55, OCC_L)
        paint(g, 2.0, -1.55, 2.05, 1.3, OCC_L)         # its top never marked
        paint(g, 1.4, 1.5, 2.0, 2.3, FREE_L)          # seen out through the gap
        paint(g, 2.0, 1.55, 2.6, 2.3, FREE_L)         # and on past the corner, outside
        return g
    if not unseen_wall:
        paint(g, -2.05, 1.5, 0.3, 1.55, OCC_L)
    else:
        paint(g, -2.05, 1.5, -1.0, 1.55, OCC_L)       # -1.0..0.3 stays unknown
    paint(g, 0.9, 1.5, 2.05, 1.55, OCC_L)
    paint(g, 2.0, -1.55, 2.05, 1.55, OCC_L)
    paint(g, 0.3, 1.5, 0.9, 2.3, FREE_L)              # the fan of beams out through the gap
    return g


def test_a_wall_never_marked_beside_the_gap_does_not_widen_it():
    # Only the cells seen through count: the unknown stretch of wall west of the gap (a
    # band without walls there made the old run 1.3 m longer and its middle 0.65 m off).
    for unseen in (False, True):
        path = square_exit_path(_box_seen_through_gap(unseen_wall=unseen), (0.6, 1.52),
                                in_m=0.5, out_m=0.55)
        assert abs(path[0, 0] - 0.6) < 0.06 and abs(path[1, 0] - 0.6) < 0.06
        assert abs(path[0, 1] - 1.03) < 0.06 and abs(path[1, 1] - 2.08) < 0.06


def test_a_gap_in_the_corner_ends_at_the_corner():
    path = square_exit_path(_box_seen_through_gap(corner=True), (1.7, 1.52), in_m=0.5,
                            out_m=0.55)
    assert abs(path[0, 0] - 1.7) < 0.06 and path[1, 1] > path[0, 1] + 1.0


def test_a_mouth_framed_inside_the_box_still_finds_the_side_seen_through():
    # The mouth (two framing returns) 0.55 m inside the north wall and nearer the west side
    # of a narrower box: the seen-through run decides the side, the mouth the place along it.
    g = _box_seen_through_gap()
    paint(g, -2.05, -1.55, 0.0, 1.55, FREE_L)
    paint(g, 0.0, -1.55, 0.05, 1.55, OCC_L)           # the west side is now x = 0
    path = square_exit_path(g, (0.53, 0.95), in_m=0.5, out_m=0.55)
    assert abs(path[0, 0] - 0.53) < 0.03 and abs(path[1, 0] - 0.53) < 0.03 and path[1, 1] > 2.0
    # a mouth at the run's very end (one wall end framing it) gives way to the run's middle
    path = square_exit_path(g, (0.35, 0.95), in_m=0.5, out_m=0.55)
    assert abs(path[0, 0] - 0.6) < 0.06 and path[1, 1] > 2.0


def test_a_mouth_beside_the_run_seen_through_takes_the_run_middle():
    path = square_exit_path(_box_seen_through_gap(), (1.2, 1.52), in_m=0.5, out_m=0.55)
    assert abs(path[0, 0] - 0.6) < 0.06 and abs(path[1, 1] - 2.08) < 0.06


def test_in_a_narrow_way_to_the_gap_it_goes_short_side_first():
    # A 0.5 m corridor up to the gap: facing along it, the 0.4 m wide front would leave 5 cm a
    # side, so the leaf passes the planned clearance and the follower turns across the way.
    g = _box_seen_through_gap()
    paint(g, 0.3, -1.0, 0.35, 1.5, OCC_L)
    paint(g, 0.85, -1.0, 0.9, 1.5, OCC_L)
    pose = (0.6, 0.2, math.pi / 2)
    w = World(g, pose)
    w.put(perception=_seen_gap(pose, (0.6, 1.52)))
    leaf = HeadOutSquare()
    assert tick(leaf) == Status.RUNNING
    assert abs(w.c.command.omega) > 0.5       # turning across the corridor
