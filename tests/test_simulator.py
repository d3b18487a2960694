"""Physics and rules of the simulated Pico: kinematics, limits, collision, odometry, outcomes.

Each test compares the simulator with an analytic value computed here, not by the simulator.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mazebt.robot.config import load_robot_config
from mazebt.robot.messages import BaseReference
from mazebt.simulator.simulator import SimRobot, finish_line
from simworld import FAR_WALL, arc, config, drive, robot, settle, sim, world, wrap

LIM = load_robot_config().limits
DT = 1.0 / config().physics_rate_hz


# ---- kinematics -------------------------------------------------------------------------------
def test_course_limits_are_the_defaults():
    assert (LIM.v_max, LIM.omega_max) == (0.5, 1.2)
    fp = load_robot_config().footprint
    assert (fp.length, fp.width) == (0.2, 0.4)


@pytest.mark.parametrize("theta", [0.0, 0.9, -2.4, math.pi])
@pytest.mark.parametrize("vx, vy", [(0.4, 0.0), (0.0, 0.3), (-0.2, 0.25)])
def test_body_frame_translation_follows_heading(theta, vx, vy):
    """vx drives along the heading, vy to the robot's left: p' = R(theta) (vx, vy)."""
    s = sim(world(start=(1.0, -2.0, theta)))
    settle(s, vx, vy)
    p0 = s.pose
    s.run_for(2.0)
    ex, ey, _ = arc(p0, vx, vy, 0.0, 2.0)
    assert s.pose[0] == pytest.approx(ex, abs=1e-9)
    assert s.pose[1] == pytest.approx(ey, abs=1e-9)
    assert s.pose[2] == wrap(theta)  # headings are kept in [-pi, pi)


@pytest.mark.parametrize("vx, vy, omega", [(0.4, 0.0, 0.8), (0.0, 0.3, -1.0), (0.3, -0.2, 0.5),
                                           (0.0, 0.0, 1.2)])
def test_constant_velocity_gives_exact_arc(vx, vy, omega):
    s = sim(world(start=(0.5, 0.5, 0.3)))
    settle(s, vx, vy, omega)
    p0 = s.pose
    t = 3.0
    s.run_for(t)
    ex, ey, eth = arc(p0, vx, vy, omega, t)
    assert s.pose[0] == pytest.approx(ex, abs=1e-9)
    assert s.pose[1] == pytest.approx(ey, abs=1e-9)
    assert wrap(s.pose[2] - eth) == pytest.approx(0.0, abs=1e-9)
    # A circle: the distance from the arc's centre stays |v| / |omega|.
    r = math.hypot(vx, vy) / abs(omega)
    cx = p0[0] + (-math.sin(p0[2]) * vx - math.cos(p0[2]) * vy) / omega
    cy = p0[1] + (math.cos(p0[2]) * vx - math.sin(p0[2]) * vy) / omega
    assert math.hypot(s.pose[0] - cx, s.pose[1] - cy) == pytest.approx(r, abs=1e-9)


def test_translational_speed_is_capped_as_a_vector():
    s = sim(world())
    settle(s, 0.6, 0.6)
    v = math.hypot(*s.velocity[:2])
    assert v == pytest.approx(LIM.v_max, abs=1e-12)
    assert s.velocity[0] == pytest.approx(s.velocity[1])  # direction kept
    p0 = s.pose
    s.run_for(2.0)
    assert math.dist(p0[:2], s.pose[:2]) == pytest.approx(2.0 * LIM.v_max, abs=1e-9)


@pytest.mark.parametrize("omega", [3.0, -5.0])
def test_rotation_rate_is_capped(omega):
    s = sim(world())
    settle(s, omega=omega)
    assert s.velocity[2] == pytest.approx(math.copysign(LIM.omega_max, omega), abs=1e-12)
    th0 = s.pose[2]
    s.run_for(1.0)
    assert abs(wrap(s.pose[2] - th0)) == pytest.approx(LIM.omega_max, abs=1e-9)


def test_cap_applies_to_the_reference_itself():
    s = sim(world())
    s.command(BaseReference(3.0, -4.0, 2.0))
    r = s.reference
    assert math.hypot(r.vx, r.vy) == pytest.approx(LIM.v_max)
    assert (r.vx / r.vy) == pytest.approx(3.0 / -4.0)
    assert r.omega == LIM.omega_max


def test_translational_acceleration_is_limited():
    s = sim(world())
    s.command(BaseReference(vx=0.5))
    speeds = []
    for _ in range(30):
        s.step()
        speeds.append(s.velocity[0])
    expected = np.minimum(LIM.a_max * DT * np.arange(1, 31), 0.5)
    assert np.allclose(speeds, expected, atol=1e-12)
    # Reversing direction: the velocity vector changes by at most a_max * dt per step.
    s.command(BaseReference(vy=0.5))
    prev = s.velocity
    for _ in range(40):
        s.step()
        dv = math.hypot(s.velocity[0] - prev[0], s.velocity[1] - prev[1])
        assert dv <= LIM.a_max * DT + 1e-12
        prev = s.velocity
    assert s.velocity[:2] == pytest.approx((0.0, 0.5), abs=1e-12)


def test_rotational_acceleration_is_limited():
    s = sim(world())
    s.command(BaseReference(omega=1.2))
    s.run_for(0.1)  # 3 steps at alpha_max
    assert s.velocity[2] == pytest.approx(min(1.2, LIM.alpha_max * 3 * DT), abs=1e-12)


def test_stopping_distance_follows_deceleration():
    """From v = 0.5 m/s at a_max the base stops within v^2 / (2 a).

    The velocity is updated at the start of each step and then held for the step, so the discrete
    stopping distance is v^2 / (2 a) - v dt / 2 (8 mm shorter at 30 Hz).
    """
    s = sim(world())
    settle(s, vx=0.5)
    x0 = s.pose[0]
    drive(s, 0.0, seconds=2.0)
    assert s.velocity == (0.0, 0.0, 0.0)
    stop = s.pose[0] - x0
    ideal = 0.5 ** 2 / (2 * LIM.a_max)
    assert stop == pytest.approx(ideal - 0.5 * DT / 2, abs=1e-9)


def test_last_reference_keeps_being_applied():
    s = sim(world())
    r = SimRobot(s)
    r.send_base_reference(BaseReference(vx=0.3, omega=0.2))
    settle(s, 0.3, 0.0, 0.2)
    p0 = s.pose
    for _ in range(50):  # the supervisor sends nothing new for 5 s
        r.wait(0.1)
    assert s.velocity == pytest.approx((0.3, 0.0, 0.2))
    ex, ey, eth = arc(p0, 0.3, 0.0, 0.2, 5.0)
    assert s.pose[:2] == pytest.approx((ex, ey), abs=1e-9)


def test_non_finite_reference_stops_the_base():
    s = sim(world())
    settle(s, vx=0.4)
    s.command(BaseReference(vx=float("nan")))
    assert s.reference.is_zero


def test_time_is_exact_after_many_steps():
    s = sim(world(), cfg=config(rules={"idle_limit_s": 1000.0, "time_limit_s": 1000.0}))
    for _ in range(12_600):
        s.step()
    assert s.outcome is None and s.steps == 12_600
    assert abs(s.time - 420.0) < 1e-12  # time is steps * dt, not a running sum


# ---- collision --------------------------------------------------------------------------------
WALL_X = [[1.0, -2.0], [1.0, 2.0]]   # a wall across the x axis at x = 1
WALL_Y = [[-2.0, 1.0], [2.0, 1.0]]   # a wall across the y axis at y = 1


def test_driving_forward_collides_at_half_length():
    s = sim(world([WALL_X]))
    out = drive(s, vx=0.5, seconds=5.0)
    assert out == "collision" and s.collisions == 1
    # The front face (x + length/2 = x + 0.1) touches the wall at x = 1.
    assert 0.9 - 1e-9 <= s.pose[0] <= 0.9 + 0.006


def test_sideways_motion_collides_at_half_width():
    s = sim(world([WALL_Y]))
    assert drive(s, vy=0.5, seconds=5.0) == "collision"
    assert 0.8 - 1e-9 <= s.pose[1] <= 0.8 + 0.006  # the side face is 0.2 m from the centre


def test_footprint_turns_with_the_robot():
    s = sim(world([WALL_Y], start=(0.0, 0.0, math.pi / 2)))
    assert drive(s, vx=0.5, seconds=5.0) == "collision"
    assert 0.9 - 1e-9 <= s.pose[1] <= 0.9 + 0.006


def test_a_corridor_just_wider_than_the_robot_is_free():
    walls = [[[-1.0, 0.21], [5.0, 0.21]], [[-1.0, -0.21], [5.0, -0.21]]]
    s = sim(world(walls))
    assert drive(s, vx=0.5, seconds=6.0) is None
    assert s.pose[0] > 2.5
    assert s.min_clearance == pytest.approx(0.01, abs=1e-9)


def test_touching_a_wall_is_a_collision_and_ends_the_attempt():
    s = sim(world([WALL_X], start=(0.899, 0.0, 0.0)))
    assert drive(s, vx=0.05, seconds=1.0) == "collision"
    pose, t = s.pose, s.time
    assert s.step() == "collision" and s.pose == pose and s.time == t  # nothing moves any more


@pytest.mark.parametrize("speed", [0.5, 3.0, 9.0, 30.0])
@pytest.mark.parametrize("heading", [0.0, 0.4, -0.9, 1.3])
def test_fast_robot_cannot_tunnel_through_a_thin_wall(speed, heading):
    """At 9 and 30 m/s the robot moves 0.3 and 1 m per step, more than its 0.2 m length."""
    fast = robot(limits={"v_max": speed, "a_max": 1e4})
    # A wall 2 m ahead along the heading, perpendicular to it, 1 m long.
    c, sn = math.cos(heading), math.sin(heading)
    cx, cy = 2.0 * c, 2.0 * sn
    wall = [[cx - 0.5 * -sn, cy - 0.5 * c], [cx + 0.5 * -sn, cy + 0.5 * c]]
    s = sim(world([wall], start=(0.0, 0.0, heading)), rob=fast)
    assert drive(s, vx=speed, seconds=10.0) == "collision"
    along = s.pose[0] * c + s.pose[1] * sn  # how far the centre got along the heading
    assert 1.9 - 1e-9 <= along <= 1.9 + 0.006


@pytest.mark.parametrize("speed", [9.0, 30.0])
def test_fast_robot_cannot_tunnel_through_a_short_wall_at_an_angle(speed):
    """A 0.1 m stub at 45 degrees, crossed diagonally (robot motion at 30 degrees)."""
    fast = robot(limits={"v_max": speed, "a_max": 1e4})
    th = math.radians(30.0)
    px, py = 3.0 * math.cos(th), 3.0 * math.sin(th)
    stub = [[px - 0.035, py - 0.035], [px + 0.035, py + 0.035]]
    s = sim(world([stub]), rob=fast)
    assert drive(s, vx=speed * math.cos(th), vy=speed * math.sin(th), seconds=5.0) == "collision"
    assert math.hypot(*s.pose[:2]) < 3.0


def test_rotation_near_a_wall_collides_where_a_corner_reaches_it():
    """A corner (0.1, -0.2) turning by theta reaches x = 0.1 cos(theta) + 0.2 sin(theta)."""
    s = sim(world([[[0.15, -2.0], [0.15, 2.0]]]))
    assert drive(s, omega=1.2, seconds=3.0) == "collision"
    # Solve 0.1 cos(t) + 0.2 sin(t) = 0.15: sqrt(0.05) sin(t + atan2(0.1, 0.2)) = 0.15.
    expected = math.asin(0.15 / math.sqrt(0.05)) - math.atan2(0.1, 0.2)
    assert s.pose[0] == 0.0 and s.pose[1] == 0.0
    assert expected - 1e-9 <= s.pose[2] <= expected + 0.03


def test_rotation_clear_of_the_half_diagonal_is_free():
    s = sim(world([[[0.23, -2.0], [0.23, 2.0]]]))  # half diagonal is sqrt(0.1^2 + 0.2^2) = 0.2236
    assert drive(s, omega=1.2, seconds=6.0) is None


# ---- odometry ---------------------------------------------------------------------------------
SCHEDULE = [(0.4, 0.0, 0.0, 2.0), (0.3, 0.2, 0.7, 2.5), (0.0, -0.3, 0.0, 1.5),
            (0.0, 0.0, -1.2, 2.0), (0.5, 0.0, 0.4, 3.0)]


def _run_schedule(s, schedule=SCHEDULE):
    for vx, vy, om, t in schedule:
        drive(s, vx, vy, om, t)


def test_zero_drift_odometry_is_truth_in_the_start_frame():
    start = (1.0, 2.0, 0.7)
    s = sim(world(start=start))
    _run_schedule(s)
    x, y, th = s.pose
    c, sn = math.cos(start[2]), math.sin(start[2])
    dx, dy = x - start[0], y - start[1]
    o = s.odometry()
    assert (o.x, o.y) == pytest.approx((c * dx + sn * dy, -sn * dx + c * dy), abs=1e-9)
    assert wrap(o.a - (th - start[2])) == pytest.approx(0.0, abs=1e-9)
    assert o.stamp == s.time


def test_distance_scale_error_scales_distance():
    s = sim(world(), cfg=config(odometry={"distance_scale_error": 0.05}))
    drive(s, vx=0.5, seconds=4.0)
    o = s.odometry()
    assert o.x == pytest.approx(1.05 * s.pose[0], rel=1e-9)
    assert o.y == pytest.approx(0.0, abs=1e-12) and o.a == 0.0
    assert s.distance == pytest.approx(s.pose[0], rel=1e-12)


def test_heading_scale_error_scales_rotation():
    s = sim(world(), cfg=config(odometry={"heading_scale_error": 0.1}))
    settle(s, omega=0.5)
    drive(s, omega=0.0, seconds=1.0)
    true_turn = s.pose[2]
    assert s.odometry().a == pytest.approx(1.1 * true_turn, abs=1e-9)


def test_heading_drift_grows_with_distance():
    k = 0.02
    s = sim(world(), cfg=config(odometry={"heading_drift_rad_per_m": k}))
    drive(s, vx=0.5, seconds=4.5)
    d = s.pose[0]
    o = s.odometry()
    assert s.pose[2] == 0.0
    assert o.a == pytest.approx(k * d, rel=1e-9)
    # Dead reckoning bends off the true straight line: y ~ k d^2 / 2 for small k d.
    assert o.y == pytest.approx(k * d * d / 2, rel=0.02)


def test_distance_noise_is_a_random_walk_of_the_configured_size():
    sigma = 0.05
    errs = []
    for seed in range(60):
        s = sim(world(), seed=seed, cfg=config(odometry={"noise_sigma": sigma}))
        drive(s, vx=0.5, seconds=4.5)  # 2 m
        errs.append(s.odometry().x - s.pose[0])
    errs = np.array(errs)
    expected = sigma * math.sqrt(2.0)  # sigma * sqrt(distance)
    assert errs.std(ddof=1) == pytest.approx(expected, rel=0.3)
    assert abs(errs.mean()) < 4 * expected / math.sqrt(len(errs))


# ---- outcomes ---------------------------------------------------------------------------------
EXIT_AHEAD = [[2.0, -1.0], [3.0, -1.0], [3.0, 1.0], [2.0, 1.0]]


def test_exit_when_the_whole_footprint_is_inside():
    s = sim(world(exit=EXIT_AHEAD))
    s.command(BaseReference(vx=0.5))
    while s.outcome is None:
        s.step()
        if s.outcome is None:
            assert s.pose[0] - 0.1 <= 2.0 + 1e-9  # rear face not yet inside
    assert s.outcome == "exit"
    assert 2.1 < s.pose[0] <= 2.1 + 0.5 * DT + 1e-9


def test_no_exit_when_only_partly_inside():
    s = sim(world(exit=EXIT_AHEAD, start=(2.05, 0.0, 0.0)))
    assert s.run_for(5.0) is None
    # An exit narrower than the robot (0.3 m < 0.4 m width) can never be reached.
    s = sim(world(exit=[[2.0, -0.15], [3.0, -0.15], [3.0, 0.15], [2.0, 0.15]]))
    s.command(BaseReference(vx=0.5))
    for _ in range(200):
        assert s.step() is None


# A 4 x 2 m outline whose mouth is its east side's lower half, the exit box outside it.
OUTLINE = [[[0.0, 0.0], [4.0, 0.0]], [[0.0, 2.0], [4.0, 2.0]], [[0.0, 0.0], [0.0, 2.0]],
           [[4.0, 1.0], [4.0, 2.0]]]
MOUTH_EXIT = [[4.0, 0.0], [5.0, 0.0], [5.0, 1.0], [4.0, 1.0]]


def test_the_finish_line_is_the_exit_edge_on_the_outline():
    assert finish_line(world(OUTLINE, start=(1.0, 1.0, 0.0), exit=MOUTH_EXIT)) == (0, 1.0, 4.0)
    # An exit inside the walls' extent has no such edge: only the polygon counts.
    assert finish_line(world(OUTLINE, start=(1.0, 1.0, 0.0),
                             exit=[[2.0, 0.5], [3.0, 0.5], [3.0, 1.5], [2.0, 1.5]])) is None


def test_exit_when_wholly_across_the_finish_line_outside_the_exit_box():
    # Beyond x = 4 but below the exit box: left diagonally at the outline's corner.
    s = sim(world(OUTLINE, start=(4.5, -0.4, 0.5), exit=MOUTH_EXIT))
    assert s.step() == "exit"
    # Straddling the line is not across it (rear corners at x < 4).
    s = sim(world(OUTLINE, start=(4.05, -0.4, 0.0), exit=MOUTH_EXIT))
    assert s.run_for(1.0) is None


def test_idle_after_standing_still_for_30_s():
    s = sim(world())
    assert s.run_for(29.9) is None
    assert s.run_for(1.0) == "idle"
    assert s.time == pytest.approx(30.0, abs=DT + 1e-9)


def test_idle_counts_from_the_last_motion():
    s = sim(world())
    drive(s, vx=0.3, seconds=10.0)
    s.command(BaseReference())
    s.run_for(30.0)
    assert s.outcome is None  # still decelerating at t = 10 s, so 30 s have not passed
    s.run_for(5.0)
    assert s.outcome == "idle"
    stopped = 10.0 + 0.3 / LIM.a_max
    assert s.time == pytest.approx(stopped + 30.0, abs=2 * DT)


def test_slow_rotation_keeps_the_robot_from_idling():
    s = sim(world())
    assert drive(s, omega=0.05, seconds=60.0) is None


def test_timeout_at_7_minutes():
    s = sim(world())
    assert config().rules.time_limit_s == 420.0
    s.command(BaseReference(vx=0.3, omega=0.6))  # circles forever, never idle
    s.run_for(419.9)
    assert s.outcome is None
    s.run_for(1.0)
    assert s.outcome == "timeout"
    assert s.time == pytest.approx(420.0, abs=1e-9)


def test_time_limit_is_configurable():
    s = sim(world(), cfg=config(rules={"time_limit_s": 2.0, "idle_limit_s": 100.0}))
    assert s.run_for(5.0) == "timeout"
    assert s.time == pytest.approx(2.0, abs=1e-9)


def test_wall_at_the_exit_edge_collides_before_the_robot_is_inside():
    s = sim(world([[[2.15, -1.0], [2.15, 1.0]]], exit=EXIT_AHEAD))
    assert drive(s, vx=0.5, seconds=10.0) == "collision"
    assert s.pose[0] == pytest.approx(2.05, abs=0.006)


# ---- determinism ------------------------------------------------------------------------------
def _noisy_run(seed):
    cfg = config(laser={"noise_sigma": 0.01, "dropout_rate": 0.05},
                 odometry={"noise_sigma": 0.02, "distance_scale_error": 0.01})
    s = sim(world([[[3.0, -3.0], [3.0, 3.0]], [[-3.0, 1.0], [3.0, 1.0]]]), seed=seed, cfg=cfg)
    scans, odo = [], []
    for vx, vy, om, t in SCHEDULE[:3]:
        s.command(BaseReference(vx, vy, om))
        for _ in range(int(t * 10)):
            s.run_for(0.1)
            scans.append(s.scan().ranges.copy())
            o = s.odometry()
            odo.append((o.x, o.y, o.a))
    return s.pose, np.array(scans), np.array(odo), s.outcome


def test_same_seed_same_run():
    a, b = _noisy_run(7), _noisy_run(7)
    assert a[0] == b[0] and a[3] == b[3]
    assert np.array_equal(a[1], b[1]) and np.array_equal(a[2], b[2])


def test_different_seed_different_noise_same_truth():
    a, b = _noisy_run(7), _noisy_run(8)
    assert a[0] == b[0]  # ground truth does not depend on the seed
    assert not np.array_equal(a[1], b[1])
    assert not np.array_equal(a[2], b[2])


def test_far_wall_helper_is_really_out_of_the_way():
    s = sim(world([FAR_WALL]))
    assert s.clearance == 1.0 and np.isinf(s.scan().ranges).all()


@pytest.mark.parametrize("seed", range(8))
def test_clearance_matches_shapely_distance(seed):
    """The collision kernel against shapely's exact polygon-to-segment distance."""
    from shapely.geometry import LineString

    from mazebt.simulator.geometry import footprint_polygon, rectangle_clearance

    rng = np.random.default_rng(100 + seed)
    fp = load_robot_config().footprint
    for _ in range(200):
        pose = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-math.pi, math.pi))
        a = rng.uniform(-1.5, 1.5, 2)
        b = a + rng.uniform(-1.0, 1.0, 2)
        got = rectangle_clearance(np.array([[*a, *b]]), pose, fp.length / 2, fp.width / 2, 1.0)
        exact = footprint_polygon(fp, pose).distance(LineString([a, b]))
        assert got == pytest.approx(min(exact, 1.0), abs=1e-9)


def test_odometry_noise_does_not_depend_on_how_often_the_laser_is_read():
    cfg = config(laser={"noise_sigma": 0.01}, odometry={"noise_sigma": 0.05})
    runs = []
    for every in (1, 3, 0):
        s = sim(world(), seed=11, cfg=cfg)
        s.command(BaseReference(vx=0.4, omega=0.3))
        for k in range(90):
            s.step()
            if every and k % every == 0:
                s.scan()
        runs.append(s.odometry())
    assert runs[0] == runs[1] == runs[2]


def test_min_clearance_includes_the_start():
    s = sim(world([WALL_X], start=(0.85, 0.0, 0.0)))  # front face 0.05 m from the wall
    drive(s, vx=-0.5, seconds=2.0)
    assert s.clearance > 0.5 and s.min_clearance == pytest.approx(0.05, abs=1e-12)
