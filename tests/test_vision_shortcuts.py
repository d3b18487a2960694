"""Vision's shortcuts taken for speed give what the plain computations give."""

from __future__ import annotations

import numpy as np
import pytest

from mazebt.vision.junctions import _may_hold_square, _median, _percentile


@pytest.mark.parametrize("seed", range(5))
def test_median_and_percentiles_equal_numpy_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    for n in range(1, 30):
        # door widths are whole cells: many ties, values where rounding decides a comparison
        w = (rng.integers(5, 40, n) + 2) * 0.05
        v = sorted(w.tolist())
        assert _median(v) == float(np.median(w))
        for q in (10, 50, 90):
            assert _percentile(v, q) == float(np.percentile(w, q))


def _windows(free: np.ndarray, s: int) -> np.ndarray:
    """Free cells of every s x s window, by brute force."""
    nx, ny = free.shape
    return np.array([[free[i:i + s, j:j + s].sum() for j in range(ny - s + 1)]
                     for i in range(nx - s + 1)])


@pytest.mark.parametrize("seed", range(20))
def test_the_square_pretest_never_rejects_a_window_that_holds_enough(seed):
    rng = np.random.default_rng(seed)
    s = int(rng.integers(2, 6))
    shape = (int(rng.integers(s, 12)), int(rng.integers(s, 12)))
    free = rng.random(shape) < rng.uniform(0.3, 1.0)
    best = int(_windows(free, s).max())
    for need in (best - 1, best, best + 0.5, best + 1):
        if best >= need:
            assert _may_hold_square(free, s, need)
    # a corridor (free band narrower than the square) is rejected without the table
    band = np.zeros((12, 12), dtype=bool)
    band[:, 4:7] = True
    assert not _may_hold_square(band, 5, 0.9 * 25)


def test_a_deferred_scene_is_the_scene_computed_at_once():
    import math
    import pickle

    from test_vision_scenes import junction_world, sim_scan

    from mazebt.vision import load_vision_config, perceive
    from mazebt.vision.perception import SCENE_FIELDS
    from mazebt.vision.pipeline import perceive_detailed

    cfg = load_vision_config()
    world = junction_world({"left", "front"}, w=1.0, ws=0.8)
    scan = sim_scan(world, (0.4, 0.05, math.radians(4)), sigma=0.01, dropout=0.02, seed=3)
    lazy, whole = perceive(scan, cfg), perceive_detailed(scan, cfg)[0]
    assert "_scene" in lazy.__dict__ and lazy.__dict__["_scene"] is not None
    assert lazy.misalignment_rad == whole.misalignment_rad   # no scene needed for this
    assert lazy.__dict__["_scene"] is not None
    assert lazy.junction == whole.junction                    # the first read runs it, once
    assert lazy.__dict__["_scene"] is None
    for name in SCENE_FIELDS:
        a, b = getattr(lazy, name), getattr(whole, name)
        assert np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b
    assert lazy == whole
    again = pickle.loads(pickle.dumps(perceive(scan, cfg)))   # pickled whole
    assert again == whole and again.door_candidate == whole.door_candidate
    with pytest.raises(AttributeError):
        lazy.no_such_field
    with pytest.raises(Exception):
        lazy.junction = None                                  # still frozen


def test_outside_is_the_exit_kind_and_reads_no_deferred_scene():
    import math

    from test_vision_scenes import junction_world, sim_scan

    from mazebt.robot.messages import LaserScan
    from mazebt.vision import load_vision_config, perceive
    from mazebt.vision.perception import JunctionKind

    cfg = load_vision_config()
    world = junction_world({"left", "front"}, w=1.0, ws=0.8)
    inside = perceive(sim_scan(world, (0.4, 0.05, math.radians(4)), sigma=0.01, seed=1), cfg)
    assert inside.outside is False
    assert inside.__dict__["_scene"] is not None          # not run for it
    assert inside.junction.kind is not JunctionKind.EXIT
    out = perceive(LaserScan(-2.0, 2.0, 0.004, 0.01, 10.0, np.full(1001, np.inf), 0.0), cfg)
    assert out.outside and out.junction.kind is JunctionKind.EXIT
