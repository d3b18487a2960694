"""Following a planned path with a holonomic base: translate at the carrot, turn to face it.

Pure pursuit without the car's constraint: the carrot ``c`` is the path point ``lookahead`` of
arc length past the robot's projection onto the path; the base translates straight at it,

    v_map = v * (c - p) / |c - p|,        (v_x, v_y) = R(-a) v_map,

and turns so the laser faces the way it drives, ``omega = K_z * wrap(phi - a)`` with
``phi = atan2(c - p)``; where the path is narrow it faces across it instead (``phi +- pi/2``,
the 0.2 m short side first), still within the laser's field of view. The speed respects the bends ahead and the goal: a vertex at arc distance
d ahead where the path turns by theta allows

    v <= sqrt(v_c(theta)^2 + 2 b d),      v_c = v_corner + (v_max - v_corner) * max(0, 1 - theta / theta_c),

and the goal at distance r allows v <= sqrt(2 b r) (b the planned deceleration). Toward the edge
of the laser's field of view the base drives slower, and when the carrot lies more than
``turn_first`` off its heading (in or near the blind cone behind the laser) it only turns.
"""

from __future__ import annotations

import math

import numpy as np

from mazebt.motion.config import PathParams
from mazebt.robot.messages import BaseReference


def follow_path(pose: tuple[float, float, float], path: np.ndarray, params: PathParams,
                v_max: float, omega_max: float, k_heading: float,
                clearance: np.ndarray | None = None) -> tuple[BaseReference, float]:
    """The base reference that follows ``path`` from ``pose``.

    Args:
        pose: map-frame pose (x, y, a) [m, m, rad].
        path: ``(N, 2)`` map-frame points, N >= 1.
        params: path-following parameters (``motion.yaml`` ``path``).
        v_max, omega_max: the robot's limits [m/s], [rad/s].
        k_heading: heading feedback gain [1/s].
        clearance: wall clearance at each path point [m]; where it is below
            ``params.sideways_below`` within ``params.lookahead`` ahead, the base drives with its
            short side first (heading across the path), which needs half the width.

    Returns:
        The reference (robot frame) and the path length left from the robot's projection [m].
    """
    x, y, a = pose
    pts = np.asarray(path, dtype=float).reshape(-1, 2)
    p = np.array([x, y])
    if len(pts) == 1:
        pts = np.vstack([p, pts])
        clearance = None
    seg = np.diff(pts, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    s_cum = np.concatenate([[0.0], np.cumsum(seg_len)])
    # Projection of the robot onto each segment; keep the nearest.
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.clip(np.einsum("ij,ij->i", p - pts[:-1], seg) / (seg_len ** 2), 0.0, 1.0)
    t = np.nan_to_num(t)
    proj = pts[:-1] + seg * t[:, None]
    k = int(np.argmin(np.hypot(*(proj - p).T)))
    s0 = s_cum[k] + t[k] * seg_len[k]
    remaining = float(s_cum[-1] - s0)
    narrow = False
    if clearance is not None and len(clearance) == len(pts):
        near = (s_cum >= s0 - params.lookahead) & (s_cum <= s0 + params.lookahead)
        narrow = bool(near.any()) and \
            float(np.min(np.asarray(clearance)[near])) < params.sideways_below
    # Where it is narrow a short carrot keeps the base on the planned centre line (a long one
    # cuts the corner round a wall end).
    reach = params.lookahead_narrow if narrow else params.lookahead
    carrot = _at(pts, s_cum, min(s_cum[-1], s0 + reach))
    d = carrot - p
    dist = math.hypot(d[0], d[1])
    if dist < 1e-6:
        return BaseReference(0.0, 0.0, 0.0), remaining
    phi = math.atan2(d[1], d[0])

    v = min(params.speed, v_max, math.sqrt(2.0 * params.decel * max(remaining, 0.0)) + 0.05)
    # Bends ahead: each interior vertex within 1.5 m beyond the robot limits the speed now.
    idx = np.arange(k + 1, len(pts) - 1)
    if idx.size:
        ahead = s_cum[idx] - s0
        idx, ahead = idx[ahead <= 1.5], ahead[ahead <= 1.5]
    if idx.size:
        u, w = seg[idx - 1], seg[idx]
        norm = seg_len[idx - 1] * seg_len[idx]
        with np.errstate(invalid="ignore", divide="ignore"):
            cos = np.where(norm > 1e-12, np.einsum("ij,ij->i", u, w) / norm, 1.0)
        theta = np.arccos(np.clip(cos, -1.0, 1.0))
        vc = params.corner_speed + (params.speed - params.corner_speed) * \
            np.maximum(0.0, 1.0 - theta / params.corner_angle)
        v = min(v, float(np.min(np.sqrt(vc * vc + 2.0 * params.decel * np.maximum(ahead, 0.0)))))
    err = math.remainder(phi - a, math.tau)
    facing = phi
    if narrow:
        # Face across the path, on whichever side is nearer the present heading.
        facing = min((phi + math.pi / 2, phi - math.pi / 2),
                     key=lambda f: abs(math.remainder(f - a, math.tau)))
    turn = math.remainder(facing - a, math.tau)
    if abs(err) > params.turn_first:
        v = 0.0  # the way on lies in the laser's blind cone: turn to see it before driving
    elif abs(err) > math.pi / 2 and params.turn_first < math.pi:
        # Beyond sideways, toward the edge of the field of view (turn_first >= pi: the caller
        # drives unturned on purpose, at the speed it set).
        v *= max(0.2, (params.turn_first - abs(err)) / (params.turn_first - math.pi / 2))
    omega = max(-omega_max, min(omega_max, k_heading * turn))
    return BaseReference(v * math.cos(err), v * math.sin(err), omega), remaining


def _at(pts: np.ndarray, s_cum: np.ndarray, s: float) -> np.ndarray:
    i = int(np.searchsorted(s_cum, s, side="right")) - 1
    i = min(max(i, 0), len(pts) - 2)
    span = s_cum[i + 1] - s_cum[i]
    f = 0.0 if span <= 0 else (s - s_cum[i]) / span
    return pts[i] + f * (pts[i + 1] - pts[i])
