"""Path following (mazebt.motion.path): a pure function of pose and path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mazebt.motion.config import load_motion_config
from mazebt.motion.path import follow_path

P = load_motion_config().path
LIM = dict(v_max=0.5, omega_max=1.2, k_heading=2.0)


def test_straight_ahead_drives_forward_at_cruise_speed():
    path = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    cmd, left = follow_path((0.0, 0.0, 0.0), path, P, **LIM)
    assert cmd.vx == pytest.approx(P.speed, abs=1e-6)
    assert cmd.vy == pytest.approx(0.0, abs=1e-9) and cmd.omega == pytest.approx(0.0, abs=1e-9)
    assert left == pytest.approx(3.0)


def test_off_the_path_it_steers_back_sideways_and_turns_to_face_the_carrot():
    path = np.array([[0.0, 0.0], [3.0, 0.0]])
    cmd, _ = follow_path((0.0, -0.3, 0.0), path, P, **LIM)
    assert cmd.vy > 0.1 and cmd.vx > 0.1 and cmd.omega > 0.0


def test_a_path_behind_the_robot_is_turned_to_before_driving():
    path = np.array([[0.0, 0.0], [-3.0, 0.0]])
    cmd, _ = follow_path((0.0, 0.0, 0.0), path, P, **LIM)
    assert (cmd.vx, cmd.vy) == (0.0, 0.0)           # the blind cone: turn first
    assert abs(cmd.omega) == pytest.approx(1.2)      # full rate toward the path
    side = np.array([[0.0, 0.0], [-1.0, 3.0]])        # ~108 deg off: turn first as well
    cmd, _ = follow_path((0.0, 0.0, 0.0), side, P, **LIM)
    assert (cmd.vx, cmd.vy) == (0.0, 0.0) and cmd.omega > 0
    edge = np.array([[0.0, 0.0], [-0.3, 3.0]])        # ~96 deg off: slow, sideways
    cmd, _ = follow_path((0.0, 0.0, 0.0), edge, P, **LIM)
    assert 0.0 < math.hypot(cmd.vx, cmd.vy) < 0.5 * P.speed and cmd.vy > 0


def test_speed_drops_toward_the_goal_and_before_a_right_angle_bend():
    goal = np.array([[0.0, 0.0], [0.05, 0.0]])
    near_goal, _ = follow_path((0.0, 0.0, 0.0), goal, P, **LIM)
    assert near_goal.vx < P.speed * 0.8
    # A right angle 0.1 m ahead: sqrt(v_c^2 + 2 b d) = sqrt(0.25^2 + 2 * 0.6 * 0.1) < 0.45.
    bend = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.2], [0.1, 2.0]])
    at_bend, _ = follow_path((0.0, 0.0, 0.0), bend, P, **LIM)
    straight = np.array([[0.0, 0.0], [0.1, 0.0], [0.3, 0.0], [2.1, 0.0]])
    on_straight, _ = follow_path((0.0, 0.0, 0.0), straight, P, **LIM)
    assert math.hypot(at_bend.vx, at_bend.vy) < math.hypot(on_straight.vx, on_straight.vy) - 0.05


def test_the_reference_is_in_the_robot_frame():
    path = np.array([[0.0, 0.0], [0.0, 3.0]])         # path north, robot faces north
    cmd, _ = follow_path((0.0, 0.0, math.pi / 2), path, P, **LIM)
    assert cmd.vx == pytest.approx(P.speed, abs=1e-6) and abs(cmd.vy) < 1e-9


def test_a_one_point_path_and_standing_on_the_goal():
    cmd, left = follow_path((0.0, 0.0, 0.0), np.array([[1.0, 0.0]]), P, **LIM)
    assert cmd.vx > 0 and left == pytest.approx(1.0)
    cmd, left = follow_path((1.0, 0.0, 0.0), np.array([[1.0, 0.0]]), P, **LIM)
    assert (cmd.vx, cmd.vy, cmd.omega) == (0.0, 0.0, 0.0) and left == pytest.approx(0.0)


def test_where_the_path_is_narrow_the_base_faces_across_it():
    path = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    wide, _ = follow_path((0.0, 0.0, 0.3), path, P, **LIM, clearance=np.array([0.4, 0.4, 0.4]))
    assert wide.omega < 0                               # turn to face along the path
    narrow, _ = follow_path((0.0, 0.0, 0.3), path, P, **LIM,
                            clearance=np.array([0.2, 0.2, 0.4]))
    assert narrow.omega > 0                             # toward +90 deg, the nearer side
    across, _ = follow_path((0.0, 0.0, math.pi / 2), path, P, **LIM,
                            clearance=np.array([0.2, 0.2, 0.2]))
    assert across.omega == pytest.approx(0.0, abs=1e-9)
    assert across.vy < -0.3 and abs(across.vx) < 1e-9    # sideways, along the path
