"""The known-map oracle against analytic answers, doors, events and impossible worlds."""

import math
from dataclasses import replace

import pytest
from shapely.geometry import LineString

from mazebt.robot.config import Footprint, load_robot_config
from mazebt.simulator.config import load_sim_config
from mazebt.simulator.oracle import load_oracle_params, oracle
from mazebt.simulator.world import parse_world
from mazebt.simulator.worlds import resolve_world
from mazebt.simulator.world import load_world

ROBOT = load_robot_config()
R = min(ROBOT.footprint.length, ROBOT.footprint.width) / 2 + load_oracle_params().margin_m
V = ROBOT.limits.v_max


def world(walls, exit_poly, start=(0.0, 0.0, 0.0), doors=(), events=()):
    data = {"name": "t", "robot": {"start": list(start)}, "walls": walls, "exit": exit_poly}
    if doors:
        data["doors"] = list(doors)
    if events:
        data["events"] = list(events)
    return parse_world(data)


def straight():
    walls = [[[-1, -0.5], [10, -0.5]], [[-1, 0.5], [10, 0.5]], [[-1, -0.5], [-1, 0.5]]]
    return world(walls, [[5, -0.5], [6, -0.5], [6, 0.5], [5, 0.5]])


def test_straight_corridor_length_and_time():
    # The 0.2 m long footprint fits in the exit once its centre is 0.1 m past x = 5.
    res = oracle(straight())
    assert res.length_m == pytest.approx(5.1, abs=1e-6)
    assert res.time_s == pytest.approx(5.1 / V, abs=1e-6)
    assert res.through_doors == ()
    assert res.path[0] == (0.0, 0.0)
    assert res.path[-1][0] == pytest.approx(5.1, abs=1e-6)


def test_l_turn_matches_tangent_arc_tangent():
    # Corridor east, then north; inner corner at C = (2.5, 0.5). Square footprint so the goal
    # is simply y >= 4.1 for x in [2.6, 3.4].
    walls = [[[-1, -0.5], [3.5, -0.5]], [[3.5, -0.5], [3.5, 5]], [[-1, 0.5], [2.5, 0.5]],
             [[2.5, 0.5], [2.5, 5]], [[-1, -0.5], [-1, 0.5]]]
    w = world(walls, [[2.5, 4], [3.5, 4], [3.5, 5], [2.5, 5]])
    robot = replace(ROBOT, footprint=Footprint(0.2, 0.2))
    res = oracle(w, robot)
    # Tangent from P = (0, 0) to the circle of radius r around C, arc to (2.5 + r, 0.5), then up.
    cx, cy = 2.5, 0.5
    d = math.hypot(cx, cy)
    tangent = math.sqrt(d * d - R * R)
    phi_t = math.atan2(-cy, -cx) + math.acos(R / d)
    expected = tangent + R * (0.0 - phi_t) + (4.1 - 0.5)
    # The inflated corner is an inscribed polygon: at most a few mm shorter, never longer.
    assert res.length_m == pytest.approx(expected, abs=0.01)
    assert res.length_m <= expected + 1e-9
    assert res.path[-1][1] == pytest.approx(4.1, abs=1e-6)


def test_path_keeps_clear_of_every_wall():
    w = load_world(resolve_world("maze_2015"))
    res = oracle(w)
    path = LineString(res.path)
    # Inscribed round caps: chords come at most r (1 - cos(pi / (4 quad_segs))) closer.
    q = load_oracle_params().quad_segs
    clear = R * math.cos(math.pi / (4 * q))
    gaps = [path.distance(LineString(wall.segment)) for wall in w.walls]
    assert min(gaps) >= clear - 1e-6
    assert min(gaps) < R + 0.01  # and it does hug the corners (a shortest path)


def door_world(detour: bool):
    # A corridor east with a door across it at x = 3; optionally a long way round over the top.
    walls = [[[-1, -0.5], [8, -0.5]], [[-1, 0.5], [3, 0.5]], [[-1, -0.5], [-1, 0.5]],
             [[3, 0.5], [8, 0.5]] if not detour else [[4, 0.5], [8, 0.5]]]
    if detour:
        walls += [[[3, 0.5], [3, 1.5]], [[4, 0.5], [4, 1.5]], [[3, 1.5], [3, 30]],
                  [[4, 1.5], [4, 29]], [[3, 30], [5, 30]], [[4, 29], [5, 29]], [[5, 29], [5, 30]]]
    # door across the corridor
    return world(walls, [[7, -0.5], [8, -0.5], [8, 0.5], [7, 0.5]],
                 doors=[{"id": "door1", "segment": [[3, -0.5], [3, 0.5]]}])


def test_door_adds_request_and_opening_time():
    res = oracle(door_world(detour=False))
    sim = load_sim_config()
    wait = load_oracle_params().door_request_s + 1.0 / sim.rules.door_speed_mps
    assert res.through_doors == ("door1",)
    assert res.length_m == pytest.approx(7.1, abs=1e-6)
    assert res.time_s == pytest.approx(7.1 / V + wait, abs=1e-6)


def test_faster_to_wait_for_door_than_to_take_dead_end_detour():
    # The "detour" pocket leads nowhere, so the door is the only way and is taken.
    res = oracle(door_world(detour=True))
    assert res.through_doors == ("door1",)


def test_door_skipped_when_open_route_is_faster():
    # A bay above the corridor (x 2.2..3.8, y 0.5..1.5) lets the robot pass over the door's end:
    # about 0.5 m more, far less than the 3.4 s the door costs.
    walls = [[[-1, -0.5], [8, -0.5]], [[-1, -0.5], [-1, 0.5]], [[-1, 0.5], [2.2, 0.5]],
             [[3.8, 0.5], [8, 0.5]], [[2.2, 0.5], [2.2, 1.5]], [[3.8, 0.5], [3.8, 1.5]],
             [[2.2, 1.5], [3.8, 1.5]]]
    w = world(walls, [[7, -0.5], [8, -0.5], [8, 0.5], [7, 0.5]],
              doors=[{"id": "door1", "segment": [[3, -0.5], [3, 0.5]]}])
    res = oracle(w)
    assert res.through_doors == ()
    assert 7.1 < res.length_m < 8.1
    assert res.time_s == pytest.approx(res.length_m / V)
    assert res.time_s < 7.1 / V + 0.1 + 1.0 / 0.3


def test_no_way_out_is_reported_not_raised():
    walls = [[[-1, -0.5], [4, -0.5]], [[-1, 0.5], [4, 0.5]], [[-1, -0.5], [-1, 0.5]],
             [[4, -0.5], [4, 0.5]]]
    res = oracle(world(walls, [[5, -0.5], [6, -0.5], [6, 0.5], [5, 0.5]]))
    assert res.length_m is None and res.time_s is None
    assert "no collision-free path" in res.reason
    assert res.as_dict()["length_m"] is None


def test_exit_smaller_than_footprint_is_unreachable():
    walls = [[[-1, -0.5], [10, -0.5]], [[-1, 0.5], [10, 0.5]]]
    res = oracle(world(walls, [[5, -0.1], [5.15, -0.1], [5.15, 0.1], [5, 0.1]]))
    assert res.length_m is None
    assert "does not fit" in res.reason


def test_events_final_versus_initial():
    w = load_world(resolve_world("maze_dynamic"))
    final = oracle(w)
    initial = oracle(w, params=replace(load_oracle_params(), events="initial"))
    # The block event closes the short bottom corridor: the final world needs the detour.
    assert final.length_m > initial.length_m + 1.0
    assert initial.length_m == pytest.approx(6.6, abs=0.05)


def test_pure_same_answer_twice():
    w = load_world(resolve_world("maze_2015"))
    a, b = oracle(w), oracle(w)
    assert a == b
    assert a.through_doors == ("door1",)


@pytest.mark.parametrize("seed", [1, 9, 23])
def test_tangent_pruning_changes_nothing(seed):
    # Pruned visibility graph against every pair of nodes, on rotated generated mazes.
    from shapely.geometry import Polygon

    from mazebt.simulator.generator import generate_world
    from mazebt.simulator.oracle import goal_region, shortest_path

    w = generate_world(seed, rows=5, cols=5, door=False, rotation_deg=-3.0 + seed / 10)
    fp = ROBOT.footprint
    goal = goal_region(Polygon(w.exit), fp.length, fp.width, 8)
    segs = [x.segment for x in w.walls]
    fast = shortest_path(segs, w.start[:2], goal, R)
    full = shortest_path(segs, w.start[:2], goal, R, prune=False)
    assert fast is not None and full is not None
    assert fast[0] == pytest.approx(full[0], abs=1e-9)


def test_start_within_margin_of_a_wall_still_solves():
    # The footprint clears the back wall by 0.5 mm, less than the 1 mm margin.
    walls = [[[-0.1005, -0.5], [-0.1005, 0.5]], [[-0.1005, -0.5], [5, -0.5]],
             [[-0.1005, 0.5], [5, 0.5]]]
    res = oracle(world(walls, [[3, -0.5], [4, -0.5], [4, 0.5], [3, 0.5]]))
    assert res.length_m == pytest.approx(3.1, abs=1e-3)
    assert res.path[0] == (0.0, 0.0)


def test_oracle_time_is_a_lower_bound_of_a_simulated_drive():
    from mazebt.robot.messages import BaseReference
    from mazebt.simulator.simulator import Simulator

    w = straight()
    sim = Simulator(w, seed=0)
    sim.command(BaseReference(vx=V))
    sim.run_for(30.0)
    assert sim.outcome == "exit"
    res = oracle(w)
    assert res.time_s <= sim.time <= res.time_s + 1.0  # acceleration and the 30 Hz judging
