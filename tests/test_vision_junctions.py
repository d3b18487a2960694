"""Junction analysis on simulated scans: every kind, the offset junction, doors, open space."""

import math

import pytest
from test_vision_scenes import (
    junction_truth, junction_world, open_end_world, room_world, sim_scan)

from mazebt.vision import JunctionKind, Opening, perceive_detailed

J = 2.0
SHAPES = [{"left"}, {"right"}, {"left", "right"}, {"left", "front"}, {"right", "front"},
          {"left", "right", "front"}]


def _perceive(world, pose, sigma=0.02, dropout=0.02, seed=0):
    return perceive_detailed(sim_scan(world, pose, sigma, dropout, seed))


def _openings(p):
    return {o.value for o in p.junction.openings}


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: "+".join(sorted(s)))
@pytest.mark.parametrize("w,ws,x,y,deg", [(0.5, 0.5, 1.4, 0.0, 5), (1.0, 0.8, 2.4, 0.2, -10),
                                           (1.5, 1.2, 1.0, -0.4, 12), (0.8, 1.5, 2.7, 0.1, 0)])
def test_junction_kinds_and_openings(shape, w, ws, x, y, deg):
    world = junction_world(shape, w=w, ws=ws, J=J)
    p, _, _ = _perceive(world, (x, y, math.radians(deg)), seed=int(10 * x))
    truth = junction_truth(shape, J, x)
    assert p.junction.kind.value == truth.kind
    assert _openings(p) == set(truth.openings)
    assert abs(p.junction.distance_m - truth.distance) < 0.15
    assert not p.door_candidate


def test_corner_dimensions_of_a_left_turn():
    world = junction_world({"left"}, w=1.0, ws=0.8, J=J)
    p, _, _ = _perceive(world, (1.5, 0.0, 0.0), sigma=0.01, dropout=0.0)
    c = p.junction.corner(Opening.LEFT)
    assert c is not None
    assert abs(c.entry_near - 0.5) < 0.1 and abs(c.entry_far - 1.3) < 0.1
    assert abs(c.width - 0.8) < 0.15 and abs(c.lateral - 0.5) < 0.03
    assert p.junction.corner(Opening.RIGHT) is None


@pytest.mark.parametrize("jog,mirror", [(0.1, False), (0.2, False), (0.15, True)])
def test_parallel_wall_offset_junction(jog, mirror):
    """The corridor continues shifted sideways after the side arm: still side + front."""
    world = junction_world({"left", "front"}, w=0.8, ws=0.8, J=J, jog=jog, mirror=mirror)
    side = "right" if mirror else "left"
    for x in (1.3, 2.4):
        p, _, _ = _perceive(world, (x, 0.0, math.radians(4)), seed=7)
        assert p.junction.kind is JunctionKind.JUNCTION
        assert _openings(p) == {side, "front"}


def test_staggered_crossing_is_one_junction():
    world = junction_world({"left", "right", "front"}, w=1.0, ws=0.9, J=J, stagger=0.25)
    p, _, _ = _perceive(world, (1.4, 0.0, 0.0), seed=2)
    assert _openings(p) == {"left", "right", "front"}
    assert abs(p.junction.distance_m - 0.6) < 0.15


@pytest.mark.parametrize("w", [0.5, 1.0, 1.5])
def test_dead_end_is_a_door_candidate(w):
    world = junction_world(set(), w=w, ws=w, J=J)
    end = J + w
    p, _, an = _perceive(world, (end - 0.9, 0.0, math.radians(-6)), seed=5)
    assert p.junction.kind is JunctionKind.DEAD_END and not p.junction.openings
    assert p.door_candidate
    assert abs(an.end_width_m - w) < 0.12
    assert abs(p.junction.distance_m - 0.6) < 0.1


def test_straight_corridor():
    world = junction_world({"front"}, w=1.0)
    p, _, _ = _perceive(world, (0.0, 0.2, math.radians(-8)))
    assert p.junction.kind is JunctionKind.CORRIDOR and _openings(p) == {"front"}
    assert not p.door_candidate


def test_open_space_in_a_room():
    p, _, _ = _perceive(room_world(4.0), (1.5, 2.0, math.radians(10)))
    assert p.junction.kind is JunctionKind.OPEN_SPACE


def test_exit_beyond_an_open_corridor_end():
    p, _, _ = _perceive(open_end_world(1.0), (1.5, 0.0, math.radians(5)))
    assert p.junction.kind is JunctionKind.EXIT


def test_not_an_exit_inside_a_corridor():
    p, _, _ = _perceive(open_end_world(1.0), (-1.0, 0.0, 0.0))
    assert p.junction.kind is not JunctionKind.EXIT


@pytest.mark.parametrize("x", [1.0, 1.6, 2.1, 2.6])
@pytest.mark.parametrize("step,mirror", [(0.25, False), (0.35, True), (0.4, False)])
def test_a_wall_stepping_out_is_no_way_out(x, step, mirror):
    """The 2015 maze's parallel wall offset: the corridor widens; the seed's robot saw a side
    path there. Before, at and after the step the corridor must read as a corridor."""
    from test_vision_scenes import step_world

    world = step_world(w=1.0, step=step, J=J, mirror=mirror)
    p, _, _ = _perceive(world, (x, 0.0, math.radians(-5 if mirror else 5)), sigma=0.03, seed=9)
    assert p.junction.kind is JunctionKind.CORRIDOR and _openings(p) == {"front"}


def test_the_2015_maze_offset_and_its_left_turn():
    """In the shipped 2015 maze the bottom corridor's south wall steps out at x = 2.5."""
    from mazebt.simulator import load_world, resolve_world

    world = load_world(resolve_world("maze_2015"))
    p, _, _ = _perceive(world, (1.8, 0.5, 0.05), seed=3)
    assert p.junction.kind is JunctionKind.CORRIDOR
    p, _, _ = _perceive(world, (3.2, 0.5, 0.05), seed=3)
    assert p.junction.kind is JunctionKind.JUNCTION and _openings(p) == {"left"}
    assert abs(p.junction.distance_m - 0.8) < 0.15
    assert abs(p.centre_error_m + 0.175) < 0.02
