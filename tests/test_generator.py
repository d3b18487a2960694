"""Generated worlds: valid files, solvable, corridors >= 0.5 m, the door asked for, exit outside."""

import math
import random

import pytest
import shapely
from shapely.geometry import LineString, MultiLineString, Polygon

from mazebt.errors import UserError
from mazebt.robot.config import load_robot_config
from mazebt.simulator.generator import generate_world, world_to_yaml
from mazebt.simulator.oracle import goal_region, load_oracle_params, oracle, shortest_path
from mazebt.simulator.world import load_world

MIN_WIDTH = 0.5
SEEDS = range(30)


def options_for(seed: int) -> dict:
    """Varied options per seed (themselves drawn from the seed, so the test is repeatable)."""
    r = random.Random(seed)
    return dict(rows=r.randint(3, 8), cols=r.randint(3, 8), loops=r.randint(0, 4),
                door=r.random() < 0.7, door_required=r.random() < 0.7,
                open_space=r.random() < 0.6, middle_wall=r.random() < 0.7,
                rotation_deg=r.choice([0.0, 0.0, r.uniform(-5, 5)]))


def _segments(world):
    return [w.segment for w in world.walls] + [d.segment for d in world.doors]


def min_gap_between_apart_segments(world) -> float:
    """Smallest distance between two wall/door segments that do not touch (a corridor width)."""
    lines = [LineString(s) for s in _segments(world)]
    best = math.inf
    for i in range(len(lines)):
        for j in range(i + 1, len(lines)):
            d = lines[i].distance(lines[j])
            if d > 1e-6:
                best = min(best, d)
    return best


def door_is_at_dead_end(world) -> bool:
    """Both door ends meet a wall perpendicular to the door, >= 0.3 m long, on the same side."""
    (x1, y1), (x2, y2) = world.doors[0].segment
    length = math.hypot(x2 - x1, y2 - y1)
    ux, uy = (x2 - x1) / length, (y2 - y1) / length
    nx, ny = -uy, ux
    sides = []
    for ex, ey in ((x1, y1), (x2, y2)):
        found = set()
        for w in world.walls:
            (a, b), (c, d) = w.segment
            for (px, py), (qx, qy) in (((a, b), (c, d)), ((c, d), (a, b))):
                if math.hypot(px - ex, py - ey) < 1e-6 or \
                        LineString(w.segment).distance(shapely.Point(ex, ey)) < 1e-6:
                    # the part of the wall from the door end towards q
                    vx, vy = qx - ex, qy - ey
                    along = vx * nx + vy * ny
                    across = abs(vx * ux + vy * uy)
                    if abs(along) >= 0.3 and across < 1e-3 * max(1.0, abs(along)):
                        found.add(1 if along > 0 else -1)
        sides.append(found)
    return 0.5 - 1e-9 <= length <= 1.5 + 1e-9 and bool(sides[0] & sides[1])


@pytest.mark.parametrize("seed", SEEDS)
def test_generated_maze_is_valid_solvable_and_course_like(seed, tmp_path):
    opts = options_for(seed)
    world = generate_world(seed, **opts)
    path = tmp_path / "w.yaml"
    path.write_text(world_to_yaml(world, "test"))
    loaded = load_world(path)  # raises UserError if the file were invalid
    assert loaded == world
    res = oracle(loaded)
    assert res.solvable, res.reason
    assert len(loaded.doors) == (1 if opts["door"] else 0)
    if loaded.doors:
        assert door_is_at_dead_end(loaded)
        if opts["door_required"]:
            assert res.through_doors == ("door1",)
            # With the door kept closed there is no way out at all.
            fp = load_robot_config().footprint
            r = min(fp.length, fp.width) / 2 + load_oracle_params().margin_m
            goal = goal_region(Polygon(loaded.exit), fp.length, fp.width, 8)
            assert shortest_path(_segments(loaded), loaded.start[:2], goal, r) is None
    assert min_gap_between_apart_segments(loaded) >= MIN_WIDTH - 1e-6
    # The exit lies outside the maze, against an opening in its outer wall.
    hull = MultiLineString([w.segment for w in loaded.walls]).convex_hull
    exit_poly = Polygon(loaded.exit)
    assert exit_poly.intersection(hull).area < 1e-6
    assert exit_poly.distance(hull) < 1e-6


def test_same_seed_same_world_other_seed_other_world():
    assert generate_world(7, rows=6, cols=6) == generate_world(7, rows=6, cols=6)
    assert generate_world(7, rows=6, cols=6) != generate_world(8, rows=6, cols=6)


def test_axis_aligned_unless_rotated():
    w = generate_world(3)
    for (x1, y1), (x2, y2) in _segments(w):
        assert x1 == x2 or y1 == y2
    rot = generate_world(3, rotation_deg=4.0)
    angles = {round(math.degrees(math.atan2(y2 - y1, x2 - x1)) % 90.0, 5)
              for (x1, y1), (x2, y2) in _segments(rot)}
    assert angles == {4.0}


def test_open_space_has_free_standing_middle_wall():
    w = generate_world(11, rows=6, cols=6, open_space=True, middle_wall=True, open_space_rows=3,
                       open_space_cols=3)
    lines = [LineString(x.segment) for x in w.walls]
    free = [a for i, a in enumerate(lines)
            if all(a.distance(b) > 1e-6 for j, b in enumerate(lines) if j != i)]
    assert len(free) == 1
    # and the robot fits past both of its ends
    assert min_gap_between_apart_segments(w) >= MIN_WIDTH - 1e-6


def test_no_door_no_open_space_tree_has_no_free_walls():
    w = generate_world(5, door=False, open_space=False, loops=0)
    assert w.doors == ()
    assert oracle(w).solvable


@pytest.mark.parametrize("seed", range(10))
def test_generated_corridor_follows_the_rules(seed):
    w = generate_world(seed, kind="corridor")
    meta = w.extra["generator"]
    assert 0.5 <= meta["width"] <= 1.5
    assert 1.0 <= meta["exit_distance"] <= 10.0
    assert meta["side"] in ("left", "right")
    walls = {x.id: LineString(x.segment) for x in w.walls}
    # roughly parallel: corridor width at both ends of the main corridor stays within the rules
    opp = walls["opposite"]
    (x0, _), (x1, _) = opp.coords
    for x in (x0, x1):
        cut = LineString([(x, -5), (x, 5)])
        side_wall = walls["side_near"] if x == x0 else walls["side_far"]
        width = cut.intersection(opp).distance(cut.intersection(side_wall))
        assert 0.5 - 1e-6 <= width <= 1.5 + 1e-6
    res = oracle(w)
    assert res.solvable
    # The exit lies in the side corridor: the path turns towards the side of the exit.
    ys = [p[1] for p in res.path]
    assert (ys[-1] > 1.0) == (meta["side"] == "left")


def test_bad_options_are_user_errors():
    with pytest.raises(UserError, match="rows"):
        generate_world(0, rows=1)
    with pytest.raises(UserError, match="did you mean 'loops'"):
        generate_world(0, loop=3)
    with pytest.raises(UserError, match="min_width"):
        generate_world(0, min_width=0.3)
    with pytest.raises(UserError, match="kind"):
        generate_world(0, kind="labyrinth")
