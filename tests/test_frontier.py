"""Frontier solver on hand-painted occupancy grids (no simulator)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from gridkit import FREE_L, OCC_L, corridor_x, grid, paint
from mazebt.errors import UserError
from mazebt.solving.frontier import DoorSite, Target, load_frontier_config, plan


def _closed_corridor():
    """A corridor from x=-1 to x=2, closed at both ends (no frontier)."""
    g = grid()
    corridor_x(g, -1.0, 2.0, 0.0, 1.0)
    paint(g, -1.05, -0.55, -1.0, 0.55, OCC_L)
    paint(g, 2.0, -0.55, 2.05, 0.55, OCC_L)
    return g


def test_drives_to_the_open_end_of_a_corridor():
    g = grid()
    corridor_x(g, -1.0, 2.0, 0.0, 1.0)
    paint(g, -1.05, -0.55, -1.0, 0.55, OCC_L)      # closed behind, unknown beyond x = 2
    p = plan(g, (0.0, 0.0), 0.0)
    assert p.target.kind == "frontier"
    assert p.target.xy[0] == pytest.approx(2.0, abs=0.1)
    assert p.path[0] == pytest.approx((0.0, 0.0), abs=0.1)
    assert p.path[-1][0] == pytest.approx(2.0, abs=0.1)
    assert np.all(np.abs(p.path[:, 1]) < 0.3)       # kept away from the walls
    assert p.length_m == pytest.approx(2.0, abs=0.3)


def test_prefers_the_frontier_ahead_over_an_equal_one_behind():
    g = grid()
    corridor_x(g, -2.0, 2.0, 0.0, 1.0)             # unknown at both ends, 2 m each way
    ahead = plan(g, (0.0, 0.0), 0.0)
    behind = plan(g, (0.0, 0.0), math.pi)
    assert ahead.target.xy[0] > 1.5 and behind.target.xy[0] < -1.5


def test_the_previous_goal_is_kept_against_a_slightly_cheaper_one():
    g = grid()
    corridor_x(g, -2.0, 2.3, 0.0, 1.0)
    cfg = dataclasses.replace(load_frontier_config(), heading_cost_m=0.0)
    free_choice = plan(g, (0.0, 0.0), 0.0, config=cfg)
    assert free_choice.target.xy[0] < 0                # west end is 0.3 m nearer
    kept = plan(g, (0.0, 0.0), 0.0, config=cfg,
                previous=dataclasses.replace(free_choice.target, xy=(2.3, 0.0)))
    assert kept.target.xy[0] > 2.0


def test_the_previous_goal_is_kept_when_its_cheapest_cell_has_moved_along_the_frontier():
    # An open area's edge: the frontier runs across x = 2.3 from y = -1 to 1. The last goal lay
    # off its upper part (seen since); the cheapest cell is now in the middle, 0.7 m away, but
    # it is the same group.
    g = grid()
    paint(g, -2.0, -1.0, 2.3, 1.0, FREE_L)
    paint(g, -2.0, 1.0, 2.3, 1.05, OCC_L)            # walls along both long sides: the east
    paint(g, -2.0, -1.05, 2.3, -1.0, OCC_L)          # and west edges are separate groups
    cfg = dataclasses.replace(load_frontier_config(), heading_cost_m=0.0, keep_goal_m=1.0)
    last = plan(g, (0.0, 0.0), 0.0, config=cfg).target
    prev = dataclasses.replace(last, xy=(2.6, 0.6))
    near = dataclasses.replace(cfg, keep_goal_radius_m=1.0)
    # Kept: the east edge (2.3 m) beats the west one (2.0 m) only with the bonus.
    assert plan(g, (0.0, 0.0), 0.0, config=near, previous=prev).target.xy[0] > 2.0
    far = dataclasses.replace(cfg, keep_goal_radius_m=0.2)
    assert plan(g, (0.0, 0.0), 0.0, config=far, previous=prev).target.xy[0] < -1.5


def test_narrow_gaps_are_not_driven_through():
    g = grid()
    corridor_x(g, -1.0, 1.0, 0.0, 1.0)
    paint(g, -1.05, -0.55, -1.0, 0.55, OCC_L)
    paint(g, 1.0, -0.55, 1.05, 0.55, OCC_L)
    paint(g, 1.0, -0.1, 1.05, 0.1, FREE_L)          # a 0.2 m slit in the end wall
    corridor_x(g, 1.05, 3.0, 0.0, 1.0)              # and unknown beyond the corridor behind it
    paint(g, 1.0, -0.55, 1.05, -0.1, OCC_L)
    paint(g, 1.0, 0.1, 1.05, 0.55, OCC_L)
    assert plan(g, (0.0, 0.0), 0.0) is None


def test_no_frontier_and_no_door_is_none_and_a_door_is_then_the_target():
    g = _closed_corridor()
    assert plan(g, (0.0, 0.0), 0.0) is None
    door = DoorSite("n0", (1.6, 0.0), 0.0)
    p = plan(g, (0.0, 0.0), 0.0, doors=(door,))
    assert p.target.kind == "door" and p.target.door is door
    assert p.path[-1] == pytest.approx((1.6, 0.0))


def test_a_door_competes_at_its_extra_cost():
    g = grid()
    corridor_x(g, -3.0, 2.0, 0.0, 1.0)
    paint(g, 2.0, -0.55, 2.05, 0.55, OCC_L)         # frontier 3 m west, door 1.6 m east
    door = DoorSite("n0", (1.6, 0.0), 0.0)
    cfg = load_frontier_config()
    cheap = dataclasses.replace(cfg, door_cost_m=1.0)
    dear = dataclasses.replace(cfg, door_cost_m=10.0)
    assert plan(g, (0.0, 0.0), 0.0, doors=(door,), config=cheap).target.kind == "door"
    assert plan(g, (0.0, 0.0), 0.0, doors=(door,), config=dear).target.kind == "frontier"


def test_the_packaged_door_cost_tries_a_candidate_ahead_before_a_frontier_behind():
    # The robot 0.5 m from the start faces a door candidate 1.1 m ahead; the corridor's open end
    # is 3.5 m behind it. At 3 m a door came after that frontier.
    g = grid()
    corridor_x(g, -3.0, 2.0, 0.0, 1.0)
    paint(g, 2.0, -0.55, 2.05, 0.55, OCC_L)
    door = DoorSite("n0", (1.6, 0.0), 0.0)
    cfg = load_frontier_config()
    assert cfg.door_cost_m == pytest.approx(1.0)
    assert plan(g, (0.5, 0.0), 0.0, doors=(door,), config=cfg).target.kind == "door"
    old = dataclasses.replace(cfg, door_cost_m=3.0)
    assert plan(g, (0.5, 0.0), 0.0, doors=(door,), config=old).target.kind == "frontier"


def test_small_holes_are_not_frontiers():
    g = _closed_corridor()
    paint(g, 0.5, -0.05, 0.65, 0.1, 0.0)              # a 3 x 3 hole of unknown cells mid-corridor
    p = plan(g, (0.0, 0.0), 0.0, doors=(DoorSite("n0", (1.6, 0.0), 0.0),))
    assert p.target.kind == "door"                    # no frontier left; and the hole is crossed
    assert np.all(np.abs(p.path[:, 1]) < 0.2)


def test_start_next_to_a_wall_searches_the_nearest_free_cell():
    g = grid()
    corridor_x(g, -1.0, 2.0, 0.0, 1.0)
    paint(g, -1.05, -0.55, -1.0, 0.55, OCC_L)
    p = plan(g, (0.0, 0.45), 0.0)                  # 5 cm from the wall: not traversable itself
    assert p is not None and p.target.xy[0] > 1.5
    assert plan(g, (0.0, 3.0), 0.0) is None        # nowhere near known free space


def test_bad_config_is_a_user_error(tmp_path: Path):
    src = Path(__file__).parents[1] / "src/mazebt/solving/frontier.yaml"
    bad = tmp_path / "f.yaml"
    bad.write_text(src.read_text().replace("clearance_pref_m: 0.40", "clearance_pref_m: 0.1"))
    with pytest.raises(UserError, match="clearance_pref_m"):
        load_frontier_config(bad)
    bad.write_text(src.read_text().replace("outline_side_seen: 0.5",
                                           "outline_side_seen: 50"))
    with pytest.raises(UserError, match="outline_side_seen.*fraction"):
        load_frontier_config(bad)


def test_block_classes_and_clearance_match_a_plain_reduction():
    # The planner reduces 2 x 2 blocks with strided min/max, which relies on the class order;
    # compare with the obvious per-block rule on a random grid.
    from mazebt.solving.frontier import _planning_cells
    from mazebt.world_model.occupancy import FREE, OCCUPIED, UNKNOWN
    from scipy import ndimage

    assert UNKNOWN < FREE < OCCUPIED
    g = grid(3.0)
    paint(g, -1.0, -1.0, 1.0, 1.0, FREE_L)
    rng = np.random.default_rng(3)
    iy0, iy1, ix0, ix1 = g.bounds
    g.log_odds[iy0:iy1, ix0:ix1] = rng.choice([0.0, FREE_L, OCC_L], size=(iy1 - iy0, ix1 - ix0),
                                              p=[0.3, 0.6, 0.1])
    cfg = dataclasses.replace(load_frontier_config(), max_hole_cells=0)
    win = g.window(margin=4)
    cls, clearance, _ = _planning_cells(g, win, cfg)
    fine = g.classes(win)
    clear = ndimage.distance_transform_edt(fine != OCCUPIED) * g.cell_m
    for r in range(cls.shape[0]):
        for c in range(cls.shape[1]):
            block = fine[2 * r:2 * r + 2, 2 * c:2 * c + 2]
            want = OCCUPIED if (block == OCCUPIED).any() else \
                FREE if (block == FREE).all() else UNKNOWN
            assert cls[r, c] == want
            assert clearance[r, c] == clear[2 * r:2 * r + 2, 2 * c:2 * c + 2].min()


def test_a_door_onto_known_space_comes_after_one_onto_the_unknown():
    # Two dead ends east and west, the same way off; behind the west one the laser has seen.
    g = grid()
    corridor_x(g, -2.0, 2.0, 0.0, 0.6)
    paint(g, -2.05, -0.3, -2.0, 0.3, OCC_L)
    paint(g, 2.0, -0.3, 2.05, 0.3, OCC_L)
    paint(g, -3.2, -0.5, -2.05, 0.5, FREE_L)          # known free beyond the west end wall
    paint(g, -3.25, -0.55, -3.2, 0.55, OCC_L)
    west, east = DoorSite("w", (-1.6, 0.0), math.pi), DoorSite("e", (1.65, 0.0), 0.0)
    cfg = load_frontier_config()
    p = plan(g, (-0.1, 0.0), 0.0, doors=(west, east), config=cfg)
    assert p.target.kind == "door" and p.target.door is east
    # Without the known-space term the nearer (west) door would be first.
    flat = dataclasses.replace(cfg, door_known_cost_m=0.0)
    assert plan(g, (-0.1, 0.0), math.pi, doors=(west, east), config=flat).target.door is west


@pytest.mark.parametrize("seed", range(3))
def test_the_cost_graph_is_the_one_scipy_builds_from_its_edges(seed):
    """_dijkstra builds the CSR arrays itself; the plain sparse route gives the same costs."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    from mazebt.solving.frontier import _STEPS, _dijkstra

    rng = np.random.default_rng(seed)
    rows, cols, h = 23, 31, 0.05
    trav = rng.random((rows, cols)) < 0.7
    factor = 1.0 + rng.random((rows, cols))
    source = int(np.flatnonzero(trav.ravel())[0])
    dist, pred = _dijkstra(trav, factor, source, h)
    ids = np.arange(rows * cols).reshape(rows, cols)
    a, b, w = [], [], []
    for y in range(rows):
        for x in range(cols):
            for dy, dx, length in _STEPS:
                if trav[y, x] and 0 <= y + dy < rows and 0 <= x + dx < cols and \
                        trav[y + dy, x + dx]:
                    a.append(ids[y, x])
                    b.append(ids[y + dy, x + dx])
                    w.append(length * h * 0.5 * (factor[y, x] + factor[y + dy, x + dx]))
    m = coo_matrix((w, (a, b)), shape=(rows * cols,) * 2).tocsr()
    ref, _ = dijkstra(m, directed=False, indices=source, return_predecessors=True)
    assert np.allclose(dist, ref, rtol=0, atol=1e-12, equal_nan=True)
    assert np.isinf(dist).sum() == np.isinf(ref).sum()


def test_the_door_already_aimed_at_is_kept_against_a_slightly_cheaper_frontier():
    g = grid()
    corridor_x(g, -2.0, 2.0, 0.0, 1.0)
    paint(g, 2.0, -0.55, 2.05, 0.55, OCC_L)           # closed east: a door candidate there
    cfg = dataclasses.replace(load_frontier_config(), heading_cost_m=0.0, door_cost_m=0.6,
                              keep_goal_m=1.0)
    door = DoorSite("n0", (1.6, 0.0), 0.0)
    free_choice = plan(g, (0.0, 0.0), 0.0, (door,), config=cfg)
    assert free_choice.target.kind == "frontier"      # 2.0 m west against 1.6 + 0.6 m east
    kept = plan(g, (0.0, 0.0), 0.0, (door,), config=cfg,
                previous=Target("door", door.xy, 2.0, door=door))
    assert kept.target.kind == "door"


def test_once_a_door_opened_what_lies_beyond_it_comes_first():
    # A corridor open at both ends; a door opened across it at x = 1 (stand point 0.6 m, facing
    # east). The robot, west of it and facing west, would take the nearer west end; the east
    # end lies beyond the door.
    g = grid()
    corridor_x(g, -2.0, 3.0, 0.0, 1.0)
    door = DoorSite("n0", (0.6, 0.0), 0.0)
    assert plan(g, (-0.5, 0.0), math.pi).target.xy[0] < -1.5
    p = plan(g, (-0.5, 0.0), math.pi, opened=(door,))
    assert p.target.xy[0] > 2.5
    off = dataclasses.replace(load_frontier_config(), near_side_cost_m=0.0)
    assert plan(g, (-0.5, 0.0), math.pi, config=off, opened=(door,)).target.xy[0] < -1.5


def test_a_door_bypassed_round_its_side_gives_no_preference():
    # The same in an open area 3 m wide: the cut across the door's line (at most 0.8 m to
    # either side) does not separate the two sides, so the nearer west end is taken.
    g = grid()
    corridor_x(g, -2.0, 3.0, 0.0, 3.0)
    door = DoorSite("n0", (0.6, 0.0), 0.0)
    assert plan(g, (-0.5, 0.0), math.pi, opened=(door,)).target.xy[0] < -1.5


def test_a_frontier_beyond_every_wall_seen_comes_first():
    # A corridor whose walls end at x = 3; beyond them free space the laser saw out through the
    # exit (x 3..4.2). The robot near the west end faces it.
    g = grid()
    corridor_x(g, -2.0, 3.0, 0.0, 1.0)
    paint(g, 3.0, -0.5, 4.2, 0.5, FREE_L)
    assert plan(g, (-1.0, 0.0), math.pi).target.xy[0] > 3.0
    off = dataclasses.replace(load_frontier_config(), outside_bonus_m=0.0)
    assert plan(g, (-1.0, 0.0), math.pi, config=off).target.xy[0] < -1.5


def test_a_frontier_farther_from_the_start_is_preferred_by_the_outward_bias():
    # The start is the grid's centre (0, 0); the robot at x = 0.5 faces across the corridor.
    g = grid()
    corridor_x(g, -1.5, 3.0, 0.0, 1.0)
    cfg = load_frontier_config()
    assert cfg.outward_bias == pytest.approx(0.5)
    assert plan(g, (0.5, 0.0), math.pi / 2, config=cfg).target.xy[0] > 2.5   # 2.5 - 1.5 m
    off = dataclasses.replace(cfg, outward_bias=0.0)
    assert plan(g, (0.5, 0.0), math.pi / 2, config=off).target.xy[0] < -1.0  # 2.0 m


def test_the_way_to_a_frontier_seen_out_through_the_exit_goes_on_beyond_the_outline():
    # A corridor along x whose walls end at x = 3 (the outline); free space the laser saw out
    # through the exit just beyond it (to x = 3.45). The path ends 0.55 m beyond the outline.
    g = grid()
    corridor_x(g, -2.0, 3.0, 0.0, 1.0)
    paint(g, 3.0, -0.5, 3.45, 0.5, FREE_L)
    p = plan(g, (2.0, 0.0), 0.0)
    assert p.target.outside
    assert p.path[-1][0] == pytest.approx(3.0 + 0.55, abs=0.1)
    assert abs(p.path[-1][1] - p.target.xy[1]) < 1e-9       # straight out from the frontier
    assert len(p.clearance) == len(p.path)
    off = dataclasses.replace(load_frontier_config(), outside_out_m=0.0)
    assert plan(g, (2.0, 0.0), 0.0, config=off).path[-1][0] < 3.5



def _corridor_and_walled_room(hole_m: float = 0.0, seen_through: bool = False,
                              far_wall: bool = True):
    """A corridor x -2..2 closed at both ends; west of it a room x -3.5..-2 walled on every
    side whose inside is unknown. Its east wall, the corridor's end wall, has a hole ``hole_m``
    wide; with ``seen_through``, the laser saw free ground inside the room through a gap;
    without ``far_wall`` its west wall, a side of the outline, was not seen."""
    g = grid()
    corridor_x(g, -2.0, 2.0, 0.0, 0.6)
    paint(g, 2.0, -0.3, 2.05, 0.3, OCC_L)
    paint(g, -3.55, 0.8, -2.0, 0.85, OCC_L)
    paint(g, -3.55, -0.85, -2.0, -0.8, OCC_L)
    if far_wall:
        paint(g, -3.55, -0.85, -3.5, 0.85, OCC_L)
    paint(g, -2.05, -0.85, -2.0, 0.85, OCC_L)
    if hole_m > 0:
        paint(g, -2.05, -hole_m / 2, -2.0, hole_m / 2, FREE_L)
    if seen_through:
        paint(g, -3.3, 0.2, -2.6, 0.6, FREE_L)
    return g, DoorSite("w", (-1.6, 0.0), math.pi), DoorSite("e", (1.65, 0.0), 0.0)


def test_a_door_onto_walled_in_unknown_comes_before_a_nearer_one():
    # Every place of a maze is reachable: unknown space walled in on every side lies behind a
    # door. The west candidate leads into it; the east one is 1.15 m nearer.
    g, west, east = _corridor_and_walled_room()
    cfg = load_frontier_config()
    assert cfg.door_enclosed_bonus_m > 1.2
    assert plan(g, (0.6, 0.0), 0.0, doors=(west, east), config=cfg).target.door is west
    off = dataclasses.replace(cfg, door_enclosed_bonus_m=0.0)
    assert plan(g, (0.6, 0.0), 0.0, doors=(west, east), config=off).target.door is east
    # Smaller than the least area that counts: no preference.
    small = dataclasses.replace(cfg, door_enclosed_min_m2=3.0)
    assert plan(g, (0.6, 0.0), 0.0, doors=(west, east), config=small).target.door is east


def test_free_ground_seen_through_a_gap_leaves_the_room_walled_in():
    # Seen past a door panel's edge: free cells inside, but none the robot's free space reaches.
    g, west, east = _corridor_and_walled_room(seen_through=True)
    assert plan(g, (0.6, 0.0), 0.0, doors=(west, east)).target.door is west


@pytest.mark.parametrize("hole_m, enclosed", [(0.1, True), (0.5, False)])
def test_a_hole_in_the_wall_opens_the_room_only_when_wider_than_a_grazing_gap(hole_m, enclosed):
    # A beam grazing a wall leaves holes a cell or two wide in it; a wider hole onto the
    # robot's free space is a frontier into the room, not a door.
    g, west, east = _corridor_and_walled_room(hole_m)
    cfg = load_frontier_config()
    assert cfg.door_enclosed_gap_m == pytest.approx(0.2)
    target = plan(g, (0.6, 0.0), 0.0, doors=(west, east), config=cfg).target
    assert (target.door is west) == enclosed


def test_unknown_reaching_a_side_of_the_outline_not_seen_as_wall_is_not_walled_in():
    # The room's west wall, a side of the box of the walls seen, unseen: the unknown may go on
    # beyond it (the outer wall not seen yet), so it is not known to lie behind a door.
    g, west, east = _corridor_and_walled_room(far_wall=False)
    cfg = load_frontier_config()
    assert cfg.outline_side_seen == pytest.approx(0.5)
    assert plan(g, (0.6, 0.0), 0.0, doors=(west, east), config=cfg).target.door is east
    trusting = dataclasses.replace(cfg, outline_side_seen=0.0)
    assert plan(g, (0.6, 0.0), 0.0, doors=(west, east), config=trusting).target.door is west


def test_a_door_candidate_on_the_outer_wall_comes_after_one_inside():
    # A closed corridor x -3..3 whose south wall, 6 m long, is a side of the outline: a
    # candidate facing it has the outer wall for its end wall, and behind it the outside.
    g = grid()
    corridor_x(g, -3.0, 3.0, 0.0, 0.6)
    paint(g, -3.05, -0.3, -3.0, 0.3, OCC_L)
    paint(g, 3.0, -0.3, 3.05, 0.3, OCC_L)
    outer = DoorSite("s", (-0.5, 0.0), -math.pi / 2)
    inner = DoorSite("e", (2.6, 0.0), 0.0)   # the east end: a side of the outline, 0.7 m long
    cfg = load_frontier_config()
    assert cfg.door_outside_cost_m == pytest.approx(5.0)
    assert plan(g, (-0.5, 0.0), 0.0, doors=(outer, inner), config=cfg).target.door is inner
    off = dataclasses.replace(cfg, door_outside_cost_m=0.0)
    assert plan(g, (-0.5, 0.0), 0.0, doors=(outer, inner), config=off).target.door is outer


def test_a_short_side_of_the_outline_is_not_taken_for_the_outer_wall():
    # A closed corridor 1.5 m long: its south wall is a side of what was seen, too short to
    # tell the outer wall from any corridor's wall.
    g = grid()
    corridor_x(g, -0.75, 0.75, 0.0, 0.6)
    paint(g, -0.8, -0.3, -0.75, 0.3, OCC_L)
    paint(g, 0.75, -0.3, 0.8, 0.3, OCC_L)
    door = DoorSite("s", (0.0, 0.0), -math.pi / 2)
    cfg = load_frontier_config()
    assert cfg.door_outside_wall_m == pytest.approx(2.0)
    plain = plan(g, (0.3, 0.0), 0.0, doors=(door,), config=cfg).target
    shorter = dataclasses.replace(cfg, door_outside_wall_m=1.0)
    outside = plan(g, (0.3, 0.0), 0.0, doors=(door,), config=shorter).target
    assert outside.cost_m - plain.cost_m == pytest.approx(cfg.door_outside_cost_m)


def test_inner_walls_in_line_with_a_gap_between_are_not_the_outer_wall():
    # The corridor's south wall, a side of the outline, broken by a 0.6 m opening at x -1.6..-1:
    # west of it 1.45 m of wall, east of it 4 m. Only a candidate on the long stretch is taken
    # to face the outer wall.
    g = grid()
    corridor_x(g, -3.0, 3.0, 0.0, 0.6)
    paint(g, -3.05, -0.3, -3.0, 0.3, OCC_L)
    paint(g, 3.0, -0.3, 3.05, 0.3, OCC_L)
    paint(g, -1.6, -0.35, -1.0, -0.3, FREE_L)
    cfg = load_frontier_config()
    off = dataclasses.replace(cfg, door_outside_cost_m=0.0)
    gap = tuple((x, -0.2) for x in np.arange(-1.7, -0.85, 0.1))     # its frontier: not a target
    for x, outer in ((-2.3, False), (1.0, True)):
        door = DoorSite("s", (x, 0.0), -math.pi / 2)
        on, flat = (plan(g, (0.0, 0.0), 0.0, doors=(door,), config=c, avoid=gap).target
                    for c in (cfg, off))
        assert on.door is door and flat.door is door
        assert on.cost_m - flat.cost_m == pytest.approx(cfg.door_outside_cost_m if outer else 0.0)


def _corridor_with_a_notch(depth: float, width: float = 0.5, closed: bool = True):
    """A corridor x -2..2, 1 m wide, closed at its west end and open east; in its north wall at
    x -1.45 a notch ``width`` wide and ``depth`` deep whose inside the laser has not seen,
    walled round (its back wall too when ``closed``)."""
    g = grid()
    corridor_x(g, -2.0, 2.0, 0.0, 1.0)
    paint(g, -2.05, -0.5, -2.0, 0.5, OCC_L)
    x0, x1 = -1.45 - width / 2, -1.45 + width / 2
    paint(g, x0, 0.5, x1, 0.55 + depth, 0.0)                   # unknown
    paint(g, x0 - 0.05, 0.5, x0, 0.55 + depth, OCC_L)
    paint(g, x1, 0.5, x1 + 0.05, 0.55 + depth, OCC_L)
    if closed:
        paint(g, x0 - 0.05, 0.55 + depth, x1 + 0.05, 0.6 + depth, OCC_L)
    return g


def test_a_frontier_onto_unknown_walled_in_inside_the_outline_comes_after_one_that_leads_on():
    # The robot beside an unseen notch walled round; the corridor's open end 3.2 m east, its
    # unknown beyond the outline.
    g = _corridor_with_a_notch(0.4)
    cfg = load_frontier_config()
    assert cfg.inner_unknown_cost_m > 0
    assert plan(g, (-1.2, 0.0), 0.0, config=cfg).target.xy[0] > 1.5
    off = dataclasses.replace(cfg, inner_unknown_cost_m=0.0)
    assert plan(g, (-1.2, 0.0), 0.0, config=off).target.xy[0] < -1.0


def test_a_notch_open_at_its_back_keeps_its_frontier_plain():
    # Without its back wall the notch's unknown reaches the outline's edge: it may go on.
    g = _corridor_with_a_notch(0.4, closed=False)
    assert plan(g, (-1.2, 0.0), 0.0).target.xy[0] < -1.0
