"""Test helper: the WallLine a robot at a pose would extract from a known wall segment."""

from __future__ import annotations

import math

import numpy as np

from mazebt.vision.perception import WallLine
from mazebt.world_model.frames import invert, transform_points


def seen(segment, pose, sigma_alpha=0.002, sigma_p=0.003, rng=None) -> WallLine:
    """The segment in the robot frame as ``p = x cos(alpha) + y sin(alpha)`` (p >= 0), with
    Gaussian noise of the given sigmas (about the segment's midpoint) when ``rng`` is given."""
    pts = transform_points(invert(pose), np.array(segment, dtype=float))
    (x1, y1), (x2, y2) = pts
    alpha = math.atan2(x1 - x2, y2 - y1)
    p = x1 * math.cos(alpha) + y1 * math.sin(alpha)
    if p < 0:
        alpha, p = alpha + math.pi, -p
    if rng is not None:
        # a fit's errors are independent about the centroid c (here the midpoint); turning the
        # normal by d_alpha about c moves the foot-point offset by (c . t) d_alpha
        c = 0.5 * (pts[0] + pts[1])
        s_c = -c[0] * math.sin(alpha) + c[1] * math.cos(alpha)
        da = rng.normal(0.0, sigma_alpha)
        alpha += da
        p += rng.normal(0.0, sigma_p) + s_c * da
    alpha = (alpha + math.pi) % (2 * math.pi) - math.pi
    return WallLine(alpha, p, (float(x1), float(y1)), (float(x2), float(y2)), 100,
                    sigma_alpha, sigma_p)
