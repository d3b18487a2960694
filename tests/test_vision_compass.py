"""Compass: misalignment from synthetic (exact) and simulated scans, and its quality flags."""

import math

import numpy as np
import pytest
from test_vision_scenes import exact_scan, junction_world, sim_scan

from mazebt.vision import Quality, load_vision_config
from mazebt.vision.compass import compass, fold
from mazebt.vision.points import beams_from_scan

CFG = load_vision_config()


def _compass(scan):
    b = beams_from_scan(scan, CFG.scan)
    return compass(b.x, b.y, CFG.compass)


@pytest.mark.parametrize("deg", [-15, -7.5, -1, 0, 2, 9, 15])
def test_exact_corridor_gives_minus_heading(deg):
    world = junction_world({"left", "front"}, w=1.0, ws=0.8)
    r = _compass(exact_scan(world, (1.0, 0.1, math.radians(deg))))
    assert r.misalignment is not None
    assert abs(math.degrees(r.misalignment) + deg) < 0.05
    assert not r.flags


@pytest.mark.parametrize("deg", [-14, -5, 3, 12])
def test_noisy_scan_within_the_one_degree_target(deg):
    world = junction_world({"left", "right"}, w=0.8, ws=1.0)
    r = _compass(sim_scan(world, (1.2, -0.1, math.radians(deg)), sigma=0.03, dropout=0.05,
                          seed=deg + 100))
    assert abs(math.degrees(r.misalignment) + deg) < 1.0


def test_headings_a_world_angle_apart_read_the_same():
    world = junction_world({"front"}, w=1.0)
    a = _compass(exact_scan(world, (0.0, 0.0, math.radians(5))))
    b = _compass(exact_scan(world, (0.0, 0.0, math.radians(95))))  # facing the side wall
    assert abs(a.misalignment - b.misalignment) < math.radians(0.1)


def test_large_misalignment_is_flagged():
    world = junction_world({"front"}, w=1.0)
    r = _compass(exact_scan(world, (0.0, 0.0, math.radians(35))))
    assert Quality.LARGE_MISALIGNMENT in r.flags
    # 35 degrees folds to -55 + 90: the compass sees -35 + 90 = 55 -> -35 (its best guess).
    assert abs(abs(math.degrees(r.misalignment)) - 35) < 0.1


def test_too_few_points_and_no_line():
    assert _compass_xy(np.zeros(3), np.zeros(3)).flags == {Quality.TOO_FEW_POINTS}
    rng = np.random.default_rng(0)
    # Clutter scattered over the trust area: no straight wall anywhere.
    r = _compass_xy(rng.uniform(-2.5, 2.5, 300), rng.uniform(-2.5, 2.5, 300))
    assert r.misalignment is None and Quality.NO_STRONG_LINE in r.flags


def _compass_xy(x, y):
    return compass(x, y, CFG.compass)


def test_a_dense_blob_in_front_does_not_win():
    """A wall 0.12 m ahead gives hundreds of points within a few cm: all angles get its votes."""
    world = junction_world(set(), w=1.0, ws=1.0)        # dead end: end wall at x = 3.0
    r = _compass(sim_scan(world, (2.78, 0.3, math.radians(4)), sigma=0.02, seed=3))
    assert abs(math.degrees(r.misalignment) + 4) < 1.0


def test_fold():
    w = math.pi / 2
    assert math.isclose(fold(math.radians(80), w), math.radians(-10))
    assert math.isclose(fold(math.radians(-50), w), math.radians(40))


def test_tracking_searches_near_the_prior_and_finds_what_the_full_search_finds():
    from mazebt.vision.compass import coarse_angle, trust_points

    world = junction_world({"left", "front"}, w=1.0, ws=0.8)
    b = beams_from_scan(exact_scan(world, (1.0, 0.1, math.radians(8))), CFG.scan)
    xt, yt = trust_points(b.x, b.y, CFG.compass)
    full = coarse_angle(xt, yt, CFG.compass)
    # A prior a scan's worth of turning away (6.9 deg at 1.2 rad/s), and one a world angle on.
    for prior in (-8.0, -1.5, -14.0, 82.0):
        tracked = coarse_angle(xt, yt, CFG.compass, math.radians(prior))
        assert tracked[0] == pytest.approx(full[0], abs=1e-12)
    # Far from every wall's angle the band holds only a weak cell (the pipeline's refinement
    # finds no wall there and searches all angles: the next test).
    far = coarse_angle(xt, yt, CFG.compass, math.radians(-8.0 + 45.0))
    assert far[0] is None or (abs(math.degrees(far[0]) + 8.0) > 20.0 and far[2] < full[2] / 4)


def test_vision_tracks_a_turning_robot_like_the_full_search():
    from mazebt.vision import Vision, perceive

    world = junction_world({"left", "right"}, w=0.8, ws=1.0)
    vision = Vision(CFG)
    for k, deg in enumerate(np.linspace(-20.0, 60.0, 25)):   # 3.3 deg a scan, through the fold
        scan = sim_scan(world, (1.2, -0.1, math.radians(deg)), sigma=0.02, dropout=0.02,
                        seed=k)
        full, tracked = perceive(scan, CFG), vision(scan)
        assert tracked.misalignment_rad == pytest.approx(full.misalignment_rad, abs=1e-9)
        assert tracked.landmarks == full.landmarks


def test_a_wrong_prior_falls_back_to_the_full_search():
    from mazebt.vision import perceive

    world = junction_world({"front"}, w=1.0)
    scan = exact_scan(world, (0.0, 0.0, math.radians(5)))
    wrong = perceive(scan, CFG, prior_e_z=math.radians(40.0))   # no wall near 40 deg
    assert wrong.misalignment_rad == pytest.approx(perceive(scan, CFG).misalignment_rad)


def test_vision_with_odometry_fits_at_the_predicted_angle_and_agrees_with_the_search():
    from mazebt.robot.messages import Odometry
    from mazebt.vision import Vision, perceive

    world = junction_world({"left", "right"}, w=0.8, ws=1.0)
    vision = Vision(CFG)
    err_full, err_tracked = [], []
    for k, deg in enumerate(np.linspace(-20.0, 60.0, 25)):   # 3.3 deg a scan, through the fold
        pose = (1.2, -0.1, math.radians(deg))
        scan = sim_scan(world, pose, sigma=0.02, dropout=0.02, seed=k)
        full = perceive(scan, CFG)
        tracked = vision(scan, Odometry(*pose, stamp=scan.stamp))
        # The fit starts from another angle than the search's: as close to the truth.
        for errs, p in ((err_full, full), (err_tracked, tracked)):
            errs.append(math.degrees(fold(p.misalignment_rad + math.radians(deg), math.pi / 2)))
        assert len(tracked.landmarks) == len(full.landmarks)
    assert max(map(abs, err_tracked)) < 0.3
    assert np.sqrt(np.mean(np.square(err_tracked))) <= 1.2 * np.sqrt(np.mean(np.square(err_full)))


def test_odometry_that_lies_about_a_turn_falls_back_to_the_search():
    from mazebt.robot.messages import Odometry
    from mazebt.vision import Vision, perceive

    world = junction_world({"front"}, w=1.0)
    vision = Vision(CFG)
    first = exact_scan(world, (0.0, 0.0, math.radians(5)))
    vision(first, Odometry(0.0, 0.0, 0.0, stamp=0.0))
    # Odometry says 35 deg turned; the robot did not turn: nothing is found at the prediction.
    scan = exact_scan(world, (0.0, 0.0, math.radians(5)))
    p = vision(scan, Odometry(0.0, 0.0, math.radians(35.0), stamp=0.1))
    assert p.misalignment_rad == pytest.approx(perceive(scan, CFG).misalignment_rad)
    assert p.misalignment_rad == pytest.approx(math.radians(-5.0), abs=math.radians(0.05))
