"""The safety behaviour: whatever a skill asks, the footprint never touches a wall.

The commanded motion is extrapolated over a short horizon; at each predicted pose the laser points
(robot frame, now) are moved into that pose's frame and tested against the footprint grown by a
margin. The reference is scaled down by the largest factor ``k`` in [0, 1] whose sweep stays clear
(bisection), so the robot slows smoothly instead of jerking to a stop. Points already inside the
margin only block motion that brings them closer.
"""

from __future__ import annotations

import math

import numpy as np

from mazebt.motion.config import SafetyParams
from mazebt.robot.config import Footprint
from mazebt.robot.messages import BaseReference


def scan_points(ranges: np.ndarray, angles: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Valid laser returns as ``(N, 2)`` points in the robot frame."""
    r, a = ranges[valid], angles[valid]
    return np.column_stack((r * np.cos(a), r * np.sin(a)))


def _penetration(points: np.ndarray, ref: BaseReference, t: np.ndarray, hx: float, hy: float) -> np.ndarray:
    """For each horizon time in ``t``, how deep the deepest point sits inside the box (<=0: clear)."""
    # Pose after time t under constant body velocity (small-angle exact enough over a horizon).
    th = ref.omega * t
    # Midpoint rule for the translation in the start frame.
    cm, sm = np.cos(th / 2), np.sin(th / 2)
    px = t * (cm * ref.vx - sm * ref.vy)
    py = t * (sm * ref.vx + cm * ref.vy)
    c, s = np.cos(th), np.sin(th)
    dx = points[None, :, 0] - px[:, None]
    dy = points[None, :, 1] - py[:, None]
    lx = c[:, None] * dx + s[:, None] * dy
    ly = -s[:, None] * dx + c[:, None] * dy
    inside = np.minimum(hx - np.abs(lx), hy - np.abs(ly))
    return inside.max(axis=1)


def safe_reference(
    ref: BaseReference,
    points: np.ndarray,
    footprint: Footprint,
    params: SafetyParams,
) -> tuple[BaseReference, float]:
    """The reference scaled so the predicted sweep keeps ``params.margin`` from every point.

    Args:
        ref: what the skill asked for.
        points: laser points ``(N, 2)`` in the robot frame.
        footprint: the robot's rectangle.
        params: margin, horizon and number of predicted poses.

    Returns:
        ``(reference, k)``: the safe reference and the scale factor applied (1 = untouched).
    """
    if len(points) == 0 or ref.is_zero:
        return ref, 1.0
    hx = footprint.length / 2 + params.margin
    hy = footprint.width / 2 + params.margin
    reach = math.hypot(hx, hy) + 0.5 * params.horizon + 0.2
    near = points[np.einsum("ij,ij->i", points, points) < reach * reach]
    if len(near) == 0:
        return ref, 1.0
    steps = int(params.steps)
    t = np.linspace(params.horizon / steps, params.horizon, steps)
    now = _penetration(near, BaseReference(), np.zeros(1), hx, hy)[0]

    def ok(k: float) -> bool:
        scaled = BaseReference(ref.vx * k, ref.vy * k, ref.omega * k)
        depth = _penetration(near, scaled, t, hx, hy)
        # Already too close: allow motion that does not push deeper.
        return bool(np.all(depth <= max(0.0, now) + 1e-9))

    if ok(1.0):
        return ref, 1.0
    lo, hi = 0.0, 1.0
    for _ in range(7):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    k = lo
    return BaseReference(ref.vx * k, ref.vy * k, ref.omega * k), k
