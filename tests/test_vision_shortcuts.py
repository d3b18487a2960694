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
