"""The ray cast keeps the extent of the last read-only wall array; it must never serve a stale
extent (a changed or writeable array) and must give the same ranges with or without it."""

import math

import numpy as np

from mazebt.simulator.geometry import near, raycast


def _ranges(segs, x, y, max_range):
    return raycast(segs, x, y, -2.0, 4.0 / 999, 1000, max_range)


def test_all_walls_in_range_give_the_same_ranges_as_the_broad_phase():
    rng = np.random.default_rng(1)
    segs = rng.uniform(-3.0, 3.0, (30, 4))
    ro = segs.copy()
    ro.setflags(write=False)
    for x, y in [(0.0, 0.0), (1.0, -0.5), (2.9, 2.9)]:
        a = _ranges(ro, x, y, 10.0)           # every wall within 10 m: no broad phase
        b = _ranges(ro, x, y, 10.0)           # the kept extent
        # the broad phase's own selection (all walls here) gives the same ranges
        c = raycast(near(segs, x, y, 10.0), x, y, -2.0, 4.0 / 999, 1000, 10.0)
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a, c)


def test_a_changed_array_is_not_served_the_old_extent():
    near_wall = np.array([[1.0, -1.0, 1.0, 1.0]])
    near_wall.setflags(write=False)
    assert math.isclose(_ranges(near_wall, 0.0, 0.0, 5.0)[500], 1.0, rel_tol=1e-4)
    far = np.array([[1.0, -1.0, 1.0, 1.0], [20.0, -1.0, 20.0, 1.0]])   # one wall out of range
    far.setflags(write=False)
    r = _ranges(far, 0.0, 0.0, 5.0)
    assert math.isclose(r[500], 1.0, rel_tol=1e-4) and np.isinf(r[0])
    # a writeable array changed in place is measured anew
    w = np.array([[1.0, -1.0, 1.0, 1.0]])
    assert math.isclose(_ranges(w, 0.0, 0.0, 5.0)[500], 1.0, rel_tol=1e-4)
    w[0] = [2.0, -1.0, 2.0, 1.0]
    assert math.isclose(_ranges(w, 0.0, 0.0, 5.0)[500], 2.0, rel_tol=1e-4)
