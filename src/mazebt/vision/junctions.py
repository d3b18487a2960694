"""Junction analysis on the minimap: corridor walls, side openings, the way ahead, dead ends,
open space, door candidates and the exit.

Everything works in the minimap's aligned frame (x along the corridor the robot faces, y to its
left; the robot at the origin) on whole-grid numpy operations; no loop runs over cells or beams.

Measurements (the seed's a1..a8, made on the grid):

- Corridor walls ``a1`` (left) and ``a2`` (right): the nearest row of occupied cells on each side
  that is at least ``wall_min_m`` long within the wall window; refined to the mean y of the hits
  on it.
- A side opening: columns x where the box (``box_depth_m`` deep, starting ``mouth_offset_m``
  beyond the wall line, and reaching at least ``side_depth_m`` beyond it) holds no occupied cell,
  nothing is occupied between the robot's line and the mouth, and a beam passed the wall line. A
  run of such columns at least ``box_along_m`` long is an opening ``[x_near, x_far]``: the robot's
  box fits into the side path. It counts only when closed on its far side by a wall that
  comes back to the wall line or runs across the box (a wall that merely steps out leaves a shadow
  that looks open: the 2015 maze's "parallel wall offset"), and the grid reaches far enough ahead
  to show that wall for every side path within reach.
- The way ahead: per grid row (fixed y), the first non-free cell along x from a start line; a
  window of rows as wide as the box gives the free length ``F`` that the box can travel. The front
  of a junction is open when ``F >= x_far + front_min_m``.
- Open space: a free square wider than any corridor (summed-area table over the grid).
- Door candidate: a dead end whose end is ``end_wall_min_m..end_wall_max_m`` wide with side walls
  (occupied cells) over at least ``side_wall_min_m`` before the end wall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mazebt.runs import true_runs
from mazebt.vision.config import DoorConfig, JunctionConfig
from mazebt.vision.minimap import FREE, OCCUPIED, Minimap
from mazebt.vision.perception import Corner, Junction, JunctionKind, Opening


@dataclass(frozen=True)
class Run:
    """A side opening along x [m] on one side."""

    side: Opening
    x_near: float
    x_far: float
    lateral: float  # distance from the robot's line to the wall line at the mouth [m]


@dataclass(frozen=True)
class Analysis:
    """The measurements behind a :class:`Junction` (kept for plots and the centring error).

    Args:
        wall_left, wall_right: lateral distances to the corridor walls a1, a2 [m] (None: none).
        runs: all side openings seen.
        front_m: how far the box can travel straight ahead from the robot [m].
        junction: the result.
        door_candidate: the dead end may be a door.
        end_width_m: width at a dead end's end wall [m] (None when not a dead end).
    """

    wall_left: float | None
    wall_right: float | None
    runs: tuple[Run, ...]
    front_m: float
    junction: Junction
    door_candidate: bool
    end_width_m: float | None = None


def corridor_walls(mm: Minimap, cfg: JunctionConfig, occupied: np.ndarray | None = None
                   ) -> tuple[float | None, float | None]:
    """Lateral distances (both >= 0) to the left and right corridor walls, or None.

    ``occupied``: the grid's occupied cells as booleans, when the caller has them already.
    """
    g = mm.grid
    cell = mm.cell
    i_lo, i_hi = mm.ix(cfg.wall_window_m[0]), mm.ix(cfg.wall_window_m[1])
    occ = (occupied if occupied is not None else g == OCCUPIED)[i_lo:i_hi + 1]
    counts = occ.sum(axis=0, dtype=np.int32)      # occupied cells per column j (fixed y)
    need = max(2, int(math.ceil(cfg.wall_min_m / cell)))
    lim = int(math.ceil((cfg.max_corridor_m + 0.1) / cell))
    x_lo, x_hi = cfg.wall_window_m
    hy_w = None                                    # the hits' y inside the window, when needed
    out: list[float | None] = []
    j0, ny = mm.j0, g.shape[1]
    for sign in (1, -1):
        # The columns j0 + sign k, k = 1..lim (inside the grid), nearest first.
        side = counts[j0 + 1:min(j0 + lim, ny - 1) + 1] if sign > 0 else \
            counts[max(j0 - lim, 0):j0][::-1]
        strong = side >= need
        first = int(strong.argmax()) if len(strong) else 0
        if len(strong) == 0 or not strong[first]:
            out.append(None)
            continue
        # The wall's cells spread over neighbouring rows with noise: take the strongest row among
        # the first strong one and the next two, then the mean of the hits within 1.5 cells of it.
        k = first + int(side[first:first + 3].argmax())
        j = j0 + sign * (k + 1)
        yw = (j - mm.j0) * cell
        if hy_w is None:
            hy_w = mm.hy[(mm.hx >= x_lo) & (mm.hx <= x_hi)]
        near = hy_w[np.abs(hy_w - yw) <= 1.5 * cell]
        y = float(near.sum()) / len(near) if len(near) else yw
        out.append(abs(y))
    return _one_corridor(out[0], out[1], cfg)


def _one_corridor(a1: float | None, a2: float | None,
                  cfg: JunctionConfig) -> tuple[float | None, float | None]:
    """Drop walls that cannot bound a corridor holding the robot.

    With ``W_max`` = ``max_corridor_m`` + 0.1 m (the slack of the wall search): walls on both
    sides, farther apart than ``W_max`` and each farther than ``W_max / 2`` from the robot, are
    no corridor walls (a robot in a corridor keeps to its middle part, so one of its walls is
    within ``W_max / 2``): they are the far ends of a crossing area or of a corridor the robot is
    crossing (the 2015 maze's column beside its pillar). Taken as corridor walls, they moved the
    side boxes beyond those far ends and hid the openings beside the robot; without them the side
    boxes start at the robot's body. One near wall and one far wall are kept: that is a room or
    a wide corridor, whose openings lie beyond the far wall (the 2015 maze's open room).
    """
    w_max = cfg.max_corridor_m + 0.1
    if a1 is not None and a2 is not None and a1 + a2 > w_max and min(a1, a2) > w_max / 2:
        return None, None
    return a1, a2


def _masks(mm: Minimap) -> tuple[np.ndarray, np.ndarray]:
    """The grid's occupied and free cells as boolean arrays (computed once per analysis)."""
    return mm.grid == OCCUPIED, mm.grid == FREE


def side_runs(mm: Minimap, wall: float | None, side: Opening, cfg: JunctionConfig,
              masks: tuple[np.ndarray, np.ndarray] | None = None) -> list[Run]:
    """Openings on one side where the box fits (see the module docstring).

    ``masks``: :func:`_masks` of the grid, when the caller has them already.
    """
    g = mm.grid
    occ_g, free_g = masks if masks is not None else _masks(mm)
    cell = mm.cell
    sign = 1 if side is Opening.LEFT else -1
    base = wall if wall is not None else cfg.box_along_m / 2 + cell  # no wall: from the body
    y_m = base + cfg.mouth_offset_m
    # Nothing may be occupied up to side_depth_m beyond the wall line: a wall that merely steps
    # out (the corridor widens; the seed team's "parallel wall offset") is no way out.
    y_d = max(y_m + cfg.box_depth_m, base + cfg.side_depth_m)
    jm = int(round(y_m / cell))
    jd = int(round(y_d / cell))
    if mm.j0 + sign * jd < 0 or mm.j0 + sign * jd >= g.shape[1]:
        return []
    jb = max(1, int(round((base + cell) / cell)))   # first row clear beyond the wall line
    if sign > 0:
        occ_box = occ_g[:, mm.j0 + jm:mm.j0 + jd + 1]
        occ_between = occ_g[:, mm.j0 + 1:mm.j0 + jm]
        free_beyond = free_g[:, mm.j0 + jb:mm.j0 + jd + 1]
    else:
        occ_box = occ_g[:, mm.j0 - jd:mm.j0 - jm + 1]
        occ_between = occ_g[:, mm.j0 - jm + 1:mm.j0]
        free_beyond = free_g[:, mm.j0 - jd:mm.j0 - jb + 1]
    # A column may hold the box when nothing in it (or between the robot and it) is occupied;
    # it is seen open when a beam went through the wall line there (a free cell beyond it). Far
    # or shadowed parts of an opening are unknown rather than free, so a run of possible columns
    # counts once enough of it is seen open.
    between_any = occ_between.any(axis=1)
    possible = ~(occ_box.any(axis=1) | between_any)
    seen = possible & free_beyond.any(axis=1)
    need = int(math.ceil(cfg.box_along_m / cell - 1e-9))
    need_seen = max(1, int(math.ceil(cfg.seen_min_m / cell - 1e-9)))
    # What closes a run on its far side: a side path's far wall comes back to the wall line
    # (occupied cells between the robot and the mouth) or runs across the box (occupied cells in
    # several of its rows). A wall that only steps out fills one or two rows of the box, along x:
    # that is a widening whose shadow behind the step merely looked open. (Seen from afar, a far
    # wall shows only a little of its length too: such an opening is reported once nearer.)
    # "Back at the wall line": up to the box's first row (a far wall whose corridor continues
    # shifted out by up to mouth_offset_m starts there).
    back = between_any | occ_box[:, 0 if sign > 0 else -1]
    nx = g.shape[0]
    close_rows = max(1, int(math.ceil(cfg.close_across_m / cell - 1e-9)))
    runs = []
    seen_sum = None
    for i_s, i_e in _runs(possible):
        if i_e - i_s + 1 < need:
            continue
        if seen_sum is None:
            seen_sum = np.cumsum(seen).tolist()     # seen columns up to and including i
        if seen_sum[i_e] - (seen_sum[i_s - 1] if i_s else 0) < need_seen:
            continue
        end = slice(i_e + 1, i_e + 3)
        across = int(occ_box[end].any(axis=0).sum()) >= close_rows
        # Unclosed (running off the grid) is no side path either: the grid reaches far enough
        # for any side path within reach to show its far wall (ahead_m >= reach + 1.5 m).
        if i_e + 1 >= nx or not (back[end].any() or across):
            continue
        x_near = (i_s - mm.i0) * cell - cell / 2
        x_far = (i_e - mm.i0) * cell + cell / 2
        runs.append(Run(side, x_near, x_far, base))
    return runs


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) index pairs of the True runs of a 1-D mask (``end`` inclusive)."""
    starts, stops = true_runs(mask)
    return list(zip(starts.tolist(), (stops - 1).tolist()))


def front_free(mm: Minimap, x_start: float, y_lo: float, y_hi: float,
               cfg: JunctionConfig, masks: tuple[np.ndarray, np.ndarray] | None = None) -> float:
    """How far [m, from the robot] a band ``front_width_m`` wide runs free along +x from
    ``x_start``.

    Args:
        mm: the minimap.
        x_start: where the band starts [m] (clipped to >= 0: the robot's own position).
        y_lo, y_hi: the band's centre may lie anywhere in [y_lo, y_hi] (y_lo <= 0 <= y_hi).
        cfg: junction settings.
        masks: :func:`_masks` of the grid, when the caller has them already.

    Returns:
        The largest free length over the allowed centres (unknown cells block).
    """
    g = mm.grid
    cell = mm.cell
    w = int(math.ceil(cfg.front_width_m / cell - 1e-9))
    nx_all, ny = g.shape
    if w > ny:
        return 0.0
    # Window s covers columns s..s+w-1, its centre at y = (s + (w-1)/2 - j0) cell; only the
    # columns of allowed windows are looked at.
    half = (w - 1) / 2
    s_lo = max(0, int(math.ceil(y_lo / cell - half + mm.j0 - 1e-9)))
    s_hi = min(ny - w, int(math.floor(y_hi / cell - half + mm.j0 + 1e-9)))
    if s_hi < s_lo:
        return 0.0
    n_cols = s_hi + w - s_lo
    free_g = (masks if masks is not None else _masks(mm))[1]
    i_s = mm.ix(max(x_start, 0.0))
    blocked = ~free_g[i_s:, s_lo:s_lo + n_cols]
    nx = blocked.shape[0]
    # Per grid column j (fixed y): x of the first non-free cell from the start line [m].
    first_i = blocked.argmax(axis=0)
    edge = ~blocked[first_i, np.arange(n_cols)]     # argmax found nothing: free to the edge
    first = (i_s - mm.i0 + first_i) * cell - cell / 2
    if edge.any():
        # Free to the grid's edge: continue with the hits beyond it (the nearest in that
        # column's y band), or nothing at all (inf) -- so far end walls are not missed.
        x_edge = (nx_all - mm.i0) * cell - cell / 2
        beyond = mm.hx >= x_edge - cell
        jj = np.rint(mm.hy[beyond] / cell).astype(np.int64) + (mm.j0 - s_lo)
        okj = (jj >= 0) & (jj < n_cols)
        far = np.full(n_cols, np.inf)
        np.minimum.at(far, jj[okj], mm.hx[beyond][okj])
        first = np.where(edge, far, first)
    # The band's free length is its most blocked column: a running minimum over w columns.
    win = first[:n_cols - w + 1].copy()
    for d in range(1, w):
        np.minimum(win, first[d:d + len(win)], out=win)
    return float(win.max())


# Cell code for open_space's summed-area table, indexed by the cell state (UNKNOWN, FREE, OCCUPIED).
_OPEN_LUT32 = np.array([0, 1, 1 << 16], dtype=np.int32)
_OPEN_LUT64 = _OPEN_LUT32.astype(np.int64)


def open_space(mm: Minimap, cfg: JunctionConfig) -> float | None:
    """Distance to the nearest free square wider than any corridor, ahead and across the
    robot's line (None when there is none within reach)."""
    g = mm.grid
    cell = mm.cell
    s = int(math.ceil(cfg.open_space_m / cell))
    nx, ny = g.shape
    if s > nx or s > ny:
        return None
    # Squares starting from just behind the robot to reach ahead, spanning the robot's line or
    # coming within half the box of it (beside the robot): only the part of the grid they cover
    # is summed.
    i_lo = mm.ix(-cfg.box_depth_m)
    i_hi = min(mm.ix(cfg.reach_m), nx - s)
    side = int(round(cfg.box_along_m / 2 / cell))
    j_lo, j_hi = max(mm.j0 - s + 1 - side, 0), min(mm.j0 + side, ny - s)
    if i_hi < i_lo or j_hi < j_lo:
        return None
    region = g[i_lo:i_hi + s, j_lo:j_hi + s]
    need = cfg.open_space_free_fraction * s * s
    if not _may_hold_square(region == FREE, s, need):
        return None
    # One summed-area table counts both: free cells weigh 1, occupied ones 2**16 (int32 holds
    # any sum: 2**16 times the grid's cell count stays below 2**31 for grids up to 32 768 cells;
    # larger grids use int64).
    big = 1 << 16
    lut = _OPEN_LUT32 if nx * ny < (1 << 15) else _OPEN_LUT64
    code = np.take(lut, region)
    # Window sums separably: along x over the code, then along y over the (smaller) result.
    t = np.zeros((code.shape[0] + 1, code.shape[1]), dtype=code.dtype)
    np.cumsum(code, axis=0, out=t[1:])
    rows_s = t[s:] - t[:-s]                                      # sums over s cells along x
    u = np.zeros((rows_s.shape[0], rows_s.shape[1] + 1), dtype=code.dtype)
    np.cumsum(rows_s, axis=1, out=u[:, 1:])
    box = u[:, s:] - u[:, :-s]                                   # (i_hi-i_lo+1, j_hi-j_lo+1)
    sub = (box < big) & (box >= need)
    rows = np.flatnonzero(sub.any(axis=1))
    if len(rows) == 0:
        return None
    return max(0.0, (i_lo + int(rows[0]) - mm.i0) * cell - cell / 2)


def _may_hold_square(free: np.ndarray, s: int, need: float) -> bool:
    """Whether some ``s`` x ``s`` window of ``free`` may hold ``need`` free cells: a cheap
    necessary test that spares the summed-area table in corridors.

    A window's row holds at most ``min(s, f_i)`` free cells, ``f_i`` the row's free cells across
    the whole region, so a window of rows ``i..i+s-1`` holds at most
    ``sum_i min(s, f_i)`` (likewise for columns); if no s consecutive rows (or columns) reach
    ``need`` this way, no window does.
    """
    for axis in (1, 0):
        per = np.minimum(np.count_nonzero(free, axis=axis), s)
        c = np.cumsum(per)
        best = c[s - 1] if len(c) == s else max(c[s - 1], int((c[s:] - c[:-s]).max()))
        if best < need:
            return False
    return True


def analyse(mm: Minimap, cfg: JunctionConfig, door: DoorConfig) -> Analysis:
    """The nearest decision point beside or ahead of the robot within reach.

    Args:
        mm: the world-aligned minimap.
        cfg: junction settings; door: door-candidate settings.

    Returns:
        The :class:`Analysis` with its :class:`Junction` (kind, openings relative to the robot's
        heading, distance_m, corner dimensions).
    """
    masks = _masks(mm)
    a1, a2 = corridor_walls(mm, cfg, masks[0])
    runs = (side_runs(mm, a1, Opening.LEFT, cfg, masks)
            + side_runs(mm, a2, Opening.RIGHT, cfg, masks))
    # Beside (the robot's centre not yet past the far edge) or ahead within reach.
    # (An opening's near edge is seen late behind the corner: allow half a box of slack.)
    runs = [r for r in runs if r.x_far >= 0.0 and r.x_near <= cfg.reach_m + cfg.box_along_m / 2]
    # The way ahead is a lane the robot reaches by driving on: within its corridor's walls and
    # at most front_lateral_m to either side of its line. (Bounded by the walls alone, a wide
    # crossing area let the band slip 1 m sideways into a corridor beside a pillar ahead.)
    lat = cfg.max_corridor_m / 2
    y_hi = min((a1 if a1 is not None else lat) + cfg.mouth_offset_m, cfg.front_lateral_m)
    y_lo = max(-(a2 if a2 is not None else lat) - cfg.mouth_offset_m, -cfg.front_lateral_m)
    front0 = front_free(mm, 0.0, y_lo, y_hi, cfg, masks)
    runs = [r for r in runs if r.x_near < front0]
    d_open = open_space(mm, cfg)

    group = _nearest_group(runs, cfg.group_gap_m)
    d_group = max(0.0, min(r.x_near for r in group)) if group else math.inf
    if d_open is not None and d_open <= d_group:
        openings = set()
        if front0 >= cfg.open_space_m / 2:
            openings.add(Opening.FRONT)
        openings |= {r.side for r in runs if r.x_near <= cfg.open_space_m / 2}
        j = Junction(JunctionKind.OPEN_SPACE, frozenset(openings), round(d_open, 3))
        return Analysis(a1, a2, tuple(runs), front0, j, False)
    if group:
        x_near = min(r.x_near for r in group)
        x_far = max(r.x_far for r in group)
        front = front_free(mm, x_near, y_lo, y_hi, cfg, masks)
        openings = {r.side for r in group}
        # FRONT: the band runs free, within front_lateral_m of the robot's line, front_min_m
        # (two box depths) beyond the decision point's far edge x_far (the far side of the side
        # openings).
        if front >= x_far + cfg.front_min_m:
            openings.add(Opening.FRONT)
        corners = []
        for side in (Opening.LEFT, Opening.RIGHT):
            rs = [r for r in group if r.side is side]
            if rs:
                r = min(rs, key=lambda q: q.x_near)
                corners.append((side, Corner(round(r.x_near, 3), round(r.x_far, 3),
                                             round(r.x_far - r.x_near, 3), round(r.lateral, 3))))
        j = Junction(JunctionKind.JUNCTION, frozenset(openings), round(d_group, 3),
                     tuple(corners))
        return Analysis(a1, a2, tuple(runs), front0, j, False)
    if front0 - cfg.dead_end_stop_m <= cfg.reach_m:
        dist = max(0.0, front0 - cfg.dead_end_stop_m)
        width, is_door = _door(mm, front0, cfg, door)
        j = Junction(JunctionKind.DEAD_END, frozenset(), round(dist, 3))
        return Analysis(a1, a2, tuple(runs), front0, j, is_door, width)
    j = Junction(JunctionKind.CORRIDOR, frozenset({Opening.FRONT}), 0.0)
    return Analysis(a1, a2, tuple(runs), front0, j, False)


def _nearest_group(runs: list[Run], gap: float) -> list[Run]:
    """The runs (both sides) forming the nearest junction: overlapping or within ``gap``."""
    if not runs:
        return []
    runs = sorted(runs, key=lambda r: r.x_near)
    group = [runs[0]]
    far = runs[0].x_far
    for r in runs[1:]:
        if r.x_near <= far + gap:
            group.append(r)
            far = max(far, r.x_far)
        else:
            break
    return group


def _door(mm: Minimap, front: float, cfg: JunctionConfig,
          door: DoorConfig) -> tuple[float | None, bool]:
    """End-wall width of a dead end and whether it may be a door (course rule sizes)."""
    g = mm.grid
    cell = mm.cell
    if not math.isfinite(front):
        return None, False
    # Rows along the side walls, stopping two cells short of the end wall (its noisy hits).
    i_end = mm.ix(front - 2 * cell)
    i_beg = mm.ix(front - door.side_wall_min_m)
    if i_beg >= i_end:
        return None, False
    rows = g[i_beg:i_end + 1]                 # columns x just before the end wall
    j0 = mm.j0
    blocked = rows != FREE
    left = blocked[:, j0 + 1:]
    right = blocked[:, :j0][:, ::-1]
    nl = np.where(left.any(axis=1), left.argmax(axis=1), -1)
    nr = np.where(right.any(axis=1), right.argmax(axis=1), -1)
    if (nl < 0).any() or (nr < 0).any():
        return None, False
    # The blocking cells must be walls (occupied), not merely unseen.
    idx = np.arange(rows.shape[0])
    wall_l = rows[idx, j0 + 1 + nl] == OCCUPIED
    wall_r = rows[idx, j0 - 1 - nr] == OCCUPIED
    # Width between the first blocked cells' centres, i.e. the wall lines.
    widths = (nl + nr + 2) * cell
    w_sorted = sorted(widths.tolist())
    width = _median(w_sorted)
    tol = door.tolerance_m
    # Noise and dropouts leave some wall cells unseen: most rows must show both walls, and the
    # width must hold steady over most of them.
    spread = _percentile(w_sorted, 90) - _percentile(w_sorted, 10)
    if abs(spread - 2 * tol) <= 1e-9:
        # At the limit itself the rounding of the interpolation decides: numpy's, as always.
        lo, hi = np.percentile(widths, [10, 90])
        spread = float(hi - lo)
    steady = spread <= 2 * tol
    n_rows = len(wall_l)   # (count / rows: np.mean of the booleans, without its overhead)
    walls = int(np.count_nonzero(wall_l)) / n_rows >= door.wall_seen_fraction and \
        int(np.count_nonzero(wall_r)) / n_rows >= door.wall_seen_fraction
    is_door = bool(walls and steady
                   and door.end_wall_min_m - tol <= width <= door.end_wall_max_m + tol)
    return width, is_door


def _median(v: list[float]) -> float:
    """The median of sorted values (the mean of the two middle ones for an even count, as
    ``np.median``; plain floats, as the door check has a handful of rows)."""
    n = len(v)
    return v[n // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2


def _percentile(v: list[float], q: float) -> float:
    """The q-th percentile of sorted values with linear interpolation (``np.percentile``'s
    default): at the virtual index ``i = (n - 1) q / 100``, with ``g = i - floor(i)``,
    ``v_lo + g (v_hi - v_lo)`` (``v_hi - (1 - g) (v_hi - v_lo)`` when ``g >= 1/2``)."""
    n = len(v)
    i = (n - 1) * (q / 100)
    k = math.floor(i)
    if i >= n - 1:
        return v[-1]
    a, b = v[k], v[k + 1]
    g = i - k
    d = b - a
    return b - d * (1 - g) if g >= 0.5 else a + d * g

