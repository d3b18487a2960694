"""Minimap: hits occupied, beams clear free cells, the grid is world-aligned."""

import math

import numpy as np
from test_vision_scenes import exact_scan, junction_world, sim_scan

from mazebt.robot.messages import LaserScan
from mazebt.vision import load_vision_config
from mazebt.vision.minimap import FREE, OCCUPIED, UNKNOWN, build_minimap
from mazebt.vision.points import beams_from_scan

CFG = load_vision_config()


def _map(scan, e_z=0.0):
    return build_minimap(beams_from_scan(scan, CFG.scan), e_z, CFG.minimap)


def test_corridor_cells():
    world = junction_world({"front"}, w=1.0)
    mm = _map(exact_scan(world, (0.0, 0.0, 0.0)))
    g = mm.grid
    # Walls at y = +-0.5: occupied ahead; the corridor between them free; beyond them unknown.
    for x in (0.5, 1.0, 2.0):
        i = mm.ix(x)
        assert g[i, mm.jy(0.5)] == OCCUPIED and g[i, mm.jy(-0.5)] == OCCUPIED
        assert (g[i, mm.jy(-0.35):mm.jy(0.35) + 1] == FREE).all()
        assert g[i, mm.jy(0.8)] == UNKNOWN
    assert g[mm.i0, mm.j0] == FREE
    # Straight behind the robot the laser is blind.
    assert g[mm.ix(-0.6), mm.j0] == UNKNOWN


def test_grid_is_aligned_with_the_world():
    """Turned 10 degrees, with e_z = -10 degrees the walls still fill grid rows."""
    world = junction_world({"front"}, w=1.0)
    th = math.radians(10)
    mm = _map(exact_scan(world, (0.0, 0.0, th)), e_z=-th)
    occ_row = (mm.grid[mm.ix(0.3):mm.ix(2.0)] == OCCUPIED)
    assert occ_row[:, mm.jy(0.5)].mean() > 0.9
    assert occ_row[:, mm.jy(-0.5)].mean() > 0.9


def test_a_dropout_leaves_no_uncleared_streak():
    world = junction_world({"front"}, w=0.6)
    scan = sim_scan(world, (0.0, 0.0, 0.0), sigma=0.01, dropout=0.05, seed=4)
    mm = _map(scan)
    band = mm.grid[mm.ix(0.2):mm.ix(2.4), mm.jy(-0.15):mm.jy(0.15) + 1]
    assert (band == FREE).all()


def test_inf_beams_clear_to_the_border_and_nan_beams_clear_nothing():
    n = 1000
    inc = 4.0 / (n - 1)
    mm = _map(LaserScan(-2.0, 2.0, inc, 0.01, 10.0, np.full(n, np.inf), 0.0))
    assert mm.grid[-1, mm.j0] == FREE
    mm = _map(LaserScan(-2.0, 2.0, inc, 0.01, 10.0, np.full(n, np.nan), 0.0))
    assert (mm.grid == FREE).sum() == 1   # only the robot's own cell
