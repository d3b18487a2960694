"""The known-map oracle: the lower bound every run is compared to.

Given the whole map, how fast could the robot possibly leave it? The robot is holonomic and may
rotate while it translates, so at the speed limit the time is set by the length of the shortest
collision-free path of its centre:

* **Configuration space.** The footprint (``L x W``) contains the disc of radius
  ``r = min(L, W) / 2`` around its centre, so wherever the footprint fits, that disc fits. Walls
  (and closed doors) are inflated by ``r + margin``; the free space of the centre is the plane
  minus the union of these inflated segments. The round caps and joins are drawn as polygons with
  their vertices on the circle (``quad_segs`` per quarter turn), i.e. slightly inside the exact
  disc sum, so the path found is never longer than the true one (up to ``margin``).
* **Goal.** A centre position ``c`` is a goal when the footprint at ``c`` fits inside the exit
  polygon ``E`` for some heading ``theta``: ``c in E (-) R(theta)`` (Minkowski difference). For a
  convex exit this is the intersection of ``E`` translated by minus each footprint corner; the
  goal region is the union over ``goal_headings`` headings in ``[0, pi)``.
* **Shortest path.** In a polygonal free space the shortest path bends only at convex obstacle
  vertices, so it lies in the visibility graph of start, those vertices and the goal region's
  vertices. Edges that are not tangent at both end vertices can never be part of a shortest
  path and are dropped before the (vectorised) visibility test; networkx's Dijkstra finds the
  path. From every node a last edge runs straight to its nearest goal point when that is visible.
* **Time.** ``t = length / v_max``. A path through a door adds, per door, the request
  (``door_request_s``, the robot stops at once at the speed limits) and the opening time
  ``|door| / door_speed``. Every subset of doors (up to ``max_door_subsets``) is tried open, the
  others closed, and the fastest is kept.
* **Events.** By default every event is applied first (walls added and removed, doors closed or
  opened), so the oracle plans in the maze the robot ends up facing; ``events: initial`` plans in
  the world as it starts.

Pure: :func:`oracle` depends only on its arguments (no global cache); parameters are read from
``oracle.yaml`` beside this module.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString, Point as ShPoint, Polygon
from shapely import affinity
from shapely.ops import nearest_points

from mazebt import yamlsource
from mazebt.robot.config import RobotConfig, load_robot_config
from mazebt.simulator.config import SimConfig, load_sim_config
from mazebt.simulator.world import Door, World
from mazebt.validate import Checker

DEFAULT_PATH = Path(str(resources.files("mazebt.simulator") / "oracle.yaml"))

Point = tuple[float, float]


@dataclass(frozen=True)
class OracleParams:
    """Oracle settings (documented defaults in ``oracle.yaml``)."""

    margin_m: float
    quad_segs: int
    goal_headings: int
    door_request_s: float
    max_door_subsets: int
    events: str


@dataclass(frozen=True)
class OracleResult:
    """The known-map lower bound of one world.

    ``length_m``/``time_s`` are None when no collision-free path leads out; ``reason`` says why.
    """

    length_m: float | None
    time_s: float | None
    through_doors: tuple[str, ...] = ()
    path: tuple[Point, ...] = ()
    reason: str = ""
    details: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def solvable(self) -> bool:
        return self.length_m is not None

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary (rounded to 0.1 mm / 1 ms)."""
        out: dict[str, Any] = {
            "length_m": None if self.length_m is None else round(self.length_m, 4),
            "time_s": None if self.time_s is None else round(self.time_s, 3),
            "through_doors": list(self.through_doors),
            "path": [[round(x, 4), round(y, 4)] for x, y in self.path],
        }
        if self.reason:
            out["reason"] = self.reason
        out.update(self.details)
        return out


def load_oracle_params(path: str | Path | None = None) -> OracleParams:
    """Oracle settings from YAML (the packaged defaults when ``path`` is None)."""
    if path is None:
        return _default_params()
    return _parse_params(Path(path))


@functools.lru_cache(maxsize=1)
def _default_params() -> OracleParams:
    return _parse_params(DEFAULT_PATH)


def _parse_params(path: Path) -> OracleParams:
    data, source = yamlsource.load(path)
    c = Checker(source)
    names = list(OracleParams.__dataclass_fields__)
    top = c.mapping((), data, required=names)
    c.raise_if_any()
    margin = c.number(("margin_m",), top["margin_m"], minimum=0.0, maximum=0.05)
    quad = c.integer(("quad_segs",), top["quad_segs"], minimum=1)
    headings = c.integer(("goal_headings",), top["goal_headings"], minimum=1)
    request = c.number(("door_request_s",), top["door_request_s"], minimum=0.0)
    subsets = c.integer(("max_door_subsets",), top["max_door_subsets"], minimum=2)
    events = c.string(("events",), top["events"])
    if events is not None and events not in ("final", "initial"):
        c.fail(("events",), f"expected 'final' or 'initial', got {events!r}")
    c.raise_if_any()
    return OracleParams(margin, quad, headings, request, subsets, events)  # type: ignore[arg-type]


# ---- the world the oracle plans in -----------------------------------------------------------
def planning_state(world: World, events: str = "final") -> tuple[list, dict[str, Door], set[str]]:
    """Walls (segments), doors by id and the ids of doors already open, after the events.

    Args:
        world: the maze.
        events: ``final`` applies every event in file order, ``initial`` ignores them.
    """
    walls: dict[object, tuple] = {(w.id or ("_", i)): w.segment for i, w in enumerate(world.walls)}
    doors = {d.id: d for d in world.doors}
    open_ids: set[str] = set()
    if events == "final":
        for i, ev in enumerate(world.events):
            for j, w in enumerate(ev.add_walls):
                walls[w.id or ("_e", i, j)] = w.segment
            for wid in ev.remove_walls:
                walls.pop(wid, None)
            open_ids.difference_update(ev.close_doors)
            open_ids.update(ev.open_doors)
    return list(walls.values()), doors, open_ids


def goal_region(exit_poly: Polygon, length: float, width: float, headings: int) -> Polygon:
    """Centre positions where the ``length x width`` footprint fits inside ``exit_poly``.

    Union over ``headings`` headings theta_k = k pi / headings of
    ``E (-) R(theta_k) = intersection over corners q of (E - q)`` (exact for a convex E, a
    superset otherwise, which keeps the bound a lower bound).
    """
    hx, hy = length / 2, width / 2
    parts = []
    for k in range(headings):
        th = math.pi * k / headings
        c, s = math.cos(th), math.sin(th)
        region = exit_poly
        for qx, qy in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)):
            region = region.intersection(
                affinity.translate(exit_poly, -(c * qx - s * qy), -(s * qx + c * qy)))
        if not region.is_empty:
            parts.append(region)
    if not parts:
        return Polygon()
    return shapely.union_all(parts)


def oracle(world: World, robot_config: RobotConfig | None = None,
           sim_config: SimConfig | None = None, params: OracleParams | None = None) -> OracleResult:
    """The shortest collision-free way out and its time at the speed limits.

    Args:
        world: the maze (already validated).
        robot_config: footprint and ``v_max`` (defaults from robot.yaml).
        sim_config: ``door_speed_mps`` (defaults from sim.yaml).
        params: oracle settings (defaults from oracle.yaml).

    Returns:
        The fastest of: the path with the doors as they stand, and paths with some closed doors
        opened (paying request and opening time). ``length_m`` None when there is no way out.
    """
    robot_config = robot_config or load_robot_config()
    sim_config = sim_config or load_sim_config()
    params = params or load_oracle_params()
    fp = robot_config.footprint
    v_max = robot_config.limits.v_max
    door_speed = sim_config.rules.door_speed_mps
    radius = min(fp.length, fp.width) / 2 + params.margin_m

    walls, doors, open_ids = planning_state(world, params.events)
    goal = goal_region(Polygon(world.exit), fp.length, fp.width, params.goal_headings)
    if goal.is_empty:
        return OracleResult(None, None, reason="the footprint does not fit inside the exit polygon")
    closed = [d for d in doors if d not in open_ids]
    if 2 ** len(closed) <= params.max_door_subsets:
        subsets = [s for k in range(len(closed) + 1) for s in itertools.combinations(closed, k)]
    else:  # too many doors to try each combination: all closed, or all open
        subsets = [(), tuple(closed)]

    best: OracleResult | None = None
    for opened in subsets:
        blocking = walls + [doors[d].segment for d in closed if d not in opened]
        found = shortest_path(blocking, world.start[:2], goal, radius, params.quad_segs)
        if found is None:
            continue
        length, path = found
        line = LineString(path) if len(path) > 1 else None
        crossed = tuple(d for d in opened
                        if line is not None and line.intersects(LineString(doors[d].segment)))
        if len(crossed) < len(opened):
            continue  # the same path is found by the subset that opens only `crossed`
        wait = sum(params.door_request_s + _seg_len(doors[d].segment) / door_speed
                   for d in crossed)
        t = length / v_max + wait
        if best is None or t < best.time_s:  # type: ignore[operator]
            best = OracleResult(length, t, crossed, tuple(path),
                                details={"door_wait_s": round(wait, 3)})
    if best is None:
        return OracleResult(None, None, reason="no collision-free path from the start to the exit"
                            + (" (even with every door open)" if doors else ""))
    return best


def _seg_len(seg) -> float:
    (x1, y1), (x2, y2) = seg
    return math.hypot(x2 - x1, y2 - y1)


def inflated_obstacles(segments, radius: float, quad_segs: int):
    """Union of the segments inflated by ``radius`` (inscribed round caps and joins)."""
    if not segments:
        return Polygon()
    lines = shapely.linestrings(np.asarray(segments, dtype=float).reshape(-1, 2, 2))
    union = shapely.union_all(shapely.buffer(lines, radius, quad_segs=quad_segs))
    # Walls that almost meet (rounded coordinates of a rotated maze) leave micro-edges in the
    # union; they would make the tangent test below meaningless, so drop them (10 um).
    return union.simplify(1e-5, preserve_topology=True)


def _convex_vertices(obstacles) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices where the obstacle is convex, with their ring neighbours (prev, next)."""
    pts, prev, nxt = [], [], []
    polys = getattr(obstacles, "geoms", [obstacles])
    for poly in polys:
        if poly.is_empty:
            continue
        poly = shapely.orient_polygons(poly) if hasattr(shapely, "orient_polygons") \
            else shapely.geometry.polygon.orient(poly, 1.0)
        for ring in [poly.exterior, *poly.interiors]:
            r = np.asarray(ring.coords)[:-1]
            if len(r) < 3:
                continue
            p, n = np.roll(r, 1, axis=0), np.roll(r, -1, axis=0)
            # Obstacle on the left of the ring's direction: convex where the turn is a left turn.
            e1, e2 = r - p, n - r
            cross = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
            keep = cross > 1e-12
            pts.append(r[keep])
            prev.append(p[keep])
            nxt.append(n[keep])
    if not pts:
        z = np.zeros((0, 2))
        return z, z, z
    return np.vstack(pts), np.vstack(prev), np.vstack(nxt)


def shortest_path(segments, start: Point, goal: Polygon, radius: float,
                  quad_segs: int = 2, prune: bool = True) -> tuple[float, list[Point]] | None:
    """Shortest path of a disc of ``radius`` from ``start`` into ``goal`` among ``segments``.

    Args:
        prune: drop edges that are not tangent at their end vertices before the visibility test
            (same answer, much faster; False checks every pair, for testing).

    Returns:
        ``(length, [start, ..., end])`` or None when the goal cannot be reached.
    """
    obst = inflated_obstacles(segments, radius, quad_segs)
    inner = obst.buffer(-1e-7) if not obst.is_empty else obst  # touching the boundary is allowed
    shapely.prepare(inner)
    free_goal = goal.difference(obst) if not obst.is_empty else goal
    if free_goal.is_empty:
        return None
    sx, sy = float(start[0]), float(start[1])
    lead: list[Point] = []
    if not obst.is_empty and inner.contains(ShPoint(sx, sy)):
        # Start within the margin of a wall: step to the nearest free point first.
        q = nearest_points(obst.boundary, ShPoint(sx, sy))[0]
        lead = [(sx, sy)]
        sx, sy = q.x, q.y
    if free_goal.contains(ShPoint(sx, sy)) or free_goal.touches(ShPoint(sx, sy)):
        return _finish(lead, [(sx, sy)])

    verts, prev, nxt = _convex_vertices(obst)
    goal_pts = []
    for g in getattr(free_goal, "geoms", [free_goal]):
        if isinstance(g, Polygon) and not g.is_empty:
            goal_pts.append(np.asarray(g.exterior.coords)[:-1])
    goal_pts = np.vstack(goal_pts) if goal_pts else np.zeros((0, 2))
    # Node table: 0 = start, then convex obstacle vertices (tangency-checked), then goal vertices.
    nodes = np.vstack(([[sx, sy]], verts, goal_pts))
    n_v = len(verts)
    is_vert = np.zeros(len(nodes), bool)
    is_vert[1:1 + n_v] = True
    pv = np.vstack(([[sx, sy]], prev, goal_pts))
    nv = np.vstack(([[sx, sy]], nxt, goal_pts))

    i, j = np.triu_indices(len(nodes), k=1)
    d = nodes[j] - nodes[i]

    def tangent(a, other_dir):
        # Both ring neighbours of vertex a lie on one side of the line: sign(cross) agree.
        c1 = other_dir[:, 0] * (pv[a, 1] - nodes[a, 1]) - other_dir[:, 1] * (pv[a, 0] - nodes[a, 0])
        c2 = other_dir[:, 0] * (nv[a, 1] - nodes[a, 1]) - other_dir[:, 1] * (nv[a, 0] - nodes[a, 0])
        return ~is_vert[a] | (c1 * c2 >= -1e-12)

    keep = np.hypot(d[:, 0], d[:, 1]) > 1e-9
    if prune:
        keep &= tangent(i, d) & tangent(j, -d)
    i, j = i[keep], j[keep]
    lines = shapely.linestrings(np.stack((nodes[i], nodes[j]), axis=1))
    clear = ~shapely.intersects(inner, lines) if not obst.is_empty else np.ones(len(i), bool)
    i, j = i[clear], j[clear]
    w = np.hypot(*(nodes[j] - nodes[i]).T)

    g = nx.Graph()
    g.add_weighted_edges_from(zip(i.tolist(), j.tolist(), w.tolist()))
    goal_node = -1
    for k in range(len(nodes) - len(goal_pts), len(nodes)):
        g.add_edge(k, goal_node, weight=0.0)
    # Straight last legs: from every node to its nearest goal point, where that is visible.
    near = shapely.shortest_line(shapely.points(nodes[:1 + n_v]), free_goal)
    ends = shapely.get_coordinates(near).reshape(-1, 2, 2)[:, 1]
    legs = shapely.linestrings(np.stack((nodes[:1 + n_v], ends), axis=1))
    ok = ~shapely.intersects(inner, legs) if not obst.is_empty else np.ones(1 + n_v, bool)
    end_ids = {}
    for k in np.nonzero(ok)[0]:
        e = len(nodes) + len(end_ids)
        end_ids[e] = (float(ends[k, 0]), float(ends[k, 1]))
        g.add_edge(int(k), e, weight=float(math.hypot(*(ends[k] - nodes[k]))))
        g.add_edge(e, goal_node, weight=0.0)
    if 0 not in g:
        return None
    try:
        route = nx.dijkstra_path(g, 0, goal_node)
    except nx.NetworkXNoPath:
        return None
    pts = [end_ids[k] if k in end_ids else (float(nodes[k, 0]), float(nodes[k, 1]))
           for k in route[:-1]]
    return _finish(lead, pts)


def _finish(lead: list[Point], pts: list[Point]) -> tuple[float, list[Point]]:
    path = lead + pts
    length = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(path, path[1:]))
    return length, path
