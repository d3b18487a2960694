"""Junction analysis on simulated scans: every kind, the offset junction, doors, open space."""

import math

import pytest
from test_vision_scenes import (
    bar_end_world, junction_truth, junction_world, open_end_world, pillar_t_world, room_world,
    sim_scan)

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


# ---- FRONT only where the way ahead runs on past the decision point -------------------------

def _maze_2015():
    from mazebt.simulator import load_world, resolve_world

    return load_world(resolve_world("maze_2015"))


@pytest.mark.parametrize("x", [3.86, 3.6, 3.4])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_2015_maze_pillar_t_has_no_front(x, seed):
    """Coming west out of the door's dead end into the column x 3..4: the pillar's east face
    (x = 3) is the crossing's far wall, the ways on are left (south) and right (north). The
    lanes beside the pillar used to pass for a way ahead and the robot drove into the pillar."""
    p, _, _ = _perceive(_maze_2015(), (x, 2.51, math.pi), sigma=0.01, dropout=0.0, seed=seed)
    assert p.junction.kind is JunctionKind.JUNCTION
    assert _openings(p) == {"left", "right"}
    assert p.junction.distance_m == 0.0


@pytest.mark.parametrize("x,deg", [(2.2, 0), (2.5, 6), (2.9, -8), (1.6, 4)])
@pytest.mark.parametrize("w", [0.75, 1.0])
def test_a_pillar_beyond_a_t_is_no_way_ahead(x, deg, w):
    """The same shape built in code: lanes beside a pillar ahead are no FRONT."""
    world = pillar_t_world(w=w, wb=1.0, lane=1.0, J=J)
    p, _, _ = _perceive(world, (x, 0.0, math.radians(deg)), seed=int(10 * x))
    assert p.junction.kind is JunctionKind.JUNCTION
    assert _openings(p) == {"left", "right"}


@pytest.mark.parametrize("extra", [0.0, 0.1, 0.2])
@pytest.mark.parametrize("x,y,deg,mirror", [(1.5, 0.0, 0, False), (2.3, -0.2, 7, False),
                                            (2.5, 0.2, -6, True), (1.9, 0.25, 10, False)])
def test_a_t_entered_along_its_bar_that_ends(extra, x, y, deg, mirror):
    """Along a T's bar with the stem to one side: where the bar ends at (or up to one box depth
    beyond) the stem's far wall, the only way on is the stem."""
    world = bar_end_world(w=1.0, ws=0.8, J=J, extra=extra, mirror=mirror)
    p, _, _ = _perceive(world, (x, y, math.radians(deg)), seed=3)
    assert p.junction.kind is JunctionKind.JUNCTION
    assert _openings(p) == {"right" if mirror else "left"}


def test_a_bar_that_runs_on_is_a_way_ahead():
    """Control for the test above: the same bar running on 0.8 m past the stem has a FRONT."""
    world = bar_end_world(w=1.0, ws=0.8, J=J, extra=0.8)
    p, _, _ = _perceive(world, (2.0, 0.0, 0.0), seed=3)
    assert _openings(p) == {"left", "front"}


@pytest.mark.parametrize("w,x,y,deg", [(1.5, 1.2, 0.5, -12), (1.5, 2.6, -0.5, 9),
                                       (1.0, 2.5, 0.25, 0), (0.5, 1.7, 0.0, 13),
                                       (1.25, 1.0, -0.35, -5)])
def test_a_crossing_keeps_its_front(w, x, y, deg):
    """Far off the corridor's centre and misaligned, a crossing's way ahead is still seen: the
    lane limit must not cost a real FRONT."""
    world = junction_world({"left", "right", "front"}, w=w, ws=1.0, J=J)
    p, _, _ = _perceive(world, (x, y, math.radians(deg)), seed=int(10 * x))
    assert p.junction.kind is JunctionKind.JUNCTION
    assert _openings(p) == {"left", "right", "front"}


@pytest.mark.parametrize("x,y,deg", [(7.0, 2.5, 0), (6.8, 2.0, -15), (7.5, 3.0, 10)])
def test_the_2015_open_space_is_never_a_dead_end(x, y, deg):
    """In the 2015 maze's open room, facing its free-standing wall (x = 8.25, y 1..4) from
    0.75-1.45 m: the room reads as a junction with both sides open (the wall blocks the way
    ahead and the free square open space needs) or as open space, never as a dead end."""
    p, _, _ = _perceive(_maze_2015(), (x, y, math.radians(deg)), seed=4)
    assert p.junction.kind in (JunctionKind.JUNCTION, JunctionKind.OPEN_SPACE)
    if p.junction.kind is JunctionKind.JUNCTION:
        assert _openings(p) == {"left", "right"}


@pytest.mark.parametrize("x,y,deg,side,dist", [(7.2, 3.6, 90, "right", 0.4),
                                                (6.9, 1.6, -90, "left", 0.6)])
@pytest.mark.parametrize("seed", [0, 2])
def test_the_2015_room_opens_beyond_the_middle_wall(x, y, deg, side, dist, seed):
    """Driving along the 2015 room's west half (1.75 m between its wall and the middle wall):
    the way on is around the middle wall's end, ahead, not the floor beside the robot. (A rule
    that dropped the far wall made the floor an opening at 0 m and the robot circled the room.)
    The room may also read as open space; its side opening still lies ahead."""
    p, _, an = _perceive(_maze_2015(), (x, y, math.radians(deg)), sigma=0.01, dropout=0.0,
                         seed=seed)
    runs = [r for r in an.runs if r.side.value == side]
    assert runs and all(abs(r.x_near - dist) < 0.1 for r in runs)
    assert p.junction.kind in (JunctionKind.JUNCTION, JunctionKind.OPEN_SPACE)
    assert side in _openings(p)
    if p.junction.kind is JunctionKind.JUNCTION:
        assert _openings(p) == {side}
        assert abs(p.junction.distance_m - dist) < 0.1
