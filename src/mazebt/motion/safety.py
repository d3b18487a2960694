"""The safety behaviour: whatever a skill asks, the footprint never touches a wall.

The commanded motion is extrapolated over a short horizon; at each predicted pose the laser points
(robot frame, now) are moved into that pose's frame and tested against the footprint grown by a
margin. A blocked reference is scaled down by the largest factor ``k`` in [0, 1] whose sweep stays
clear (bisection), so the robot slows smoothly instead of jerking to a stop; variants of the
request without its forward, sideways or rotating part are tried too, and the one that keeps most
of the request is sent. Points already inside the margin only block motion that brings them
closer.

This runs every tick on up to a few thousand points, several times per tick while blocked, so
the point arrays are kept as separate contiguous x and y columns and the fixed parts (beam
trigonometry, horizon times) are cached; the arithmetic is the same as written in the formulas.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy import ndimage

from mazebt.motion.config import SafetyParams
from mazebt.robot.config import Footprint
from mazebt.robot.messages import BaseReference

# The last beam geometry's angles (as bytes, to recognise it cheaply) and their cos and sin.
_trig_cache: list = [b"", None, None]


def _beam_trig(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin of the beam angles, recomputed only when the scan geometry changes."""
    key = angles.tobytes()
    if key != _trig_cache[0]:
        _trig_cache[:] = [key, np.cos(angles), np.sin(angles)]
    return _trig_cache[1], _trig_cache[2]


def scan_points(ranges: np.ndarray, angles: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Valid laser returns as ``(N, 2)`` points in the robot frame,
    ``(r_i cos(theta_i), r_i sin(theta_i))``."""
    angles = np.asarray(angles, dtype=float)
    cos_a, sin_a = _beam_trig(angles)
    r = ranges[valid]
    out = np.empty((len(r), 2))
    np.multiply(r, cos_a[valid], out=out[:, 0])
    np.multiply(r, sin_a[valid], out=out[:, 1])
    return out


def median_points(ranges: np.ndarray, angles: np.ndarray, valid: np.ndarray, beams: int,
                  keep_nearer: float = math.inf) -> np.ndarray:
    """:func:`scan_points` of the running median of ``beams`` neighbouring ranges (a beam with
    no return counts as infinitely far): independent range noise shrinks by about
    ``sqrt(2 beams / pi)``. A return nearer than its median by more than ``keep_nearer`` is
    kept as it is as well: what the median moves that far is no noise but an edge (a wall's
    tip seen beside a farther wall, a lone return), and the guard must not lose it."""
    if beams <= 1:
        return scan_points(ranges, angles, valid)
    r = np.where(valid, ranges, np.inf)
    m = ndimage.median_filter(r, size=beams, mode="nearest")
    ok = np.isfinite(m)
    edge = valid & (m - np.where(valid, ranges, 0.0) > keep_nearer)
    pts = scan_points(np.where(ok, m, 0.0), angles, ok)
    if not edge.any():
        return pts
    return np.vstack([pts, scan_points(ranges, angles, edge)])


class PointMemory:
    """Laser points of the last few scans kept in the odometry frame.

    The laser sees 4 of the 2 pi radians around the robot; the cone behind it is blind. A turn
    on the spot or a step sideways can swing the footprint's rear corners into a wall seen only
    a moment ago, so the guard also checks recent points, moved into the current robot frame by
    odometry (exact enough over a couple of seconds).

    The "stamp" is whatever clock the caller ages points by: time, or (the safety guard) the
    motion so far, so that a robot held still keeps what it saw behind it.

    The store holds one point per ``thin_m`` square, the newest seen there: consecutive scans
    see the same walls, and unthinned the memory held some 5 500 points (4 200 handed to the
    guard every tick) where a few hundred describe the same walls.

    Args:
        seconds: how long a point is remembered, in the stamp's units.
        stride: keep every stride-th point of a scan (the walls are sampled densely anyway).
        radius: only points this close to the robot are kept [m].
        min_step: a scan less than this (stamp units) after the last one kept adds no points,
            so memory stays bounded while the clock stands still.
        keep_near: a point older than ``seconds`` is still kept while it lies this close to the
            robot in the blind cone [m]: nothing can see it again there, and it is what a turn
            would swing the rear into (a wall's tip 1 cm behind the rear face was forgotten
            after the robot had turned on the spot for a while, then hit by the next turn).
        thin_m: side of the squares the store keeps one point of (0: every point) [m]. Points
            of a wall are then at most ``2 sqrt(2) thin_m`` apart, less than the guard's grown
            footprint is wide at a corner, so no corner slips between them.
    """

    def __init__(self, seconds: float = 2.0, stride: int = 4, radius: float = 1.2,
                 min_step: float = 0.0, keep_near: float = 0.0, thin_m: float = 0.02):
        self.seconds = seconds
        self.keep_near = keep_near
        self.thin_m = thin_m
        self.stride = stride
        self.radius = radius  # farther points cannot reach the footprint within ``seconds``
        self.min_step = min_step
        self._last_kept = -math.inf
        # Remembered points (odometry frame) and the stamp each was last seen at.
        self._x = self._y = self._t = np.zeros(0)

    def __len__(self) -> int:
        return len(self._x)

    def _forget(self, stamp: float, pose, fov: tuple[float, float]) -> None:
        """Drop the points older than ``seconds``, but those within ``keep_near`` of the robot's
        ``pose`` outside the field of view ``fov``."""
        if not len(self._t):
            return
        fresh = stamp - self._t <= self.seconds
        if fresh.all():
            return
        if self.keep_near > 0.0:
            old = np.flatnonzero(~fresh)
            x, y, a = pose
            c, s = math.cos(a), math.sin(a)
            dx, dy = self._x[old] - x, self._y[old] - y
            bx, by = c * dx + s * dy, -s * dx + c * dy
            near = bx * bx + by * by < self.keep_near * self.keep_near
            bearing = np.arctan2(by[near], bx[near])
            fresh[old[near][(bearing < fov[0]) | (bearing > fov[1])]] = True
        self._x, self._y, self._t = self._x[fresh], self._y[fresh], self._t[fresh]

    def _add(self, stamp: float, wx: np.ndarray, wy: np.ndarray) -> None:
        """Store new points (odometry frame); in each ``thin_m`` square the newest stays."""
        t_new = np.full(len(wx), stamp)
        if self.thin_m <= 0.0:
            self._x, self._y = np.concatenate((self._x, wx)), np.concatenate((self._y, wy))
            self._t = np.concatenate((self._t, t_new))
            return
        x = np.concatenate((wx, self._x))          # newest first: unique keeps the first
        y = np.concatenate((wy, self._y))
        t = np.concatenate((t_new, self._t))
        if len(x) > 1:
            cx = np.floor(x * (1.0 / self.thin_m)).astype(np.int64)
            cy = np.floor(y * (1.0 / self.thin_m)).astype(np.int64)
            # The first point of each square, in the order of the squares' keys (what
            # np.unique(..., return_index=True) gives, without its wrapper's overhead).
            key = (cx << 32) ^ (cy & 0xFFFFFFFF)
            order = np.argsort(key, kind="stable")
            sk = key[order]
            head = np.empty(len(sk), dtype=bool)
            head[0] = True
            np.not_equal(sk[1:], sk[:-1], out=head[1:])
            first = order[head]
            x, y, t = x[first], y[first], t[first]
        self._x, self._y, self._t = x, y, t

    def update(self, stamp: float, points: np.ndarray, pose, fov: tuple[float, float] = (-2.0, 2.0)
               ) -> np.ndarray:
        """Remember this scan's points (robot frame at ``pose``); return them plus the
        remembered points that now lie in the blind cone outside ``fov`` (inside it, this scan
        is what counts: a door that opened is gone), all in the current robot frame.

        A remembered point ``w`` (odometry frame) is back in the robot frame at ``(x, y, a)`` as
        ``b = R(-a) (w - (x, y))``; it is returned when its bearing ``atan2(b_y, b_x)`` lies
        outside ``fov``."""
        x, y, a = pose
        c, s = math.cos(a), math.sin(a)
        self._forget(stamp, pose, fov)
        dx, dy = self._x - x, self._y - y              # what the scans before this one saw
        bx = c * dx + s * dy
        by = -s * dx + c * dy
        if fov[0] <= -0.5 * math.pi and fov[1] >= 0.5 * math.pi:
            # A point ahead (b_x > 0) has |bearing| < pi/2: inside the field of view, no atan2.
            cand = np.flatnonzero(bx <= 0.0)
            bearing = np.arctan2(by[cand], bx[cand])
            sel = cand[(bearing < fov[0]) | (bearing > fov[1])]
        else:
            bearing = np.arctan2(by, bx)
            sel = np.flatnonzero((bearing < fov[0]) | (bearing > fov[1]))
        if stamp - self._last_kept >= self.min_step:   # else the view has not moved
            self._last_kept = stamp
            pts = points[:: self.stride]
            qx, qy = pts[:, 0], pts[:, 1]
            keep = qx * qx + qy * qy < self.radius * self.radius
            qx, qy = qx[keep], qy[keep]
            self._add(stamp, x + c * qx - s * qy, y + s * qx + c * qy)
        n = len(points)
        out = np.empty((n + len(sel), 2))
        out[:n] = points
        out[n:, 0] = bx[sel]
        out[n:, 1] = by[sel]
        return out


def drop_blind_translation(ref: BaseReference, blind_bearing: float,
                           project_rad: float = 0.0) -> BaseReference:
    """The reference without the part of its translation that points more than
    ``blind_bearing`` off the laser's axis: behind the field of view may lie a wall never seen
    (the memory holds only what was seen), so the base never backs into it. Rotation is kept.

    A translation at most ``project_rad`` past the limit is projected onto the limit's direction
    ``u = (cos L, +-sin L)`` (the side of the request): ``v' = (v . u) u``, which keeps
    ``cos(beta - L)`` of its speed and never points past the limit. Dropped whole, a robot that
    could not turn to face the way on (a 0.5 m pocket) asked for such translations for seconds
    and stood still. Farther past the limit, or straight back, it is dropped."""
    if ref.vx == 0.0 and ref.vy == 0.0:
        return ref
    bearing = math.atan2(ref.vy, ref.vx)
    past = abs(bearing) - blind_bearing
    if past <= 0.0:
        return ref
    if past > project_rad or ref.vy == 0.0:
        return BaseReference(0.0, 0.0, ref.omega)
    side = math.copysign(blind_bearing, bearing)
    ux, uy = math.cos(side), math.sin(side)
    along = ref.vx * ux + ref.vy * uy
    return BaseReference(along * ux, along * uy, ref.omega)


def _penetration(points: np.ndarray, ref: BaseReference, t: np.ndarray, hx: float, hy: float) -> np.ndarray:
    """How deep each point sits inside the box at each horizon time, ``(len(t), N)`` (<=0: out)."""
    return _depth(np.ascontiguousarray(points[:, 0]), np.ascontiguousarray(points[:, 1]), ref, t,
                  hx, hy)


def _depth(x: np.ndarray, y: np.ndarray, ref: BaseReference, t: np.ndarray, hx: float, hy: float
           ) -> np.ndarray:
    """:func:`_penetration` for points given as x and y columns."""
    return _depths(x, y, [(ref.vx, ref.vy, ref.omega)], t, hx, hy)[0]


def _depths(x: np.ndarray, y: np.ndarray, cmds: list[tuple[float, float, float]], t: np.ndarray,
            hx: float, hy: float) -> np.ndarray:
    """Depth of every point at every horizon time for several commands at once,
    ``(len(cmds), len(t), N)``; each command's slice is what it alone would give.

    Pose after time t under constant body velocity (midpoint rule for the translation),
    ``theta = omega t``, ``p = t R(theta/2) (v_x, v_y)``; a point q in that pose's frame is
    ``l = R(-theta) (q - p)``; its depth is ``min(h_x - |l_x|, h_y - |l_y|)``.
    """
    j, n_t = len(cmds), len(t)
    v = np.array(cmds, dtype=float)                   # (J, 3)
    vx, vy, om = (np.repeat(v[:, i], n_t) for i in range(3))
    tt = np.tile(t, j)                                 # every command's times, one after another
    th = om * tt
    cm, sm = np.cos(th / 2), np.sin(th / 2)
    px = tt * (cm * vx - sm * vy)
    py = tt * (sm * vx + cm * vy)
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    dx = x[None, :] - px[:, None]
    dy = y[None, :] - py[:, None]
    lx = c * dx
    lx += s * dy
    ly = -s * dx
    ly += c * dy
    np.abs(lx, out=lx)
    np.abs(ly, out=ly)
    np.subtract(hx, lx, out=lx)
    np.subtract(hy, ly, out=ly)
    return np.minimum(lx, ly, out=lx).reshape(j, n_t, len(x))


@functools.lru_cache(maxsize=8)
def _times(horizon: float, steps: int) -> np.ndarray:
    """The predicted poses' times ``horizon k / steps``, k = 1..steps (cached: fixed settings)."""
    t = np.linspace(horizon / steps, horizon, steps)
    t.setflags(write=False)
    return t


@functools.lru_cache(maxsize=8)
def _outline(hx: float, hy: float) -> tuple[np.ndarray, np.ndarray]:
    """Corners and edge points (five per side) of the ``2 hx`` by ``2 hy`` rectangle."""
    edge = np.linspace(-1.0, 1.0, 5)
    ox = np.concatenate([np.full(5, hx), np.full(5, -hx), edge * hx, edge * hx])
    oy = np.concatenate([edge * hy, edge * hy, np.full(5, hy), np.full(5, -hy)])
    ox.setflags(write=False)
    oy.setflags(write=False)
    return ox, oy


def sweeps_clear(refs: list[BaseReference], points: np.ndarray, footprint: Footprint,
                 params: SafetyParams) -> list[bool]:
    """Whether each reference, unscaled, keeps the predicted sweep ``params.margin`` from every
    point: ``safe_reference(ref, ...)[1] >= 1`` for each, in one batch and without the
    bisection a blocked reference costs there.

    Args:
        refs: candidate references.
        points: laser points ``(N, 2)`` in the robot frame.
        footprint: the robot's rectangle.
        params: margin, horizon and number of predicted poses.

    Returns:
        One flag per reference, in order.
    """
    moving = [i for i, r in enumerate(refs) if not r.is_zero]
    out = [True] * len(refs)
    if not moving:
        return out
    near = _reachable(points, footprint, params, max(math.hypot(refs[i].vx, refs[i].vy)
                                                     for i in moving))
    if near is None:
        return out
    nx, ny, allowed, hx, hy = near
    t = _times(float(params.horizon), int(params.steps))
    cmds = [(refs[i].vx, refs[i].vy, refs[i].omega) for i in moving]
    clear = (_depths(nx, ny, cmds, t, hx, hy) <= allowed).reshape(len(cmds), -1).all(axis=1)
    for i, c in zip(moving, clear.tolist()):
        out[i] = c
    return out


def _reachable(points: np.ndarray, footprint: Footprint, params: SafetyParams, speed: float):
    """The points a sweep at translation ``speed`` can reach, as x and y columns, with each
    one's allowed depth, and the grown box's half sides: ``(x, y, allowed, hx, hy)``; None when
    no point is in reach.

    The box's centre moves ``t |v|`` by the time t (the midpoint rule turns v, it does not
    stretch it) and the box lies within its half-diagonal of that centre, so no point beyond
    ``hypot(hx, hy) + horizon |v|`` can enter it. Points already inside the grown box may not
    get deeper; all others must stay out (at t = 0 a point's depth is
    ``min(h_x - |x|, h_y - |y|)``).
    """
    if len(points) == 0:
        return None
    hx = footprint.length / 2 + params.margin
    hy = footprint.width / 2 + params.margin
    reach = math.hypot(hx, hy) + params.horizon * speed
    px, py = points[:, 0], points[:, 1]
    m = px * px + py * py < reach * reach
    if not m.any():
        return None
    nx, ny = px[m], py[m]
    allowed = np.minimum(hx - np.abs(nx), hy - np.abs(ny))
    np.maximum(allowed, 0.0, out=allowed)
    allowed += 1e-9
    return nx, ny, allowed, hx, hy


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
    if ref.is_zero:
        return ref, 1.0
    # The scaled variants below reach no farther than the request.
    near = _reachable(points, footprint, params, math.hypot(ref.vx, ref.vy))
    if near is None:
        return ref, 1.0
    nx, ny, allowed, hx, hy = near
    t = _times(float(params.horizon), int(params.steps))

    def ok_many(cmds: list[tuple[float, float, float]]) -> list[bool]:
        """Whether each command's sweep keeps clear (all commands in one batch)."""
        if not cmds:
            return []
        clear = _depths(nx, ny, cmds, t, hx, hy) <= allowed
        return clear.reshape(len(cmds), -1).all(axis=1).tolist()

    def scaled(c: BaseReference, k: float) -> tuple[float, float, float]:
        return (c.vx * k, c.vy * k, c.omega * k)

    if ok_many([scaled(ref, 1.0)])[0]:
        return ref, 1.0
    # Blocked: of the request and the request with some of its parts dropped (forward, sideways,
    # rotation), each scaled down until safe, send the one that keeps most of the request. This
    # lets the robot slide sideways or rotate to line up with a narrow mouth instead of freezing.
    # Each part is scaled by the largest k in [0, 1] that keeps clear: k = 1 if that is clear,
    # else by bisection (7 halvings from [0, 1]; 0 if nothing passes). The parts' bisections are
    # independent, so each step tests all parts still searching in one batch.
    parts = _parts(ref)
    lo, hi = [0.0] * len(parts), [1.0] * len(parts)
    at_one = [False] + ok_many([scaled(p, 1.0) for p in parts[1:]])   # the request: blocked
    active = [i for i, clear in enumerate(at_one) if not clear]
    for _ in range(7):
        mids = [(lo[i] + hi[i]) / 2 for i in active]
        for i, mid, clear in zip(active, mids,
                                 ok_many([scaled(parts[i], m) for i, m in zip(active, mids)])):
            if clear:
                lo[i] = mid
            else:
                hi[i] = mid
    best, best_score = STOP_REF, 0.0
    w = ROTATION_WEIGHT
    norm = ref.vx * ref.vx + ref.vy * ref.vy + w * w * ref.omega * ref.omega
    for part, clear, k in zip(parts, at_one, lo):
        k = 1.0 if clear else k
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


class SeenSpace:
    """Which cells near the robot the laser (or the body itself) has covered lately, in the
    odometry frame: the guard lets a turn swing the footprint only through covered space.

    A turn on the spot swings a rear corner through the blind cone behind the laser, into
    space that this very turn cannot see. Remembered wall points cover what was seen from
    elsewhere; a wall never seen at all is covered by nothing, and two runs turned into one.
    Here a cell counts as covered once a beam passed through or ended in it within ``radius``
    of the robot, or the footprint stood wholly over it; a turn whose swept corners reach an
    uncovered cell is refused.

    Each cell keeps the stamp (the caller's clock, as :class:`PointMemory`'s) it was last
    covered at, and a turn trusts only cells covered since a given stamp: the odometry frame
    drifts, and at 5 % drift cells covered at the start of a run, 180 s and over a metre of
    odometry error earlier, vouched for a wall's side behind the robot that the laser had
    never seen (gen_maze_99 turned into it; gen_maze_68 came within 1.1 mm).

    Args:
        cell: cell side [m].
        extent: side of the square kept, centred on the first pose [m].
        radius: beams are sampled out to this distance [m] (only what a turn can reach).
    """

    def __init__(self, cell: float = 0.05, extent: float = 40.0, radius: float = 0.6):
        self.cell, self.radius = cell, radius
        self.n = int(extent / cell)
        # The stamp each cell was last covered at (NaN: never; it passes no comparison).
        self._stamp = np.full((self.n, self.n), np.nan, dtype=np.float32)
        self._origin: tuple[float, float] | None = None
        self._steps = np.arange(0.0, radius, cell / 2)
        self._body_key: tuple[float, float] | None = None
        self._body_pts: tuple[np.ndarray, np.ndarray] = (np.empty(0), np.empty(0))

    def _index(self, x: np.ndarray, y: np.ndarray):
        ix = np.floor((x - self._origin[0]) / self.cell).astype(np.intp)
        iy = np.floor((y - self._origin[1]) / self.cell).astype(np.intp)
        ok = (ix >= 0) & (ix < self.n) & (iy >= 0) & (iy < self.n)
        return ix, iy, ok

    def update(self, pose, ranges: np.ndarray, angles: np.ndarray, valid: np.ndarray,
               footprint, stamp: float = 0.0) -> None:
        """Cover (at ``stamp``) the cells the beams of this scan crossed near the robot, and
        those the footprint lies wholly over."""
        x, y, a = pose
        if self._origin is None:
            h = self.n * self.cell / 2
            self._origin = (x - h, y - h)
        angles = np.asarray(angles)
        # Beams far denser than the cells at ``radius`` add nothing: keep one per half cell of
        # arc there (every 10th of the 1000-beam laser at 0.6 m).
        step = abs(float(angles[1] - angles[0])) if angles.size > 1 else 1.0
        stride = max(1, int(0.5 * self.cell / max(self.radius * step, 1e-9)))
        reach = np.where(valid[::stride], np.minimum(ranges[::stride], self.radius), self.radius)
        s = self._steps
        keep = s[None, :] <= reach[:, None]
        ang = angles[::stride] + a
        px = x + np.cos(ang)[:, None] * s[None, :]
        py = y + np.sin(ang)[:, None] * s[None, :]
        # The body's own rectangle is free space; only cells wholly inside it count (a cell
        # the edge passes through may hold a wall just behind the body). One call for both.
        bx, by = self._body_cells(pose, footprint)
        self._cover(np.concatenate((px[keep], bx)), np.concatenate((py[keep], by)), (x, y),
                    self.radius + math.hypot(footprint.length, footprint.width) / 2, stamp)

    def _cover(self, x: np.ndarray, y: np.ndarray, centre: tuple[float, float] | None = None,
               reach: float = math.inf, stamp: float = 0.0) -> None:
        """Cover the cells of the points at ``stamp``; with ``centre`` and ``reach`` (all points
        lie within ``reach`` of ``centre``) the bounds test is skipped when that square is well
        inside."""
        if centre is not None:
            lim = self.n * self.cell
            ux, uy = centre[0] - self._origin[0], centre[1] - self._origin[1]
            if min(ux, uy) > reach + self.cell and max(ux, uy) < lim - reach - self.cell:
                ix = np.floor((x - self._origin[0]) / self.cell).astype(np.intp)
                iy = np.floor((y - self._origin[1]) / self.cell).astype(np.intp)
                self._stamp.ravel()[iy * self.n + ix] = stamp
                return
        ix, iy, ok = self._index(x, y)
        self._stamp.ravel()[iy[ok] * self.n + ix[ok]] = stamp

    def _body(self, footprint) -> tuple[np.ndarray, np.ndarray]:
        """Sample points of the footprint at half a cell, body frame."""
        key = (footprint.length, footprint.width)
        if self._body_key != key:
            hx, hy = footprint.length / 2, footprint.width / 2
            step = self.cell / 2
            gx, gy = np.meshgrid(np.arange(-hx, hx + 1e-9, step), np.arange(-hy, hy + 1e-9, step))
            self._body_key, self._body_pts = key, (gx.ravel(), gy.ravel())
        return self._body_pts

    def _body_cells(self, pose, footprint) -> tuple[np.ndarray, np.ndarray]:
        """Points (odometry frame) whose cells lie wholly inside the footprint at ``pose``.

        A point of a cell is less than a cell from any other along each grid axis, so less than
        ``w = cell (|cos a| + |sin a|)`` along each body axis: samples ``w`` inside the edges
        are in such cells. (A sample a fixed cell inside, as before, let a cell diagonal to the
        body reach 2 cm past it, and a wall's side 2 cm behind the rear counted as covered.)"""
        x, y, a = pose
        c, s = math.cos(a), math.sin(a)
        gx, gy = self._body(footprint)
        w = self.cell * (abs(c) + abs(s))
        m = (np.abs(gx) <= footprint.length / 2 - w) & (np.abs(gy) <= footprint.width / 2 - w)
        gx, gy = gx[m], gy[m]
        return x + c * gx - s * gy, y + s * gx + c * gy

    def turn_covered(self, pose, omega: float, horizon: float, footprint, steps: int = 6,
                     vx: float = 0.0, vy: float = 0.0, since: float = -math.inf,
                     margin: float = 0.0) -> bool:
        """Whether moving at ``(vx, vy, omega)`` (robot frame) for ``horizon`` keeps the
        footprint's outline grown by ``margin`` (corners and edge points) in cells covered at
        ``since`` or later."""
        if self._origin is None or (omega == 0.0 and vx >= 0.0):
            return True
        x, y, a = pose
        hx, hy = footprint.length / 2 + margin, footprint.width / 2 + margin
        ox, oy = _outline(hx, hy)
        t = _times(float(horizon), int(steps))[:, None]
        th = a + omega * t
        # The pose after t at constant body velocity (midpoint heading for the translation).
        mid = a + omega * t / 2
        cx = x + t * (np.cos(mid) * vx - np.sin(mid) * vy)
        cy = y + t * (np.sin(mid) * vx + np.cos(mid) * vy)
        px = (cx + np.cos(th) * ox - np.sin(th) * oy).ravel()
        py = (cy + np.sin(th) * ox + np.cos(th) * oy).ravel()
        # Outline points still on the body's present rectangle are where the body already is.
        c, s_ = math.cos(a), math.sin(a)
        lx = c * (px - x) + s_ * (py - y)
        ly = -s_ * (px - x) + c * (py - y)
        out = (np.abs(lx) > hx + 1e-6) | (np.abs(ly) > hy + 1e-6)
        px, py = px[out], py[out]
        if px.size == 0:
            return True
        ix, iy, ok = self._index(px, py)
        if not ok.all():
            return False
        return bool((self._stamp[iy, ix] >= since).all())
