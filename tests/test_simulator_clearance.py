"""The simulator computes the footprint's clearance only when it can matter (a lower bound from
the last exact value decides the rest); what it reports must be what an exact computation at
every physics step gives."""

from __future__ import annotations

import math

import pytest

from mazebt.robot.messages import BaseReference
from mazebt.simulator.geometry import rectangle_clearance
from mazebt.simulator.simulator import CLEARANCE_HORIZON
from simworld import box, sim, world


def _exact(s) -> float:
    fp = s.robot.footprint
    return rectangle_clearance(s.segments(), s.pose, fp.length / 2, fp.width / 2,
                               CLEARANCE_HORIZON)


def _drive_and_check(s, refs, steps_each: int) -> float:
    """Step through the references; check clearance and the running minimum at every step.
    Returns the minimum of the exact clearances seen."""
    low = _exact(s)
    for ref in refs:
        s.command(ref)
        for _ in range(steps_each):
            if s.step() is not None:
                break
            c = _exact(s)
            low = min(low, c)
            assert s.clearance == c
            assert s.min_clearance == low
    return low


def test_min_clearance_is_the_minimum_of_the_exact_clearance_at_every_step():
    walls = box(1.0) + [[[0.3, -0.4], [0.3, 0.4]]]   # a room with a wall piece inside
    s = sim(world(walls, start=(-0.4, 0.0, 0.0)))
    refs = [BaseReference(0.3, 0.0, 0.0), BaseReference(0.0, 0.3, 1.0),
            BaseReference(-0.3, -0.2, -1.2), BaseReference(0.2, 0.0, 0.5)]
    low = _drive_and_check(s, refs, 25)
    assert low < 0.3   # it came near the walls
    assert s.outcome is None


def test_a_collision_is_found_on_the_step_it_happens():
    s = sim(world([[[1.0, -1.0], [1.0, 1.0]]], start=(0.0, 0.0, 0.0)))
    s.command(BaseReference(0.5, 0.0, 0.3))
    for _ in range(300):
        if s.step() is not None:
            break
        assert _exact(s) > 0.0   # not yet touching
    assert s.outcome == "collision" and s.collisions == 1
    assert _exact(s) <= 0.0


def test_turning_on_the_spot_near_a_wall_is_not_missed():
    # The rear wall sets the minimum (0.05 m) at the start; driving away from it, the side wall
    # stays 0.07 m off, until the turn swings a corner (0.224 m from the centre) nearer than that.
    walls = [[[-0.15, -1.0], [-0.15, 0.2]], [[-0.14, 0.27], [3.0, 0.27]]]
    s = sim(world(walls, start=(0.0, 0.0, 0.0)))
    assert s.min_clearance == pytest.approx(0.05)
    low = _drive_and_check(s, [BaseReference(0.3, 0.0, 0.0), BaseReference(0.0, 0.0, 1.0)], 40)
    assert low < 0.049 and s.min_clearance == low


def test_a_wall_added_by_an_event_counts_at_once():
    # The rear wall sets the minimum (0.05 m); then, far from it, a wall appears just ahead: the
    # lower bound from before the event must not hide the new minimum.
    ev = [{"at": 1.0, "add_walls": [{"id": "w", "segment": [[0.52, -1.0], [0.52, 1.0]]}]}]
    s = sim(world([[[-0.15, -1.0], [-0.15, 1.0]]], start=(0.0, 0.0, 0.0), events=ev))
    assert s.min_clearance == pytest.approx(0.05)
    s.command(BaseReference(0.5, 0.0, 0.0))
    while s.time < 1.0 - 1e-9:
        s.step()
    want = 0.52 - (s.pose[0] + 0.1)
    assert 0.0 < want < 0.05
    assert s.clearance == pytest.approx(want, abs=1e-9)
    assert s.min_clearance == pytest.approx(want, abs=1e-9)


def test_the_few_segments_path_gives_what_the_array_path_gives():
    import numpy as np

    import mazebt.simulator.geometry as geo

    rng = np.random.default_rng(11)
    for _ in range(400):
        n = int(rng.integers(1, 40))
        start = rng.uniform(-1.0, 1.0, (n, 2))
        segs = np.column_stack([start, start + rng.normal(0, 0.3, (n, 2))])   # some cross it
        pose = (float(rng.normal(0, 0.2)), float(rng.normal(0, 0.2)), float(rng.uniform(-4, 4)))
        few = geo.rectangle_clearance(segs, pose, 0.1, 0.2, 1.0)
        saved = geo._FEW_SEGMENTS
        geo._FEW_SEGMENTS = -1                       # the array path for every count
        try:
            arrays = geo.rectangle_clearance(segs, pose, 0.1, 0.2, 1.0)
        finally:
            geo._FEW_SEGMENTS = saved
        assert few == pytest.approx(arrays, abs=1e-12)
