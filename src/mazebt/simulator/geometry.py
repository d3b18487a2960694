"""Geometry kernels of the simulator: laser ray casting and footprint clearance.

Walls are an ``(N, 4)`` array of segments ``[x1, y1, x2, y2]``. Both kernels are vectorised with
numpy and start with a bounding-box broad phase, so their cost follows the walls near the robot,
not the size of the maze.

Ray casting works per wall instead of per beam: a segment seen from the laser covers an interval
of beam angles; only those beams are intersected with the segment's line, and each beam keeps the
nearest hit. With ``K`` (wall, beam) pairs in view the cost is O(N + K) instead of O(N * beams).
"""

from __future__ import annotations

import functools
import math

import numpy as np
from shapely.geometry import Polygon

TWO_PI = 2.0 * math.pi
# Corner signs of a box, counter-clockwise from (+x, +y), as (4, 1) columns for broadcasting.
_CORNER_X = np.array([[1.0], [-1.0], [-1.0], [1.0]])
_CORNER_Y = np.array([[1.0], [1.0], [-1.0], [-1.0]])
# Angle offsets of a segment's beam interval: as is, one turn earlier, one turn later; (3, 1).
_TURNS = np.array([[0.0], [-TWO_PI], [TWO_PI]])


def footprint_polygon(footprint, pose) -> Polygon:
    """The footprint rectangle at ``pose = (x, y, theta)`` as a shapely polygon."""
    return Polygon(footprint_corners(footprint.length / 2, footprint.width / 2, pose))


def footprint_corners(hx: float, hy: float, pose) -> np.ndarray:
    """World coordinates (4, 2) of a ``2hx`` by ``2hy`` rectangle at ``pose``."""
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    # Corner (lx, ly) = (+-hx, +-hy) goes to (x + c lx - s ly, y + s lx + c ly); in scalar
    # arithmetic, since this runs every physics step.
    cx, sx, cy, sy = c * hx, s * hx, c * hy, s * hy
    return np.array([[x + cx - sy, y + sx + cy], [x - cx - sy, y - sx + cy],
                     [x - cx + sy, y - sx - cy], [x + cx + sy, y + sx - cy]])


def near(segs: np.ndarray, x: float, y: float, radius: float) -> np.ndarray:
    """The segments whose bounding box comes within ``radius`` (Chebyshev) of ``(x, y)``."""
    if len(segs) == 0:
        return segs
    x1, y1, x2, y2 = segs[:, 0], segs[:, 1], segs[:, 2], segs[:, 3]
    m = ((np.minimum(x1, x2) <= x + radius) & (np.maximum(x1, x2) >= x - radius)
         & (np.minimum(y1, y2) <= y + radius) & (np.maximum(y1, y2) >= y - radius))
    return segs[m]


def raycast(
    segs: np.ndarray,
    x: float,
    y: float,
    angle0: float,
    increment: float,
    beams: int,
    max_range: float,
) -> np.ndarray:
    """Exact distances along ``beams`` rays from ``(x, y)`` to the nearest segment.

    Args:
        segs: walls, ``(N, 4)``.
        x, y: ray origin (the laser) in the world frame.
        angle0: world angle of the first beam [rad].
        increment: angle between consecutive beams [rad], positive.
        beams: number of beams.
        max_range: hits beyond this are dropped.

    Returns:
        ``(beams,)`` distances; ``inf`` where a beam hits nothing within ``max_range``.
    """
    out = np.full(beams, np.inf)
    x0, y0, x1, y1 = _extent(segs)
    if x - max_range <= x0 and x1 <= x + max_range and y - max_range <= y0 and y1 <= y + max_range:
        s = segs        # all of them are within range (a maze smaller than the laser's reach)
    else:
        s = near(segs, x, y, max_range)
    if len(s) == 0:
        return out
    ax, ay = s[:, 0] - x, s[:, 1] - y
    bx, by = s[:, 2] - x, s[:, 3] - y
    # Angular interval [lo, lo + span] of each segment, relative to the first beam.
    ra = np.mod(np.arctan2(ay, ax) - angle0, TWO_PI)
    rb = np.mod(np.arctan2(by, bx) - angle0, TWO_PI)
    d = np.mod(rb - ra, TWO_PI)
    flip = d > math.pi
    lo = np.where(flip, rb, ra)
    span = np.where(flip, TWO_PI - d, d)
    # Segment line n . p = c with unit normal n; a beam with direction u hits at t = c / (n . u).
    ex, ey = bx - ax, by - ay
    inv_len = 1.0 / np.hypot(ex, ey)
    nx, ny = -ey * inv_len, ex * inv_len
    c = nx * ax + ny * ay
    # Beam index intervals; a segment may also wrap past 2*pi back onto the first beams, and a
    # field of view wider than 2*pi (allowed up to 6.4 rad) sees it again one turn later.
    # The copy one turn later can only reach a beam when the field of view spans 2*pi.
    eps = 1e-9
    turns = _TURNS if TWO_PI / increment - 1e-6 <= beams - 1 else _TURNS[:2]
    lo_i = ((lo + turns) / increment).ravel()
    hi_i = (((lo + span) + turns) / increment).ravel()
    i0 = np.maximum(np.ceil(lo_i - eps), 0).astype(np.int64)
    i1 = np.minimum(np.floor(hi_i + eps), beams - 1).astype(np.int64)
    counts = np.maximum(i1 - i0 + 1, 0)
    total = int(counts.sum())
    if total == 0:
        return out
    owner = np.repeat(np.arange(len(counts)) % len(s), counts)
    starts = np.cumsum(counts) - counts
    beam = np.repeat(i0 - starts, counts) + np.arange(total)
    phi = angle0 + _steps(increment, beams)
    cu, su = np.cos(phi), np.sin(phi)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = c[owner] / (nx[owner] * cu[beam] + ny[owner] * su[beam])
    t[~(t >= 0)] = np.inf
    np.minimum.at(out, beam, t)
    out[out > max_range] = np.inf
    return out


_extent_of: list = [None, (0.0, 0.0, 0.0, 0.0)]   # the last segment array and its extent


def _extent(segs: np.ndarray) -> tuple[float, float, float, float]:
    """``(x_min, y_min, x_max, y_max)`` over all end points. Kept for the last read-only array
    asked (the simulator passes the same one until its obstacles change)."""
    if segs is not _extent_of[0] or segs.flags.writeable:
        if len(segs) == 0:
            ext = (math.inf, math.inf, -math.inf, -math.inf)
        else:
            xs, ys = segs[:, 0::2], segs[:, 1::2]
            ext = (float(xs.min()), float(ys.min()), float(xs.max()), float(ys.max()))
        _extent_of[:] = [segs, ext]
    return _extent_of[1]


@functools.lru_cache(maxsize=8)
def _steps(increment: float, beams: int) -> np.ndarray:
    """``increment * k`` for k = 0..beams-1 (the beam angles less the first), cached."""
    out = increment * np.arange(beams)
    out.setflags(write=False)
    return out


def rectangle_clearance(segs: np.ndarray, pose, hx: float, hy: float, radius: float) -> float:
    """Distance from a ``2hx`` x ``2hy`` rectangle at ``pose`` to the nearest segment.

    Returns 0 when a segment touches or crosses the rectangle, and ``radius`` when no segment comes
    within ``radius`` of the rectangle's centre (the broad phase).
    """
    x, y, th = pose
    s = near(segs, x, y, radius + math.hypot(hx, hy))
    if len(s) == 0:
        return radius
    c, sn = math.cos(th), math.sin(th)
    if len(s) <= _FEW_SEGMENTS:
        return _clearance_few(s.tolist(), x, y, c, sn, hx, hy, radius)
    # Segment end points in the rectangle's frame, p' = R(-theta) (p - (x, y)); column 0 holds the
    # first end point of every segment, column 1 the second (whole-array operations: the call
    # count, not the arithmetic, is what costs at a few dozen segments).
    d = s - (x, y, x, y)
    dx, dy = d[:, 0::2], d[:, 1::2]
    px = c * dx + sn * dy
    py = -sn * dx + c * dy
    px1, py1, px2, py2 = px[:, 0], py[:, 0], px[:, 1], py[:, 1]
    # Separating-axis test on x, y and the segment normal.
    ex, ey = px2 - px1, py2 - py1
    overlap_x = (np.minimum(px1, px2) <= hx) & (np.maximum(px1, px2) >= -hx)
    overlap_y = (np.minimum(py1, py2) <= hy) & (np.maximum(py1, py2) >= -hy)
    overlap_n = np.abs(ex * py1 - ey * px1) <= hx * np.abs(ey) + hy * np.abs(ex)
    if np.any(overlap_x & overlap_y & overlap_n):
        return 0.0
    # Disjoint convex shapes: the closest pair has a vertex of one of them. Segment end points to
    # the box: |max(|p| - h, 0)|; box corners q to the segments: |p1 + u e - q| with
    # u = clip((q - p1) . e / |e|^2, 0, 1), all four corners at once by broadcasting.
    to_box = np.hypot(np.maximum(np.abs(px) - hx, 0.0), np.maximum(np.abs(py) - hy, 0.0))
    len2 = ex * ex + ey * ey
    qx, qy = hx * _CORNER_X, hy * _CORNER_Y
    u = np.minimum(np.maximum(((qx - px1) * ex + (qy - py1) * ey) / len2, 0.0), 1.0)
    to_corner = np.hypot(px1 + u * ex - qx, py1 + u * ey - qy)
    return float(min(to_box.min(), to_corner.min(), radius))


_FEW_SEGMENTS = 24   # up to this many near segments, plain floats beat numpy's per-call cost


def _clearance_few(segs: list, x: float, y: float, c: float, sn: float, hx: float, hy: float,
                   radius: float) -> float:
    """:func:`rectangle_clearance` for a few segments, the same tests segment by segment."""
    best = radius
    corners = ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))
    for x1, y1, x2, y2 in segs:
        dx1, dy1, dx2, dy2 = x1 - x, y1 - y, x2 - x, y2 - y
        px1, py1 = c * dx1 + sn * dy1, -sn * dx1 + c * dy1
        px2, py2 = c * dx2 + sn * dy2, -sn * dx2 + c * dy2
        ex, ey = px2 - px1, py2 - py1
        if (min(px1, px2) <= hx and max(px1, px2) >= -hx and min(py1, py2) <= hy
                and max(py1, py2) >= -hy
                and abs(ex * py1 - ey * px1) <= hx * abs(ey) + hy * abs(ex)):
            return 0.0
        for px, py in ((px1, py1), (px2, py2)):
            best = min(best, math.hypot(max(abs(px) - hx, 0.0), max(abs(py) - hy, 0.0)))
        len2 = ex * ex + ey * ey
        for qx, qy in corners:
            u = 0.0 if len2 == 0.0 else min(max(((qx - px1) * ex + (qy - py1) * ey) / len2, 0.0),
                                             1.0)
            best = min(best, math.hypot(px1 + u * ex - qx, py1 + u * ey - qy))
    return best


def point_segment_distance(px: float, py: float, seg) -> float:
    """Euclidean distance from a point to a segment ``((x1, y1), (x2, y2))``."""
    (x1, y1), (x2, y2) = seg
    ex, ey = x2 - x1, y2 - y1
    u = ((px - x1) * ex + (py - y1) * ey) / (ex * ex + ey * ey)
    u = min(1.0, max(0.0, u))
    return math.hypot(x1 + u * ex - px, y1 + u * ey - py)
