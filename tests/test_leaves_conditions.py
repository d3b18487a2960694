"""Condition leaves on the perception record: SUCCESS when it holds, FAILURE otherwise."""

import pytest
from py_trees.common import Status

from leafkit import Board, perception, tick
from mazebt.bt.leaves.conditions import DoorCandidate, ExitSeen, JunctionIs, OpeningSeen, TooClose
from mazebt.vision.perception import JunctionKind


def test_junction_is_checks_kind_and_distance():
    b = Board()
    leaf = JunctionIs(kinds=["dead_end"], max_distance=1.0)
    b.put(perception=perception(JunctionKind.DEAD_END, distance=0.5))
    assert tick(leaf) == Status.SUCCESS
    b.put(perception=perception(JunctionKind.DEAD_END, distance=1.4))
    assert tick(leaf) == Status.FAILURE
    b.put(perception=perception(JunctionKind.JUNCTION, ["left"], distance=0.5))
    assert tick(leaf) == Status.FAILURE


def test_junction_is_rejects_unknown_kind():
    with pytest.raises(ValueError, match="kinds"):
        JunctionIs(kinds=["deadend"])


@pytest.mark.parametrize("want,openings,expected", [
    ("side", ["left"], Status.SUCCESS),
    ("side", ["front"], Status.FAILURE),
    ("left", ["left", "front"], Status.SUCCESS),
    ("right", ["left", "front"], Status.FAILURE),
    ("front", ["front", "right"], Status.SUCCESS),
])
def test_opening_seen(want, openings, expected):
    b = Board()
    b.put(perception=perception(JunctionKind.JUNCTION, openings, distance=0.4))
    assert tick(OpeningSeen(opening=want)) == expected


def test_opening_seen_ignores_far_junctions_and_plain_corridors():
    b = Board()
    b.put(perception=perception(JunctionKind.JUNCTION, ["left"], distance=1.5))
    assert tick(OpeningSeen(opening="side", max_distance=1.0)) == Status.FAILURE
    b.put(perception=perception(JunctionKind.CORRIDOR, ["front"]))
    assert tick(OpeningSeen(opening="front")) == Status.FAILURE


def test_door_exit_and_too_close():
    b = Board()
    b.put(perception=perception(JunctionKind.DEAD_END, door=True, min_range=0.2))
    assert tick(DoorCandidate()) == Status.SUCCESS
    assert tick(ExitSeen()) == Status.FAILURE
    assert tick(TooClose(distance=0.25)) == Status.SUCCESS
    b.put(perception=perception(JunctionKind.EXIT, min_range=3.0))
    assert tick(DoorCandidate()) == Status.FAILURE
    assert tick(ExitSeen()) == Status.SUCCESS
    assert tick(TooClose(distance=0.25)) == Status.FAILURE


def test_no_perception_yet_is_failure():
    b = Board()
    b.put(perception=None)
    for leaf in (ExitSeen(), DoorCandidate(), OpeningSeen(), JunctionIs(kinds=["corridor"])):
        assert tick(leaf) == Status.FAILURE


def test_way_out_seen_within_its_distance_band():
    import dataclasses

    from mazebt.bt.leaves.conditions import WayOutSeen
    from mazebt.vision.perception import WayOut

    b = Board()
    leaf = WayOutSeen(max_distance=4.0, min_distance=0.7)
    for dist, expected in ((2.0, Status.SUCCESS), (0.3, Status.FAILURE), (5.0, Status.FAILURE)):
        b.put(perception=dataclasses.replace(perception(), way_out=WayOut(0.1, dist, 1.0)))
        assert tick(leaf) == expected
    b.put(perception=perception())
    assert tick(leaf) == Status.FAILURE
