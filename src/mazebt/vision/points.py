"""From a laser scan to clean beams and points: the first step of every vision function."""

from __future__ import annotations

import functools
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


@functools.lru_cache(maxsize=8)
def _geometry(angle_min: float, increment: float, n: int
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Beam angles and their cosines and sines, cached per scan geometry (it never changes)."""
    angles = angle_min + increment * np.arange(n)
    out = (angles, np.cos(angles), np.sin(angles))
    for a in out:
        a.setflags(write=False)
    return out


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
    angles, cos_a, sin_a = _geometry(float(scan.angle_min), float(scan.angle_increment), n)
    # Comparisons with NaN are False (numpy raises no warning for them).
    hit = (raw >= scan.range_min) & (raw <= scan.range_max)     # NaN and inf fail one test
    all_hit = bool(hit.all())
    k = cfg.dropout_neighbours
    if all_hit:
        r = raw.copy()
    else:
        far = raw > scan.range_max                              # +inf included: no return
        r = np.where(hit, raw, np.inf)
        if k > 0 and n > 0:
            # Nearest valid range among the k neighbours on each side (min keeps freeing
            # conservative): a running minimum over shifted copies, no window view needed.
            near = r.copy()
            for d in range(1, min(k, n - 1) + 1):
                np.minimum(near[d:], r[:-d], out=near[d:])
                np.minimum(near[:-d], r[d:], out=near[:-d])
            dropout = ~hit & np.isfinite(near)
            r = np.where(dropout, near, r)
            unreadable = ~hit & ~dropout & ~far
        else:
            unreadable = ~hit & ~far
        r[unreadable] = np.nan
    if all_hit:
        xs, ys = raw * cos_a, raw * sin_a
    else:
        rh = raw[hit]
        xs, ys = rh * cos_a[hit], rh * sin_a[hit]
    return Beams(angles, r, hit, xs, ys, float(scan.range_max))
