"""A way out seen: a framed gap of no returns, wide enough and straight ahead of clutter."""

import math

from test_vision_scenes import exact_scan

from mazebt.simulator.world import parse_world
from mazebt.vision import load_vision_config, perceive
from mazebt.vision.gaps import way_out
from mazebt.vision.points import beams_from_scan

# A closed room 4 x 2 m with a 1 m gap in its east wall (x = 4, y 0.5 .. 1.5).
ROOM = {
    "robot": {"start": [1.0, 1.0, 0.0]},
    "walls": [[[0, 0], [4, 0]], [[4, 0], [4, 0.5]], [[4, 1.5], [4, 2]], [[4, 2], [0, 2]],
              [[0, 2], [0, 0]]],
    "exit": [[4.2, 0.5], [5, 0.5], [5, 1.5], [4.2, 1.5]],
}


def _way_out(world, pose):
    cfg = load_vision_config()
    return way_out(beams_from_scan(exact_scan(world, pose), cfg.scan), cfg.way_out)


def test_a_gap_in_the_outer_wall_is_a_way_out_at_its_mouth():
    w = _way_out(parse_world(ROOM), (1.0, 1.0, 0.0))
    assert w is not None
    assert abs(w.bearing_rad) < 0.02 and abs(w.distance_m - 3.0) < 0.02
    assert 0.9 < w.width_m <= 1.0  # framed by the last beams that still hit the wall


def test_the_bearing_is_in_the_robot_frame():
    w = _way_out(parse_world(ROOM), (1.0, 1.0, 0.5))
    assert w is not None and abs(w.bearing_rad + 0.5) < 0.03


def test_a_closed_room_has_no_way_out():
    closed = dict(ROOM, walls=ROOM["walls"] + [[[4, 0.5], [4, 1.5]]])
    assert _way_out(parse_world(closed), (1.0, 1.0, 0.0)) is None


def test_a_gap_too_narrow_for_the_robot_is_none():
    narrow = dict(ROOM, walls=[[[0, 0], [4, 0]], [[4, 0], [4, 0.8]], [[4, 1.2], [4, 2]],
                               [[4, 2], [0, 2]], [[0, 2], [0, 0]]])
    assert _way_out(parse_world(narrow), (1.0, 1.0, 0.0)) is None


def test_a_gap_seen_past_a_wall_in_the_way_is_none():
    blocked = dict(ROOM, walls=ROOM["walls"] + [[[2.5, 0.7], [2.5, 1.3]]])
    # The pillar hides the middle of the gap but lets beams pass beside it.
    assert _way_out(parse_world(blocked), (1.0, 1.0, 0.0)) is None


def test_the_way_to_the_mouth_must_be_clear_of_returns():
    """A return inside the robot-wide band toward the mouth blocks it; one beside it does not."""
    import numpy as np

    from mazebt.vision.gaps import _clear

    class Pts:
        def __init__(self, pts):
            self.x, self.y = np.array(pts, dtype=float).T

    assert not _clear(Pts([[1.5, 0.1]]), 1.0, 0.0, 3.0, 0.25)
    assert _clear(Pts([[1.5, 0.4]]), 1.0, 0.0, 3.0, 0.25)
    assert _clear(Pts([[3.5, 0.0]]), 1.0, 0.0, 3.0, 0.25)   # beyond the mouth
    assert _clear(Pts([[-1.0, 0.0]]), 1.0, 0.0, 3.0, 0.25)  # behind the robot


def test_perceive_reports_it_and_json_carries_it():
    p = perceive(exact_scan(parse_world(ROOM), (1.0, 1.0, 0.0)))
    assert p.way_out is not None
    j = p.to_json()["way_out"]
    assert set(j) == {"bearing_rad", "distance_m", "width_m"} and math.isfinite(j["width_m"])
