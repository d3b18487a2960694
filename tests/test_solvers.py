"""The maze solvers on hand-built junction graphs and on abstract mazes walked at graph level.

The walker (benchmarks/bench_solvers_graph.py) plays the robot: it perceives each node's true
openings, sees down straight corridors (dead ends, door candidates, the exit), records all of it
in a JunctionGraph and follows the solver's decisions.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import networkx as nx
import pytest

from mazebt.errors import UserError
from mazebt.solving import Action, get_solver, solver_options
from mazebt.solving.base import Decision
from mazebt.vision.perception import JunctionKind, Opening
from mazebt.world_model.junction_graph import Direction, JunctionGraph, OpeningRecord, \
    OpeningState

_spec = importlib.util.spec_from_file_location(
    "bench_solvers_graph", Path(__file__).resolve().parents[1] / "benchmarks"
    / "bench_solvers_graph.py")
bench = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("bench_solvers_graph", bench)  # dataclasses look their module up
_spec.loader.exec_module(bench)

E, N, W, S = Direction.E, Direction.N, Direction.W, Direction.S
ST = OpeningState
SOLVERS = ("right_hand", "tremaux", "explorer")


def decide(name: str, graph, node, heading, **overrides):
    return get_solver(name).decide(graph, node, heading, solver_options(name, overrides))


def maze(pos: dict, corridors: list, start, heading: Direction, exit_, door=None):
    """An abstract maze: ``corridors`` are (a, dir at a, b, dir at b) with length = distance."""
    ports = {n: {} for n in pos}
    for a, da, b, db in corridors:
        length = math.dist(pos[a], pos[b]) if a != b else 4.0
        if da is not db.opposite:  # a bent corridor: walk round the corner
            length = abs(pos[a][0] - pos[b][0]) + abs(pos[a][1] - pos[b][1])
        ports[a][da] = (b, db, length)
        ports[b][db] = (a, da, length)
    return bench.Maze(pos, ports, start, heading, exit_, door)


# ---- the decision record ---------------------------------------------------------------------


def test_a_decision_behind_the_robot_is_a_turn_around():
    assert Decision.take(S, N, "x").action is Action.TURN_AROUND
    d = Decision.take(W, N, "x")
    assert d.action is Action.GO and d.opening is Opening.LEFT and d.direction is W


# ---- single decisions on hand-built graphs ---------------------------------------------------


def t_junction(east: ST = ST.UNEXPLORED, west: ST = ST.UNEXPLORED):
    """The robot arrived at a T from the south, heading north."""
    g = JunctionGraph()
    s = g.add_node(0, -2, JunctionKind.CORRIDOR, openings=[N])
    t = g.add_node(0, 0, openings={E: east, W: west, S: ST.UNEXPLORED})
    g.traverse(s, N, t, 2.0)
    return g, t


def test_right_hand_takes_the_rightmost_way():
    g, t = t_junction()
    d = decide("right_hand", g, t, N)
    assert d.direction is E and d.opening is Opening.RIGHT and "right-hand" in d.reason


@pytest.mark.parametrize("name", SOLVERS)
def test_a_visible_exit_is_taken(name):
    g, t = t_junction(west=ST.EXIT)
    assert decide(name, g, t, N).direction is W


def test_a_t_with_a_visible_dead_end():
    g, t = t_junction(east=ST.DEAD_END)
    assert decide("explorer", g, t, N).direction is W
    assert decide("right_hand", g, t, N, skip_dead_ends=True).direction is W
    assert decide("tremaux", g, t, N, skip_dead_ends=True).direction is W
    # the plain wall follower drives into it, as a wall follower would
    assert decide("right_hand", g, t, N).direction is E


def test_the_explorer_tries_a_door_last():
    g, t = t_junction(east=ST.DOOR)
    assert decide("explorer", g, t, N).direction is W
    g.mark(t, W, ST.DEAD_END)
    d = decide("explorer", g, t, N)
    assert d.direction is E and "door" in d.reason


def test_the_explorer_prefers_a_far_exit_to_a_near_unexplored_way():
    g, t = t_junction()
    far = g.add_node(0, 6, openings={S: ST.UNEXPLORED, N: ST.EXIT})
    g.openings(t)[N] = OpeningRecord()
    g.traverse(t, N, far, 6.0)
    d = decide("explorer", g, t, N)
    assert d.direction is N and d.route == (t, far) and "exit" in d.reason


def test_the_explorer_replans_round_a_blocked_corridor():
    """A 2 m square a-b-c-d, all driven (the east side d-c bends: 3 m); c has an unexplored
    way north. Facing west at a, north is 5.5 m with turns, east 6.4 m; when a's corridor north
    is blocked, the way goes east round the square."""
    g = JunctionGraph()
    a = g.add_node(0, 0, openings=[N, E])
    b = g.add_node(0, 2, openings=[S, E])
    c = g.add_node(2, 2, openings=[W, S, N])
    d = g.add_node(2, 0, openings=[N, W])
    g.traverse(a, N, b, 2)
    g.traverse(b, E, c, 2, arrival=E)
    g.traverse(c, S, d, 3)
    g.traverse(d, W, a, 2)
    first = decide("explorer", g, a, W)
    assert first.direction is N and first.route == (a, b, c)
    g.block(a, N)
    again = decide("explorer", g, a, W)
    assert again.direction is E and again.route == (a, d, c)
    for name in ("right_hand", "tremaux"):
        assert decide(name, g, a, W).direction is E


@pytest.mark.parametrize("name", SOLVERS)
def test_no_way_out_is_reported(name):
    g, t = t_junction(east=ST.BLOCKED, west=ST.BLOCKED)
    g.block(t, S)
    d = decide(name, g, t, N)
    assert d.action is Action.NO_WAY_OUT and d.direction is None and d.reason


@pytest.mark.parametrize("name", SOLVERS)
def test_at_the_exit_there_is_nothing_to_decide(name):
    g = JunctionGraph()
    x = g.add_node(0, 0, JunctionKind.EXIT, openings=[S])
    assert decide(name, g, x, N).action is Action.AT_EXIT


def test_tremaux_turns_back_from_a_known_node_reached_by_a_new_passage():
    """a is left north to b, b east round to c, c west into a through its east side: a is
    known and the passage is new, so Trémaux goes back through it (marking it twice)."""
    g = JunctionGraph()
    a = g.add_node(0, 0, openings=[N, E, W])
    b = g.add_node(0, 2, openings=[S, E])
    c = g.add_node(2, 0, openings=[W, N])
    g.traverse(a, N, b, 2)
    g.traverse(b, E, c, 4, arrival=S)
    g.traverse(c, W, a, 2)
    d = decide("tremaux", g, a, W)
    assert d.action is Action.TURN_AROUND and d.direction is E and "new passage" in d.reason
    # back at c along it (now marked twice): c's only other way, north, has one mark
    g.traverse(a, E, c, 2, arrival=E)
    d = decide("tremaux", g, c, E)
    assert d.direction is N and "marked once" in d.reason


def test_right_hand_loop_detection_picks_an_unused_way():
    """Back at a node it left by its rightmost way before: take the next unused one."""
    g = JunctionGraph()
    b = g.add_node(0, 4, openings=[S, E, W])
    c = g.add_node(4, 0, openings=[N, W])
    g.traverse(b, E, c, 8, arrival=S)         # left b by E once
    g.traverse(c, W, b, 8, arrival=N)         # came back into b from the south
    d = decide("right_hand", g, b, N)
    assert d.direction is W and "loop" in d.reason


def test_the_explorer_tie_break_does_not_depend_on_storage_order():
    chosen = []
    for order in ([E, W, S], [W, E, S]):
        g = JunctionGraph()
        t = g.add_node(0, 0, openings=order)
        chosen.append(decide("explorer", g, t, N).direction)
    assert chosen[0] is chosen[1]


# ---- options -------------------------------------------------------------------------------


def test_options_come_from_yaml_and_overrides_are_checked():
    assert solver_options("explorer").turn_90_m == 0.5
    assert solver_options("explorer", {"turn_90_m": 1.0}).turn_90_m == 1.0
    with pytest.raises(UserError, match="did you mean 'turn_90_m'"):
        solver_options("explorer", {"turn_9_m": 1.0})
    with pytest.raises(UserError, match="true or false"):
        solver_options("tremaux", {"skip_dead_ends": "yes"})
    with pytest.raises(UserError, match="did you mean 'tremaux'"):
        get_solver("tremau")


# ---- walks on abstract mazes ---------------------------------------------------------------


def square_loop_with_exit_branch():
    """A 4 m square loop a-b-c-d; the robot starts at m, half way up its west side, heading
    north; the exit branch leaves b westward. Going clockwise, a right-hand follower keeps its
    hand on the island and never turns left into the exit branch without loop detection."""
    pos = {"m": (0, 2), "b": (0, 4), "c": (4, 4), "d": (4, 0), "a": (0, 0), "x": (-2, 4)}
    corridors = [("m", N, "b", S), ("b", E, "c", W), ("c", S, "d", N), ("d", W, "a", E),
                 ("a", N, "m", S), ("b", W, "x", E)]
    return maze(pos, corridors, "m", N, "x")


def test_right_hand_with_loop_detection_leaves_the_loop():
    w = bench.walk(square_loop_with_exit_branch(), "right_hand",
                   solver_options("right_hand", {"take_seen_exit": False}))
    assert w.exited
    # once round clockwise (16 m); back at m its rightmost way (north) was used before: the
    # loop is detected there and the robot turns round, going anticlockwise m-a-d-c-b (14 m),
    # where the exit branch is now on its right (2 m)
    assert w.walked_m == pytest.approx(16 + 14 + 2)


def test_explorer_sees_the_exit_branch_and_takes_it():
    w = bench.walk(square_loop_with_exit_branch(), "explorer")
    assert w.exited and w.walked_m == pytest.approx(4.0)


def t_maze_with_a_door():
    """Start s south of a T at j; east a 3 m dead end; west, 1 m along, a door; beyond it the
    exit. From j the west looks like a short dead end (a door candidate)."""
    pos = {"s": (0, -2), "j": (0, 0), "e": (3, 0), "door": (-1, 0), "k": (-4, 0),
           "x": (-4, 3)}
    corridors = [("s", N, "j", S), ("j", E, "e", W), ("j", W, "door", E),
                 ("door", W, "k", E), ("k", N, "x", S)]
    return maze(pos, corridors, "s", N, "x", door=("door", W))


def test_the_door_is_tried_and_driven_through():
    w = bench.walk(t_maze_with_a_door(), "explorer")
    assert w.exited and w.door_requests == 1
    assert w.walked_m == pytest.approx(2 + 1 + bench.DOOR_WAIT + 3 + 3)


@pytest.mark.parametrize("name", ["right_hand", "tremaux"])
def test_the_baselines_also_get_through_the_door(name):
    w = bench.walk(t_maze_with_a_door(), name)
    assert w.exited and w.door_requests >= 1
    assert w.walked_m > bench.walk(t_maze_with_a_door(), "explorer").walked_m


def full_grid(n: int):
    """Every cell of an n x n grid joined to its neighbours (many loops), and no exit."""
    pos, corridors = {}, []
    for (i, j) in nx.grid_2d_graph(n, n).nodes:
        pos[(i, j)] = (float(i), float(j))
    for (a, b) in nx.grid_2d_graph(n, n).edges:
        d = E if b[0] > a[0] else N
        corridors.append((a, d, b, d.opposite))
    return maze(pos, corridors, (0, 0), N, "nowhere")


def test_tremaux_terminates_on_a_cyclic_graph_without_exit():
    m = full_grid(4)
    w = bench.walk(m, "tremaux", max_steps=1000)
    assert not w.exited and "twice" in w.reason
    traversals = [d["traversals"] for _, _, d in w.graph.graph.edges(data=True)]
    assert len(traversals) == 24 and max(traversals) <= 2   # every corridor, none thrice
    assert w.steps <= 2 * 24


def test_the_explorer_ends_cleanly_without_exit():
    w = bench.walk(full_grid(4), "explorer", max_steps=1000)
    assert not w.exited and "no exit seen" in w.reason


def test_solvers_compared_on_random_grid_mazes_with_loops():
    """Same 12 mazes (8 x 8, loops): everyone exits; the explorer walks the least in total."""
    total = dict.fromkeys(SOLVERS, 0.0)
    for seed in range(12):
        m = bench.make_maze(8, 0.15, seed)
        for name in SOLVERS:
            w = bench.walk(m, name)
            assert w.exited, (seed, name, w.reason)
            total[name] += w.walked_m
    assert total["explorer"] < total["tremaux"]
    assert total["explorer"] < total["right_hand"]


def test_a_door_beats_an_unexplored_way_only_when_that_is_far_dearer():
    """Unexplored ways 30 m away against a door candidate right here: with door_cost_m 20 the
    door is cheaper; with 40 the far way is."""
    g, t = t_junction(east=ST.DOOR, west=ST.DEAD_END)
    s = g.follow(t, S)[0]
    far = g.add_node(0, -32, openings={N: ST.UNEXPLORED, S: ST.UNEXPLORED})
    g.openings(s)[S] = OpeningRecord()
    g.traverse(s, S, far, 30.0)
    assert decide("explorer", g, t, N, door_cost_m=20.0, outward_bias=0.0).direction is E
    assert decide("explorer", g, t, N, door_cost_m=40.0, outward_bias=0.0).direction is S


def test_the_outward_bias_prefers_ways_farther_from_the_start():
    """At the start s (facing north), frontiers 3 m west and 4 m east, both a quarter turn
    away: nearest first without the bias; with bias 2 the one 1 m farther from the start is
    worth 2 m of route, so the east one wins (the exit lies on the maze's boundary)."""
    g = JunctionGraph()
    s0 = g.add_node(0, 0, JunctionKind.CORRIDOR, openings=[E, W])
    a = g.add_node(-3, 0, openings=[E, W])
    b = g.add_node(4, 0, openings=[W, E])
    for far, d in ((a, W), (b, E)):
        g.traverse(s0, d, far, abs(g.position(far)[0]))
        g.traverse(far, d.opposite, s0, abs(g.position(far)[0]))
    assert decide("explorer", g, s0, N, outward_bias=0.0).route == (s0, a)
    assert decide("explorer", g, s0, N, outward_bias=2.0).route == (s0, b)
