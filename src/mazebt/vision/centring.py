"""Centring error e_y in a corridor and exit detection (nothing around the robot).

Centring (the seed's y position error): the left and right bounds are measured ahead of the
robot, not beside it, from the wall hits in the aligned frame. With ``k_left > 0`` the distance to
the left wall and ``k_right < 0`` the (signed) position of the right wall,

    e_y = (k_left + k_right) / 2,

positive when the corridor's centre lies to the robot's left; the corridor skill drives
``v_y = K_y e_y``.
"""

from __future__ import annotations

import numpy as np

from mazebt.vision.config import CentringConfig, ExitConfig
from mazebt.vision.minimap import Minimap
from mazebt.vision.points import Beams


def centre_error(mm: Minimap, wall_left: float | None, wall_right: float | None,
                 cfg: CentringConfig) -> float | None:
    """e_y [m] from the corridor walls' hits ahead of the robot, or None without both walls.

    Args:
        mm: the minimap (its hits in the aligned frame are used, not its cells).
        wall_left, wall_right: the corridor walls' lateral distances from the junction analysis.
        cfg: the window ahead and the band around each wall line.
    """
    if wall_left is None or wall_right is None:
        return None
    x_lo, x_hi = cfg.window_m
    ahead = (mm.hx >= x_lo) & (mm.hx <= x_hi)
    bounds = []
    for y_wall in (wall_left, -wall_right):
        near = np.abs(mm.hy - y_wall) <= cfg.band_m
        sel = near & ahead
        # Beside a side opening the window may hold no wall: then use the wall's whole extent.
        y = mm.hy[sel] if sel.sum() >= 3 else mm.hy[near]
        # (sum / count: the mean without np.mean's per-call overhead; the band drops outliers)
        bounds.append(float(y.sum()) / len(y) if len(y) else y_wall)
    k_left, k_right = bounds
    return 0.5 * (k_left + k_right)


def is_exit(beams: Beams, cfg: ExitConfig) -> bool:
    """True when (almost) no beam returns within ``range_m``: the robot is outside the maze.

    A mostly unreadable scan (0 or NaN readings without valid neighbours) is never an exit, so a
    blinded laser does not look like freedom.
    """
    n = len(beams.ranges)
    if n == 0:
        return False
    r = beams.ranges
    unreadable = np.isnan(r)
    if np.count_nonzero(unreadable) > 0.5 * n:
        return False
    near = beams.hit & (r < cfg.range_m)
    return bool(np.count_nonzero(near) <= cfg.max_fraction * n)
