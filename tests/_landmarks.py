"""Test helper: the WallLine a robot at a pose would extract from a known wall segment."""

from __future__ import annotations

import math

import numpy as np

from mazebt.vision.perception import WallLine
from mazebt.world_model.frames import invert, transform_points


def seen(segment, pose, sigma_alpha=0.002, sigma_p=0.003, rng=None) -> WallLine:
    """The segment in the robot frame as ``p = x cos(alpha) + y sin(alpha)`` (p >= 0), with
    Gaussian noise of the given sigmas on (alpha, p) when ``rng`` is given."""
    pts = transform_points(invert(pose), np.array(segment, dtype=float))
    (x1, y1), (x2, y2) = pts
    alpha = math.atan2(x1 - x2, y2 - y1)
    p = x1 * math.cos(alpha) + y1 * math.sin(alpha)
    if p < 0:
        alpha, p = alpha + math.pi, -p
    if rng is not None:
        alpha += rng.normal(0.0, sigma_alpha)
        p += rng.normal(0.0, sigma_p)
    alpha = (alpha + math.pi) % (2 * math.pi) - math.pi
    return WallLine(alpha, p, (float(x1), float(y1)), (float(x2), float(y2)), 100,
                    sigma_alpha, sigma_p)
