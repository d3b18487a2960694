"""Corridor following: the seed's two feedback laws plus a forward speed profile.

    v_y   = K_y e_y          (centring: e_y from the left and right bounds ahead)
    omega = K_z e_z          (alignment: e_z from the Hough compass)
    v_x   = v * sat((d_front - d_stop) / (d_slow - d_stop))   (slow down before a wall ahead)

Forward speed also drops while the misalignment is large, so the robot turns before it drives.
"""

from __future__ import annotations

import math

from mazebt.motion.config import CorridorParams
from mazebt.robot.config import Limits
from mazebt.robot.messages import BaseReference


def follow_corridor(
    misalignment: float | None,
    centre_error: float | None,
    front_distance: float,
    params: CorridorParams,
    k_y: float,
    k_z: float,
    limits: Limits,
    speed: float | None = None,
) -> BaseReference:
    """The base reference that drives along a corridor.

    Args:
        misalignment: e_z [rad] (None when the compass has no line: no rotation).
        centre_error: e_y [m], positive when the corridor centre is to the left (None: no centring).
        front_distance: free distance straight ahead [m].
        params: corridor parameters.
        k_y, k_z: centring and alignment gains [1/s].
        limits: the base's limits.
        speed: cruising speed override [m/s].

    Returns:
        The reference, within the limits.
    """
    v = params.speed if speed is None else speed
    span = max(params.slow_distance - params.stop_distance, 1e-6)
    v *= min(1.0, max(0.0, (front_distance - params.stop_distance) / span))
    e_z = misalignment or 0.0
    if abs(e_z) > params.max_misalignment:
        v *= 0.3
    vy = k_y * (centre_error or 0.0)
    omega = max(-limits.omega_max, min(limits.omega_max, k_z * e_z))
    return clip(BaseReference(v, vy, omega), limits)


def clip(ref: BaseReference, limits: Limits) -> BaseReference:
    """Scale the translation to ``v_max`` and saturate the rotation at ``omega_max``."""
    speed = math.hypot(ref.vx, ref.vy)
    k = limits.v_max / speed if speed > limits.v_max else 1.0
    omega = max(-limits.omega_max, min(limits.omega_max, ref.omega))
    return BaseReference(ref.vx * k, ref.vy * k, omega)


def front_distance(points, half_width: float) -> float:
    """Free distance straight ahead of a box of ``half_width`` (robot frame points ``(N, 2)``)."""
    import numpy as np

    if len(points) == 0:
        return float("inf")
    ahead = points[(points[:, 0] > 0.0) & (np.abs(points[:, 1]) <= half_width)]
    return float(ahead[:, 0].min()) if len(ahead) else float("inf")
