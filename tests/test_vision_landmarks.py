"""Wall landmarks (both extractors) and the shared line fits."""

import math

import numpy as np
import pytest
from test_vision_scenes import exact_scan, junction_world, sim_scan

from mazebt.vision import load_vision_config
from mazebt.vision.landmarks import extract
from mazebt.vision.lines import fit_groups, fit_line, lines_at_angles
from mazebt.vision.points import beams_from_scan

CFG = load_vision_config()
W = math.pi / 2


def test_fit_line_recovers_a_line():
    t = np.linspace(-1, 1, 50)
    a, p = 0.3, 1.2
    x = p * math.cos(a) - t * math.sin(a)
    y = p * math.sin(a) + t * math.cos(a)
    f = fit_line(x, y)
    assert math.isclose(f.alpha, a, abs_tol=1e-9) and math.isclose(f.p, p, abs_tol=1e-9)
    assert math.isclose(f.length, 2.0, abs_tol=1e-9) and f.rms < 1e-6
    g = fit_groups(np.concatenate((x, x + 1)), np.concatenate((y, y)), np.array([0, 50]))
    assert np.allclose(g["alpha"], a) and math.isclose(g["p"][0], p)


def test_fit_line_needs_two_points():
    assert fit_line(np.array([1.0]), np.array([2.0])) is None


def test_lines_at_angles_cuts_at_gaps():
    x = np.concatenate((np.linspace(0, 1, 40), np.linspace(1.5, 2.5, 40)))
    y = np.full(80, 0.5)
    f = lines_at_angles(x, y, np.array([math.pi / 2]), 0.03, 0.04, 10, gap=0.2)
    assert len(f["n"]) == 2
    f = lines_at_angles(x, y, np.array([math.pi / 2]), 0.03, 0.04, 10, gap=None)
    assert len(f["n"]) == 1


@pytest.mark.parametrize("method", ["hough", "split_merge"])
def test_corridor_walls_as_lines(method):
    world = junction_world({"front"}, w=1.0)
    th = math.radians(6)
    scan = exact_scan(world, (0.0, 0.1, th))
    b = beams_from_scan(scan, CFG.scan)
    lines = extract(b, -th, W, CFG.landmarks, method=method)
    assert len(lines) >= 2
    # Left wall y = 0.5 is 0.4 m away, right wall 0.6 m; normals at +-90 deg minus the heading.
    byp = sorted(lines[:2], key=lambda w: w.p)
    assert abs(byp[0].p - 0.4 * math.cos(th)) < 0.01 and abs(byp[1].p - 0.6 * math.cos(th)) < 0.01
    assert abs(math.remainder(byp[0].alpha - (math.pi / 2 - th), 2 * math.pi)) < 0.01
    for w in lines[:2]:
        assert math.hypot(w.end[0] - w.start[0], w.end[1] - w.start[1]) > 2.0
        assert w.points >= CFG.landmarks.min_points


def test_hough_lines_on_a_noisy_t_junction_are_accurate():
    world = junction_world({"left", "right"}, w=1.0, ws=1.0)
    th = math.radians(-9)
    b = beams_from_scan(sim_scan(world, (1.5, 0.0, th), sigma=0.02, seed=1), CFG.scan)
    lines = extract(b, -th, W, CFG.landmarks, method="hough")
    # The end wall x = 3 is 1.5 m ahead: a line with normal near -th and p near 1.5 cos(th).
    end = [w for w in lines if abs(math.remainder(w.alpha + th, 2 * math.pi)) < 0.05]
    assert end and abs(end[0].p - 1.5 * math.cos(th)) < 0.02


def test_no_landmarks_without_points():
    from mazebt.robot.messages import LaserScan

    scan = LaserScan(-2.0, 2.0, 4 / 999, 0.01, 10.0, np.full(1000, np.inf), 0.0)
    assert extract(beams_from_scan(scan, CFG.scan), 0.0, W, CFG.landmarks) == ()
