"""Door-sized dead ends found in occupancy grids, in all four directions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gridkit import OCC_L, corridor_x, grid, paint
from mazebt.world_model.pockets import find_pockets

RULE = dict(end_wall_min_m=0.5, end_wall_max_m=1.5, side_wall_min_m=0.3, tolerance_m=0.1,
            stand_m=0.4)


def _pockets(g):
    w = g.window()
    x0, y0 = g.centre_of(w[0], w[2])
    origin = (float(x0) - g.cell_m / 2, float(y0) - g.cell_m / 2)
    return find_pockets(g.classes(w), origin, g.cell_m, **RULE)


def _dead_end(width=1.0, length=2.0):
    """An x-aligned corridor from 0 to ``length``, closed at its east end."""
    g = grid()
    corridor_x(g, 0.0, length, 0.0, width)
    paint(g, length, -width / 2 - 0.05, length + 0.05, width / 2 + 0.05, OCC_L)
    return g


@pytest.mark.parametrize("width", [0.5, 1.0, 1.5])
def test_a_dead_end_of_door_size_is_found_with_its_stand_point(width):
    found = _pockets(_dead_end(width))
    east = [p for p in found if p.facing_rad == 0.0]
    assert len(east) == 1
    p = east[0]
    assert p.xy[0] == pytest.approx(2.0 - 0.4, abs=0.06)
    assert p.xy[1] == pytest.approx(0.0, abs=0.06)
    assert p.width_m == pytest.approx(width, abs=0.1)


def test_too_wide_an_end_is_no_door():
    assert [p for p in _pockets(_dead_end(2.0)) if p.facing_rad == 0.0] == []


@pytest.mark.parametrize("k", [1, 2, 3])
def test_all_four_directions(k):
    g = _dead_end(1.0)
    g.log_odds[:] = np.rot90(g.log_odds, k)        # the same dead end turned by k quarters
    g.bounds = (0, g.n, 0, g.n)
    found = _pockets(g)
    assert len(found) == 1
    facing = found[0].facing_rad
    # rot90 turns index space counter-clockwise: with y up that is clockwise in the map.
    assert math.remainder(facing + k * math.pi / 2, math.tau) == pytest.approx(0.0, abs=1e-9)


def test_an_l_bend_and_a_t_are_not_dead_ends():
    g = grid()
    corridor_x(g, 0.0, 2.0, 0.0, 1.0)
    paint(g, 2.0, -0.55, 2.05, 0.5, OCC_L)           # east end wall ...
    paint(g, 1.0, 0.45, 2.0, 0.55, -1.5)             # ... but the north wall opens: an L
    paint(g, 1.0, 0.55, 2.0, 2.0, -1.5)
    assert [p for p in _pockets(g) if p.facing_rad == 0.0] == []


def test_a_straight_wall_seen_sideways_is_no_door():
    g = grid()
    corridor_x(g, -2.0, 2.0, 0.0, 3.0)                # a wide hall, no end walls
    assert _pockets(g) == []


def test_unseen_stretches_beside_a_corridor_wall_are_no_side_walls():
    # A 0.5 m corridor whose north wall is seen for 1.2 m between unknown stretches (the
    # blind cone behind the robot, a wall seen poorly): the corridor is no pocket facing north.
    g = grid()
    corridor_x(g, -1.0, 1.0, 0.0, 0.5)
    paint(g, -1.0, 0.25, -0.6, 0.30, 0.0)            # the north wall unknown at both ends,
    paint(g, 0.6, 0.25, 1.0, 0.30, 0.0)              # the corridor in front of them too
    paint(g, -1.0, -0.25, -0.6, 0.25, 0.0)
    paint(g, 0.6, -0.25, 1.0, 0.25, 0.0)
    assert [p for p in _pockets(g) if abs(p.facing_rad - math.pi / 2) < 1e-9] == []
    # The same with the two ends seen as cross walls is a pocket of 1.2 m end wall.
    paint(g, -0.65, -0.25, -0.6, 0.25, OCC_L)
    paint(g, 0.6, -0.25, 0.65, 0.25, OCC_L)
    north = [p for p in _pockets(g) if abs(p.facing_rad - math.pi / 2) < 1e-9]
    assert len(north) == 1 and north[0].width_m == pytest.approx(1.2, abs=0.1)


def test_an_end_wall_partly_unknown_next_to_a_side_wall_still_makes_a_pocket():
    # The east end wall of a 0.65 m dead end seen once from afar: its last 0.15 m (next to the
    # north side wall) still unknown, the interior in front of it seen free.
    g = _dead_end(0.65)
    paint(g, 2.0, 0.175, 2.05, 0.325, 0.0)
    w = g.window()
    x0, y0 = g.centre_of(w[0], w[2])
    origin = (float(x0) - g.cell_m / 2, float(y0) - g.cell_m / 2)
    found = find_pockets(g.classes(w), origin, g.cell_m, **RULE, bridge_m=0.15)
    east = [p for p in found if p.facing_rad == 0.0]
    assert len(east) == 1 and east[0].width_m == pytest.approx(0.65, abs=0.1)
    # Without bridging the run stops at the unknown stretch, short of the side wall.
    assert [p for p in _pockets(g) if p.facing_rad == 0.0] == []
    # A wider unknown stretch than the bridge is no end wall.
    paint(g, 2.0, 0.0, 2.05, 0.325, 0.0)
    found = find_pockets(g.classes(w), origin, g.cell_m, **RULE, bridge_m=0.15)
    assert [p for p in found if p.facing_rad == 0.0] == []


def test_a_side_wall_never_seen_occupied_makes_only_a_weak_pocket():
    g = _dead_end(1.0)
    # The south side wall's last 0.4 m before the end wall unknown (seen at a grazing angle).
    paint(g, 1.6, -0.6, 2.0, -0.5, 0.0)
    assert [p for p in _pockets(g) if p.facing_rad == 0.0] == []
    w = g.window()
    x0, y0 = g.centre_of(w[0], w[2])
    origin = (float(x0) - g.cell_m / 2, float(y0) - g.cell_m / 2)
    found = [p for p in find_pockets(g.classes(w), origin, g.cell_m, **RULE, weak=True)
             if p.facing_rad == 0.0]
    assert len(found) == 1 and found[0].weak
    assert all(not p.weak for p in _pockets(_dead_end(1.0)))
