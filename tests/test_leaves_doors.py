"""Door leaves: request once, wait with a timeout on the robot's clock."""

from py_trees.common import Status

from leafkit import Board, perception, tick
from mazebt.bt.leaves.doors import RequestDoor, WaitDoorOpen
from mazebt.robot.messages import STOP, BaseReference
from mazebt.vision.perception import JunctionKind


def test_request_door_asks_and_stands_still():
    b = Board()
    b.put(command=BaseReference(0.2, 0, 0))
    assert tick(RequestDoor()) == Status.SUCCESS
    assert b.door_request is True
    assert b.command == STOP


def test_wait_door_open_succeeds_when_the_way_opens():
    b = Board()
    b.put(perception=perception(JunctionKind.DEAD_END, distance=0.4, door=True))
    leaf = WaitDoorOpen(timeout=5.0)
    assert tick(leaf) == Status.RUNNING
    b.put(time=2.0, perception=perception(JunctionKind.CORRIDOR))
    assert tick(leaf) == Status.SUCCESS


def test_wait_door_open_times_out_on_the_robot_clock():
    b = Board()
    b.put(perception=perception(JunctionKind.DEAD_END, distance=0.4, door=True))
    leaf = WaitDoorOpen(timeout=5.0)
    assert tick(leaf) == Status.RUNNING
    b.put(time=4.9)
    assert tick(leaf) == Status.RUNNING
    b.put(time=5.1)
    assert tick(leaf) == Status.FAILURE
    assert b.command == STOP


def test_wait_door_open_restarts_its_clock_when_reentered():
    b = Board()
    b.put(perception=perception(JunctionKind.DEAD_END, door=True))
    leaf = WaitDoorOpen(timeout=5.0)
    tick(leaf)
    b.put(time=4.0)
    leaf.stop(Status.INVALID)  # preempted
    assert b.command == STOP
    tick(leaf)
    b.put(time=8.0)
    assert tick(leaf) == Status.RUNNING


def _dead_end_with_wall_at(x: float):
    import dataclasses

    import numpy as np
    ys = np.linspace(-0.4, 0.4, 41)
    pts = np.column_stack([np.full_like(ys, x), ys])
    return dataclasses.replace(perception(JunctionKind.DEAD_END, distance=0.3), points=pts)


def test_wait_door_open_succeeds_when_the_free_distance_ahead_grows():
    # The door opens onto another dead end: the junction stays DEAD_END, but the wall recedes.
    b = Board()
    b.put(perception=_dead_end_with_wall_at(0.4))
    leaf = WaitDoorOpen(timeout=5.0, opened_by=0.3)
    assert tick(leaf) == Status.RUNNING
    b.put(perception=_dead_end_with_wall_at(0.6), time=1.0)
    assert tick(leaf) == Status.RUNNING            # 0.2 m: not yet
    b.put(perception=_dead_end_with_wall_at(1.6), time=2.0)
    assert tick(leaf) == Status.SUCCESS and b.command == STOP


def test_wait_door_open_looks_toward_the_targeted_door_when_not_square_to_it():
    # The robot stands turned 0.9 rad left of the door (held short of facing it): the door lies
    # 0.5 m away along the door's direction; straight ahead a wall's end stays at 0.45 m.
    import dataclasses
    import math

    import numpy as np
    import py_trees
    from py_trees.common import Access

    from mazebt.solving.frontier import DoorSite, Target

    def scene(door_at):
        ts = np.linspace(-0.25, 0.25, 26)
        b = -0.9                                       # the door's bearing in the robot frame
        door = np.column_stack([door_at * math.cos(b) - ts * math.sin(b),
                                door_at * math.sin(b) + ts * math.cos(b)])
        ahead = np.column_stack([np.full(13, 0.45), np.linspace(-0.15, 0.15, 13)])
        return dataclasses.replace(perception(JunctionKind.DEAD_END, distance=0.3),
                                   points=np.vstack([door, ahead]))

    b = Board()
    w = py_trees.blackboard.Client(name="test-world-model")
    for k in ("pose", "target"):
        w.register_key(key=k, access=Access.WRITE, remap_to="/" + k)
    site = DoorSite("n0", (0.0, 0.0), 0.0)
    w.pose, w.target = (0.0, 0.0, 0.9), Target("door", (0.0, 0.0), 1.0, door=site)
    b.put(perception=scene(0.5))
    leaf = WaitDoorOpen(timeout=5.0, opened_by=0.3)
    assert tick(leaf) == Status.RUNNING
    b.put(perception=scene(1.5), time=1.0)
    assert tick(leaf) == Status.SUCCESS
    # Without the target it measures straight ahead, where the wall's end stays: no opening.
    w.target = None
    b.put(perception=scene(0.5), time=2.0)
    leaf2 = WaitDoorOpen(name="plain", timeout=5.0, opened_by=0.3)
    assert tick(leaf2) == Status.RUNNING
    b.put(perception=scene(1.5), time=3.0)
    assert tick(leaf2) == Status.RUNNING


def _scan_with_door(slid_m: float, near: float = 0.8):
    """A 1 m wide dead end (end wall ``near`` ahead) whose end wall, a door, has slid
    ``slid_m`` to the left: beams through the gap reach a wall 1.5 m farther."""
    import numpy as np

    from leafkit import scan_from_points

    def fn(a):
        c, s = np.cos(a), np.abs(np.sin(a))
        with np.errstate(divide="ignore"):
            y = near * np.tan(a)
            side = 0.5 / s                            # the side walls, up to the end wall
            end = near / c
            beyond = (near + 1.5) / c
        inside = (c > 0) & (np.abs(y) < 0.5)
        through = inside & (y < -0.5 + slid_m)
        return np.where(inside, np.where(through, beyond, end), side)

    return scan_from_points(fn)


def test_wait_door_open_sees_a_door_start_to_slide_in_the_scan():
    # Far from square to it the band ahead is still blocked, but the beams through the gap at
    # its edge reach farther: open after 0.1 m of sliding (a third of a second).
    b = Board()
    b.put(perception=perception(JunctionKind.DEAD_END, distance=0.4, door=True),
          scan=_scan_with_door(0.0))
    leaf = WaitDoorOpen(timeout=1.5, slid_beams=5, slid_settle_s=3.0)
    assert tick(leaf) == Status.RUNNING
    b.put(time=0.2, scan=_scan_with_door(0.0))
    assert tick(leaf) == Status.RUNNING       # a still scene: nothing grew
    b.put(time=0.4, scan=_scan_with_door(0.1))
    assert tick(leaf) == Status.RUNNING and "sliding" in leaf.feedback_message
    b.put(time=2.0, scan=_scan_with_door(0.6))
    assert tick(leaf) == Status.RUNNING       # past the timeout, but the door is opening
    b.put(time=3.4, scan=_scan_with_door(1.0))
    assert tick(leaf) == Status.SUCCESS and "sliding" in leaf.feedback_message


def test_wait_door_open_slid_beams_ignores_a_single_beam_and_can_be_off():
    import numpy as np

    from mazebt.robot.messages import LaserScan

    b = Board()
    s0 = _scan_with_door(0.0)
    b.put(perception=perception(JunctionKind.DEAD_END, distance=0.4, door=True), scan=s0)
    leaf = WaitDoorOpen(timeout=1.5, slid_beams=5)
    tick(leaf)
    spike = np.array(s0.ranges)
    spike[500:503] += 1.0                      # three beams: a noise burst, not a door
    b.put(time=0.3, scan=LaserScan(s0.angle_min, s0.angle_max, s0.angle_increment,
                                   s0.range_min, s0.range_max, spike, 0.3))
    assert tick(leaf) == Status.RUNNING
    off = WaitDoorOpen(name="off", timeout=1.5, slid_beams=0)
    b.put(time=0.0, scan=s0)
    tick(off)
    b.put(time=0.4, scan=_scan_with_door(0.3))
    assert tick(off) == Status.RUNNING
    b.put(time=1.6)
    assert tick(off) == Status.FAILURE


def _dead_end_grid():
    """The map of _scan_with_door's dead end as seen many times with the door shut: free
    inside, its end wall at x = 0.8 (the door) and its side walls at l_max."""
    from gridkit import FREE_L, grid, paint

    g = grid(4.0)
    top = g.config.l_max
    paint(g, -0.5, -0.5, 0.8, 0.5, FREE_L)
    paint(g, 0.8, -0.55, 0.85, 0.55, top)                 # the door
    paint(g, -0.5, 0.5, 1.6, 0.55, top)                   # the side walls, on past the door
    paint(g, -0.5, -0.55, 1.6, -0.5, top)
    return g


def _door_board(g):
    import py_trees
    from py_trees.common import Access

    b = Board()
    w = py_trees.blackboard.Client(name="test-world-model")
    for k in ("pose", "target", "occupancy"):
        w.register_key(key=k, access=Access.WRITE, remap_to="/" + k)
    w.pose, w.target, w.occupancy = (0.0, 0.0, 0.0), None, g
    b.put(perception=_dead_end_with_wall_at(0.8), scan=_scan_with_door(0.0))
    return b


def test_wait_door_open_frees_the_door_line_the_scan_sees_through_and_waits_for_the_map():
    # The door slides away whole: its cells on the map, seen shut many times, would take ten
    # scans to turn free. The wait frees those the scan sees through and ends when the band
    # toward the door is free on the map; the side walls stay.
    g = _dead_end_grid()
    b = _door_board(g)
    leaf = WaitDoorOpen(timeout=1.5, slid_beams=5, slid_settle_s=3.5)
    assert tick(leaf) == Status.RUNNING
    b.put(time=0.4, scan=_scan_with_door(1.0))
    assert tick(leaf) == Status.SUCCESS and "sliding" in leaf.feedback_message
    assert g.all_free([0.82, 0.82, 1.0], [0.0, 0.3, 0.0])           # the door's cells, beyond
    assert not g.all_free([0.5], [0.52]) and not g.all_free([1.2], [-0.52])   # side walls


def test_wait_door_open_without_freeing_waits_for_the_map_at_most_slid_settle_s():
    g = _dead_end_grid()
    b = _door_board(g)
    leaf = WaitDoorOpen(timeout=1.5, slid_beams=5, slid_settle_s=3.5, door_line_m=0.0)
    tick(leaf)
    b.put(time=0.4, scan=_scan_with_door(1.0))
    assert tick(leaf) == Status.RUNNING                 # seen sliding, the map still shut
    # The free distance ahead grows too: still waiting for the map (it ended the wait at once).
    b.put(time=1.0, perception=_dead_end_with_wall_at(2.3))
    assert tick(leaf) == Status.RUNNING and "waiting for the map" in leaf.feedback_message
    b.put(time=3.8)
    assert tick(leaf) == Status.RUNNING
    b.put(time=4.0)
    assert tick(leaf) == Status.SUCCESS and "not through" in leaf.feedback_message
    # The map sees the way through (the grid folded the scans): at once.
    g2 = _dead_end_grid()
    b2 = _door_board(g2)
    from gridkit import FREE_L, paint
    leaf2 = WaitDoorOpen(name="map", timeout=1.5, slid_beams=5, door_line_m=0.0)
    tick(leaf2)
    paint(g2, 0.8, -0.5, 1.6, 0.5, FREE_L)
    b2.put(time=0.5, perception=_dead_end_with_wall_at(2.3))
    assert tick(leaf2) == Status.SUCCESS


def test_wait_door_open_with_nothing_ahead_at_the_start_waits_slid_settle_s():
    # Held where nothing lies in the band toward the door (free distance inf): no door line to
    # free or to watch on the map, a slide seen in the scan ends the wait after slid_settle_s.
    import dataclasses

    import numpy as np

    g = _dead_end_grid()
    b = _door_board(g)
    b.put(perception=dataclasses.replace(_dead_end_with_wall_at(0.8), points=np.zeros((0, 2))))
    leaf = WaitDoorOpen(timeout=1.5, slid_beams=5, slid_settle_s=3.5)
    assert tick(leaf) == Status.RUNNING
    b.put(time=0.4, scan=_scan_with_door(1.0))
    assert tick(leaf) == Status.RUNNING and "sliding" in leaf.feedback_message
    b.put(time=3.9)
    assert tick(leaf) == Status.SUCCESS


def test_wait_door_open_waits_until_the_planner_can_pass_not_only_a_slit():
    # The map sees a 0.2 m slit where the door was: free straight ahead, but too narrow for the
    # planner's clearance; the wait goes on until the gap is wide enough to plan through.
    from gridkit import FREE_L, paint

    g = _dead_end_grid()
    b = _door_board(g)
    leaf = WaitDoorOpen(timeout=1.5, slid_beams=5, door_line_m=0.0)
    tick(leaf)
    paint(g, 0.8, -0.1, 1.6, 0.1, FREE_L)
    b.put(time=0.5, perception=_dead_end_with_wall_at(2.3))
    assert tick(leaf) == Status.RUNNING and "waiting for the map" in leaf.feedback_message
    paint(g, 0.8, -0.5, 1.6, 0.5, FREE_L)
    b.put(time=0.7)
    assert tick(leaf) == Status.SUCCESS


def _passing(pose):
    import py_trees
    from py_trees.common import Access
    from mazebt.bt.leaves.doors import AskInPassing
    from mazebt.world_model.junction_graph import Direction, JunctionGraph, OpeningState
    b = Board()
    w = py_trees.blackboard.Client(name="test-passing")
    for k in ("pose", "graph"):
        w.register_key(key=k, access=Access.WRITE, remap_to="/" + k)
    g = JunctionGraph()
    g.add_node(1.0, 0.0, JunctionKind.DEAD_END, {Direction.E: OpeningState.DOOR})  # wall at 1.4
    w.pose, w.graph = pose, g
    b.put(command=BaseReference(0.4, 0.0, 0.0))
    return b, w, AskInPassing()


def test_ask_in_passing_asks_once_in_reach_of_a_candidate_with_its_end_wall_in_view():
    b, w, leaf = _passing((0.6, 0.3, 0.0))      # every corner within 1.2 m of (1.4, 0)
    assert tick(leaf) == Status.RUNNING
    assert b.door_request is True and b.command == STOP
    b.put(door_request=False, command=BaseReference(0.4, 0.0, 0.0))
    tick(leaf)                                   # asked already: the task's command stands
    assert b.door_request is False and b.command.vx == 0.4


def test_ask_in_passing_leaves_candidates_out_of_reach_or_out_of_view_alone():
    for pose in ((-0.2, 0.0, 0.0),               # 1.6 m from the wall
                 (0.6, 0.3, 3.0)):               # in reach, the wall behind
        b, w, leaf = _passing(pose)
        assert tick(leaf) == Status.RUNNING
        assert b.door_request is False and b.command.vx == 0.4
