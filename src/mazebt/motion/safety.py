"""The safety behaviour: whatever a skill asks, the footprint never touches a wall.

The commanded motion is extrapolated over a short horizon; at each predicted pose the laser points
(robot frame, now) are moved into that pose's frame and tested against the footprint grown by a
margin. A blocked reference is scaled down by the largest factor ``k`` in [0, 1] whose sweep stays
clear (bisection), so the robot slows smoothly instead of jerking to a stop; variants of the
request without its forward, sideways or rotating part are tried too, and the one that keeps most
of the request is sent. Points already inside the margin only block motion that brings them
closer.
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


class PointMemory:
    """Laser points of the last few scans kept in the odometry frame.

    The laser sees 4 of the 2 pi radians around the robot; the cone behind it is blind. A turn
    on the spot or a step sideways can swing the footprint's rear corners into a wall seen only
    a moment ago, so the guard also checks recent points, moved into the current robot frame by
    odometry (exact enough over a couple of seconds).

    Args:
        seconds: how long a point is remembered [s].
        stride: keep every stride-th point of a scan (the walls are sampled densely anyway).
        radius: only points this close to the robot are kept [m].
    """

    def __init__(self, seconds: float = 2.0, stride: int = 4, radius: float = 1.2):
        self.seconds = seconds
        self.stride = stride
        self.radius = radius  # farther points cannot reach the footprint within ``seconds``
        self._scans: list[tuple[float, np.ndarray]] = []

    def update(self, stamp: float, points: np.ndarray, pose, fov: tuple[float, float] = (-2.0, 2.0)
               ) -> np.ndarray:
        """Remember this scan's points (robot frame at ``pose``); return them plus the recent
        points that now lie in the blind cone outside ``fov`` (inside it, this scan is what
        counts: a door that opened is gone), all in the current robot frame."""
        x, y, a = pose
        c, s = math.cos(a), math.sin(a)
        pts = points[:: self.stride]
        pts = pts[np.einsum("ij,ij->i", pts, pts) < self.radius * self.radius]
        world = np.column_stack((x + c * pts[:, 0] - s * pts[:, 1],
                                 y + s * pts[:, 0] + c * pts[:, 1]))
        self._scans = [(t, p) for t, p in self._scans if stamp - t <= self.seconds]
        self._scans.append((stamp, world))
        old = np.concatenate([p for _, p in self._scans[:-1]]) if len(self._scans) > 1 \
            else np.zeros((0, 2))
        dx, dy = old[:, 0] - x, old[:, 1] - y
        back = np.column_stack((c * dx + s * dy, -s * dx + c * dy))
        bearing = np.arctan2(back[:, 1], back[:, 0])
        back = back[(bearing < fov[0]) | (bearing > fov[1])]
        return np.concatenate((points, back))


def _penetration(points: np.ndarray, ref: BaseReference, t: np.ndarray, hx: float, hy: float) -> np.ndarray:
    """How deep each point sits inside the box at each horizon time, ``(len(t), N)`` (<=0: out)."""
    # Pose after time t under constant body velocity (midpoint rule for the translation).
    th = ref.omega * t
    cm, sm = np.cos(th / 2), np.sin(th / 2)
    px = t * (cm * ref.vx - sm * ref.vy)
    py = t * (sm * ref.vx + cm * ref.vy)
    c, s = np.cos(th), np.sin(th)
    dx = points[None, :, 0] - px[:, None]
    dy = points[None, :, 1] - py[:, None]
    lx = c[:, None] * dx + s[:, None] * dy
    ly = -s[:, None] * dx + c[:, None] * dy
    return np.minimum(hx - np.abs(lx), hy - np.abs(ly))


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
        ``(reference, k)``: the safe reference and how much of the request it keeps (1 =
        untouched, 0 = stopped).
    """
    if len(points) == 0 or ref.is_zero:
        return ref, 1.0
    hx = footprint.length / 2 + params.margin
    hy = footprint.width / 2 + params.margin
    # Only points the sweep can reach matter: the grown box's half-diagonal plus how far the
    # commanded motion carries any of its corners over the horizon.
    radius = math.hypot(hx, hy)
    reach = radius + params.horizon * (math.hypot(ref.vx, ref.vy) + abs(ref.omega) * radius)
    near = points[np.einsum("ij,ij->i", points, points) < reach * reach]
    if len(near) == 0:
        return ref, 1.0
    steps = int(params.steps)
    t = np.linspace(params.horizon / steps, params.horizon, steps)
    # Points already inside the grown box may not get deeper; all others must stay out.
    allowed = np.maximum(_penetration(near, BaseReference(), np.zeros(1), hx, hy)[0], 0.0) + 1e-9

    def ok_cmd(cmd: BaseReference) -> bool:
        return bool(np.all(_penetration(near, cmd, t, hx, hy) <= allowed))

    def ok(k: float) -> bool:
        return ok_cmd(BaseReference(ref.vx * k, ref.vy * k, ref.omega * k))

    if ok(1.0):
        return ref, 1.0
    # Blocked: of the request and the request with some of its parts dropped (forward, sideways,
    # rotation), each scaled down until safe, send the one that keeps most of the request. This
    # lets the robot slide sideways or rotate to line up with a narrow mouth instead of freezing.
    best, best_score = STOP_REF, 0.0
    w = ROTATION_WEIGHT
    norm = ref.vx * ref.vx + ref.vy * ref.vy + w * w * ref.omega * ref.omega
    for part in _parts(ref):
        def ok_part(k: float, part=part) -> bool:
            return ok_cmd(BaseReference(part.vx * k, part.vy * k, part.omega * k))

        k = 1.0 if ok_part(1.0) else _largest(ok_part)
        cand = BaseReference(part.vx * k, part.vy * k, part.omega * k)
        score = (cand.vx * ref.vx + cand.vy * ref.vy + w * w * cand.omega * ref.omega) / norm
        if score > best_score + 1e-9:
            best, best_score = cand, score
    return best, best_score


ROTATION_WEIGHT = 0.2  # metres per radian when comparing translations and rotations
STOP_REF = BaseReference()


def _parts(ref: BaseReference) -> list[BaseReference]:
    """The request and its variants with forward, sideways or rotation dropped."""
    out = [ref]
    for keep in ((0, 1, 1), (1, 0, 1), (1, 1, 0), (0, 0, 1), (0, 1, 0), (1, 0, 0)):
        cand = BaseReference(ref.vx * keep[0], ref.vy * keep[1], ref.omega * keep[2])
        if not cand.is_zero and cand != ref and cand not in out:
            out.append(cand)
    return out


def _largest(ok) -> float:
    """The largest k in [0, 1] with ok(k), by bisection (ok(0) assumed; 0 if nothing passes)."""
    lo, hi = 0.0, 1.0
    for _ in range(7):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo
