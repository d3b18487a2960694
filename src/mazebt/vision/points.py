"""From a laser scan to clean beams and points: the first step of every vision function."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mazebt.robot.messages import LaserScan
from mazebt.vision.config import ScanConfig


@dataclass(frozen=True)
class Beams:
    """A scan's beams after dropout handling, in the robot frame (x forward, y left).

    Args:
        angles: beam angles theta_i [rad], ``(n,)``.
        ranges: ranges r_i [m], ``(n,)``; for freeing space: a dropout is filled with its nearest
            valid neighbours' smaller range, a beam that returned nothing reads ``inf``, and an
            unreadable beam (0 or NaN with no valid neighbour) reads ``nan``.
        hit: beams whose original reading is a valid return, ``(n,)`` bool.
        x, y: the valid returns as points, x_i = r_i cos(theta_i), y_i = r_i sin(theta_i).
        range_max: the laser's largest valid range [m].
    """

    angles: np.ndarray
    ranges: np.ndarray
    hit: np.ndarray
    x: np.ndarray
    y: np.ndarray
    range_max: float

    @property
    def count(self) -> int:
        return int(self.hit.sum())


def beams_from_scan(scan: LaserScan, cfg: ScanConfig) -> Beams:
    """Split a scan into valid returns, dropouts and real "no return" beams.

    Args:
        scan: the laser scan (any reading outside [range_min, range_max] is invalid).
        cfg: scan settings (dropout neighbourhood).

    Returns:
        The :class:`Beams`. Never raises for NaN, inf or an empty scan.
    """
    raw = np.asarray(scan.ranges, dtype=float)
    n = len(raw)
    angles = scan.angle_min + scan.angle_increment * np.arange(n)
    with np.errstate(invalid="ignore"):
        hit = np.isfinite(raw) & (raw >= scan.range_min) & (raw <= scan.range_max)
        far = (raw > scan.range_max) | np.isposinf(raw)   # nothing within range in that direction
    r = np.where(hit, raw, np.inf)
    k = cfg.dropout_neighbours
    if k > 0 and n > 0 and not hit.all():
        # Nearest valid range among the k neighbours on each side (min keeps freeing conservative).
        pad = np.pad(r, k, constant_values=np.inf)
        win = np.lib.stride_tricks.sliding_window_view(pad, 2 * k + 1)
        near = win.min(axis=1)
        dropout = ~hit & np.isfinite(near)
        r = np.where(dropout, near, r)
        unreadable = ~hit & ~dropout & ~far
    else:
        unreadable = ~hit & ~far
    r = np.where(unreadable, np.nan, r)
    xs = raw[hit] * np.cos(angles[hit])
    ys = raw[hit] * np.sin(angles[hit])
    return Beams(angles, r, hit, xs, ys, float(scan.range_max))
