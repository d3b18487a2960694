"""The course's door rule and the world's dynamic events, as the simulator applies them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mazebt.robot.messages import BaseReference
from mazebt.simulator.simulator import SimRobot
from simworld import FAR_WALL, config, drive, robot, sim, world

RULES = config().rules
DT = 1.0 / config().physics_rate_hz
DOOR_X = 1.5


def door_world(width: float = 1.0, start=(0.32, 0.0, 0.0), events=None):
    """A corridor along x, ``width`` wide, closed by door ``d1`` at x = 1.5; exit behind it.

    The door runs from the left wall (y = +width/2) to the right one; it slides towards the right.
    """
    h = width / 2
    walls = [[[-1.0, h], [4.0, h]], [[-1.0, -h], [4.0, -h]], [[-1.0, -h], [-1.0, h]],
             [[4.0, -h], [4.0, h]]]
    doors = [{"id": "d1", "segment": [[DOOR_X, h], [DOOR_X, -h]]}]
    exit_ = [[2.5, -h], [3.5, -h], [3.5, h], [2.5, h]]
    return world(walls, start=start, exit=exit_, doors=doors, events=events)


def _ahead(s) -> float:
    """How far ahead the laser sees along the robot's x axis (the beam nearest 0 rad, projected).

    There is no beam at exactly 0 rad (1000 beams over -2..2 rad), so the range r of the nearest
    beam at angle a is projected, r cos(a): for a wall perpendicular to x that is its distance.
    """
    sc = s.scan()
    i = int(np.argmin(np.abs(sc.angles)))
    return float(sc.ranges[i] * math.cos(sc.angles[i]))


# ---- the door rule ----------------------------------------------------------------------------
def test_course_door_rule_defaults():
    assert (RULES.door_request_range_m, RULES.door_speed_mps) == (1.3, 0.3)


def test_request_too_far_changes_nothing_and_is_counted():
    # Rear corners at x = 0.28 - 0.1 = 0.18: 1.32 m from the door, only the front is within 1.3 m.
    s = sim(door_world(start=(0.28, 0.0, 0.0)))
    assert s.request_door() is False
    assert s.door_requests == 1 and s.doors_opened == 0
    s.run_for(5.0)
    assert s.door_status() == {"d1": "closed"}
    assert _ahead(s) == pytest.approx(DOOR_X - 0.28, abs=1e-9)


def test_request_with_the_whole_robot_within_range_opens():
    s = sim(door_world(start=(0.32, 0.0, 0.0)))  # rear corners 1.28 m from the door
    assert s.request_door() is True
    assert s.door_status() == {"d1": "opening"}
    assert s.door_requests == 1 and s.doors_opened == 1


def test_the_whole_footprint_counts_so_orientation_matters():
    # Turned by 90 degrees the 0.4 m side lies along x: rear corners at 0.12, 1.38 m away.
    s = sim(door_world(start=(0.32, 0.0, math.pi / 2)))
    assert s.request_door() is False
    assert s.door_status() == {"d1": "closed"}


@pytest.mark.parametrize("ref", [BaseReference(vx=0.1), BaseReference(vy=-0.05),
                                 BaseReference(omega=0.2)])
def test_request_while_commanded_to_move_changes_nothing(ref):
    s = sim(door_world(start=(0.6, 0.0, 0.0)))
    s.command(ref)
    s.step()
    assert s.request_door() is False
    s.run_for(0.5)
    assert s.door_status() == {"d1": "closed"} and s.door_requests == 1


def test_commanded_zero_is_what_counts_even_while_still_braking():
    s = sim(door_world(start=(0.5, 0.0, 0.0)))
    drive(s, vx=0.2, seconds=0.5)
    s.command(BaseReference())
    assert s.velocity[0] > 0.0  # still rolling
    assert s.request_door() is True


@pytest.mark.parametrize("width", [0.6, 1.0, 1.45])
def test_door_slides_open_at_0_3_m_per_s(width):
    s = sim(door_world(width=width))
    assert s.request_door()
    t0, seen = s.time, set()
    while s.door_status()["d1"] != "open":
        seen.add(s.door_status()["d1"])
        s.step()
        assert s.time - t0 < 10.0
    opening_time = s.time - t0
    assert seen == {"opening"}
    assert width / 0.3 - 1e-9 <= opening_time <= width / 0.3 + DT + 1e-9
    s.run_for(20.0)
    assert s.door_status() == {"d1": "open"}  # stays open


def test_sliding_door_blocks_only_its_remaining_part():
    s = sim(door_world(width=1.0))
    s.request_door()
    s.run_for(2.5)  # 0.75 m slid away: what is left spans y in [-0.5, -0.25]
    door = [seg for seg in s.segments() if seg[0] == DOOR_X and seg[2] == DOOR_X]
    assert len(door) == 1
    assert math.hypot(door[0][2] - door[0][0], door[0][3] - door[0][1]) == pytest.approx(
        0.25, abs=0.3 * DT + 1e-9)
    sc = s.scan()
    dx = DOOR_X - s.pose[0]
    y_hit = dx * np.tan(sc.angles)
    through = np.abs(sc.angles) < 0.6
    on_door = through & (y_hit < -0.26) & (y_hit > -0.49)
    in_gap = through & (y_hit > -0.24) & (y_hit < 0.4)
    assert on_door.sum() > 10 and in_gap.sum() > 10
    assert np.allclose(sc.ranges[on_door], dx / np.cos(sc.angles[on_door]), atol=1e-9)
    # Through the opening: these beams cross the door's line and end further on.
    assert np.all(sc.ranges[in_gap] > dx / np.cos(sc.angles[in_gap]) + 0.05)


def test_driving_into_a_closed_door_is_a_collision():
    s = sim(door_world())
    assert drive(s, vx=0.5, seconds=5.0) == "collision"
    assert s.pose[0] == pytest.approx(DOOR_X - 0.1, abs=0.006)
    assert s.door_status() == {"d1": "closed"}


def test_driving_into_a_moving_door_is_a_collision():
    s = sim(door_world(start=(1.0, 0.0, 0.0)))
    assert s.request_door()
    assert drive(s, vx=0.5, seconds=5.0) == "collision"
    assert s.door_status() == {"d1": "opening"}
    assert s.pose[0] == pytest.approx(DOOR_X - 0.1, abs=0.006)


def test_passing_through_an_open_door_reaches_the_exit():
    s = sim(door_world())
    r = SimRobot(s)
    r.send_base_reference(BaseReference())
    r.send_open_door_request()
    r.wait(1.0 / 0.3 + 0.1)
    assert s.door_status() == {"d1": "open"}
    assert _ahead(s) == pytest.approx(4.0 - 0.32, abs=1e-9)  # the laser sees the far wall
    assert drive(s, vx=0.5, seconds=10.0) == "exit"
    assert s.collisions == 0


def test_more_requests_change_nothing_and_are_all_counted():
    s = sim(door_world())
    assert s.request_door() is True
    assert s.request_door() is False  # already opening
    s.run_for(4.0)
    assert s.request_door() is False  # already open
    assert s.door_requests == 3 and s.doors_opened == 1


def test_request_after_the_attempt_ended_does_nothing():
    s = sim(door_world(), cfg=config(rules={"time_limit_s": 0.5}))
    assert s.run_for(1.0) == "timeout"
    assert s.request_door() is False and s.door_status() == {"d1": "closed"}


def test_request_in_a_world_without_doors_is_counted():
    s = sim(world())
    assert s.request_door() is False and s.door_requests == 1 and s.door_status() == {}


# ---- events -----------------------------------------------------------------------------------
WALL_AHEAD = [[1.0, -1.0], [1.0, 1.0]]


def test_timed_event_adds_a_wall_at_its_time():
    s = sim(world(events=[{"at": 1.0, "add_walls": [WALL_AHEAD]}]))
    while s.time < 1.0 - 1e-9:
        assert np.isinf(_ahead(s)) and s.fired_events == []
        s.step()
    assert s.fired_events == [0] and s.steps == 30
    assert _ahead(s) == pytest.approx(1.0, abs=1e-9)
    assert drive(s, vx=0.5, seconds=5.0) == "collision"
    assert s.pose[0] == pytest.approx(0.9, abs=0.006)


def test_timed_event_removes_a_wall_by_id():
    w = world([{"id": "block", "segment": WALL_AHEAD}, FAR_WALL],
              events=[{"at": 0.5, "remove_walls": ["block"]}])
    s = sim(w)
    assert _ahead(s) == pytest.approx(1.0)
    s.run_for(0.5)
    assert np.isinf(_ahead(s))
    assert drive(s, vx=0.5, seconds=6.0) is None and s.pose[0] > 2.0


def test_events_remove_a_wall_another_event_added():
    w = world(events=[{"at": 0.2, "add_walls": [{"id": "tmp", "segment": WALL_AHEAD}]},
                      {"at": 0.6, "remove_walls": ["tmp"]}])
    s = sim(w)
    s.run_for(0.4)
    assert _ahead(s) == pytest.approx(1.0)
    s.run_for(0.4)
    assert np.isinf(_ahead(s)) and s.fired_events == [0, 1]


def test_events_open_and_close_a_door():
    L = 1.0
    s = sim(door_world(width=L, events=[{"at": 0.1, "open_doors": ["d1"]},
                                         {"at": 6.0, "close_doors": ["d1"]}]))
    s.run_for(0.2)
    assert s.door_status() == {"d1": "opening"} and s.door_requests == 0
    s.run_for(0.1 + L / 0.3 + DT - 0.2)
    assert s.door_status() == {"d1": "open"}
    s.run_for(6.0 - s.time)
    assert s.door_status() == {"d1": "closing"}
    s.run_for(L / 0.3 - 0.1)
    assert s.door_status() == {"d1": "closing"}
    s.run_for(0.1 + DT)
    assert s.door_status() == {"d1": "closed"}
    assert _ahead(s) == pytest.approx(DOOR_X - 0.32, abs=1e-9)
    # A closed door can be asked again.
    assert s.request_door() is True


def test_a_door_closing_on_the_robot_is_a_collision():
    s = sim(door_world(events=[{"at": 0.0, "open_doors": ["d1"]},
                               {"at": 9.0, "close_doors": ["d1"]}]))
    s.run_for(4.0)
    drive(s, vx=0.3, seconds=4.0)  # into the doorway, x about 1.5
    s.command(BaseReference())
    assert abs(s.pose[0] - DOOR_X) < 0.1 and s.outcome is None
    assert s.run_for(5.0) == "collision"
    assert s.door_status() == {"d1": "closing"}


REGION = [[1.0, -1.0], [1.5, -1.0], [1.5, 1.0], [1.0, 1.0]]


def test_region_event_fires_when_the_centre_enters():
    behind = [[0.5, -1.0], [0.5, 1.0]]
    s = sim(world(events=[{"when_robot_in": REGION, "add_walls": [behind]}]))
    s.command(BaseReference(vx=0.3))
    n = len(s.segments())
    while s.pose[0] <= 1.0:
        s.step()
        assert (s.fired_events == []) == (s.pose[0] <= 1.0)
    assert s.fired_events == [0] and len(s.segments()) == n + 1
    # The way back is closed now.
    assert drive(s, vx=-0.3, seconds=6.0) == "collision"


def test_region_event_does_not_fire_for_the_footprint_edge():
    s = sim(world(events=[{"when_robot_in": REGION, "add_walls": [[[3.0, -1], [3.0, 1]]]}]))
    drive(s, vx=0.3, seconds=3.1)  # stops short of x = 1.0 (front face inside the region)
    s.command(BaseReference())
    s.run_for(1.0)
    assert 0.9 < s.pose[0] < 1.0 and s.fired_events == []


def test_region_event_fires_only_once():
    s = sim(world(events=[{"when_robot_in": REGION, "add_walls": [[[5.0, -1], [5.0, 1]]]}]))
    n = len(s.segments())
    for _ in range(3):  # in, out, in again
        drive(s, vx=0.4, seconds=3.5)
        drive(s, vx=-0.4, seconds=3.5)
    assert s.fired_events == [0] and len(s.segments()) == n + 1


def test_a_wall_added_onto_the_robot_collides_at_once():
    s = sim(world(events=[{"at": 1.0, "add_walls": [[[0.0, -1.0], [0.0, 1.0]]]}]))
    assert s.run_for(2.0) == "collision"
    assert s.steps == 30


def test_a_wall_appearing_just_ahead_of_a_fast_robot_is_not_tunnelled():
    """At 9 m/s the robot moves 0.3 m a step; the wall appears 0.05 m ahead of its front face.

    Found by this test: the simulator used the clearance from before the event, took one long
    step and jumped over the new wall.
    """
    fast = robot(limits={"v_max": 9.0, "a_max": 1e4})
    region = [[2.0, -1.0], [2.29, -1.0], [2.29, 1.0], [2.0, 1.0]]
    s = sim(world(events=[{"when_robot_in": region, "add_walls": [[[2.25, -1], [2.25, 1]]]}]),
            rob=fast)
    s.command(BaseReference(vx=9.0))
    while not s.fired_events:
        s.step()
    assert s.pose[0] + 0.1 < 2.25  # the new wall is still ahead of the front face
    assert s.run_for(1.0) == "collision"
    assert s.pose[0] + 0.1 == pytest.approx(2.25, abs=0.006)


def test_events_due_at_the_start_shape_the_first_scan():
    s = sim(world(events=[{"at": 0.0, "add_walls": [WALL_AHEAD]},
                          {"when_robot_in": [[-1, -1], [1, -1], [1, 1], [-1, 1]],
                           "add_walls": [[[-2.0, -1.0], [-2.0, 1.0]]]}]))
    assert s.time == 0.0 and s.fired_events == [0, 1]
    assert _ahead(s) == pytest.approx(1.0, abs=1e-9)
