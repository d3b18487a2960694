"""Taking a turn through an ad-hoc frame, as in the seed.

At the turn's start a local frame is placed at the (compass-aligned) odometry pose; the turn is a
path in that frame built from the junction's corner dimensions: straight ahead to the side
corridor's centre line less the arc radius ``R``, a quarter arc of radius ``R``, and straight into
the side corridor::

    P(s) = (s, 0)                                    0 <= s < s1         s1 = c - R
    P(s) = (c - R + R sin phi, sigma R (1 - cos phi))  phi = (s - s1)/R   s1 <= s < s2 = s1 + pi R/2
    P(s) = (c, sigma (R + s - s2))                   s2 <= s <= S

with ``c`` the distance ahead to the side corridor's centre and ``sigma`` +1 for left, -1 for
right. Tracking uses a feedforward along the path tangent (speed ``v``) and feedback on the x and y
error, rotated into the robot frame (the seed's law); the holonomic base turns its heading toward
the tangent while it translates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mazebt.motion.config import TurnParams
from mazebt.robot.config import Limits
from mazebt.robot.messages import BaseReference
from mazebt.world_model.frames import LocalFrame, Pose
from mazebt.world_model.motion_model import wrap_angle


@dataclass(frozen=True)
class TurnPath:
    """A path sampled every ``step`` metres: points (N, 2) and tangent headings (N,)."""

    points: np.ndarray
    headings: np.ndarray
    step: float
    curvature: np.ndarray | None = None  # d heading / d s [1/m]; 0 on straights
    handover: int | None = None  # index from which corridor following (vision) can take over

    @property
    def length(self) -> float:
        return self.step * (len(self.points) - 1)


def turn_path(ahead: float, side: int, lateral: float, params: TurnParams, step: float = 0.01,
              inside_corner: float | None = None, clearance: float = 0.0,
              half_length: float = 0.1, half_width: float = 0.2) -> TurnPath:
    """The path of a turn in the turn's local frame.

    The arc radius is the largest (up to ``min(c, lateral + depth)``) whose path keeps the
    footprint ``clearance`` away from the inside corner of the junction,
    ``(inside_corner, side * lateral)``; a wide arc is fastest but cuts that corner.

    Args:
        ahead: distance ahead to the centre line of the target corridor [m] (c).
        side: +1 turn left, -1 turn right, 0 straight on.
        lateral: distance sideways to the side corridor's mouth [m].
        params: turn parameters (depth past the mouth, minimum radius).
        step: sampling distance [m].
        inside_corner: distance ahead to the near edge of the side opening [m], if known.
        clearance: distance the footprint must keep from the inside corner [m].
        half_length, half_width: the footprint's half sides [m].

    Returns:
        The sampled path.
    """
    ahead = max(0.0, ahead)
    if side == 0:
        n = max(2, int(math.ceil((ahead + params.depth) / step)) + 1)
        s = np.linspace(0.0, (n - 1) * step, n)
        return TurnPath(np.column_stack((s, np.zeros(n))), np.zeros(n), step)
    end_y = max(lateral, 0.0) + params.depth
    # The arc ends align_distance before the mouth, so the robot enters the side corridor
    # straight and centred.
    largest = max(0.0, min(ahead, lateral - params.align_distance))
    if inside_corner is None:
        return _arc_path(ahead, side, end_y, largest, params, step)
    best, best_gap = None, -math.inf
    for radius in np.linspace(largest, 0.0, 16):
        path = _arc_path(ahead, side, end_y, float(radius), params, step)
        gap = corner_gap(path, inside_corner, side * lateral, half_length, half_width)
        if gap >= clearance:
            return path
        if gap > best_gap:
            best, best_gap = path, gap
    return best


def corner_gap(path: TurnPath, cx: float, cy: float, hx: float, hy: float) -> float:
    """Smallest distance from the corner point ``(cx, cy)`` to the footprint along the path.

    The footprint (``2hx`` x ``2hy``) is placed at every path point with the path's heading, which
    is how the tracker drives it.
    """
    dx, dy = cx - path.points[:, 0], cy - path.points[:, 1]
    c, s = np.cos(path.headings), np.sin(path.headings)
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    return float(np.min(np.hypot(np.maximum(np.abs(lx) - hx, 0.0),
                                 np.maximum(np.abs(ly) - hy, 0.0))))


def _arc_path(ahead: float, side: int, end_y: float, radius: float, params: TurnParams,
              step: float) -> TurnPath:
    if radius < params.min_radius:
        radius = 0.0  # too tight for an arc: go to the centre line, rotate on the spot, go in
    s1 = ahead - radius
    s2 = s1 + 0.5 * math.pi * radius
    total = s2 + (end_y - radius)
    s = np.arange(0.0, total + step / 2, step)
    x = np.empty_like(s)
    y = np.empty_like(s)
    h = np.empty_like(s)
    a = s < s1
    x[a], y[a], h[a] = s[a], 0.0, 0.0
    b = (s >= s1) & (s < s2)
    if radius > 0:
        phi = (s[b] - s1) / radius
        x[b] = s1 + radius * np.sin(phi)
        y[b] = side * radius * (1.0 - np.cos(phi))
        h[b] = side * phi
    c = s >= s2
    x[c], y[c], h[c] = ahead, side * (radius + s[c] - s2), side * 0.5 * math.pi
    kappa = np.where(b, side / radius if radius > 0 else 0.0, 0.0)
    handover = int(np.searchsorted(s, s2 - 1e-9))
    return TurnPath(np.column_stack((x, y)), h, step, kappa, handover)


@dataclass
class TurnTracker:
    """Follows a :class:`TurnPath` on odometry mapped into the turn's local frame.

    Args:
        path: the path in the local frame.
        frame: the local frame, placed at the start.
        params: turn parameters.
        k_turn: feedback gain on the position error [1/s].
        k_z: heading gain [1/s].
    """

    path: TurnPath
    frame: LocalFrame
    params: TurnParams
    k_turn: float
    k_z: float
    progress: int = 0

    def command(self, odometry_pose: Pose, limits: Limits) -> tuple[BaseReference, bool]:
        """The reference for this tick and whether the turn is done.

        The progress index only moves forward (nearest path point within a window ahead), so a
        path that passes close to itself cannot make the tracker jump.
        """
        x, y, a = self.frame.to_local(odometry_pose)
        pts = self.path.points
        window = pts[self.progress: self.progress + 60]
        d2 = (window[:, 0] - x) ** 2 + (window[:, 1] - y) ** 2
        self.progress += int(np.argmin(d2))
        last = len(pts) - 1
        end_err = math.hypot(pts[-1, 0] - x, pts[-1, 1] - y)
        heading_err = wrap_angle(self.path.headings[-1] - a)
        if self.progress >= last - 1 and end_err < self.params.done_tolerance \
                and abs(heading_err) < 0.1:
            return BaseReference(), True
        # Once the arc is driven and the heading is on the side corridor, corridor following
        # centres the robot into the mouth better than odometry on the corner estimate can.
        if self.path.handover is not None and self.progress >= self.path.handover \
                and abs(heading_err) < self.params.handover_heading:
            return BaseReference(), True
        look = min(last, self.progress + max(1, int(0.08 / self.path.step)))
        tx, ty = pts[look]
        th = self.path.headings[look]
        # The heading follows the path where the robot is (not the look-ahead), so at a pivot
        # it turns on the pivot rather than before it.
        th_here = self.path.headings[min(last, self.progress + 1)]
        # Feedforward along the tangent, slowing to a stop at the end of the path.
        remaining = (last - self.progress) * self.path.step
        kappa = 0.0 if self.path.curvature is None else float(self.path.curvature[self.progress])
        # On the arc the heading must keep up: v |kappa| within most of the rotation limit.
        v_arc = 0.8 * limits.omega_max / abs(kappa) if kappa else math.inf
        v = min(self.params.speed, v_arc, max(0.05, 1.5 * remaining))
        # Slow down while off the path, so the feedback wins before a narrow mouth.
        off = math.sqrt(float(d2.min()))
        v *= max(0.25, 1.0 - off / 0.12)
        fx, fy = v * math.cos(th), v * math.sin(th)
        if self.progress >= last - 1:
            fx = fy = 0.0
        # Feedback on the x and y error toward the look-ahead point, in the local frame.
        ex, ey = tx - x, ty - y
        wx, wy = fx + self.k_turn * ex, fy + self.k_turn * ey
        # Translate only as fast as the heading keeps up: at a pivot (radius 0) the robot
        # rotates on the spot before it drives into the side corridor.
        lag = abs(wrap_angle(th_here - a))
        scale = min(1.0, max(0.0, 1.0 - (lag - 0.1) / 0.3))
        wx, wy = wx * scale, wy * scale
        # Into the robot frame: rotate by -a.
        c, s = math.cos(a), math.sin(a)
        vx, vy = c * wx + s * wy, -s * wx + c * wy
        omega = v * kappa * scale + self.k_z * wrap_angle(th_here - a)
        speed = math.hypot(vx, vy)
        if speed > limits.v_max:
            vx, vy = vx * limits.v_max / speed, vy * limits.v_max / speed
        omega = max(-limits.omega_max, min(limits.omega_max, omega))
        return BaseReference(vx, vy, omega), False
