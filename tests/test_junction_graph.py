"""The junction graph: direction conventions, observe/merge under drift, traversals, marks,
routes, persistence and drawing, on hand-built observations."""

from __future__ import annotations

import dataclasses
import json
import math

import matplotlib
import networkx as nx
import pytest

from mazebt.errors import UserError
from mazebt.vision.perception import Junction, JunctionKind, Opening
from mazebt.world_model.junction_graph import (
    Direction, JunctionGraph, OpeningState, as_direction, load_graph_config, quarter_turns,
    to_relative, to_world,
)

matplotlib.use("Agg")

E, N, W, S = Direction.E, Direction.N, Direction.W, Direction.S
L, R, F = Opening.LEFT, Opening.RIGHT, Opening.FRONT
ST = OpeningState


def junction(*openings: Opening, d: float = 0.0, kind=JunctionKind.JUNCTION) -> Junction:
    return Junction(kind, frozenset(openings), d)


# ---- directions ------------------------------------------------------------------------------


@pytest.mark.parametrize("angle, expected", [
    (0.0, E), (0.7, E), (0.9, N), (math.pi / 2, N), (2.4, W), (-3.1, W), (3.1, W),
    (-1.5, S), (2 * math.pi + 0.1, E), (-math.pi / 2 - 0.6, S),
])
def test_headings_snap_to_the_nearest_world_direction(angle, expected):
    assert Direction.from_angle(angle) is expected


def test_direction_angles_units_and_turns():
    assert [d.angle for d in (E, N, W, S)] == pytest.approx([0, math.pi / 2, math.pi, -math.pi / 2])
    assert N.unit == (0.0, 1.0) and W.unit == (-1.0, 0.0)
    assert (N.left, N.right, N.opposite) == (W, E, S)
    assert E.turned(5) is N and E.turned(-1) is S


@pytest.mark.parametrize("heading", [E, N, W, S])
def test_relative_and_world_directions_round_trip(heading):
    assert to_world(F, heading) is heading
    assert to_world(L, heading) is heading.left
    assert to_world(R, heading) is heading.right
    for o in (L, R, F):
        assert to_relative(to_world(o, heading), heading) is o
    assert to_relative(heading.opposite, heading) is None  # behind: turn around


def test_headings_given_as_angles_are_snapped():
    assert to_world(L, 0.1) is N                 # facing east, left is north
    assert to_world(R, math.pi / 2 + 0.2) is E   # facing north, right is east
    assert quarter_turns(0.05, S) == -1 and quarter_turns(N, S) == 2 and quarter_turns(W, S) == 1
    assert as_direction(math.pi) is W


# ---- observe and merge -----------------------------------------------------------------------


def test_a_junction_ahead_becomes_a_node_with_world_openings():
    g = JunctionGraph()
    obs = g.observe((1.0, 2.0, math.pi / 2), junction(L, R, d=0.8))  # facing north
    assert obs.created
    assert g.position(obs.node) == pytest.approx((1.0, 2.8))
    assert set(g.openings(obs.node)) == {W, E, S}   # left, right and the way behind
    assert all(r.state is ST.UNEXPLORED for r in g.openings(obs.node).values())
    assert g.start == obs.node


def test_the_start_without_a_way_behind_has_no_back_opening():
    g = JunctionGraph()
    n = g.observe((0, 0, 0), junction(F, kind=JunctionKind.CORRIDOR), back_open=False).node
    assert set(g.openings(n)) == {E}


def test_one_junction_seen_from_two_headings_is_one_node():
    """A T with openings W, E, S: from the south the robot sees left and right, from the east it
    sees front and left; in world directions both are {W, E, S}."""
    g = JunctionGraph()
    a = g.observe((0.0, -1.0, math.pi / 2), junction(L, R, d=1.0))
    b = g.observe((1.0, 0.05, math.pi), junction(F, L, d=1.0))   # facing west, 5 cm off
    assert not b.created and b.node == a.node
    assert len(g) == 1 and set(g.openings(a.node)) == {W, E, S}


def test_a_side_opening_missed_from_far_is_tolerated_and_added_later():
    g = JunctionGraph()
    far = g.observe((0, 0, 0), junction(L, d=3.0))                # only the left seen from 3 m
    near = g.observe((2.6, 0.05, 0), junction(L, R, d=0.4))       # both from close by
    assert near.node == far.node and len(g) == 1
    assert set(g.openings(far.node)) == {N, S, W}


def test_two_missing_openings_make_another_node():
    g = JunctionGraph()
    g.observe((0, 0, 0), junction(d=1.0, kind=JunctionKind.DEAD_END))   # signature {W}
    other = g.observe((0.35, 0, 0), junction(L, R, F, d=0.95))        # {N, S, E, W}, 0.3 m on
    assert other.created and len(g) == 2


def test_the_same_place_is_the_same_node_whatever_the_openings():
    c = load_graph_config()
    g = JunctionGraph(dataclasses.replace(c, merge=dataclasses.replace(c.merge,
                                                                       same_place_m=0.25)))
    first = g.observe((0, 0, 0), junction(d=1.0, kind=JunctionKind.DEAD_END)).node
    again = g.observe((0.1, 0, 0), junction(L, R, F, d=0.95))         # 5 cm away
    assert again.node == first and set(g.openings(first)) == {N, S, E, W}


def test_position_fusion_weights_the_close_observation_more():
    g = JunctionGraph()
    n = g.observe((0, 0, 0), junction(L, d=4.0)).node                 # r = 0.3 + 0.05 * 4
    g.observe((3.8, 0.0, 0), junction(L, d=0.0), odometry_m=3.8)     # 0.2 m short of it
    x, _ = g.position(n)
    assert 3.8 < x < 3.9   # pulled most of the way to the close look


def loop_graph(offset: float, travelled: float, fix_at: float | None = None):
    """A node seen at the start, then seen again after ``travelled`` metres, ``offset`` away."""
    g = JunctionGraph()
    first = g.observe((0, 0, 0), junction(L, R), odometry_m=0.0).node
    if fix_at is not None:
        g.confident_fix(fix_at)
    again = g.observe((offset, 0, 0), junction(L, R), odometry_m=travelled)
    return g, first, again


def test_revisit_after_a_long_drive_merges_despite_drift():
    # 3 % of 20 m = 0.6 m of possible drift; a 0.5 m offset is within the gate
    g, first, again = loop_graph(0.5, 20.0)
    assert again.node == first and not again.created
    assert again.gate_m == pytest.approx(math.sqrt(0.3 ** 2 + 0.3 ** 2 + 0.6 ** 2))


def test_the_same_offset_without_driving_is_another_node():
    g, first, again = loop_graph(0.5, 0.5)
    assert again.created and len(g) == 2


def test_a_confident_fix_shrinks_the_gate_again():
    """Seen at odometry 0, fixed at 19.5 m, seen again at 20 m: only 0.5 m of drift counts."""
    g, first, again = loop_graph(0.5, 20.0, fix_at=19.5)
    assert again.created
    assert again.gate_m == pytest.approx(math.sqrt(0.09 + 0.09 + (0.03 * 0.5) ** 2))


def test_the_gate_never_exceeds_the_maximum_radius():
    g, first, again = loop_graph(1.3, 200.0)
    assert again.created and again.gate_m == pytest.approx(1.2)


def test_odometry_is_integrated_from_poses_when_not_given():
    g = JunctionGraph()
    first = g.observe((0, 0, 0), junction(L, R)).node
    for x in range(1, 11):                      # drive 10 m east and come back: 20 m
        g.observe((float(x), 5.0, 0), junction(F, kind=JunctionKind.CORRIDOR))
    again = g.observe((0.45, 0.0, 0), junction(L, R))
    assert again.node == first                  # 0.45 m offset after ~30 m driven


def test_a_door_candidate_adds_a_door_opening_ahead_that_the_signature_ignores():
    g = JunctionGraph()
    n = g.observe((0, 0, math.pi / 2), junction(d=0.5, kind=JunctionKind.DEAD_END),
                  door_candidate=True).node
    assert g.opening(n, N).state is ST.DOOR and g.opening(n, S).state is ST.UNEXPLORED
    again = g.observe((0, 0.1, math.pi / 2), junction(d=0.4, kind=JunctionKind.DEAD_END))
    assert again.node == n


def test_the_exit_kind_sticks():
    g = JunctionGraph()
    n = g.observe((0, 0, 0), junction(F, d=0.5, kind=JunctionKind.EXIT)).node
    g.observe((0.4, 0, 0), junction(F, d=0.0, kind=JunctionKind.CORRIDOR))
    assert g.kind(n) is JunctionKind.EXIT


# ---- traversals, marks, loops ----------------------------------------------------------------


def square():
    """Four corners of a 2 m square, each with its two loop openings, plus a stub south at a."""
    g = JunctionGraph()
    a = g.add_node(0, 0, openings=[N, E, S])
    b = g.add_node(0, 2, openings=[S, E])
    c = g.add_node(2, 2, openings=[W, S])
    d = g.add_node(2, 0, openings=[N, W])
    return g, a, b, c, d


def test_traverse_marks_both_ends_and_counts():
    g, a, b, c, d = square()
    t = g.traverse(a, N, b, 2.0)
    assert t.new_edge and not t.loop
    assert g.opening(a, N).state is ST.EXPLORED and g.opening(b, S).state is ST.EXPLORED
    assert g.opening(a, N).departures == 1 and g.opening(b, S).arrivals == 1
    assert g.follow(a, N) == (b, S) and g.follow(b, S) == (a, N)
    back = g.traverse(b, S, a, 2.2)
    assert back.edge == t.edge and not back.new_edge
    assert g.edge(t.edge)["traversals"] == 2
    assert g.edge(t.edge)["length"] == pytest.approx(2.1)
    assert g.opening(a, N).marks == 2


def test_closing_the_square_is_a_loop():
    g, a, b, c, d = square()
    assert not g.traverse(a, N, b, 2).loop
    assert not g.traverse(b, E, c, 2, arrival=E).loop
    assert not g.traverse(c, S, d, 2).loop
    closing = g.traverse(d, W, a, 2)
    assert closing.loop and g.visits(a) == 2
    assert g.graph.number_of_edges() == 4


def test_loop_detection_by_merging_under_drift():
    """Drive round a 3 m square with 4 % scale error on odometry: the fourth corner observed is
    the first node again, and the graph closes the cycle."""
    g = JunctionGraph()
    scale = 1.04
    corners = [(0, 0, 0.0), (3, 0, math.pi / 2), (3, 3, math.pi), (0, 3, -math.pi / 2)]
    nodes, odo = [], 0.0
    for i in range(5):
        x, y, a = corners[i % 4]
        # odometry stretched about the start: the error grows with distance
        obs = g.observe((x * scale, y * scale, a), junction(L, R), odometry_m=odo)
        nodes.append(obs.node)
        if i:
            g.traverse(nodes[i - 1], Direction.from_angle(corners[(i - 1) % 4][2]), obs.node, 3.0)
        odo += 3.0 * scale
    assert nodes[4] == nodes[0] and len(g) == 4
    assert nx.cycle_basis(nx.Graph(g.graph)) != []


def test_two_corridors_between_the_same_pair_are_two_edges():
    g = JunctionGraph()
    a = g.add_node(0, 0, openings=[N, E])
    b = g.add_node(2, 2, openings=[S, W])
    g.traverse(a, N, b, 4.0, arrival=E)     # up, then right: arrives heading east, port W
    g.traverse(a, E, b, 4.0, arrival=N)     # right, then up: port S
    assert g.graph.number_of_edges(a, b) == 2
    assert g.follow(a, N) == (b, W) and g.follow(a, E) == (b, S)


def test_a_corridor_back_to_the_same_node_is_a_self_loop():
    g = JunctionGraph()
    a = g.add_node(0, 0, openings=[N, E, W])
    t = g.traverse(a, N, a, 8.0, arrival=W)      # round a block, back in through the east
    assert t.loop and g.follow(a, N) == (a, E) and g.follow(a, E) == (a, N)


def test_blocking_an_opening_blocks_its_corridor_from_both_ends():
    g, a, b, c, d = square()
    g.traverse(a, N, b, 2)
    g.block(b, S)
    assert g.opening(a, N).state is ST.BLOCKED and g.edge(g.opening(a, N).edge)["blocked"]
    assert not g.passable(a, N) and not g.passable(b, S)


def test_traverse_rejects_unknown_nodes():
    g, a, *_ = square()
    with pytest.raises(KeyError):
        g.traverse(a, N, "nope", 1.0)


# ---- routes ----------------------------------------------------------------------------------


def test_route_to_the_nearest_unexplored_opening_counts_turns():
    g = JunctionGraph()
    a = g.add_node(0, 0, openings={W: ST.UNEXPLORED, N: ST.UNEXPLORED, S: ST.EXPLORED})
    # facing north: north is straight on (0), west a quarter turn
    r = g.route(a, N, [ST.UNEXPLORED], turn_90_m=0.5, turn_180_m=0.9)
    assert r.target == (a, N) and r.first is N and r.cost == 0.0
    # facing east (just arrived from the west), west is behind: north is still cheaper
    r = g.route(a, E, [ST.UNEXPLORED], turn_90_m=0.5, turn_180_m=0.9)
    assert r.target == (a, N) and r.cost == 0.5


def test_route_runs_through_known_corridors_and_avoids_blocked_ones():
    g, a, b, c, d = square()
    g.traverse(a, N, b, 2)
    g.traverse(b, E, c, 2, arrival=E)
    g.traverse(c, S, d, 2)
    g.traverse(d, W, a, 2)
    g.mark(a, S, ST.DEAD_END)
    x = g.add_node(2, 4, openings=[S])            # a node beyond c, reached north of c
    g.openings(c)[N] = type(g.opening(c, S))()    # c gets an unexplored north opening
    r = g.route(a, N, [ST.UNEXPLORED], 0.5, 0.9)
    assert r.target == (c, N) and r.first is N and r.nodes == (a, b, c)
    g.block(a, N)                                  # the north corridor closes: go round east
    r = g.route(a, N, [ST.UNEXPLORED], 0.5, 0.9)
    assert r.first is E and r.nodes == (a, d, c)
    assert x in g


def test_route_is_none_when_nothing_is_reachable():
    g, a, *_ = square()
    for d in list(g.openings(a)):
        g.mark(a, d, ST.DEAD_END)
    assert g.route(a, N, [ST.UNEXPLORED]) is None
    assert g.route(a, None, [ST.EXIT]) is None


def test_route_first_takes_the_first_reachable_goal():
    g = JunctionGraph()
    a = g.add_node(0, 0, openings={N: ST.UNEXPLORED, E: ST.DOOR})
    i, r = g.route_first(a, N, [[ST.EXIT], [ST.UNEXPLORED], [ST.DOOR]])
    assert i == 1 and r.target == (a, N)


# ---- persistence and drawing -----------------------------------------------------------------


def explored_square():
    g, a, b, c, d = square()
    g.traverse(a, N, b, 2)
    g.traverse(b, E, c, 2, arrival=E)
    g.mark(a, S, ST.EXIT)
    g.block(c, S)
    return g


def test_node_link_json_round_trip(tmp_path):
    g = explored_square()
    path = tmp_path / "graph.json"
    g.save(path)
    back = JunctionGraph.load(path)
    assert back.to_json() == g.to_json()
    assert json.loads(path.read_text())["multigraph"] is True
    assert back.follow("n0", N) == ("n1", S)


def test_loading_a_bad_file_is_a_user_error(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(UserError, match="malformed JSON"):
        JunctionGraph.load(bad)
    bad.write_text('{"graph": {}, "nodes": [], "edges": []}')
    with pytest.raises(UserError, match="not a saved junction graph"):
        JunctionGraph.load(bad)
    with pytest.raises(UserError, match="no such file"):
        JunctionGraph.load(tmp_path / "missing.json")


def test_graphml_export_reads_back_with_networkx(tmp_path):
    g = explored_square()
    path = tmp_path / "graph.graphml"
    g.write_graphml(path)
    back = nx.read_graphml(path)
    assert back.number_of_nodes() == 4 and back.number_of_edges() == 2
    assert back.nodes["n0"]["open_S"] == "exit" and back.nodes["n2"]["open_S"] == "blocked"


def test_draw_puts_nodes_ticks_and_counts_on_the_axes():
    import matplotlib.pyplot as plt

    g = explored_square()
    fig, ax = plt.subplots()
    g.draw(ax)
    ticks = sum(len(g.openings(n)) for n in g.nodes)
    assert len(ax.lines) == ticks + g.graph.number_of_edges()
    assert len(ax.collections) == len(g)               # one scatter per node
    assert sorted(t.get_text() for t in ax.texts if t.get_text().isdigit()) == ["1", "1"]
    plt.close(fig)


# ---- configuration ---------------------------------------------------------------------------


def test_default_configuration_is_documented_values():
    c = load_graph_config()
    assert c.merge.radius_m == 0.30 and c.merge.drift_fraction == 0.03
    assert c.merge.radius_max_m == 1.2 and c.merge.signature_tolerance == 1


def test_a_bad_configuration_names_key_and_line(tmp_path):
    p = tmp_path / "g.yaml"
    p.write_text("merge:\n  radius_m: -1\n  drift_fraction: 0.03\n  range_fraction: 0.05\n"
                 "  radius_max_m: 1.2\n  signature_tolerance: 1\n  same_place_m: 0.25\n"
                 "draw:\n  tick_m: 0.2\n")
    with pytest.raises(UserError) as err:
        load_graph_config(p)
    assert "merge.radius_m" in str(err.value) and ":2:" in str(err.value)
    p.write_text("merge: {}\ndraw: {tick_m: 0.2}\n")
    with pytest.raises(UserError, match="missing required key 'radius_m'"):
        load_graph_config(p)


def test_a_stale_departure_through_a_closed_opening_records_nothing():
    """The robot left d by its end wall (a door that stayed shut, now a dead end), turned back
    and reached c: no corridor through the wall appears, and c's way to d is untouched."""
    g = JunctionGraph()
    c = g.add_node(0, 0, openings=[E, N])
    d = g.add_node(2, 0, JunctionKind.DEAD_END, openings=[W])
    g.traverse(c, E, d, 2.0)
    g.mark(d, E, ST.DEAD_END)
    t = g.traverse(d, E, c, 2.0, arrival=W)
    assert t.edge is None and not t.new_edge
    assert g.graph.number_of_edges() == 1 and g.opening(d, E).state is ST.DEAD_END
    assert g.follow(c, E) == (d, W) and g.passable(c, E)
    g.block(c, N)
    g.traverse(c, N, d, 3.0, arrival=E)        # stale too: c's north is blocked
    assert g.opening(c, N).state is ST.BLOCKED and g.graph.number_of_edges() == 1


def test_a_port_keeps_its_first_corridor():
    g = JunctionGraph()
    a = g.add_node(0, 0, openings=[E])
    b = g.add_node(2, 0, openings=[W, N])
    x = g.add_node(2, 2, openings=[S, W])
    g.traverse(a, E, b, 2.0)
    g.traverse(x, W, a, 3.0, arrival=W)          # an inconsistent drive into a's east port
    assert g.follow(a, E) == (b, W)
