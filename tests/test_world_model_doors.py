"""The world model's occupancy grid and door candidates (graph nodes) from synthetic scans."""

from __future__ import annotations

import dataclasses

import pytest

from leafkit import perception, scan_corridor
from mazebt.robot.messages import Odometry
from mazebt.vision.perception import JunctionKind as K
from mazebt.world_model.junction_graph import Direction as D
from mazebt.world_model.junction_graph import OpeningState as S
from mazebt.world_model.model import WorldModel, load_world_model_config


def _model(**changes) -> WorldModel:
    cfg = dataclasses.replace(load_world_model_config(), localisation=False, **changes)
    return WorldModel(cfg)


def _doors(wm: WorldModel):
    return [(n, wm.graph.position(n)) for n in wm.graph.nodes
            if any(r.state is S.DOOR for r in wm.graph.openings(n).values())]


@pytest.mark.parametrize("front, ticks", [(1.8, 30), (3.0, 60)])
def test_a_door_sized_dead_end_in_the_grid_becomes_one_door_node(front, ticks):
    # Near the robot (within door_search_radius_m) the next search finds it; farther only the
    # search over all the grid, every door_search_full_every-th search (every 5 s).
    wm = _model()
    scan = scan_corridor(1.0, front=front)
    for k in range(ticks):
        wm.update(perception(), Odometry(0.0, 0.0, 0.0, 0.1 * k), scan)
    assert wm.occupancy is not None and wm.bb.occupancy is wm.occupancy
    doors = _doors(wm)
    assert len(doors) == 1
    node, (x, y) = doors[0]
    assert x == pytest.approx(front - wm.config.door_stand_m, abs=0.08) and \
        y == pytest.approx(0.0, abs=0.08)
    assert D.E in wm.graph.openings(node)


def test_an_open_corridor_gives_no_door():
    wm = _model()
    scan = scan_corridor(1.0)
    for k in range(30):
        wm.update(perception(), Odometry(0.0, 0.0, 0.0, 0.1 * k), scan)
    assert _doors(wm) == []


def test_vision_door_candidate_is_noted_once_where_the_robot_would_stand():
    wm = _model()
    seen = perception(K.DEAD_END, distance=0.7, door=True)
    for k in range(5):
        wm.update(seen, Odometry(0.0, 0.0, 0.0, 0.1 * k), None)
    doors = _doors(wm)
    assert len(doors) == 1 and doors[0][1] == pytest.approx((0.7, 0.0))
    assert wm.occupancy is None


@pytest.mark.parametrize("every, analysed", [(0, 0), (1, 6), (2, 3)])
def test_vision_doors_are_read_every_nth_scan_only(every, analysed):
    """Reading vision's door candidate runs its junction analysis: only every n-th scan."""
    from mazebt.vision.perception import Junction, Perception

    wm = _model(vision_doors_every=every)
    runs = []

    def scene():
        runs.append(1)
        return {"junction": Junction(K.DEAD_END, frozenset(), 0.7), "door_candidate": True,
                "centre_error_m": None, "minimap": None, "wall_left_m": None,
                "wall_right_m": None}

    scan = scan_corridor(1.0)
    for k in range(6):
        p = Perception.with_scene_deferred(scene, stamp=0.1 * k, misalignment_rad=0.0)
        wm.update(p, Odometry(0.0, 0.0, 0.0, 0.1 * k), scan)
    assert len(runs) == analysed
    assert len(_doors(wm)) == (1 if every else 0)


def test_without_occupancy_no_grid_and_no_door_nodes_are_kept():
    # The junction-graph trees: their graph holds only the junctions they record themselves.
    wm = _model(occupancy=False)
    for k in range(30):
        wm.update(perception(K.DEAD_END, distance=0.7, door=True),
                  Odometry(0.0, 0.0, 0.0, 0.1 * k), scan_corridor(1.0, front=2.0))
    assert wm.occupancy is None and wm.bb.occupancy is None and len(wm.graph) == 0


def test_a_dead_end_seen_from_afar_is_found_by_the_full_search():
    # The dead end 3.4 m ahead, beyond the 3 m search radius: only the every-n-th full search
    # over the grid finds it (a corridor that ends in a door, seen from its far end).
    scan = scan_corridor(1.0, front=3.4)
    for full_every, expect in ((1, 1), (10 ** 6, 0)):
        wm = _model(door_search_full_every=full_every)
        for k in range(60):
            wm.update(perception(), Odometry(0.0, 0.0, 0.0, 0.1 * k), scan)
        assert len(_doors(wm)) == expect


def test_a_search_of_the_whole_grid_is_spread_over_four_free_ticks():
    import math

    import numpy as np

    import mazebt.world_model.model as wm_mod
    from mazebt.robot.messages import LaserScan
    from mazebt.vision import perceive

    calls = []
    real = wm_mod.find_pockets
    tick = [0]

    def spy(*args, **kwargs):
        calls.append((tick[0], kwargs["facings"]))
        return real(*args, **kwargs)

    wm_mod.find_pockets = spy
    try:
        model = wm_mod.WorldModel()
        ranges = np.full(1000, 2.0)
        for k in range(110):
            tick[0] = k
            scan = LaserScan(-2.0, 2.0, 4.0 / 999, 0.01, 10.0, ranges, 0.1 * k)
            model.update(perceive(scan), Odometry(0.0, 0.0, 0.0, 0.1 * k), scan)
    finally:
        wm_mod.find_pockets = real
    # Never on a tick that folded a scan into the grid (every other one here), never twice on
    # one tick; searches near the robot whole, every 5th over all the grid one direction a tick.
    ticks = [t for t, _ in calls]
    assert len(set(ticks)) == len(ticks) and all(t % 2 == 1 for t in ticks)
    whole = [f for _, f in calls if len(f) == 4]
    split = [f[0] for _, f in calls if len(f) == 1]
    assert len(whole) == 9 and split == [0.0, math.pi, math.pi / 2, -math.pi / 2] * 2


def test_a_weak_door_candidate_is_retired_when_the_dead_end_is_seen_better():
    m = _model()
    m._add_door(2.0, 0.0, D.E, weak=True)
    (weak,) = m.graph.nodes
    assert m.weak_doors == {weak} and m.bb.weak_doors == {weak}
    m._add_door(2.05, 0.02, D.E, weak=True)          # the same one again: nothing new
    assert len(m.graph.nodes) == 1
    m._add_door(2.1, 0.05, D.E)                       # seen with its side walls: a plain one
    plain = [n for n in m.graph.nodes if n != weak]
    assert len(plain) == 1 and m.graph.position(plain[0]) == pytest.approx((2.1, 0.05))
    assert m.weak_doors == frozenset()
    assert m.graph.opening(weak, D.E).state is S.DEAD_END
    m._add_door(2.0, 0.0, D.E, weak=True)             # a plain one is known there
    assert len(m.graph.nodes) == 2


def test_a_door_candidate_seen_open_is_marked_opened_and_its_wall_cells_freed():
    # Whoever asked (a request opens any door within reach): seen sliding away while in view,
    # the candidate opened; its cells turn free at once rather than over ten folded scans.
    from mazebt.world_model.occupancy import FREE
    wm = _model()
    for k in range(30):
        wm.update(perception(), Odometry(0.0, 0.0, 0.0, 0.1 * k), scan_corridor(1.0, front=1.8))
    ((node, _),) = _doors(wm)
    for k in range(30, 40):                     # still shut: nothing changes
        wm.update(perception(), Odometry(0.0, 0.0, 0.0, 0.1 * k), scan_corridor(1.0, front=1.8))
    assert wm.graph.opening(node, D.E).state is S.DOOR
    for k in range(40, 42):                     # the end wall gone
        wm.update(perception(), Odometry(0.0, 0.0, 0.0, 0.1 * k), scan_corridor(1.0))
    assert wm.graph.opening(node, D.E).state is S.EXPLORED
    iy, ix = wm.occupancy.cell_of(1.82, 0.0)
    assert wm.occupancy.classes()[iy, ix] == FREE


def test_without_door_watch_only_the_wait_notices_a_door_opening():
    wm = _model(door_open_share=0.0)
    for k in range(30):
        wm.update(perception(), Odometry(0.0, 0.0, 0.0, 0.1 * k), scan_corridor(1.0, front=1.8))
    ((node, _),) = _doors(wm)
    for k in range(30, 32):
        wm.update(perception(), Odometry(0.0, 0.0, 0.0, 0.1 * k), scan_corridor(1.0))
    assert wm.graph.opening(node, D.E).state is S.DOOR
