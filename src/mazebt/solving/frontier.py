"""Frontier solver: drive to the cheapest place where known free space meets the unknown.

The laser sees up to 10 m, so most dead ends are known to be dead ends before the robot gets
there: they leave no frontier. What is left are the mouths of unseen corridors and the edge of
open spaces. The solver plans on the occupancy grid (:mod:`mazebt.world_model.occupancy`):

- *traversable* cells are known free with clearance ``c >= c_min`` to the nearest occupied cell
  (the body's half width plus a margin: the holonomic base can always drive sideways through);
- a step between neighbouring cells a, b costs its length times
  ``f = 1 + k_narrow * clip((c_pref - c) / (c_pref - c_min), 0, 1)`` (mean of a and b), so paths
  keep to the middle of corridors;
- unknown islands of at most ``max_hole_cells`` are gaps between beams and count as free;
- *frontier* cells are traversable cells with an unknown 4-neighbour, grouped 8-connected; groups
  smaller than ``min_frontier_cells`` are not worth a drive;
- Dijkstra from the robot's cell gives the path cost g(n) to every cell; a frontier group is worth
  ``g + heading_cost_m * |turn| / pi`` at its cheapest cell (turning round costs time), and the
  group the robot is already heading for gets ``keep_goal_m`` off (no dithering between equals):
  that is every group with a cell within ``keep_goal_radius_m`` of the last goal, since a
  frontier's cheapest cell shifts as the laser sees more of it;
- a door candidate not yet tried competes at ``g + door_cost_m + door_known_cost_m * k``, k the
  fraction of the strip behind its end wall the laser has already seen (``keep_goal_m`` off
  for the one already aimed at, as for a frontier): a door is worth trying
  when the frontiers left are farther away than that, or when none is left, and one that would
  only open onto known space comes last;
- every target gets ``outward_bias`` metres cheaper per metre it lies from the start (the exit
  is on the maze's boundary); a frontier group reaching out of the box of the occupied cells
  (space seen through the exit) gets ``outside_bonus_m`` off, and the path to it goes on out,
  ``outside_out_m`` beyond the outline; once a door opened, targets not
  beyond it cost ``near_side_cost_m`` more.

:func:`plan` is a pure function of the grid, the robot's position and the door candidates.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from mazebt.validate import flat_numbers
from mazebt.world_model.occupancy import (FREE, OCCUPIED, UNKNOWN, OccupancyGrid, box_lines,
                                          occupied_box)

DEFAULT_PATH = Path(str(resources.files("mazebt.solving") / "frontier.yaml"))


@dataclass(frozen=True)
class FrontierConfig:
    """Frontier-solver parameters; defaults documented in ``frontier.yaml``."""

    clearance_min_m: float
    clearance_pref_m: float
    narrow_cost: float
    min_frontier_cells: int
    max_hole_cells: int
    coarsen: int
    heading_cost_m: float
    keep_goal_m: float
    keep_goal_radius_m: float
    door_cost_m: float
    door_known_cost_m: float
    door_beyond_m: float
    door_enclosed_bonus_m: float
    door_enclosed_min_m2: float
    door_enclosed_gap_m: float
    outline_side_seen: float
    door_outside_cost_m: float
    door_outside_wall_m: float
    inner_unknown_cost_m: float
    near_side_cost_m: float
    outside_bonus_m: float
    outside_margin_m: float
    outside_out_m: float
    outside_reach_m: float
    outward_bias: float
    start_search_m: float
    path_step_m: float
    avoid_m: float


_NUMBERS = ("clearance_min_m", "clearance_pref_m", "narrow_cost", "heading_cost_m",
            "keep_goal_m", "keep_goal_radius_m", "door_cost_m", "door_known_cost_m",
            "door_beyond_m", "door_enclosed_bonus_m", "door_enclosed_min_m2",
            "door_enclosed_gap_m", "outline_side_seen", "door_outside_cost_m",
            "door_outside_wall_m", "inner_unknown_cost_m", "near_side_cost_m", "outside_bonus_m",
            "outside_margin_m", "outside_out_m", "outside_reach_m", "outward_bias",
            "start_search_m", "path_step_m", "avoid_m")


def load_frontier_config(path: str | Path | None = None) -> FrontierConfig:
    """Load and validate a frontier-solver configuration (the packaged default when None).

    Raises:
        UserError: listing every problem with its key path and line.
    """
    return _default() if path is None else _load(Path(path))


@functools.lru_cache(maxsize=1)
def _default() -> FrontierConfig:
    return _load(DEFAULT_PATH)


def _load(path: Path) -> FrontierConfig:
    values, c = flat_numbers(path, _NUMBERS, ("min_frontier_cells", "max_hole_cells", "coarsen"),
                             minimum=0.0)
    if values["clearance_pref_m"] <= values["clearance_min_m"]:
        c.fail(("clearance_pref_m",), "must be larger than clearance_min_m")
    if values["path_step_m"] <= 0:
        c.fail(("path_step_m",), "must be positive")
    if values["outline_side_seen"] > 1:
        c.fail(("outline_side_seen",), "is a fraction: at most 1")
    c.raise_if_any()
    return FrontierConfig(**values)


@dataclass(frozen=True)
class DoorSite:
    """A door candidate to try: where to stand and which way the door is.

    Args:
        node: its junction-graph node.
        xy: the place to stand (the dead end's decision point) in the map frame [m].
        facing_rad: map-frame heading that faces the end wall [rad].
    """

    node: str
    xy: tuple[float, float]
    facing_rad: float


@dataclass(frozen=True)
class Target:
    """Where the solver sends the robot.

    Args:
        kind: ``"frontier"`` or ``"door"``.
        xy: the goal in the map frame [m].
        cost_m: its score (path cost plus the terms above) [m].
        door: the door site when ``kind == "door"``.
        cells: size of the frontier group (0 for a door).
        outside: a frontier group reaching out of the box of the occupied cells (seen through
            the exit).
    """

    kind: str
    xy: tuple[float, float]
    cost_m: float
    door: DoorSite | None = None
    cells: int = 0
    outside: bool = False


@dataclass(frozen=True)
class Plan:
    """A target and the path to it.

    Args:
        target: where it leads.
        path: ``(N, 2)`` map-frame points from the robot to the goal.
        length_m: the path's length [m].
        clearance: ``(N,)`` wall clearance at each path point [m].
    """

    target: Target
    path: np.ndarray
    length_m: float
    clearance: np.ndarray


_STEPS = ((0, 1, 1.0), (1, 0, 1.0), (1, 1, math.sqrt(2.0)), (1, -1, math.sqrt(2.0)))
_CROSS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=bool)


@dataclass(frozen=True)
class _Lattice:
    """The cells planned on: lower-left corner (x0, y0) of cell (0, 0), cell side h, shape."""

    x0: float
    y0: float
    h: float
    rows: int
    cols: int

    def cell(self, x: float, y: float) -> tuple[int, int]:
        return int(math.floor((y - self.y0) / self.h)), int(math.floor((x - self.x0) / self.h))

    def xy(self, flat: np.ndarray | int):
        r, c = np.divmod(np.asarray(flat), self.cols)
        return self.x0 + (c + 0.5) * self.h, self.y0 + (r + 0.5) * self.h

    def box(self, xy, r: int) -> tuple[int, int, int, int, int, int] | None:
        """``(iy, ix, y0, y1, x0, x1)``: the cell of map point ``xy`` and the rows and columns
        within ``r`` cells of it, clipped to the lattice; None when none is left."""
        iy, ix = self.cell(*xy)
        y0, y1 = max(0, iy - r), min(self.rows, iy + r + 1)
        x0, x1 = max(0, ix - r), min(self.cols, ix + r + 1)
        return None if y0 >= y1 or x0 >= x1 else (iy, ix, y0, y1, x0, x1)


def plan(grid: OccupancyGrid, start: tuple[float, float], heading: float,
         doors: tuple[DoorSite, ...] = (), config: FrontierConfig | None = None,
         previous: Target | None = None,
         avoid: tuple[tuple[float, float], ...] = (),
         opened: tuple[DoorSite, ...] = ()) -> Plan | None:
    """The cheapest frontier or door candidate and the path to it.

    Args:
        grid: the occupancy grid (map frame).
        start: the robot's position [m].
        heading: the robot's heading [rad].
        doors: door candidates not yet tried.
        config: solver parameters (packaged defaults when None).
        previous: the target of the last plan (for hysteresis).
        avoid: goals the robot could not reach lately: targets within ``avoid_m`` are skipped.
        opened: door candidates that opened: targets not on the far side of one (not reached
            through it) cost ``near_side_cost_m`` more.

    Returns:
        The plan, or None when no frontier and no door candidate can be reached.
    """
    cfg = config or load_frontier_config()
    costs = _path_costs(grid, start, cfg)
    if costs is None:
        return None
    cls, clearance, trav, lat, dist, pred = costs
    rows, cols = lat.rows, lat.cols

    candidates: list[tuple[float, Target, int]] = []
    far = _far_side(cls, trav, lat, opened) if opened and cfg.near_side_cost_m > 0 else None

    def near_side(cell: int) -> float:
        return 0.0 if far is None or far.flat[cell] else cfg.near_side_cost_m

    box = occupied_box(cls)                         # the outline, as far as walls were seen
    half = grid.n * grid.cell_m / 2                 # the grid is centred at the start
    home = (grid.origin[0] + half, grid.origin[1] + half)

    def outward(xy) -> float:
        return -cfg.outward_bias * math.dist(xy, home)

    near_unknown = ndimage.binary_dilation(cls == UNKNOWN, structure=_CROSS)
    reached = np.isfinite(dist).reshape(rows, cols)
    frontier = trav & near_unknown & reached
    if frontier.any():
        labels, n = ndimage.label(frontier, structure=np.ones((3, 3), dtype=bool))
        flat_labels = labels.ravel()
        idx = np.flatnonzero(flat_labels)
        sizes = np.bincount(flat_labels[idx], minlength=n + 1)
        # The cheapest cell of each group: sort by cost, keep each label's first occurrence.
        order = idx[np.argsort(dist[idx], kind="stable")]
        _, first = np.unique(flat_labels[order], return_index=True)
        min_cells = max(1, int(math.ceil(cfg.min_frontier_cells / cfg.coarsen)))
        kept = _labels_near(labels, lat, previous.xy, cfg.keep_goal_radius_m) \
            if previous is not None and previous.kind == "frontier" else set()
        outside = _labels_outside(labels, box, int(round(cfg.outside_margin_m / lat.h))) \
            if cfg.outside_bonus_m > 0 else set()
        inner = _inner_unknown_labels(cls, labels, n, box) \
            if cfg.inner_unknown_cost_m > 0 else np.zeros(n + 1, dtype=bool)
        for cell in order[first]:
            lab = flat_labels[cell]
            if sizes[lab] < min_cells:
                continue
            x, y = lat.xy(cell)
            xy = (float(x), float(y))
            if any(math.dist(xy, q) < cfg.avoid_m for q in avoid):
                continue
            score = float(dist[cell]) + _turn_cost(start, heading, xy, cfg) + near_side(cell) \
                + outward(xy)
            if lab in kept:
                score -= cfg.keep_goal_m
            if lab in outside:
                score -= cfg.outside_bonus_m
            if inner[lab]:
                score += cfg.inner_unknown_cost_m
            candidates.append((score, Target("frontier", xy, score, cells=int(sizes[lab]),
                                              outside=lab in outside), cell))
    outline = _outline(cls, box, int(round(cfg.door_enclosed_gap_m / (2 * lat.h)))) \
        if doors and (cfg.door_enclosed_bonus_m > 0 or cfg.door_outside_cost_m > 0) else None
    enclosed = _enclosed_unknown(cls, reached, outline,
                                 cfg.door_enclosed_min_m2 / lat.h ** 2, cfg.outline_side_seen) \
        if outline is not None and cfg.door_enclosed_bonus_m > 0 else None
    for door in doors:
        if any(math.dist(door.xy, q) < cfg.avoid_m for q in avoid):
            continue
        cell = _nearest_reached(dist, lat, door.xy, radius=int(math.ceil(0.3 / lat.h)))
        if cell is None:
            continue
        score = float(dist[cell]) + cfg.door_cost_m + \
            cfg.door_known_cost_m * _known_beyond(cls, lat, door, cfg.door_beyond_m) + \
            near_side(cell) + outward(door.xy)
        if enclosed is not None and _strip(enclosed, lat, door, cfg.door_beyond_m).any():
            score -= cfg.door_enclosed_bonus_m
        if outline is not None and cfg.door_outside_cost_m > 0 and \
                _behind_outer_wall(outline, lat, door, cfg.outline_side_seen,
                                   cfg.door_outside_wall_m):
            score += cfg.door_outside_cost_m
        if previous is not None and previous.door is not None and \
                previous.door.node == door.node:
            score -= cfg.keep_goal_m        # the door already aimed at: kept like a frontier
        candidates.append((score, Target("door", door.xy, score, door=door), cell))
    if not candidates:
        return None
    score, target, cell = min(candidates, key=lambda c: c[0])
    path, cells = _path(lat, pred, cell, cfg.path_step_m)
    clear = clearance.ravel()[cells]
    if target.kind == "door":
        path = np.vstack([path, np.asarray(target.xy)[None, :]])
        clear = np.append(clear, clear[-1])
    elif target.outside and cfg.outside_out_m > 0:
        # The frontier seen out through the exit: the way on ends beyond the outline, not at
        # the frontier (a robot stopped there, half out, gave it up: gen_maze_69, 51, 39).
        out = _out_point(cls, box, lat, target.xy, cfg.outside_out_m, cfg.outside_reach_m)
        if out is not None:
            path = np.vstack([path, np.asarray(out)[None, :]])
            clear = np.append(clear, clear[-1])
    length = float(np.sum(np.hypot(*np.diff(path, axis=0).T))) if len(path) > 1 else 0.0
    return Plan(target, path, length, clear)


def plan_to(grid: OccupancyGrid, start: tuple[float, float], goal: tuple[float, float],
            config: FrontierConfig | None = None) -> Plan | None:
    """The cheapest path (same costs as :func:`plan`) to the reachable cell nearest ``goal``
    (within 0.5 m), as a plan whose target is that goal; None when none is reachable."""
    cfg = config or load_frontier_config()
    costs = _path_costs(grid, start, cfg)
    if costs is None:
        return None
    cls, clearance, trav, lat, dist, pred = costs
    cell = _nearest_reached(dist, lat, goal, radius=int(math.ceil(0.5 / lat.h)))
    if cell is None:
        return None
    path, cells = _path(lat, pred, cell, cfg.path_step_m)
    length = float(np.sum(np.hypot(*np.diff(path, axis=0).T))) if len(path) > 1 else 0.0
    return Plan(Target("frontier", (float(goal[0]), float(goal[1])), float(dist[cell])), path,
                length, clearance.ravel()[cells])


def _path_costs(grid: OccupancyGrid, start, cfg: FrontierConfig):
    """The planning lattice and the path costs from ``start`` over it: ``(classes, clearance,
    traversable, lattice, dist, pred)`` (dist and pred flat, per cell), or None when the grid
    is empty or no traversable cell is near the start."""
    win = grid.window(margin=2 * cfg.coarsen)
    if win is None:
        return None
    cls, clearance, lat = _planning_cells(grid, win, cfg)
    trav = (cls == FREE) & (clearance >= cfg.clearance_min_m)
    s_cell = _start_cell(lat, trav, start, cfg.start_search_m)
    if s_cell is None:
        return None
    span = cfg.clearance_pref_m - cfg.clearance_min_m
    factor = 1.0 + cfg.narrow_cost * np.clip((cfg.clearance_pref_m - clearance) / span, 0.0, 1.0)
    dist, pred = _dijkstra(trav, factor, s_cell, lat.h)
    return cls, clearance, trav, lat, dist, pred


def _planning_cells(grid: OccupancyGrid, win, cfg: FrontierConfig):
    """Classes and wall clearance [m] of the cells planned on, and their lattice.

    Clearance is measured on the grid's own cells; with ``coarsen = f`` the planner works on
    f x f blocks: occupied if any cell is, free if all are, unknown otherwise, and the block's
    clearance is its cells' smallest (never optimistic).
    """
    fine = grid.classes(win)
    _fill_holes(fine, cfg.max_hole_cells)
    h = grid.cell_m
    clear = ndimage.distance_transform_edt(fine != OCCUPIED) * h
    x0, y0 = grid.origin[0] + win[2] * h, grid.origin[1] + win[0] * h
    f = cfg.coarsen
    if f == 1:
        return fine, clear, _Lattice(x0, y0, h, *fine.shape)
    rows, cols = fine.shape[0] // f, fine.shape[1] // f
    # Reduce over the f * f strided views of the blocks' cells: ten times quicker than numpy's
    # reductions over the axes of a 4-d reshape. The classes are ordered UNKNOWN < FREE <
    # OCCUPIED, so a block is free when its least cell is and occupied when its largest is.
    cells = [fine[i:rows * f:f, j:cols * f:f] for i in range(f) for j in range(f)]
    lo, hi = np.minimum.reduce(cells), np.maximum.reduce(cells)
    cls = np.full((rows, cols), UNKNOWN, dtype=np.uint8)
    cls[lo == FREE] = FREE
    cls[hi == OCCUPIED] = OCCUPIED
    clearance = np.minimum.reduce([clear[i:rows * f:f, j:cols * f:f]
                                   for i in range(f) for j in range(f)])
    return cls, clearance, _Lattice(x0, y0, h * f, rows, cols)


def _fill_holes(cls: np.ndarray, max_cells: int) -> None:
    """Small unknown islands inside seen space are gaps between beams: count them free."""
    labels, n = ndimage.label(cls == UNKNOWN)
    if n == 0:
        return
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    small = sizes <= max_cells
    small[0] = False
    # An island touching the window's edge may be the start of the unknown beyond.
    for edge in (labels[0], labels[-1], labels[:, 0], labels[:, -1]):
        small[edge] = False
    cls[small[labels]] = FREE


def _start_cell(lat: _Lattice, trav: np.ndarray, start, radius_m: float) -> int | None:
    """The robot's cell, or the nearest traversable cell within ``radius_m`` (flat; None if none)."""
    return _nearest_cell(trav, lat, start, max(1, int(math.ceil(radius_m / lat.h))))


def _nearest_cell(mask: np.ndarray, lat: _Lattice, xy, radius: int) -> int | None:
    """The cell of ``mask`` (rows x cols) nearest to map point ``xy`` within ``radius`` cells
    (flat), or None."""
    box = lat.box(xy, radius)
    if box is None:
        return None
    iy, ix, y0, y1, x0, x1 = box
    sub = mask[y0:y1, x0:x1]
    if not sub.any():
        return None
    yy, xx = np.nonzero(sub)
    k = int(np.argmin((yy + y0 - iy) ** 2 + (xx + x0 - ix) ** 2))
    return int((yy[k] + y0) * lat.cols + xx[k] + x0)


def _dijkstra(trav: np.ndarray, factor: np.ndarray, source: int, h: float):
    """Path costs [m] and predecessors over the traversable cells (8-connected)."""
    rows, cols = trav.shape
    ids = np.arange(rows * cols).reshape(rows, cols)
    a_list, b_list, w_list = [], [], []
    for dy, dx, length in _STEPS:
        ya, yb = (slice(0, rows - dy), slice(dy, rows))
        if dx >= 0:
            xa, xb = slice(0, cols - dx), slice(dx, cols)
        else:
            xa, xb = slice(-dx, cols), slice(0, cols + dx)
        both = trav[ya, xa] & trav[yb, xb]
        a_list.append(ids[ya, xa][both])
        b_list.append(ids[yb, xb][both])
        w_list.append(length * h * 0.5 * (factor[ya, xa][both] + factor[yb, xb][both]))
    a, b, w = np.concatenate(a_list), np.concatenate(b_list), np.concatenate(w_list)
    n = rows * cols
    # The CSR arrays directly (rows by a stable sort of the edges' first cell): what
    # coo_matrix(...).tocsr() builds, in 0.25 instead of 0.43 ms.
    order = np.argsort(a, kind="stable")
    indptr = np.zeros(n + 1, dtype=np.int32)
    np.cumsum(np.bincount(a, minlength=n), out=indptr[1:])
    m = csr_matrix((w[order], b[order].astype(np.int32), indptr), shape=(n, n))
    dist, pred = dijkstra(m, directed=False, indices=source, return_predecessors=True)
    return dist, pred


def _labels_near(labels: np.ndarray, lat: _Lattice, xy, radius_m: float) -> set[int]:
    """The labels (non-zero) of the cells within ``radius_m`` of map point ``xy``."""
    box = lat.box(xy, int(math.ceil(radius_m / lat.h)))
    if box is None:
        return set()
    iy, ix, y0, y1, x0, x1 = box
    yy, xx = np.mgrid[y0:y1, x0:x1]
    near = np.hypot(yy - iy, xx - ix) * lat.h <= radius_m
    found = labels[y0:y1, x0:x1][near]
    return set(int(v) for v in np.unique(found[found > 0]))


def _labels_outside(labels: np.ndarray, box: tuple[int, int, int, int] | None,
                    margin: int) -> set[int]:
    """The labels (non-zero) with a cell more than ``margin`` cells outside ``box``, the bounding
    box of the occupied cells: free space beyond every wall seen, which only beams that returned
    nothing (through the exit) clear."""
    if box is None:
        return set()
    r0, r1, c0, c1 = box[0] - margin, box[1] + margin, box[2] - margin, box[3] + margin
    found = np.concatenate([labels[:max(r0, 0)].ravel(), labels[r1 + 1:].ravel(),
                            labels[:, :max(c0, 0)].ravel(), labels[:, c1 + 1:].ravel()])
    return set(int(v) for v in np.unique(found[found > 0]))


def _out_point(cls: np.ndarray, box: tuple[int, int, int, int] | None, lat: _Lattice, xy,
               out_m: float, reach_m: float):
    """The point ``out_m`` beyond the side of ``box`` (the occupied cells' bounding box) that
    ``xy`` lies farthest out of (or nearest inside, by at most ``reach_m``), straight out from
    ``xy``; None when ``xy`` is deeper inside or already that far out, or an occupied cell lies
    on the way."""
    if box is None:
        return None
    h = lat.h
    east, north, west, south = box_lines(box, lat.x0, lat.y0, h)
    x, y = xy
    beyond = (x - east, y - north, west - x, south - y)
    side = int(np.argmax(beyond))
    if beyond[side] < -reach_m or beyond[side] >= out_m:
        return None
    out = ((east + out_m, y), (x, north + out_m), (west - out_m, y), (x, south - out_m))[side]
    n = max(2, int(math.ceil(math.dist(xy, out) / (0.5 * h))) + 1)
    for px, py in zip(np.linspace(x, out[0], n), np.linspace(y, out[1], n)):
        iy, ix = lat.cell(px, py)
        if 0 <= iy < lat.rows and 0 <= ix < lat.cols and cls[iy, ix] == OCCUPIED:
            return None
    return (float(out[0]), float(out[1]))


def _nearest_reached(dist: np.ndarray, lat: _Lattice, xy, radius: int) -> int | None:
    """The reachable cell nearest to map point ``xy`` within ``radius`` cells (flat), or None."""
    return _nearest_cell(np.isfinite(dist.reshape(lat.rows, lat.cols)), lat, xy, radius)


def _known_beyond(cls: np.ndarray, lat: _Lattice, door: DoorSite, depth_m: float) -> float:
    """The fraction of the cells behind a door candidate's end wall that the laser has seen.

    The robot stands about 0.4 m before the end wall; the strip from 0.55 m to
    ``0.55 + depth_m`` ahead of that place, 0.4 m wide, is what an opened door would show.
    Where it is already known (seen from elsewhere, or walls), the door leads nowhere new.
    """
    strip = _strip(cls, lat, door, depth_m)
    # Cells outside the window were never touched by a beam: unknown.
    return 0.0 if strip.size == 0 else \
        float(np.count_nonzero(strip != UNKNOWN)) / _strip_cells(lat, depth_m)


def _strip_cells(lat: _Lattice, depth_m: float) -> int:
    return len(np.arange(0.55, 0.55 + depth_m + 1e-9, lat.h)) * \
        len(np.arange(-0.2, 0.2 + 1e-9, lat.h))


def _strip(values: np.ndarray, lat: _Lattice, door: DoorSite, depth_m: float) -> np.ndarray:
    """The values of the lattice cells behind a door candidate's end wall (``_known_beyond``'s
    strip) that lie inside the lattice."""
    c, s = math.cos(door.facing_rad), math.sin(door.facing_rad)
    along = np.arange(0.55, 0.55 + depth_m + 1e-9, lat.h)
    across = np.arange(-0.2, 0.2 + 1e-9, lat.h)
    a, b = np.meshgrid(along, across)
    x = door.xy[0] + c * a - s * b
    y = door.xy[1] + s * a + c * b
    ix = np.floor((x - lat.x0) / lat.h).astype(np.intp)
    iy = np.floor((y - lat.y0) / lat.h).astype(np.intp)
    inside = (ix >= 0) & (ix < lat.cols) & (iy >= 0) & (iy < lat.rows)
    return values[iy[inside], ix[inside]]


@dataclass(frozen=True)
class _Outline:
    """The maze's outline as far as walls were seen: the box ``(row0, row1, col0, col1)`` of
    the occupied lattice cells, the walls grown by the gap closed (``wall``), and the fraction
    of each side of the box (south, north, west, east) that is wall (``sides``)."""

    box: tuple[int, int, int, int]
    wall: np.ndarray
    sides: dict[str, float]

    def edge(self, side: str) -> tuple:
        return _edge(self.box, side)


def _edge(box: tuple[int, int, int, int], side: str) -> tuple:
    """The index of one side's row or column of ``box``: ``"S"``, ``"N"``, ``"W"`` or ``"E"``."""
    r0, r1, c0, c1 = box
    return {"S": (r0, slice(c0, c1 + 1)), "N": (r1, slice(c0, c1 + 1)),
            "W": (slice(r0, r1 + 1), c0), "E": (slice(r0, r1 + 1), c1)}[side]


def _outline(cls: np.ndarray, box: tuple[int, int, int, int] | None,
             close: int) -> _Outline | None:
    """The outline of the walls seen (None before any), walls grown by ``close`` cells so that
    the holes beams grazing a wall leave in it still close it."""
    if box is None:
        return None
    wall = cls == OCCUPIED
    if close > 0:
        wall = ndimage.binary_dilation(wall, structure=np.ones((3, 3), dtype=bool),
                                       iterations=close)
    return _Outline(box, wall, {k: float(wall[_edge(box, k)].mean()) for k in "SNWE"})


def _enclosed_unknown(cls: np.ndarray, reached: np.ndarray, outline: _Outline,
                      min_cells: float, side_seen: float) -> np.ndarray | None:
    """Cells of the regions inside the outline that the robot's free space does not border,
    of at least ``min_cells`` cells; None when there are none.

    Every place of a maze can be reached, so space walled in on every side, with no frontier
    into it, lies behind a door (or inside a closed island). A region reaching a side of the
    outline that is less than ``side_seen`` wall is open: that side may not be the outer wall
    yet (gen_maze_41: unknown above inner walls, the outer wall not seen). The robot's free
    space is every free cell connected (4-connected, walls excepted) to a cell it can drive to
    (``reached``); free cells seen through a gap beyond a wall (past a door panel's edge) belong
    to the region they lie in.
    """
    r0, r1, c0, c1 = outline.box
    wall = outline.wall
    free = (cls == FREE) & ~wall
    parts, _ = ndimage.label(free, structure=_CROSS)
    ours = np.isin(parts, np.unique(parts[reached & free]))
    ours &= parts > 0
    region = np.zeros(cls.shape, dtype=bool)
    region[r0:r1 + 1, c0:c1 + 1] = ~wall[r0:r1 + 1, c0:c1 + 1] & ~ours[r0:r1 + 1, c0:c1 + 1]
    labels, n = ndimage.label(region, structure=_CROSS)
    if n == 0:
        return None
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    open_ = np.zeros(n + 1, dtype=bool)
    open_[0] = True
    open_[labels[ndimage.binary_dilation(ours, structure=_CROSS)]] = True
    for side, seen in outline.sides.items():
        if seen < side_seen:
            open_[labels[outline.edge(side)]] = True
    keep = (~open_) & (sizes >= min_cells)
    return keep[labels] if keep.any() else None


def _behind_outer_wall(outline: _Outline, lat: _Lattice, door: DoorSite, side_seen: float,
                       wall_m: float) -> bool:
    """Whether a door candidate's end wall is the outer wall: the strip's first row behind it
    lies beyond a side of the outline that is at least ``side_seen`` wall, and the end wall is
    part of one straight wall along that side at least ``wall_m`` long. Inner walls in line at
    the edge of what was seen leave gaps between them (gen_maze_51: the real door, at the edge,
    waited 60 s); the outer wall runs on. A door leads on inside the maze; behind the outer wall
    is the outside."""
    c, s = math.cos(door.facing_rad), math.sin(door.facing_rad)
    iy, ix = lat.cell(door.xy[0] + 0.65 * c, door.xy[1] + 0.65 * s)
    r0, r1, c0, c1 = outline.box
    side = "E" if c > 0.7 else "W" if c < -0.7 else "N" if s > 0.7 else "S"
    beyond = {"E": ix > c1, "W": ix < c0, "N": iy > r1, "S": iy < r0}[side]
    if not beyond or outline.sides[side] < side_seen:
        return False
    line = outline.wall[outline.edge(side)]
    at = (iy - r0) if side in "EW" else (ix - c0)
    at = int(np.clip(at, 0, len(line) - 1))
    if not line[at]:
        return False
    gaps = np.flatnonzero(~line)
    lo = gaps[gaps < at].max(initial=-1) + 1
    hi = gaps[gaps > at].min(initial=len(line))
    return (hi - lo) * lat.h >= wall_m


def _inner_unknown_labels(cls: np.ndarray, labels: np.ndarray, n: int,
                          box: tuple[int, int, int, int] | None) -> np.ndarray:
    """Per frontier group (``labels``, 1..n; index 0 unused): True when every unknown region it
    borders lies inside the outline, reaching none of its edges.

    Such a frontier opens onto a shadow behind a wall end, a corner or a room walled round,
    while the maze's unexplored part reaches the outline (gen_maze_9: the robot drove round a
    shadow for 40 s while the real door waited). Regions are 4-connected; a frontier cell
    borders the region of its 4-neighbours (the highest label, where two meet).
    """
    out = np.zeros(n + 1, dtype=bool)
    if box is None:
        return out
    r0, r1, c0, c1 = box
    unknown = cls == UNKNOWN
    inside = np.zeros_like(unknown)
    inside[r0 + 1:r1, c0 + 1:c1] = unknown[r0 + 1:r1, c0 + 1:c1]
    regions, m = ndimage.label(unknown, structure=_CROSS)
    if m == 0:
        return out
    reaches_edge = np.zeros(m + 1, dtype=bool)
    reaches_edge[np.unique(regions[unknown & ~inside])] = True
    reaches_edge[0] = False
    beside = ndimage.grey_dilation(regions, footprint=_CROSS)
    leads_on = np.zeros(n + 1, dtype=bool)
    cells = labels > 0
    np.logical_or.at(leads_on, labels[cells], reaches_edge[beside[cells]])
    out[1:] = ~leads_on[1:]
    return out


def _far_side(cls: np.ndarray, trav: np.ndarray, lat: _Lattice,
              opened: tuple[DoorSite, ...]) -> np.ndarray | None:
    """The traversable cells on the far side of the doors that opened (rows x cols, bool): those
    connected to the space behind a door's end wall without crossing the door's line. None when
    no door's far side is known or it is also reached round the door (a loop bypasses it).

    The door's line is cut across the gap it left: from the middle of the end wall (0.4 m past
    the stand point) outward until a wall, 0.3 to 0.55 m past the stand point, at most 0.8 m to
    either side; the cut cells are on neither side.
    """
    far = np.zeros(trav.shape, dtype=bool)
    found = False
    h = lat.h

    def cell(door, a, b):
        c, s = math.cos(door.facing_rad), math.sin(door.facing_rad)
        iy, ix = lat.cell(door.xy[0] + c * a - s * b, door.xy[1] + s * a + c * b)
        return (iy, ix) if 0 <= iy < lat.rows and 0 <= ix < lat.cols else None

    for door in opened:
        free = trav.copy()
        for along in np.arange(0.30, 0.55 + 1e-9, 0.5 * h):
            for sign in (1.0, -1.0):
                for across in np.arange(0.0, 0.8 + 1e-9, 0.5 * h):
                    rc = cell(door, along, sign * across)
                    if rc is None or cls[rc] == OCCUPIED:
                        break
                    free[rc] = False
        labels, _ = ndimage.label(free)

        def first_label(alongs):
            for a in alongs:
                rc = cell(door, a, 0.0)
                if rc is not None and labels[rc] > 0:
                    return labels[rc]
            return 0

        beyond = first_label(np.arange(0.6, 1.2 + 1e-9, 0.5 * h))
        before = first_label(np.arange(0.25, -0.5 - 1e-9, -0.5 * h))
        if beyond == 0 or beyond == before:
            continue
        far |= labels == beyond
        found = True
    return far if found else None


def _turn_cost(start, heading: float, xy, cfg: FrontierConfig) -> float:
    dx, dy = xy[0] - start[0], xy[1] - start[1]
    if math.hypot(dx, dy) < 1e-6:
        return 0.0
    turn = abs(math.remainder(math.atan2(dy, dx) - heading, math.tau))
    return cfg.heading_cost_m * turn / math.pi


def _path(lat: _Lattice, pred: np.ndarray, cell: int, step_m: float
          ) -> tuple[np.ndarray, np.ndarray]:
    """The cell chain from the start to ``cell`` as map points thinned to about ``step_m``, and
    their cells (flat)."""
    chain = [cell]
    while pred[chain[-1]] >= 0:
        chain.append(int(pred[chain[-1]]))
    chain.reverse()
    x, y = lat.xy(np.asarray(chain))
    pts = np.column_stack([x, y])
    keep = max(1, int(round(step_m / lat.h)))
    idx = list(range(0, len(pts), keep))
    if idx[-1] != len(pts) - 1:
        idx.append(len(pts) - 1)
    return pts[idx], np.asarray(chain)[idx]
