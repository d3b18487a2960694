"""Following a planned path with a holonomic base: translate at the carrot, turn to face it.

Pure pursuit without the car's constraint: the carrot ``c`` is the path point ``lookahead`` of
arc length past the robot's projection onto the path; the base translates straight at it,

    v_map = v * (c - p) / |c - p|,        (v_x, v_y) = R(-a) v_map,

and turns so the laser faces the way it drives, ``omega = K_z * wrap(phi - a)`` with
``phi = atan2(c - p)``; where the path is narrow it faces across it instead (``phi +- pi/2``,
the 0.2 m short side first), still within the laser's field of view. Facing exactly across, the
carrot sits at 90 degrees where the speed already drops toward the field of view's edge, and any
heading lag put it there (12 % of the time crept at 0.1 m/s or turned on the spot at 0.4 rad/s):
so the base leans ``beta`` toward the way on, ``phi -+ (pi/2 - beta)``, as far as the clearance
lets the leaning body fit. Across the path a ``2 h_x`` by ``2 h_y`` body leaning by ``beta``
reaches ``h_x cos beta + h_y sin beta = R sin(beta + alpha)`` (``R = hypot(h_x, h_y)``,
``alpha = atan2(h_x, h_y)``), which must stay ``narrow_lead_margin`` within the least clearance
``c`` near the robot:

    beta = clip(asin(min(1, (c - m) / R)) - alpha, 0, narrow_lead).

The speed respects the bends ahead and the goal: a vertex at arc distance d ahead where the path
turns by theta allows

    v <= sqrt(v_c(theta)^2 + 2 b d),      v_c = v_corner + (v_max - v_corner) * max(0, 1 - theta / theta_c),

and the goal at distance r allows v <= sqrt(2 b r) (b the planned deceleration). Toward the edge
of the laser's field of view the base drives slower, and when the carrot lies more than
``turn_first`` off its heading (in or near the blind cone behind the laser) it only turns.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from mazebt.motion.config import PathParams
from mazebt.robot.messages import BaseReference


def follow_path(pose: tuple[float, float, float], path: np.ndarray, params: PathParams,
                v_max: float, omega_max: float, k_heading: float,
                clearance: np.ndarray | None = None,
                half_size: tuple[float, float] | None = None) -> tuple[BaseReference, float]:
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
        half_size: the body's half length and half width ``(h_x, h_y)`` [m]: where the path is
            narrow the base leans toward the way on as far as they fit (None: no lean).

    Returns:
        The reference (robot frame) and the path length left from the robot's projection [m].
    """
    x, y, a = pose
    # Plain floats: a planned path has tens of points, where numpy's per-call cost was most of
    # the time (82 us a call, against some 20 us so).
    pts = np.asarray(path, dtype=float).reshape(-1, 2).tolist()
    if len(pts) == 1:
        pts = [[x, y], pts[0]]
        clearance = None
    n = len(pts)
    seg = [(q[0] - p[0], q[1] - p[1]) for p, q in zip(pts, pts[1:])]
    seg_len = [math.hypot(dx, dy) for dx, dy in seg]
    s_cum = [0.0]
    for length in seg_len:
        s_cum.append(s_cum[-1] + length)
    # Projection of the robot onto each segment; keep the nearest (the first of equals).
    k, t_k, best = 0, 0.0, math.inf
    for i, ((dx, dy), length) in enumerate(zip(seg, seg_len)):
        px, py = pts[i]
        t = 0.0 if length == 0.0 else \
            min(1.0, max(0.0, ((x - px) * dx + (y - py) * dy) / (length * length)))
        d = math.hypot(px + t * dx - x, py + t * dy - y)
        if d < best:
            k, t_k, best = i, t, d
    s0 = s_cum[k] + t_k * seg_len[k]
    remaining = s_cum[-1] - s0
    narrow, lean = False, 0.0
    if clearance is not None and len(clearance) == n:
        near = [c for s_i, c in zip(s_cum, np.asarray(clearance, dtype=float).tolist())
                if s0 - params.lookahead <= s_i <= s0 + params.lookahead]
        narrow = bool(near) and min(near) < params.sideways_below
        if narrow and half_size is not None:
            lean = narrow_lean(min(near), half_size, params)
    # Where it is narrow a short carrot keeps the base on the planned centre line (a long one
    # cuts the corner round a wall end).
    reach = params.lookahead_narrow if narrow else params.lookahead
    cx, cy = _at(pts, s_cum, min(s_cum[-1], s0 + reach))
    dist = math.hypot(cx - x, cy - y)
    if dist < 1e-6:
        return BaseReference(0.0, 0.0, 0.0), remaining
    phi = math.atan2(cy - y, cx - x)

    v = min(params.speed, v_max, math.sqrt(2.0 * params.decel * max(remaining, 0.0)) + 0.05)
    # Bends ahead: each interior vertex within 1.5 m beyond the robot limits the speed now.
    for i in range(k + 1, n - 1):
        ahead = s_cum[i] - s0
        if ahead > 1.5:
            break
        (ux, uy), (wx, wy) = seg[i - 1], seg[i]
        norm = seg_len[i - 1] * seg_len[i]
        cos = (ux * wx + uy * wy) / norm if norm > 1e-12 else 1.0
        theta = math.acos(min(1.0, max(-1.0, cos)))
        vc = params.corner_speed + (params.speed - params.corner_speed) * \
            max(0.0, 1.0 - theta / params.corner_angle)
        v = min(v, math.sqrt(vc * vc + 2.0 * params.decel * max(ahead, 0.0)))
    err = math.remainder(phi - a, math.tau)
    facing = phi
    if narrow:
        # Face across the path, on whichever side is nearer the present heading.
        across = math.pi / 2 - lean
        facing = min((phi + across, phi - across),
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


def narrow_lean(clearance: float, half_size: tuple[float, float], params: PathParams) -> float:
    """How far [rad] the base facing across a narrow path leans toward the way on: the largest
    ``beta <= params.narrow_lead`` at which the body's reach across the path,
    ``h_x cos beta + h_y sin beta``, stays ``params.narrow_lead_margin`` within ``clearance``."""
    hx, hy = half_size
    room = clearance - params.narrow_lead_margin
    if params.narrow_lead <= 0.0 or room <= hx:
        return 0.0
    r = math.hypot(hx, hy)
    return max(0.0, min(params.narrow_lead, math.asin(min(1.0, room / r)) - math.atan2(hx, hy)))


def _at(pts: list, s_cum: list[float], s: float) -> tuple[float, float]:
    """The path point at arc length ``s``."""
    i = min(max(bisect.bisect_right(s_cum, s) - 1, 0), len(pts) - 2)
    span = s_cum[i + 1] - s_cum[i]
    f = 0.0 if span <= 0 else (s - s_cum[i]) / span
    (x0, y0), (x1, y1) = pts[i], pts[i + 1]
    return x0 + f * (x1 - x0), y0 + f * (y1 - y0)
