"""Messages exchanged with the robot, after the course's 2015 ``emc::IO`` API.

All are immutable: a message is a record of one moment, never updated in place.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LaserScan:
    """One laser scan in the robot frame (x forward, y left), beams counter-clockwise.

    A reading outside ``[range_min, range_max]`` (including 0, NaN and inf) means no valid return.

    Args:
        angle_min: angle of the first beam [rad].
        angle_max: angle of the last beam [rad].
        angle_increment: angle between beams [rad].
        range_min: smallest valid range [m].
        range_max: largest valid range [m].
        ranges: read-only array of ranges [m], one per beam.
        stamp: time of the scan [s].
    """

    angle_min: float
    angle_max: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: np.ndarray
    stamp: float

    def __post_init__(self) -> None:
        r = np.asarray(self.ranges, dtype=float)
        r.setflags(write=False)
        object.__setattr__(self, "ranges", r)

    # Computed once per scan (read-only): vision, the guard and the world model each ask.
    @functools.cached_property
    def angles(self) -> np.ndarray:
        """Beam angles [rad] in the robot frame (read-only)."""
        a = self.angle_min + self.angle_increment * np.arange(len(self.ranges))
        a.setflags(write=False)
        return a

    @functools.cached_property
    def valid(self) -> np.ndarray:
        """Mask of beams with a valid return (read-only)."""
        r = self.ranges
        with np.errstate(invalid="ignore"):
            v = np.isfinite(r) & (r >= self.range_min) & (r <= self.range_max)
        v.setflags(write=False)
        return v


@dataclass(frozen=True)
class Odometry:
    """Dead-reckoned pose of the base in its odometry frame: x, y [m], a [rad], stamp [s]."""

    x: float
    y: float
    a: float
    stamp: float


@dataclass(frozen=True)
class BaseReference:
    """Velocity reference for the holonomic base in the robot frame.

    Args:
        vx: forward speed [m/s].
        vy: leftward speed [m/s].
        omega: counter-clockwise rotation rate [rad/s].
    """

    vx: float = 0.0
    vy: float = 0.0
    omega: float = 0.0

    @property
    def is_zero(self) -> bool:
        return self.vx == 0.0 and self.vy == 0.0 and self.omega == 0.0


STOP = BaseReference()
