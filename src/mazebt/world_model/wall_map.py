"""The wall map: walls in the map frame as lines (alpha_w, r_w) with an extent and a covariance.

A mapped wall is the line ``{q : q . n = r_w}`` with unit normal ``n = (cos alpha_w, sin alpha_w)``
and tangent ``t = (-sin alpha_w, cos alpha_w)``; its extent is the interval ``[s_0, s_1]`` of the
tangent coordinate ``s = q . t``, so its end points are ``r_w n + s_i t``. ``(alpha_w, r_w)`` and
``(alpha_w + pi, -r_w)`` are the same line; a wall keeps the sign it was first seen with and
observations are flipped to it when they compare.

An observed :class:`~mazebt.vision.perception.WallLine` ``(alpha, p)`` (robot frame) seen from the
pose estimate ``(x, y, theta)`` with covariance P is put into the map frame by::

    alpha_w = alpha + theta
    r_w     = p + x cos(alpha_w) + y sin(alpha_w)
    Sigma_o = J_z R J_z^T + J_x P J_x^T
    J_z = d(alpha_w, r_w)/d(alpha, p)    = [[1, 0], [-x sin(alpha_w) + y cos(alpha_w), 1]]
    J_x = d(alpha_w, r_w)/d(x, y, theta) = [[0, 0, 1],
                                            [cos(alpha_w), sin(alpha_w), -x sin(alpha_w) + y cos(alpha_w)]]

Association (nearest neighbour, Mahalanobis gate)::

    nu  = [wrap(alpha_w,o - alpha_w,i), r_w,o - r_w,i]     (observation flipped to the wall's sign)
    d^2 = nu^T (Sigma_o + Sigma_i)^-1 nu  <=  chi^2_2 gate

plus hard limits on |nu| and an extent check: the observed end points projected on the wall's
tangent must overlap the wall's extent or leave a gap of at most ``max_gap_m``, so a collinear
wall across a doorway or a side corridor stays a separate wall.

Merging fuses the two estimates (information form, ``Sigma = (Sigma_i^-1 + Sigma_o^-1)^-1``) with a
covariance floor (the observation is correlated with the pose it was corrected with, so the wall
may not become arbitrarily certain), re-projects the extent on the refined line and extends it
with the observed part.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mazebt.world_model.motion_model import TWO_PI, wrap_angle

Segment = tuple[tuple[float, float], tuple[float, float]]


@dataclass(frozen=True)
class MapConfig:
    """Association and merging settings (defaults documented in ``localisation.yaml``).

    Args:
        gate_chi2: Mahalanobis gate on d^2 for 2 degrees of freedom.
        max_angle_rad: hard limit on the angle difference of an association.
        max_offset_m: hard limit on the offset difference of an association.
        max_gap_m: largest gap along the wall between its extent and an observation.
        min_new_length_m: shortest observed extent that founds a new wall.
        min_sigma_alpha: covariance floor of a mapped wall's angle [rad].
        min_sigma_r: covariance floor of a mapped wall's offset [m].
    """

    gate_chi2: float
    max_angle_rad: float
    max_offset_m: float
    max_gap_m: float
    min_new_length_m: float
    min_sigma_alpha: float
    min_sigma_r: float


@dataclass(frozen=True)
class MapObservation:
    """A wall observation put into the map frame.

    Args:
        alpha: normal direction alpha_w [rad].
        r: signed offset r_w [m].
        cov: 2 x 2 covariance of (alpha_w, r_w).
        points: 2 x 2 array of the observed end points in the map frame.
    """

    alpha: float
    r: float
    cov: np.ndarray = field(compare=False)
    points: np.ndarray = field(compare=False)

    @property
    def length(self) -> float:
        return float(np.hypot(*(self.points[1] - self.points[0])))

    def flipped(self) -> "MapObservation":
        """The same line as ``(alpha + pi, -r)``."""
        d = np.diag([1.0, -1.0])
        return MapObservation(float(wrap_angle(self.alpha + math.pi)), -self.r,
                              d @ self.cov @ d, self.points)


@dataclass(frozen=True)
class MapWall:
    """One wall of the map.

    Args:
        id: stable identifier (order of creation).
        alpha: normal direction alpha_w [rad].
        r: signed offset r_w [m] of the line from the map origin along the normal.
        cov: 2 x 2 covariance of (alpha, r).
        s0, s1: extent along the tangent (s0 <= s1) [m].
        hits: number of observations merged into it.
    """

    id: int
    alpha: float
    r: float
    cov: np.ndarray = field(compare=False)
    s0: float
    s1: float
    hits: int = 1

    @property
    def normal(self) -> np.ndarray:
        return np.array([math.cos(self.alpha), math.sin(self.alpha)])

    @property
    def tangent(self) -> np.ndarray:
        return np.array([-math.sin(self.alpha), math.cos(self.alpha)])

    @property
    def start(self) -> tuple[float, float]:
        q = self.r * self.normal + self.s0 * self.tangent
        return float(q[0]), float(q[1])

    @property
    def end(self) -> tuple[float, float]:
        q = self.r * self.normal + self.s1 * self.tangent
        return float(q[0]), float(q[1])

    @property
    def length(self) -> float:
        return self.s1 - self.s0


def observation_to_map(alpha: float, p: float, start: tuple[float, float],
                       end: tuple[float, float], pose: np.ndarray, pose_cov: np.ndarray,
                       meas_cov: np.ndarray) -> MapObservation:
    """Put a robot-frame line observation into the map frame with its propagated covariance.

    Args:
        alpha, p: the observed line (robot frame) [rad], [m].
        start, end: its observed end points (robot frame) [m].
        pose: pose estimate [x, y, theta].
        pose_cov: its 3 x 3 covariance P.
        meas_cov: 2 x 2 covariance R of (alpha, p).

    Returns:
        The observation in the map frame.
    """
    x, y, th = (float(v) for v in np.asarray(pose, dtype=float).reshape(3))
    aw = float(wrap_angle(alpha + th))
    c, s = math.cos(aw), math.sin(aw)
    rw = p + x * c + y * s
    dr_da = -x * s + y * c
    jz = np.array([[1.0, 0.0], [dr_da, 1.0]])
    jx = np.array([[0.0, 0.0, 1.0], [c, s, dr_da]])
    cov = jz @ meas_cov @ jz.T + jx @ pose_cov @ jx.T
    ct, st = math.cos(th), math.sin(th)
    rot = np.array([[ct, -st], [st, ct]])
    pts = np.array([start, end], dtype=float) @ rot.T + np.array([x, y])
    return MapObservation(aw, float(rw), 0.5 * (cov + cov.T), pts)


def observation_row(alpha: float, p: float, x1: float, y1: float, x2: float, y2: float,
                    pose: tuple[float, float, float], pc: tuple[float, ...],
                    r_aa: float, r_ap: float, r_pp: float) -> tuple[float, ...]:
    """:func:`observation_to_map` written out in scalars (no numpy: the per-tick path handles a
    few landmarks, where numpy's per-call overhead would dominate).

    With ``a = -x sin(alpha_w) + y cos(alpha_w)``, ``j = (cos(alpha_w), sin(alpha_w), a)`` (row 2
    of ``J_x``) and the symmetric R and P, the two products are::

        J_z R J_z^T = [[R_aa,           a R_aa + R_ap              ],
                       [a R_aa + R_ap,  a^2 R_aa + 2 a R_ap + R_pp ]]
        J_x P J_x^T = [[P_tt,           (P j)_t                    ],
                       [(P j)_t,        j^T P j                    ]]

    Args:
        alpha, p: the observed line (robot frame).
        x1, y1, x2, y2: its observed end points (robot frame).
        pose: pose estimate (x, y, theta).
        pc: its covariance's upper triangle (P_xx, P_xy, P_xt, P_yy, P_yt, P_tt).
        r_aa, r_ap, r_pp: the measurement covariance R of (alpha, p).

    Returns:
        ``(alpha_w, r_w, S_aa, S_ar, S_rr, qx1, qy1, qx2, qy2)``: the line, its covariance and
        the end points in the map frame.
    """
    x, y, th = pose
    pxx, pxy, pxt, pyy, pyt, ptt = pc
    aw = (alpha + th + math.pi) % TWO_PI - math.pi
    c, s = math.cos(aw), math.sin(aw)
    rw = p + x * c + y * s
    a = -x * s + y * c
    pj_t = c * pxt + s * pyt + a * ptt
    jpj = (c * (c * pxx + s * pxy + a * pxt) + s * (c * pxy + s * pyy + a * pyt) + a * pj_t)
    s_aa = r_aa + ptt
    s_ar = a * r_aa + r_ap + pj_t
    s_rr = a * a * r_aa + 2.0 * a * r_ap + r_pp + jpj
    ct, st = math.cos(th), math.sin(th)
    return (aw, rw, s_aa, s_ar, s_rr, ct * x1 - st * y1 + x, st * x1 + ct * y1 + y,
            ct * x2 - st * y2 + x, st * x2 + ct * y2 + y)


class WallMap:
    """Walls in the map frame; built from observations, read by the localiser and pictures.

    Args:
        config: association and merging settings.
        walls: walls to start with (e.g. a known map).
    """

    def __init__(self, config: MapConfig, walls: tuple[MapWall, ...] | list[MapWall] = ()):
        self.config = config
        self._walls: list[MapWall] = list(walls)
        self._next_id = max((w.id for w in self._walls), default=-1) + 1
        self._arrays: tuple[np.ndarray, ...] | None = None

    @classmethod
    def from_segments(cls, config: MapConfig, segments, sigma_alpha: float = 0.0,
                      sigma_r: float = 0.0) -> "WallMap":
        """A map of known walls (e.g. a prior map, or a test's ground truth).

        Args:
            config: association and merging settings.
            segments: ``[((x1, y1), (x2, y2)), ...]`` in the map frame.
            sigma_alpha, sigma_r: their uncertainty (raised to the configured floor).

        Returns:
            The map.
        """
        m = cls(config)
        cov = np.diag([sigma_alpha ** 2, sigma_r ** 2])
        for (x1, y1), (x2, y2) in segments:
            alpha = math.atan2(x1 - x2, y2 - y1)  # normal = tangent rotated by -90 deg
            r = x1 * math.cos(alpha) + y1 * math.sin(alpha)
            m.add(MapObservation(alpha, r, cov, np.array([[x1, y1], [x2, y2]], dtype=float)))
        return m

    # ---- reading -----------------------------------------------------------------------------
    @property
    def walls(self) -> tuple[MapWall, ...]:
        return tuple(self._walls)

    def __len__(self) -> int:
        return len(self._walls)

    def __getitem__(self, index: int) -> MapWall:
        return self._walls[index]

    def segments(self) -> list[Segment]:
        """The map as segments ``((x1, y1), (x2, y2))`` in the map frame (for pictures)."""
        return [(w.start, w.end) for w in self._walls]

    def to_json(self) -> list[dict]:
        """JSON-ready walls: line, extent end points and standard deviations."""
        return [{"id": w.id, "alpha": w.alpha, "r": w.r, "start": list(w.start),
                 "end": list(w.end), "sigma_alpha": math.sqrt(w.cov[0, 0]),
                 "sigma_r": math.sqrt(w.cov[1, 1]), "hits": w.hits} for w in self._walls]

    # ---- association -------------------------------------------------------------------------
    def _stack(self) -> tuple[np.ndarray, ...]:
        if self._arrays is None:
            ws = self._walls
            self._arrays = (np.array([w.alpha for w in ws]), np.array([w.r for w in ws]),
                            np.array([w.cov for w in ws]).reshape(-1, 2, 2),
                            np.array([w.s0 for w in ws]), np.array([w.s1 for w in ws]))
        return self._arrays

    def distances(self, obs: MapObservation) -> tuple[np.ndarray, np.ndarray]:
        """Squared Mahalanobis distance of ``obs`` to every wall, and which walls are near it.

        A wall is *near* when it passes the hard gates (angle, offset) and the extent check; it
        matches when it is near and also passes the Mahalanobis gate.

        Args:
            obs: an observation in the map frame.

        Returns:
            ``(d2, near)``: arrays over the walls; d2 is inf where a wall does not match.
        """
        n = len(self._walls)
        if n == 0:
            return np.zeros(0), np.zeros(0, dtype=bool)
        cfg = self.config
        al, r, cov, s0, s1 = self._stack()
        da = wrap_angle(obs.alpha - al)
        flip = np.abs(da) > math.pi / 2
        # (alpha, r) ~ (alpha + pi, -r): compare in the wall's sign
        da = np.where(flip, wrap_angle(da - math.pi), da)
        dr = np.where(flip, -obs.r, obs.r) - r
        sgn = np.where(flip, -1.0, 1.0)
        s_aa = cov[:, 0, 0] + obs.cov[0, 0]
        s_rr = cov[:, 1, 1] + obs.cov[1, 1]
        s_ar = cov[:, 0, 1] + sgn * obs.cov[0, 1]
        det = s_aa * s_rr - s_ar ** 2
        with np.errstate(divide="ignore", invalid="ignore"):
            d2 = (s_rr * da ** 2 - 2.0 * s_ar * da * dr + s_aa * dr ** 2) / det
        # extent: the observed end points on each wall's tangent
        sa, ca = np.sin(al), np.cos(al)
        s_obs = -np.outer(sa, obs.points[:, 0]) + np.outer(ca, obs.points[:, 1])  # (n, 2)
        gap = np.maximum(s_obs.min(axis=1) - s1, s0 - s_obs.max(axis=1))
        near = ((np.abs(da) <= cfg.max_angle_rad) & (np.abs(dr) <= cfg.max_offset_m)
                & (gap <= cfg.max_gap_m))
        match = near & np.isfinite(d2) & (det > 0) & (d2 <= cfg.gate_chi2)
        return np.where(match, d2, np.inf), near

    def associate(self, obs: MapObservation) -> tuple[int | None, float, bool]:
        """The nearest wall passing every gate.

        Args:
            obs: an observation in the map frame.

        Returns:
            ``(index, d2, near)``: the matching wall and its distance, or ``(None, inf, near)``
            when none matches; ``near`` says some wall is close in angle, offset and extent (an
            unmatched observation near a wall is doubtful: it must not found a duplicate wall).
        """
        d2, near = self.distances(obs)
        if not np.isfinite(d2).any():
            return None, math.inf, bool(near.any())
        i = int(np.argmin(d2))
        return i, float(d2[i]), True

    def associate_many(self, rows: list[tuple[float, ...]]) -> tuple[list[int], list[bool]]:
        """:meth:`associate` for the k observations of one scan, against the map as it is now.

        The same gates as :meth:`distances`. The hard angle and offset limits are applied to
        every (observation, wall) pair at once (arrays); the few pairs left get the Mahalanobis
        gate and the extent check one by one. Angles are compared modulo pi:
        ``t = (alpha_o - alpha_i + pi/2) mod 2 pi``, flipped (``(alpha_o + pi, -r_o)``) when
        ``t >= pi``, and ``nu_alpha = t - pi/2`` (minus pi when flipped).

        Args:
            rows: observations as from :func:`observation_row`.

        Returns:
            ``(index, near)``: per observation the nearest matching wall (-1 for none) and
            whether some wall is near it.
        """
        k, n = len(rows), len(self._walls)
        index, near = [-1] * k, [False] * k
        if n == 0 or k == 0:
            return index, near
        cfg = self.config
        al, rr, _, _, _ = self._stack()
        obs = np.array(rows)
        t = (obs[:, 0:1] - al + 0.5 * math.pi) % TWO_PI                    # (k, n)
        flip = t >= math.pi
        da = np.where(flip, t - 1.5 * math.pi, t - 0.5 * math.pi)
        dr = np.where(flip, -obs[:, 1:2], obs[:, 1:2]) - rr
        ko, wi = np.nonzero((np.abs(da) <= cfg.max_angle_rad) & (np.abs(dr) <= cfg.max_offset_m))
        if len(ko) == 0:
            return index, near
        best = [math.inf] * k
        for i, j, a, d, f in zip(ko.tolist(), wi.tolist(), da[ko, wi].tolist(),
                                 dr[ko, wi].tolist(), flip[ko, wi].tolist()):
            w = self._walls[j]
            o = rows[i]
            # extent: the observed end points on the wall's tangent (-sin, cos)
            sn, cs = math.sin(w.alpha), math.cos(w.alpha)
            sa, sb = -o[5] * sn + o[6] * cs, -o[7] * sn + o[8] * cs
            if max(min(sa, sb) - w.s1, w.s0 - max(sa, sb)) > cfg.max_gap_m:
                continue
            near[i] = True
            c00, c01, _, c11 = w.cov.ravel().tolist()
            s_aa = c00 + o[2]
            s_rr = c11 + o[4]
            s_ar = c01 + (-o[3] if f else o[3])
            det = s_aa * s_rr - s_ar * s_ar
            if not det > 0.0:
                continue
            d2 = (s_rr * a * a - 2.0 * s_ar * a * d + s_aa * d * d) / det
            if d2 <= cfg.gate_chi2 and d2 < best[i]:
                best[i], index[i] = d2, j
        return index, near

    # ---- changing ----------------------------------------------------------------------------
    def add(self, obs: MapObservation) -> int:
        """Found a new wall from an observation.

        Args:
            obs: the observation (map frame).

        Returns:
            The new wall's index.
        """
        t = np.array([-math.sin(obs.alpha), math.cos(obs.alpha)])
        s = obs.points @ t
        wall = MapWall(self._next_id, obs.alpha, obs.r, self._floor(obs.cov),
                       float(s.min()), float(s.max()))
        self._next_id += 1
        self._walls.append(wall)
        self._arrays = None
        return len(self._walls) - 1

    def merge(self, index: int, obs: MapObservation) -> MapWall:
        """Fuse an associated observation into wall ``index`` and extend its extent.

        ``Sigma = (Sigma_i^-1 + Sigma_o^-1)^-1``, ``m = m_i + Sigma_i (Sigma_i + Sigma_o)^-1 (m_o - m_i)``
        (angle difference wrapped), then the covariance floor.

        Args:
            index: the wall's index.
            obs: the observation (map frame).

        Returns:
            The updated wall.
        """
        oc, pts = obs.cov, obs.points
        return self._merge(index, obs.alpha, obs.r, float(oc[0, 0]), float(oc[0, 1]),
                           float(oc[1, 1]), float(pts[0, 0]), float(pts[0, 1]),
                           float(pts[1, 0]), float(pts[1, 1]))

    def merge_row(self, index: int, row: tuple[float, ...]) -> MapWall:
        """:meth:`merge` of an observation given as a row of :func:`observation_row` (the
        per-tick path: no arrays built for it).

        Args:
            index: the wall's index.
            row: ``(alpha_w, r_w, S_aa, S_ar, S_rr, qx1, qy1, qx2, qy2)``.

        Returns:
            The updated wall.
        """
        return self._merge(index, *row)

    def _merge(self, index: int, oa: float, orr: float, oaa: float, oar: float, orr_: float,
               x1: float, y1: float, x2: float, y2: float) -> MapWall:
        # written out in scalars: numpy's per-call overhead on 2 x 2 arrays is most of the cost.
        # S = Sigma_i + Sigma_o = [[a, b], [b, d]],  K = Sigma_i S^-1,  Sigma = (I - K) Sigma_i
        w = self._walls[index]
        if abs(wrap_angle(oa - w.alpha)) > math.pi / 2:
            oa, orr, oar = wrap_angle(oa + math.pi), -orr, -oar      # the same line, flipped
        pa, pq, _, pu = w.cov.ravel().tolist()
        nu_a, nu_r = wrap_angle(oa - w.alpha), orr - w.r
        a, b, d = pa + oaa, pq + oar, pu + orr_
        det = a * d - b * b
        if det != 0.0 and math.isfinite(det):
            k00, k01 = (pa * d - pq * b) / det, (pq * a - pa * b) / det
            k10, k11 = (pq * d - pu * b) / det, (pu * a - pq * b) / det
        else:
            k00, k01, k10, k11 = 0.5, 0.0, 0.0, 0.5      # singular sum: split the difference
        alpha = float(wrap_angle(w.alpha + k00 * nu_a + k01 * nu_r))
        r = float(w.r + k10 * nu_a + k11 * nu_r)
        c00 = pa - (k00 * pa + k01 * pq)
        c01 = pq - (k00 * pq + k01 * pu)
        c10 = pq - (k10 * pa + k11 * pq)
        c11 = pu - (k10 * pq + k11 * pu)
        off = 0.5 * (c01 + c10)
        lo_a, lo_r = self.config.min_sigma_alpha ** 2, self.config.min_sigma_r ** 2
        cov = np.array([[max(c00, lo_a), off], [off, max(c11, lo_r)]])   # the floor
        # extent: the old end points r n + s t and the observed ones on the new tangent
        tx, ty = -math.sin(alpha), math.cos(alpha)
        onx, ony = math.cos(w.alpha), math.sin(w.alpha)
        otx, oty = -ony, onx
        s_all = [(w.r * onx + s_ * otx) * tx + (w.r * ony + s_ * oty) * ty for s_ in (w.s0, w.s1)]
        s_all += [x1 * tx + y1 * ty, x2 * tx + y2 * ty]
        new = MapWall(w.id, alpha, r, cov, min(s_all), max(s_all), w.hits + 1)
        self._walls[index] = new
        if self._arrays is not None:   # keep the stacked arrays current instead of rebuilding
            al, rr, cw, s0, s1 = self._arrays
            al[index], rr[index], cw[index] = alpha, r, cov
            s0[index], s1[index] = new.s0, new.s1
        return new

    def _floor(self, cov: np.ndarray) -> np.ndarray:
        lo = np.array([self.config.min_sigma_alpha, self.config.min_sigma_r]) ** 2
        return cov + np.diag(np.maximum(0.0, lo - np.diag(cov)))
