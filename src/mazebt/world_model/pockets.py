"""Door candidates found in the occupancy grid: dead-end pockets of the course's door size.

The course's door rule (``../shared/reference/facts.md``): a door closes a dead end whose end wall
is ``end_wall_min_m..end_wall_max_m`` long between side walls of at least ``side_wall_min_m``.
Vision finds such a dead end only when the robot faces it; the frontier solver rarely drives to
face a dead end it has already seen the end of, so the grid is searched for the same shape in
all four world directions. For the east-facing case (the others are the grid flipped or
transposed), with O the occupied and F the free cells:

- a *face* cell (r, c) is occupied with the ``k = side_wall_min_m / h`` cells west of it (one
  cell of wall smear skipped) clear: none occupied and at least 70 % seen free;
- a pocket is a run of face cells down a column whose length is the end-wall size, bounded above
  and below by side walls: rows whose cells ``c-k .. c-1`` are mostly not free (occupied, or
  unknown where the laser saw the wall only at a grazing angle) and partly seen occupied (an
  unseen stretch alone is no wall: beside a corridor's long wall it made a "pocket" of the
  corridor itself, which the robot then tried to turn and face).

A pocket whose side walls are mostly not free but hardly seen occupied is *weak*: the world
model keeps it as a candidate tried only when nothing else is left (a door at the end of a long
corridor seen only from the corridor's far end had such side walls, and the run ended no_exit).

A straight wall seen sideways gives a run that is too long or has no side walls; an L bend or a T
leaves a free row beside the run. The stand point is ``stand_m`` in front of the end wall,
mid-width, facing it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mazebt.world_model.occupancy import FREE, OCCUPIED

EAST, NORTH, WEST, SOUTH = 0.0, math.pi / 2, math.pi, -math.pi / 2


@dataclass(frozen=True)
class Pocket:
    """A dead end that may be a door, in grid-window cells and the map frame.

    Args:
        xy: where to stand to ask (map frame) [m].
        facing_rad: map heading that faces the end wall [rad].
        width_m: the end wall's length [m].
        weak: its side walls were mostly not seen free but hardly seen occupied: a candidate
            only when nothing else is left (a side wall seen at a grazing angle from afar
            stays unknown; so does the space beside a corridor's long wall).
    """

    xy: tuple[float, float]
    facing_rad: float
    width_m: float
    weak: bool = False


def find_pockets(classes: np.ndarray, origin: tuple[float, float], cell_m: float,
                 end_wall_min_m: float, end_wall_max_m: float, side_wall_min_m: float,
                 tolerance_m: float, stand_m: float, side_fraction: float = 0.6,
                 side_occupied: float = 0.3, bridge_m: float = 0.0,
                 facings: tuple[float, ...] = (EAST, WEST, NORTH, SOUTH),
                 weak: bool = False) -> list[Pocket]:
    """Every door-sized dead end in a window of the occupancy grid.

    Args:
        classes: UNKNOWN / FREE / OCCUPIED per cell, ``[row = y, col = x]``.
        origin: map position of the window's lower-left corner [m].
        cell_m: cell side [m].
        end_wall_min_m, end_wall_max_m, side_wall_min_m, tolerance_m: the door rule's sizes.
        stand_m: distance from the end wall to the stand point [m].
        side_fraction: share of a side wall's cells that must not be free.
        side_occupied: share of a side wall's cells that must be seen occupied.
        bridge_m: stretches of the end wall up to this long still unknown, with the interior
            seen free in front of them, do not break it [m].
        facings: only pockets facing these ways (``EAST``, ``WEST``, ``NORTH``, ``SOUTH``): a
            caller may spread one search over several calls, each direction's a quarter.
        weak: also return the pockets whose side walls fail only ``side_occupied``, flagged.

    Returns:
        The pockets found.
    """
    occ = classes == OCCUPIED
    free = classes == FREE
    out: list[Pocket] = []
    rows, cols = occ.shape
    # Each facing searches the window as an east-facing view: as it is (EAST), reversed (WEST),
    # transposed (NORTH) or both (SOUTH). A view is made contiguous once (the many passes below
    # over a transposed or reversed view iterated strided, most of their cost), and the running
    # counts along its rows are computed once per orientation: a row read backwards counts
    # ``C[-1] - C[::-1]`` of the same row read forwards.
    masks: dict[bool, tuple[np.ndarray, np.ndarray]] = {}
    counts: dict[bool, tuple[np.ndarray, np.ndarray]] = {}

    def view(transposed: bool, flip: bool):
        if transposed not in masks:
            o, f = (occ.T, free.T) if transposed else (occ, free)
            masks[transposed] = (np.ascontiguousarray(o), np.ascontiguousarray(f))
            counts[transposed] = (_running(masks[transposed][1]),
                                  _running(masks[transposed][0]))
        (o, f), (fc, oc) = masks[transposed], counts[transposed]
        if flip:
            return (np.ascontiguousarray(o[:, ::-1]), np.ascontiguousarray(f[:, ::-1]),
                    fc[:, -1:] - fc[:, ::-1], oc[:, -1:] - oc[:, ::-1])
        return o, f, fc, oc

    # (facing, (transposed, reversed), map from view (row, col) to window (row, col))
    views = (
        (EAST, (False, False), lambda r, c: (r, c)),
        (WEST, (False, True), lambda r, c: (r, cols - 1 - c)),
        (NORTH, (True, False), lambda r, c: (c, r)),
        (SOUTH, (True, True), lambda r, c: (rows - 1 - c, r)),
    )
    k = max(2, int(math.ceil(side_wall_min_m / cell_m)))
    lo = (end_wall_min_m - tolerance_m) / cell_m
    hi = (end_wall_max_m + tolerance_m) / cell_m
    stand = int(round(stand_m / cell_m))
    bridge = int(round(bridge_m / cell_m))
    for facing, how, back in views:
        if facing not in facings:
            continue
        o, f, fi, ocum = view(*how)
        for r, c, r0, r1, strong in _runs(o, f, k, lo, hi, side_fraction, side_occupied, bridge,
                                          weak=weak, fi=fi, ocum=ocum):
            sr, sc = back(int(round((r0 + r1) / 2)), c - stand)
            x = origin[0] + (sc + 0.5) * cell_m
            y = origin[1] + (sr + 0.5) * cell_m
            out.append(Pocket((x, y), facing, (r1 - r0 + 1) * cell_m, not strong))
    return out


def _running(mask: np.ndarray) -> np.ndarray:
    """Running counts of ``mask`` along its rows with a leading 0: ``C[:, j]`` counts the
    first j cells of each row."""
    out = np.zeros((mask.shape[0], mask.shape[1] + 1), dtype=np.int32)
    np.cumsum(mask, axis=1, dtype=np.int32, out=out[:, 1:])
    return out


def _runs(o: np.ndarray, f: np.ndarray, k: int, lo: float, hi: float, side_fraction: float,
          side_occupied: float, bridge: int = 0, interior_free: float = 0.7, weak: bool = False,
          fi: np.ndarray | None = None, ocum: np.ndarray | None = None):
    """East-facing pockets in one view: (row, col, first row, last row, strong) of each end
    wall; with ``weak`` also those whose side walls fail only the ``side_occupied`` share.
    ``fi`` and ``ocum``: the running counts of ``f`` and ``o`` along the rows (see
    :func:`_running`), when the caller has them."""
    rows, cols = o.shape
    if cols < k + 3 or rows < 3:
        return
    if fi is None:
        fi = _running(f)
    if ocum is None:
        ocum = _running(o)
    # Side walls: cells not seen free (a side wall seen only at a grazing angle is often
    # unknown in places; a free row beside the run is an opening, not a wall).
    # (every cell is free or not: the running count of the others is the column less fi)
    oi = np.arange(cols + 1, dtype=np.int32) - fi
    # Columns c = k+2 .. cols-1. The interior F[r, c-k-1 .. c-2]: no occupied cell and at
    # least interior_free of it seen free (a few unknown cells between beams must not break the
    # end wall's run). (Column slices c - 1 and c - k - 1 of the running counts.)
    free_n = fi[:, k + 1:cols - 1] - fi[:, 1:cols - k - 1]
    occ_n = ocum[:, k + 1:cols - 1] - ocum[:, 1:cols - k - 1]
    interior = (occ_n == 0) & (free_n >= interior_free * k)
    face = np.zeros_like(o)
    face[:, k + 2:] = o[:, k + 2:] & interior

    def share(cums: tuple[np.ndarray, ...], r: np.ndarray, col: np.ndarray) -> list[np.ndarray]:
        """Per running count in ``cums``, the share of the cells col-k .. col-1 of row r it
        counts (float32; 0 outside the window and left of the columns searched), at the given
        cells only."""
        ok = (r >= 0) & (r < rows) & (col >= k + 2)
        rr, cc = np.where(ok, r, 0), np.where(ok, col, k)
        return [np.where(ok, ((cum[rr, cc] - cum[rr, cc - k]) / k).astype(np.float32),
                         np.float32(0.0)) for cum in cums]

    # A one-row gap in a face run is noise unless that row is a side wall (a thin wall between
    # two pockets must keep them apart). Side wall: the share of cells not seen free.
    gr, gc = np.nonzero(~face[1:-1] & face[:-2] & face[2:])
    gr += 1
    gap = share((oi,), gr, gc)[0] < side_fraction
    face[gr[gap], gc[gap]] = True
    # Up to ``bridge`` end-wall cells still unknown (hit once, seen from afar) with the interior
    # free in front of them extend a run of face cells, between two runs or up to a side wall
    # (which the side-wall test below then requires).
    unseen = np.zeros_like(o)
    unseen[:, k + 2:] = ~(o[:, k + 2:] | f[:, k + 2:]) & interior
    grown = face.copy()
    for g in range(1, min(bridge, rows - 1) + 1):
        stretch = unseen[:rows - g + 1].copy()             # unseen at r .. r + g - 1
        for j in range(1, g):
            stretch &= unseen[j:rows - g + 1 + j]
        after = np.zeros_like(stretch)                     # face at r - 1: extend downwards
        after[1:] = face[:rows - g]
        before = np.zeros_like(stretch)                    # face at r + g: extend upwards
        before[:rows - g] = face[g:]
        ext = stretch & (after | before)
        for j in range(g):
            grown[j:rows - g + 1 + j] |= ext
    face = grown
    # Runs down each column, all columns at once: +1 where a run starts, -1 after it ends.
    # (Built transposed, one row per column, so that nonzero walks it contiguously.)
    edges = np.diff(np.hstack([np.zeros((cols, 1), np.int8), face.T.astype(np.int8),
                               np.zeros((cols, 1), np.int8)]), axis=1)
    sc, sr = np.nonzero(edges == 1)        # column-major: starts and ends pair up in order
    _, er = np.nonzero(edges == -1)
    er = er - 1
    n = er - sr + 1
    ok = (n >= lo) & (n <= hi)
    sc, sr, er = sc[ok], sr[ok], er[ok]
    # The two rows on either side of each run: side walls (not free), and seen occupied (the
    # four rows of every run in one batch).
    m = len(sr)
    side_not_free, side_occ = share((oi, ocum), np.concatenate((sr - 2, sr - 1, er + 1, er + 2)),
                                    np.tile(sc, 4))
    below = np.maximum(side_not_free[:m], side_not_free[m:2 * m])
    above = np.maximum(side_not_free[2 * m:3 * m], side_not_free[3 * m:])
    walled = (below >= side_fraction) & (above >= side_fraction)
    seen_below = np.maximum(side_occ[:m], side_occ[m:2 * m])
    seen_above = np.maximum(side_occ[2 * m:3 * m], side_occ[3 * m:])
    strong = walled & (seen_below >= side_occupied) & (seen_above >= side_occupied)
    keep = walled if weak else strong
    for r0, r1, col, st in zip(sr[keep], er[keep], sc[keep], strong[keep]):
        yield (int(r0) + int(r1)) // 2, int(col), int(r0), int(r1), bool(st)
