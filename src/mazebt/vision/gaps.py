"""A way out seen: a run of beams that return nothing, wide enough for the robot.

Inside a closed maze every beam hits a wall within the laser's 10 m, so a run of consecutive
beams without a return can only look out through the exit (or past the far end of a corridor
challenge). The run is framed by the returns just before and after it; its width is the distance
between those two points, its place their midpoint. It only counts when the straight way to it is
clear (no return in a band as wide as the robot), so a gap seen past a corner is not taken.
"""

from __future__ import annotations

import math

import numpy as np

from mazebt.runs import true_runs
from mazebt.vision.config import WayOutConfig
from mazebt.vision.perception import WayOut
from mazebt.vision.points import Beams


def way_out(beams: Beams, cfg: WayOutConfig) -> WayOut | None:
    """The widest opening to the outside, or None.

    Args:
        beams: the scan's beams (``inf`` range: no return).
        cfg: minimum run length and width.

    Returns:
        Bearing, distance and width of the opening's mouth (robot frame), or None.
    """
    none = np.isinf(beams.ranges)
    if not none.any():
        return None
    best = None
    r = beams.ranges
    for start, stop in zip(*true_runs(none)):
        if stop - start < cfg.min_beams or start == 0 or stop >= len(r):
            continue  # too short (dropouts), or running off the field of view: no framed mouth
        a0, a1 = beams.angles[start - 1], beams.angles[stop]
        r0, r1 = r[start - 1], r[stop]
        if not (math.isfinite(r0) and math.isfinite(r1)):
            continue
        p0 = (r0 * math.cos(a0), r0 * math.sin(a0))
        p1 = (r1 * math.cos(a1), r1 * math.sin(a1))
        width = math.hypot(p1[0] - p0[0], p1[1] - p0[1])
        mx, my = (p0[0] + p1[0]) / 2, (p0[1] + p1[1]) / 2
        dist = math.hypot(mx, my)
        if width < cfg.min_width_m or dist > cfg.max_distance_m:
            continue
        if not _clear(beams, mx / dist, my / dist, dist, cfg.clear_half_width_m):
            continue  # seen past a corner: the straight way to it is blocked
        if best is None or width > best.width_m:
            best = WayOut(math.atan2(my, mx), dist, width)
    return best


def _clear(beams: Beams, ux: float, uy: float, dist: float, half_width: float) -> bool:
    """No return inside the band of ``half_width`` along the way to the mouth (unit u, dist)."""
    t = beams.x * ux + beams.y * uy
    lateral = np.abs(beams.x * uy - beams.y * ux)
    return not bool(np.any((t > 0.0) & (t < dist - 0.05) & (lateral < half_width)))
