"""The progress watchdog shared by the path-driving leaves."""

import math

import pytest

from mazebt.bt.leaves.stillness import Stillness


def test_counts_still_time_and_restarts_on_motion_or_turn():
    s = Stillness(0.05, 0.1)
    assert s.update(0.0, (0.0, 0.0, 0.0)) is None            # first pose: the count starts
    assert s.update(1.0, (0.04, 0.0, 0.05)) == pytest.approx(1.0)
    assert s.update(2.0, (0.06, 0.0, 0.0)) is None           # moved 6 cm
    assert s.update(3.0, (0.06, 0.0, 0.0)) == pytest.approx(1.0)
    assert s.update(4.0, (0.06, 0.0, 0.2)) is None           # turned 0.2 rad
    # Headings wrap: -pi and pi are the same heading.
    s.restart(5.0, (0.0, 0.0, math.pi))
    assert s.update(6.0, (0.0, 0.0, -math.pi + 0.01)) == pytest.approx(1.0)
