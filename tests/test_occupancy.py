"""Occupancy grid: the inverse sensor model on synthetic scans, and its configuration."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from leafkit import scan_corridor, scan_from_points
from mazebt.errors import UserError
from mazebt.world_model.occupancy import (FREE, OCCUPIED, UNKNOWN, OccupancyGrid,
                                          load_occupancy_config)


def _cls(g: OccupancyGrid, x: float, y: float) -> int:
    iy, ix = g.cell_of(x, y)
    return int(g.classes()[iy, ix])


def test_corridor_scan_frees_the_corridor_and_marks_the_walls():
    g = OccupancyGrid(centre=(0.0, 0.0))
    scan = scan_corridor(1.0, front=3.0)
    for _ in range(3):
        g.integrate((0.0, 0.0, 0.0), scan)
    assert _cls(g, 1.0, 0.0) == FREE
    assert _cls(g, 2.0, 0.3) == FREE
    assert _cls(g, 1.0, 0.51) == OCCUPIED or _cls(g, 1.0, 0.49) == OCCUPIED
    assert _cls(g, 3.01, 0.0) == OCCUPIED or _cls(g, 2.99, 0.0) == OCCUPIED
    assert _cls(g, 1.0, 1.0) == UNKNOWN          # behind the wall
    assert _cls(g, -1.0, 0.0) == UNKNOWN         # behind the robot (outside the field of view)


def test_pose_places_the_scan_in_the_map_frame():
    g = OccupancyGrid(centre=(0.0, 0.0))
    scan = scan_corridor(1.0, front=2.0)
    for _ in range(3):
        g.integrate((1.0, 2.0, math.pi / 2), scan)   # facing north from (1, 2)
    assert _cls(g, 1.0, 3.0) == FREE
    assert OCCUPIED in (_cls(g, 1.0, 3.99), _cls(g, 1.0, 4.01))
    assert OCCUPIED in (_cls(g, 1.49, 3.0), _cls(g, 1.51, 3.0))


def test_a_wall_that_appears_flips_free_cells_within_a_few_scans():
    g = OccupancyGrid(centre=(0.0, 0.0))
    open_scan = scan_corridor(1.0, front=5.0)
    for _ in range(20):
        g.integrate((0.0, 0.0, 0.0), open_scan)
    assert _cls(g, 1.5, 0.0) == FREE
    closed = scan_corridor(1.0, front=1.5)
    for _ in range(5):
        g.integrate((0.0, 0.0, 0.0), closed)
    assert OCCUPIED in (_cls(g, 1.49, 0.0), _cls(g, 1.51, 0.0))


def test_a_dropout_clears_only_part_of_the_line():
    # A wall 1 m away all round, but for a few beams straight ahead that return nothing.
    g = OccupancyGrid(centre=(0.0, 0.0))
    scan = scan_from_points(lambda a: np.where(np.abs(a) < 0.007, np.inf, 1.0))
    assert 2 <= np.isinf(scan.ranges).sum() < g.config.no_return_run
    for _ in range(3):
        g.integrate((0.0, 0.0, 0.0), scan)
    reach = g.config.no_return_free_m
    assert _cls(g, reach - 0.2, 0.0) == FREE
    assert _cls(g, reach + 0.3, 0.0) == UNKNOWN


def test_a_run_of_beams_without_a_return_clears_farther():
    # A gap the laser looks out through (the exit): its line is cleared to no_return_run_free_m.
    g = OccupancyGrid(centre=(0.0, 0.0))
    scan = scan_from_points(lambda a: np.full_like(a, np.inf))
    for _ in range(3):
        g.integrate((0.0, 0.0, 0.0), scan)
    reach = g.config.no_return_run_free_m
    assert reach > g.config.no_return_free_m + 1.0
    assert _cls(g, reach - 0.2, 0.0) == FREE
    assert _cls(g, reach + 0.3, 0.0) == UNKNOWN


def test_window_spans_what_was_touched():
    g = OccupancyGrid(centre=(0.0, 0.0))
    assert g.window() is None
    g.integrate((0.0, 0.0, 0.0), scan_corridor(1.0, front=2.0))
    iy0, iy1, ix0, ix1 = g.window(margin=0)
    x0, y0 = g.centre_of(iy0, ix0)
    x1, y1 = g.centre_of(iy1 - 1, ix1 - 1)
    assert x1 == pytest.approx(2.0, abs=0.1) and y0 == pytest.approx(-0.5, abs=0.1)
    assert x0 <= 0.0 <= x1 and y0 <= 0.0 <= y1


def test_rays_leaving_the_grid_are_dropped():
    g = OccupancyGrid(load_occupancy_config(), centre=(50.0, 50.0))
    g.integrate((0.0, 0.0, 0.0), scan_corridor(1.0, front=2.0))   # far outside: nothing to do
    assert g.window() is None


SRC = Path(__file__).parents[1] / "src/mazebt/world_model/occupancy.yaml"


@pytest.mark.parametrize("old, new, expect", [
    ("beam_stride: 2", "beam_strid: 2", "did you mean 'beam_stride'"),
    ("l_free: -0.4", "l_free: 0.4", "l_free"),
    ("free_below: -0.3", "free_below: 1.2", "l_min < free_below < occupied_above"),
    ("cell_m: 0.05", "cell_m: fine", "cell_m"),
])
def test_bad_config_is_a_user_error_naming_the_key(tmp_path: Path, old, new, expect):
    bad = tmp_path / "occ.yaml"
    bad.write_text(SRC.read_text().replace(old, new))
    with pytest.raises(UserError) as e:
        load_occupancy_config(bad)
    assert expect in str(e.value) and "occ.yaml" in str(e.value)


def test_clear_seen_through_frees_only_cells_the_scan_sees_past():
    # A wall seen many times 0.8 m ahead (l_max) is gone: beams now reach 2 m. Its cells turn
    # free at once; a wall cell the beams end at, and a cell behind it, are left as they are.
    import dataclasses as dc
    import numpy as np

    from leafkit import scan_from_points
    from mazebt.world_model.occupancy import OccupancyGrid, load_occupancy_config

    g = OccupancyGrid(dc.replace(load_occupancy_config(), extent_m=6.0))
    top = g.config.l_max
    iy, ix = g.cell_of(0.82, 0.0)
    g.log_odds[iy - 6:iy + 7, ix] = top                      # the old wall, 0.6 m long
    scan = scan_from_points(lambda a: np.where(np.abs(a) < 0.3, 2.0 / np.cos(a), 0.5))
    ys = np.linspace(-0.3, 0.3, 13)
    assert not g.all_free(np.full(13, 0.82), ys)
    g.log_odds[g.cell_of(0.4, 0.45)] = top                   # where a beam ends (0.5 m)
    g.log_odds[g.cell_of(0.8, 0.85)] = top                   # behind it
    changed = g.clear_seen_through((0.0, 0.0, 0.0), scan,
                                   np.concatenate([np.full(13, 0.82), [0.4, 0.8]]),
                                   np.concatenate([ys * 0.9, [0.45, 0.85]]))
    assert changed >= 10
    assert g.all_free(np.full(11, 0.82), ys[1:-1] * 0.9)
    assert g.log_odds[g.cell_of(0.4, 0.45)] == top and g.log_odds[g.cell_of(0.8, 0.85)] == top
    # The same call again changes nothing; the robot turned away: nothing seen through there.
    assert g.clear_seen_through((0.0, 0.0, 0.0), scan, np.full(13, 0.82), ys * 0.9) == 0
    g.log_odds[iy, ix] = top
    assert g.clear_seen_through((0.0, 0.0, 2.5), scan, np.array([0.82]), np.array([0.0])) == 0


def test_box_lines_are_the_centres_of_the_outermost_occupied_cells():
    from mazebt.world_model.occupancy import OCCUPIED, box_lines, occupied_box

    cls = np.zeros((6, 8), dtype=np.int8)
    cls[1, 2] = cls[4, 6] = OCCUPIED
    box = occupied_box(cls)
    assert box == (1, 4, 2, 6)
    east, north, west, south = box_lines(box, 10.0, 20.0, 0.05)
    assert (east, north, west, south) == pytest.approx((10.325, 20.225, 10.125, 20.075))
