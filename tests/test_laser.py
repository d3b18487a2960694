"""The simulated laser against analytic ray lengths, its angle convention, noise and dropouts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mazebt.robot.config import load_robot_config
from mazebt.robot.messages import BaseReference
from mazebt.simulator.config import load_sim_config
from simworld import box, box_ranges, config, robot, sim, world

SPEC = load_robot_config().laser


def test_scan_geometry_is_the_course_laser():
    s = sim(world(box()))
    sc = s.scan()
    assert len(sc.ranges) == SPEC.beams == 1000
    assert (sc.angle_min, sc.angle_max) == (-2.0, 2.0)
    assert (sc.range_min, sc.range_max) == (0.01, 10.0)
    assert sc.angle_increment == pytest.approx(4.0 / 999)
    assert sc.angles[0] == -2.0 and sc.angles[-1] == pytest.approx(2.0, abs=1e-12)
    assert sc.stamp == s.time


@pytest.mark.parametrize("pose", [(0.0, 0.0, 0.0), (0.7, -0.4, 0.3), (-1.2, 1.1, 2.5),
                                  (1.5, 1.5, -3.0), (0.0, -1.6, math.pi / 2)])
def test_ranges_in_a_square_room_match_analytic_distances(pose):
    s = sim(world(box(2.0), start=pose))
    sc = s.scan()
    expected = box_ranges(pose[0], pose[1], pose[2] + sc.angles, 2.0)
    assert np.max(np.abs(sc.ranges - expected)) < 1e-9


def test_ranges_follow_the_robot_as_it_moves():
    s = sim(world(box(2.0)))
    s.command(BaseReference(vx=0.3, vy=-0.1, omega=0.7))
    s.run_for(2.5)
    x, y, th = s.pose
    sc = s.scan()
    assert np.max(np.abs(sc.ranges - box_ranges(x, y, th + sc.angles))) < 1e-9


def _beam(angle: float) -> int:
    return int(round((angle - SPEC.angle_min) / SPEC.angle_increment))


def test_beam_angles_are_counter_clockwise_with_y_to_the_left():
    """A wall 1 m to the robot's left (y = +1 in the robot frame) shows on beams with angle > 0."""
    s = sim(world([[[-3.0, 1.0], [3.0, 1.0]]]))
    sc = s.scan()
    left, right, ahead = _beam(math.pi / 2), _beam(-math.pi / 2), _beam(0.0)
    assert sc.ranges[left] == pytest.approx(1.0 / math.sin(sc.angles[left]), abs=1e-9)
    assert np.isinf(sc.ranges[right]) and np.isinf(sc.ranges[ahead])
    hit = np.isfinite(sc.ranges)
    assert np.all(sc.angles[hit] > 0.0)
    # The nearest return is straight to the left, at 1 m.
    assert sc.angles[np.argmin(sc.ranges)] == pytest.approx(math.pi / 2, abs=SPEC.angle_increment)


def test_beam_angles_rotate_with_the_robot():
    """Facing +y (theta = pi/2) the same wall is straight ahead: beam 0 rad, x forward."""
    s = sim(world([[[-3.0, 1.0], [3.0, 1.0]]], start=(0.0, 0.0, math.pi / 2)))
    sc = s.scan()
    assert sc.angles[np.argmin(sc.ranges)] == pytest.approx(0.0, abs=SPEC.angle_increment)
    assert np.min(sc.ranges) == pytest.approx(1.0, abs=1e-5)


def test_a_small_target_lights_only_its_beams():
    """A 0.1 m plate 1 m ahead, to the right: beams i with angle_min + i*inc in its span."""
    plate = [[1.0, -0.35], [1.0, -0.25]]
    s = sim(world([plate]))
    sc = s.scan()
    lo, hi = math.atan2(-0.35, 1.0), math.atan2(-0.25, 1.0)
    inside = (sc.angles >= lo - 1e-12) & (sc.angles <= hi + 1e-12)
    assert inside.sum() > 10
    assert np.all(np.isfinite(sc.ranges[inside]))
    assert np.all(np.isinf(sc.ranges[~inside]))
    assert np.allclose(sc.ranges[inside], 1.0 / np.cos(sc.angles[inside]), atol=1e-9)


def test_no_hit_beams_read_inf_and_beyond_range_max_too():
    s = sim(world([[[12.0, -50.0], [12.0, 50.0]], [[9.0, 0.5], [9.0, 5.0]]]))
    sc = s.scan()
    # The wall at 9 m is in range for beams that meet it; the one at 12 m is beyond range_max.
    finite = np.isfinite(sc.ranges)
    assert finite.any() and np.all(sc.ranges[finite] <= SPEC.range_max)
    assert np.all(sc.ranges[finite] == pytest.approx(9.0 / np.cos(sc.angles[finite])))
    assert np.isinf(sc.ranges[_beam(0.0)])  # straight ahead: 12 m, beyond range
    assert np.isinf(sc.ranges[_beam(-1.0)])
    assert not sc.valid[~finite].any()


def test_laser_behind_the_robot_sees_nothing():
    s = sim(world([[[-1.0, -3.0], [-1.0, 3.0]]]))  # a wall behind, outside -2..2 rad
    sc = s.scan()
    back = np.abs(sc.angles) > math.pi - math.atan2(3.0, 1.0)
    assert np.all(np.isfinite(sc.ranges[back]))
    assert np.all(np.isinf(sc.ranges[~back]))


def test_field_of_view_wider_than_a_full_turn():
    """angle_max - angle_min up to 6.4 rad is allowed: beams past 2 pi must see walls again."""
    wide = robot(laser={"angle_min": -3.2, "angle_max": 3.2})
    th = math.pi / 4 + 3.15  # the first beam just before a room corner
    s = sim(world(box(2.0), start=(0.0, 0.0, th)), rob=wide)
    sc = s.scan()
    assert np.max(np.abs(sc.ranges - box_ranges(0.0, 0.0, th + sc.angles))) < 1e-9


def _truth_and_scans(n: int, seed: int, **laser):
    s = sim(world(box(2.0), start=(0.3, -0.2, 0.4)), seed=seed, cfg=config(laser=laser))
    truth = box_ranges(0.3, -0.2, 0.4 + s.scan().angles)
    scans = []
    for _ in range(n):
        s.step()  # a new instant: a fresh draw (the robot stands still)
        scans.append(np.array(s.scan().ranges))
    return truth, np.array(scans)


@pytest.mark.parametrize("sigma", [0.01, 0.05])
def test_range_noise_has_the_configured_sigma(sigma):
    truth, scans = _truth_and_scans(10, seed=3, noise_sigma=sigma)
    err = (scans - truth).ravel()
    assert err.std() == pytest.approx(sigma, rel=0.05)  # 10,000 samples: 1 % standard error
    assert abs(err.mean()) < 4 * sigma / math.sqrt(err.size)
    # Gaussian: about 68 % within one sigma, 95 % within two.
    assert np.mean(np.abs(err) < sigma) == pytest.approx(0.683, abs=0.02)
    assert np.mean(np.abs(err) < 2 * sigma) == pytest.approx(0.954, abs=0.01)


def test_default_noise_is_one_centimetre_without_dropouts():
    noise = load_sim_config().laser
    assert (noise.noise_sigma, noise.dropout_rate) == (0.01, 0.0)


def test_the_same_instant_gives_the_same_scan():
    s = sim(world(box()), cfg=config(laser={"noise_sigma": 0.01}))
    assert s.scan() is s.scan()


@pytest.mark.parametrize("rate", [0.05, 0.3])
def test_dropouts_read_zero_or_inf_at_the_configured_rate(rate):
    truth, scans = _truth_and_scans(10, seed=5, noise_sigma=0.0, dropout_rate=rate)
    dropped = ~np.isclose(scans, truth, rtol=0.0, atol=1e-9)
    assert set(np.unique(scans[dropped])) <= {0.0, np.inf}
    assert dropped.mean() == pytest.approx(rate, abs=4 * math.sqrt(rate * (1 - rate) / 10_000))
    zeros = np.mean(scans[dropped] == 0.0)
    assert zeros == pytest.approx(0.5, abs=0.06)  # both kinds occur, about equally often


def test_dropouts_are_invalid_returns():
    s = sim(world(box()), cfg=config(laser={"noise_sigma": 0.0, "dropout_rate": 0.5}))
    sc = s.scan()
    bad = (sc.ranges == 0.0) | np.isinf(sc.ranges)
    assert bad.any() and not sc.valid[bad].any() and sc.valid[~bad].all()


def test_no_dropouts_by_default_and_noise_never_below_range_min():
    s = sim(world([[[0.11, -1.0], [0.11, 1.0]]]), cfg=config(laser={"noise_sigma": 0.05}))
    sc = s.scan()
    hit = np.isfinite(sc.ranges)
    assert np.all(sc.ranges[hit] >= SPEC.range_min)
    assert not np.any(sc.ranges == 0.0)


def _brute_force_ranges(segs, x, y, angles, max_range):
    """Per beam and segment: solve p + t u = a + s (b - a) with t >= 0 and 0 <= s <= 1."""
    ux, uy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    ax, ay = segs[:, 0] - x, segs[:, 1] - y
    ex, ey = segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]
    den = ux * ey - uy * ex  # cross(u, e)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (ax * ey - ay * ex) / den   # cross(a, e) / cross(u, e)
        s = (ax * uy - ay * ux) / den   # cross(a, u) / cross(u, e)
    ok = (np.abs(den) > 1e-12) & (t >= 0) & (s >= -1e-12) & (s <= 1 + 1e-12)
    t = np.where(ok, t, np.inf).min(axis=1)
    t[t > max_range] = np.inf
    return t


@pytest.mark.parametrize("seed", range(12))
def test_ranges_match_brute_force_among_random_walls(seed):
    """Random walls around the robot (many crossing behind it and the +-2 rad edges)."""
    rng = np.random.default_rng(seed)
    n = 40
    mid = rng.uniform(-6.0, 6.0, (n, 2))
    ang = rng.uniform(0.0, math.pi, n)
    half = rng.uniform(0.05, 3.0, n)[:, None]
    d = np.column_stack((np.cos(ang), np.sin(ang))) * half
    segs = np.column_stack((mid - d, mid + d))
    x, y, th = rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-math.pi, math.pi)
    # Keep only walls clear of the robot, so the world is valid.
    from mazebt.simulator.geometry import rectangle_clearance

    keep = [s for s in segs if rectangle_clearance(s[None, :], (x, y, th), 0.1, 0.2, 1.0) > 0]
    w = world([[[a, b], [c, e]] for a, b, c, e in keep], start=(x, y, th))
    s = sim(w)
    sc = s.scan()
    expected = _brute_force_ranges(np.array(keep), x, y, th + sc.angles, SPEC.range_max)
    assert np.array_equal(np.isinf(sc.ranges), np.isinf(expected))
    fin = np.isfinite(expected)
    assert np.max(np.abs(sc.ranges[fin] - expected[fin]), initial=0.0) < 1e-9


def test_a_wall_end_seen_head_on_is_visible():
    """A beam running exactly along a wall hits its end cap, at the end point's distance;
    without the cap (zero thickness) the wall is invisible end-on."""
    th = -(SPEC.angle_min + SPEC.angle_increment * 500)  # beam 500 points along world +x
    w = world([[[1.0, 0.0], [3.0, 0.0]]], start=(0.0, 0.0, th))
    capped = sim(w, cfg=config(laser={"wall_thickness_m": 0.02})).scan()
    assert abs(capped.ranges[500] - 1.0) < 1e-9
    assert np.isinf(sim(w).scan().ranges[500])
