"""Localisation on wall landmarks: an extended Kalman filter (filterpy) plus the wall map.

State ``x = [x, y, theta]`` in the map frame (the start pose is the map origin). Each tick:

1. **Predict** from the odometry increment ``d = (d_x, d_y, d_theta)`` (body frame, see
   :func:`~mazebt.world_model.motion_model.odometry_increment`)::

       x^- = f(x, d, 1)                  F = df/dx,  G = df/du
       P^- = F P F^T + G M G^T            M = diag(sigma_x^2, sigma_y^2, sigma_theta^2)

   with the increment noise M scaled by the motion of the step (``localisation.yaml``).

2. **Update** with the landmarks associated to mapped walls ``(alpha_w, r_w)``; per landmark::

       h(x) = [ alpha_w - theta,  r_w - (x cos(alpha_w) + y sin(alpha_w)) ]
       H    = dh/dx = [[ 0,            0,            -1 ],
                       [ -cos(alpha_w), -sin(alpha_w),  0 ]]

   If the predicted distance is negative the robot sees the line from its other side, and h
   becomes ``(alpha_w - theta + pi, -(r_w - ...))`` (second row of H negated), so the prediction
   has the observation's convention ``p >= 0``. The residual wraps its angle; the measurement
   noise is the landmark's R (its sigmas read about the centroid of its points, see
   :meth:`Localiser._prepare`) plus the wall's own uncertainty mapped through
   ``H_w = dh/d(alpha_w, r_w)``::

       R_eff = R + H_w Sigma_w H_w^T,   H_w = [[1, 0], [x sin(alpha_w) - y cos(alpha_w), 1]]

   All landmarks of a scan that pass their gate make one stacked update (z, h, H stacked,
   R block-diagonal; :meth:`Localiser._correct`). The per-landmark functions below
   (:func:`h_line`, :func:`h_jacobian`, :func:`h_map_jacobian`, :func:`residual`) state the
   model one landmark at a time, in filterpy's calling convention; the tests check the stacked
   update against sequential filterpy updates built from them.

3. **Map**: associated landmarks refine and extend their walls (seen from the posterior); the
   others found new walls.

Robot software: this module never reads ground truth and never imports the simulator.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from filterpy.kalman import ExtendedKalmanFilter

from mazebt import yamlsource
from mazebt.robot.messages import Odometry
from mazebt.validate import Checker
from mazebt.vision.perception import WallLine
from mazebt.world_model import motion_model
from mazebt.world_model.motion_model import wrap_angle
from mazebt.world_model.wall_map import MapConfig, MapObservation, WallMap, observation_row

DEFAULT_PATH = Path(str(resources.files("mazebt.world_model") / "localisation.yaml"))


# ---- configuration ---------------------------------------------------------------------------
@dataclass(frozen=True)
class InitialConfig:
    sigma_xy: float
    sigma_theta: float


@dataclass(frozen=True)
class ProcessNoise:
    """Odometry increment noise (see ``localisation.yaml`` for each term's meaning)."""

    distance_fraction: float
    lateral_fraction: float
    distance_random_walk: float
    heading_per_rad: float
    heading_per_m: float
    floor_m: float
    floor_rad: float


@dataclass(frozen=True)
class OdometryGuard:
    max_step_m: float
    max_step_rad: float


@dataclass(frozen=True)
class MeasurementConfig:
    min_sigma_alpha: float
    min_sigma_p: float
    sigma_scale: float
    min_length_m: float
    update_gate_chi2: float
    relock_after_ticks: float
    relock_sigma_xy: float
    relock_sigma_theta: float


@dataclass(frozen=True)
class LocalisationConfig:
    """All localisation settings; build with :func:`load_localisation_config`."""

    initial: InitialConfig
    process_noise: ProcessNoise
    odometry: OdometryGuard
    measurement: MeasurementConfig
    map: MapConfig
    learn_map: bool


_SECTIONS = {"initial": InitialConfig, "process_noise": ProcessNoise, "odometry": OdometryGuard,
             "measurement": MeasurementConfig, "map": MapConfig}
_POSITIVE = {"relock_after_ticks", "relock_sigma_xy", "relock_sigma_theta", "max_step_m", "max_step_rad", "sigma_scale", "gate_chi2", "update_gate_chi2",
             "max_angle_rad", "max_offset_m", "min_sigma_alpha", "min_sigma_p", "min_sigma_r"}


def parse_localisation_config(data: Any, source: yamlsource.Source) -> LocalisationConfig:
    """Validate localisation settings (every problem reported with its key path and line).

    Args:
        data: parsed YAML.
        source: where it came from.

    Returns:
        The settings.

    Raises:
        UserError: listing every problem.
    """
    c = Checker(source)
    top = c.mapping((), data, required=list(_SECTIONS))
    c.raise_if_any()
    parts: dict[str, Any] = {}
    learn = True
    for sec, cls in _SECTIONS.items():
        names = list(cls.__dataclass_fields__)
        extra = ["learn"] if sec == "map" else []
        raw = c.mapping((sec,), top.get(sec), required=names, optional=extra) or {}
        vals = {}
        for k, v in raw.items():
            if k == "learn":
                if not isinstance(v, bool):
                    c.fail((sec, k), f"expected true or false, got {v!r}")
                else:
                    learn = v
                continue
            x = c.number((sec, k), v, minimum=0.0, positive=k in _POSITIVE)
            if x is not None:
                vals[k] = x
        parts[sec] = cls(**vals) if set(vals) == set(names) else None
    c.raise_if_any()
    return LocalisationConfig(learn_map=learn, **parts)


def load_localisation_config(path: str | Path | None = None) -> LocalisationConfig:
    """Load and validate localisation settings (the packaged defaults when ``path`` is None).

    Args:
        path: a YAML file with every section of ``localisation.yaml``.

    Returns:
        The settings.

    Raises:
        UserError: for a missing file, malformed YAML or a wrong value.
    """
    if path is None:
        return _default_config()
    data, source = yamlsource.load(path)
    return parse_localisation_config(data, source)


@functools.lru_cache(maxsize=1)
def _default_config() -> LocalisationConfig:
    data, source = yamlsource.load(DEFAULT_PATH)
    return parse_localisation_config(data, source)


# ---- measurement model -----------------------------------------------------------------------
def seen_from_behind(x: np.ndarray, alpha_w: float, r_w: float) -> bool:
    """True when the line's predicted distance ``r_w - (x cos(alpha_w) + y sin(alpha_w))`` < 0."""
    xv = np.asarray(x, dtype=float).reshape(3)
    return r_w - (xv[0] * math.cos(alpha_w) + xv[1] * math.sin(alpha_w)) < 0.0


def h_line(x: np.ndarray, alpha_w: float, r_w: float, flip: bool = False) -> np.ndarray:
    """Predicted observation ``h(x) = [alpha_w - theta, r_w - (x cos(alpha_w) + y sin(alpha_w))]``.

    Args:
        x: pose [x, y, theta].
        alpha_w, r_w: the world line.
        flip: the line is seen from its other side: return ``(alpha + pi, -p)``.

    Returns:
        ``[alpha, p]`` as a (2, 1) column (filterpy's convention); alpha wrapped.
    """
    xv = np.asarray(x, dtype=float).reshape(3)
    a = alpha_w - xv[2]
    p = r_w - (xv[0] * math.cos(alpha_w) + xv[1] * math.sin(alpha_w))
    if flip:
        a, p = a + math.pi, -p
    return np.array([[wrap_angle(a)], [p]])


def h_jacobian(x: np.ndarray, alpha_w: float, r_w: float, flip: bool = False) -> np.ndarray:
    """H = dh/dx = [[0, 0, -1], [-cos(alpha_w), -sin(alpha_w), 0]] (row 2 negated when flipped).

    Args:
        x: pose [x, y, theta] (H does not depend on it).
        alpha_w, r_w: the world line.
        flip: as in :func:`h_line`.

    Returns:
        The 2 x 3 Jacobian.
    """
    del x, r_w
    sgn = -1.0 if flip else 1.0
    return np.array([[0.0, 0.0, -1.0],
                     [-sgn * math.cos(alpha_w), -sgn * math.sin(alpha_w), 0.0]])


def h_map_jacobian(x: np.ndarray, alpha_w: float, flip: bool = False) -> np.ndarray:
    """H_w = dh/d(alpha_w, r_w) = [[1, 0], [x sin(alpha_w) - y cos(alpha_w), 1]] (row 2 negated
    when flipped): maps the wall's own covariance into measurement space.

    Args:
        x: pose [x, y, theta].
        alpha_w: the wall's normal direction.
        flip: as in :func:`h_line`.

    Returns:
        The 2 x 2 Jacobian.
    """
    xv = np.asarray(x, dtype=float).reshape(3)
    sgn = -1.0 if flip else 1.0
    return np.array([[1.0, 0.0],
                     [sgn * (xv[0] * math.sin(alpha_w) - xv[1] * math.cos(alpha_w)), sgn]])


def residual(z: np.ndarray, hx: np.ndarray) -> np.ndarray:
    """``y = z - h(x)`` with the angle component wrapped to [-pi, pi).

    Args:
        z: observed ``[alpha, p]``.
        hx: predicted ``[alpha, p]``.

    Returns:
        The residual in the shape of ``z``.
    """
    y = np.asarray(z, dtype=float) - np.asarray(hx, dtype=float)
    flat = y.reshape(-1)
    flat[0] = wrap_angle(flat[0])
    return flat.reshape(y.shape)


# ---- the filter ------------------------------------------------------------------------------
def _inv_sym3(a: float, b: float, c: float, d: float, e: float, f: float
              ) -> tuple[float, float, float, float, float, float] | None:
    """The inverse of the symmetric ``[[a, b, c], [b, d, e], [c, e, f]]`` by its cofactors, as
    the same upper triangle; None unless it is positive definite (its leading minors > 0).

    A 3 x 3 in plain floats: numpy's per-call overhead on it is far more than the arithmetic."""
    m_ad = a * d - b * b
    co_a, co_b, co_c = d * f - e * e, c * e - b * f, b * e - c * d
    det = a * co_a + b * co_b + c * co_c
    if not (a > 0.0 and m_ad > 0.0 and det > 0.0):
        return None
    k = 1.0 / det
    return (co_a * k, co_b * k, co_c * k, (a * f - c * c) * k, (b * c - a * e) * k, m_ad * k)


class _PoseEKF(ExtendedKalmanFilter):
    """filterpy's EKF with the nonlinear motion model ``f`` in the prediction of x."""

    def __init__(self) -> None:
        super().__init__(dim_x=3, dim_z=2, dim_u=3)
        self.dt = 1.0

    def predict_x(self, u: Any = 0) -> None:
        self.x = motion_model.f(self.x, u, self.dt)


def _map_observation(row: tuple[float, ...]) -> MapObservation:
    """A :class:`MapObservation` from a row of :func:`observation_row`."""
    return MapObservation(row[0], row[1], np.array([[row[2], row[3]], [row[3], row[4]]]),
                          np.array([[row[5], row[6]], [row[7], row[8]]]))


@dataclass(frozen=True)
class Estimate:
    """The localiser's output for one tick.

    Args:
        pose: (x, y, theta) in the map frame.
        covariance: 3 x 3 covariance of the pose (read-only).
        associated: landmarks that corrected the pose this tick.
        added: walls founded this tick.
        rejected: landmarks not used (invalid, too short, failed the update gate).
        odometry_skipped: the odometry increment was a glitch (non-finite or a jump) and skipped.
    """

    pose: tuple[float, float, float]
    covariance: np.ndarray = field(compare=False)
    associated: int = 0
    added: int = 0
    rejected: int = 0
    odometry_skipped: bool = False


class Localiser:
    """EKF pose tracking on wall landmarks, building the wall map as it goes.

    Args:
        config: settings (the packaged defaults when None).
        pose: initial pose in the map frame (the map origin by default).
        covariance: initial covariance (from ``initial`` in the config when None).
        wall_map: a map to start from (empty when None).
        learn_map: add and refine walls (the config's ``map.learn`` when None).
    """

    def __init__(self, config: LocalisationConfig | None = None,
                 pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 covariance: np.ndarray | None = None, wall_map: WallMap | None = None,
                 learn_map: bool | None = None):
        self.config = config or load_localisation_config()
        ini = self.config.initial
        self._ekf = _PoseEKF()
        self._ekf.x = np.array(pose, dtype=float).reshape(3, 1)
        self._ekf.P = (np.array(covariance, dtype=float) if covariance is not None else
                       np.diag([ini.sigma_xy ** 2, ini.sigma_xy ** 2, ini.sigma_theta ** 2]))
        self.wall_map = wall_map if wall_map is not None else WallMap(self.config.map)
        self.learn_map = self.config.learn_map if learn_map is None else learn_map
        self._last_odom: tuple[float, float, float] | None = None
        self._skipped = False
        self._lost = 0

    # ---- reading -----------------------------------------------------------------------------
    @property
    def pose(self) -> tuple[float, float, float]:
        x, y, a = self._ekf.x.ravel().tolist()
        return x, y, a

    @property
    def covariance(self) -> np.ndarray:
        p = self._ekf.P.copy()
        p.setflags(write=False)
        return p

    # ---- prediction --------------------------------------------------------------------------
    def increment_noise(self, d: np.ndarray) -> np.ndarray:
        """M, the covariance of an odometry increment, scaled by its motion.

        ``sigma_x = k_d |d| + floor``, ``sigma_y = k_l |d| + floor`` (plus a random-walk variance
        ``k_rw^2 |d|`` on both), ``sigma_theta = k_t |d_theta| + k_tm |d| + floor``.

        Args:
            d: increment (d_x, d_y, d_theta).

        Returns:
            The 3 x 3 diagonal covariance in the body frame.
        """
        pn = self.config.process_noise
        d0, d1, d2 = (float(v) for v in d)    # plain floats: numpy scalars are slow in math
        dist = math.hypot(d0, d1)
        rw = pn.distance_random_walk ** 2 * dist
        sx = pn.distance_fraction * dist + pn.floor_m
        sy = pn.lateral_fraction * dist + pn.floor_m
        st = pn.heading_per_rad * abs(d2) + pn.heading_per_m * dist + pn.floor_rad
        return np.array([[sx ** 2 + rw, 0.0, 0.0], [0.0, sy ** 2 + rw, 0.0], [0.0, 0.0, st ** 2]])

    def predict_increment(self, d: np.ndarray) -> bool:
        """Predict with a body-frame odometry increment (u dt = d, dt = 1).

        Args:
            d: (d_x, d_y, d_theta) since the last prediction.

        Returns:
            False when the increment was not finite or a jump, and was skipped.
        """
        d = np.asarray(d, dtype=float).reshape(3)
        guard = self.config.odometry
        d0, d1, d2 = d.tolist()
        if not (math.isfinite(d0) and math.isfinite(d1) and math.isfinite(d2)) \
                or math.hypot(d0, d1) > guard.max_step_m or abs(d2) > guard.max_step_rad:
            return False
        self._predict(d, 1.0, self.increment_noise(d))
        return True

    def predict_velocity(self, u: np.ndarray, dt: float) -> bool:
        """Predict with body-frame velocities (v_x, v_y, omega) held for ``dt`` seconds.

        Args:
            u: commanded or measured velocities.
            dt: time step [s].

        Returns:
            False when the input was not finite or implied a jump, and was skipped.
        """
        u = np.asarray(u, dtype=float).reshape(3)
        if not math.isfinite(dt) or dt <= 0.0:
            return False
        return self.predict_increment(u * dt)

    def predict_odometry(self, odom: Odometry) -> bool:
        """Predict from a new odometry reading (the first one only sets the baseline).

        Args:
            odom: the newest odometry.

        Returns:
            False when the increment was skipped (a glitch); the baseline moves on regardless, so
            one glitch costs one increment, not the rest of the run.
        """
        cur = (float(odom.x), float(odom.y), float(odom.a))
        if not all(math.isfinite(v) for v in cur):
            return False
        prev, self._last_odom = self._last_odom, cur
        if prev is None:
            return True
        return self.predict_increment(motion_model.odometry_increment(prev, cur))

    def _predict(self, u: np.ndarray, dt: float, m: np.ndarray) -> None:
        ekf = self._ekf
        ekf.dt = dt
        ekf.F = motion_model.jacobian_x(ekf.x, u, dt)
        g = motion_model.jacobian_u(ekf.x, u, dt) / dt   # noise is on the increment u dt
        ekf.Q = g @ m @ g.T
        ekf.predict(u=u)
        ekf.P = 0.5 * (ekf.P + ekf.P.T)

    # ---- correction --------------------------------------------------------------------------
    def _prepare(self, landmarks: Sequence[WallLine]) -> tuple[list[tuple[float, ...]], int]:
        """The usable landmarks of a scan as plain floats, with their measurement covariance R.

        Unusable: a non-finite or non-numeric value, ``p < 0``, a negative sigma, or an observed
        extent shorter than ``min_length_m``. The sigmas (floored, times ``sigma_scale``) are read
        as those of a line fit about the centroid ``c`` of its points: turning the normal by
        ``d_alpha`` about ``c`` moves the foot-point offset by ``s_c d_alpha`` with ``s_c = c . t``,
        ``t = (-sin(alpha), cos(alpha))`` (c taken as the extent's midpoint)::

            R = [[s_a^2,       s_c s_a^2            ],
                 [s_c s_a^2,   s_p^2 + s_c^2 s_a^2  ]]

        Plain floats, not numpy: a scan has a few landmarks, where numpy's per-call overhead
        would be most of the cost.

        Args:
            landmarks: walls seen in the scan.

        Returns:
            ``(rows, rejected)``: per usable landmark ``(alpha, p, x1, y1, x2, y2, R_aa, R_ap,
            R_pp)`` (alpha wrapped), and how many landmarks were unusable.
        """
        mc = self.config.measurement
        lo_a, lo_p, k = mc.min_sigma_alpha, mc.min_sigma_p, mc.sigma_scale
        min_len = mc.min_length_m
        rows = []
        for w in landmarks:
            try:
                a, p, sa, sp = float(w.alpha), float(w.p), float(w.sigma_alpha), float(w.sigma_p)
                x1, y1, x2, y2 = (float(w.start[0]), float(w.start[1]), float(w.end[0]),
                                  float(w.end[1]))
            except (TypeError, ValueError, IndexError):
                continue
            # one test for all eight: a sum is finite only if every term is (and no overflow)
            if not math.isfinite(a + p + sa + sp + x1 + y1 + x2 + y2):
                continue
            if p < 0.0 or sa < 0.0 or sp < 0.0 or math.hypot(x2 - x1, y2 - y1) < min_len:
                continue
            sa, sp = max(sa, lo_a) * k, max(sp, lo_p) * k
            s_c = -0.5 * (x1 + x2) * math.sin(a) + 0.5 * (y1 + y2) * math.cos(a)
            va = sa * sa
            rows.append(((a + math.pi) % motion_model.TWO_PI - math.pi, p, x1, y1, x2, y2,
                         va, s_c * va, sp * sp + s_c * s_c * va))
        return rows, len(landmarks) - len(rows)

    def _map_rows(self, rows: list[tuple[float, ...]]) -> list[tuple[float, ...]]:
        """The landmarks put into the map frame at the current estimate (see
        :func:`~mazebt.world_model.wall_map.observation_row`)."""
        x = self._ekf.x
        p = self._ekf.P
        pose = tuple(x.ravel().tolist())
        pxx, pxy, pxt, _, pyy, pyt, _, _, ptt = p.ravel().tolist()
        pc = (pxx, pxy, pxt, pyy, pyt, ptt)
        return [observation_row(*r[:6], pose, pc, *r[6:]) for r in rows]

    def _correct(self, rows: list[tuple[float, ...]], walls: list[int]) -> list[bool]:
        """One stacked EKF update with every associated landmark that passes its gate.

        For landmark i on wall ``(alpha_i, r_i)`` with covariance ``Sigma_w,i`` (flip sign
        ``e_i = -1`` when the wall is seen from behind, else 1; ``c_i, s_i = cos, sin(alpha_i)``),
        at the prior ``x^- = (x, y, theta)``, ``P^-``::

            h_i(x) = [ alpha_i - theta (+ pi if e_i < 0),  e_i (r_i - x c_i - y s_i) ]
            H_i    = [[ 0, 0, -1 ], [ -e_i c_i, -e_i s_i, 0 ]]
            R_i    = R_meas,i + H_w,i Sigma_w,i H_w,i^T,  H_w,i = [[1, 0], [e_i (x s_i - y c_i), e_i]]
            nu_i   = z_i - h_i(x^-),  nu_i,alpha <- wrap(nu_i,alpha)
            d_i^2  = nu_i^T S_i^-1 nu_i <= update_gate_chi2,   S_i = H_i P^- H_i^T + R_i

        The m landmarks that pass are stacked, ``z = [z_1; ...; z_m]``, ``H = [H_1; ...; H_m]``
        (2m x 3), ``nu = [nu_1; ...; nu_m]``, ``R = blockdiag(R_1, ..., R_m)`` (the landmarks'
        errors are independent given the pose), and one update is made. It is made in
        information form, which with R block-diagonal needs only 3 x 3 sums and two 3 x 3
        inverses (no 2m x 2m solve)::

            P^+ = (P^-^-1 + H^T R^-1 H)^-1 = (P^-^-1 + sum_i H_i^T R_i^-1 H_i)^-1
            K   = P^+ H^T R^-1             (= P^- H^T (H P^- H^T + R)^-1)
            x^+ = x^- + K nu = x^- + P^+ sum_i H_i^T R_i^-1 nu_i     (theta wrapped)

        With ``W_i = R_i^-1 = [[w_aa, w_ap], [w_ap, w_pp]]``, ``u_i = -e_i c_i``,
        ``v_i = -e_i s_i`` and ``g_i = W_i nu_i``::

            H_i^T W_i H_i = [[ w_pp u^2,  w_pp u v,  -w_ap u ],
                             [ w_pp u v,  w_pp v^2,  -w_ap v ],
                             [ -w_ap u,   -w_ap v,    w_aa   ]]
            H_i^T g_i     = ( u g_p, v g_p, -g_a )

        h is linear in x and H does not depend on it, so this equals m sequential updates,
        except that the flip, ``H_w`` and the gates are evaluated once, at the prior: the same to
        first order. The 2 x 2 blocks ``S_i`` are written out in scalars::

            H_i P H_i^T = [[P_tt,                    e_i (c_i P_xt + s_i P_yt)                 ],
                           [e_i (c_i P_xt + s_i P_yt), c_i^2 P_xx + 2 c_i s_i P_xy + s_i^2 P_yy ]]

        Args:
            rows: the associated landmarks, as from :meth:`_prepare`.
            walls: the walls they were associated with.

        Returns:
            Per landmark, whether it passed the gate and corrected the pose.
        """
        ekf = self._ekf
        xv, p = ekf.x, ekf.P
        x, y, th = xv.ravel().tolist()
        pxx, pxy, pxt, _, pyy, pyt, _, _, ptt = p.ravel().tolist()
        gate = self.config.measurement.update_gate_chi2
        two_pi = motion_model.TWO_PI
        ok: list[bool] = []
        info = [0.0] * 6          # H^T R^-1 H, upper triangle (xx, xy, xt, yy, yt, tt)
        gain_b = [0.0] * 3        # H^T R^-1 nu
        used = 0
        for z, j in zip(rows, walls):
            w = self.wall_map[j]
            c, s = math.cos(w.alpha), math.sin(w.alpha)
            pred = w.r - (x * c + y * s)
            e = -1.0 if pred < 0.0 else 1.0
            h_a = w.alpha - th + (math.pi if e < 0.0 else 0.0)
            nu_a = (z[0] - h_a + math.pi) % two_pi - math.pi
            nu_p = z[1] - e * pred
            g = e * (x * s - y * c)
            wa, wb, _, wd = w.cov.ravel().tolist()
            r_aa = z[6] + wa
            r_ap = z[7] + g * wa + e * wb
            r_pp = z[8] + g * g * wa + 2.0 * g * e * wb + wd
            s_aa = ptt + r_aa
            s_ap = e * (c * pxt + s * pyt) + r_ap
            s_pp = c * c * pxx + 2.0 * c * s * pxy + s * s * pyy + r_pp
            det = s_aa * s_pp - s_ap * s_ap
            passed = det > 0.0 and (s_pp * nu_a * nu_a - 2.0 * s_ap * nu_a * nu_p
                                    + s_aa * nu_p * nu_p) / det <= gate   # NaN: False
            det_r = r_aa * r_pp - r_ap * r_ap
            passed = passed and det_r > 0.0
            ok.append(passed)
            if passed:
                # this landmark's share of the information H^T R^-1 H and of H^T R^-1 nu
                w_aa, w_ap, w_pp = r_pp / det_r, -r_ap / det_r, r_aa / det_r
                u, v = -e * c, -e * s
                g_a, g_p = w_aa * nu_a + w_ap * nu_p, w_ap * nu_a + w_pp * nu_p
                info[0] += w_pp * u * u
                info[1] += w_pp * u * v
                info[2] -= w_ap * u
                info[3] += w_pp * v * v
                info[4] -= w_ap * v
                info[5] += w_aa
                gain_b[0] += u * g_p
                gain_b[1] += v * g_p
                gain_b[2] -= g_a
                used += 1
        if used == 0:
            return ok
        prior_info = _inv_sym3(pxx, pxy, pxt, pyy, pyt, ptt)
        if prior_info is None:
            return [False] * len(ok)
        post = _inv_sym3(*(a + b for a, b in zip(prior_info, info)))
        if post is None:
            return [False] * len(ok)
        qxx, qxy, qxt, qyy, qyt, qtt = post
        b0, b1, b2 = gain_b
        xn = np.array([[x + qxx * b0 + qxy * b1 + qxt * b2],
                       [y + qxy * b0 + qyy * b1 + qyt * b2],
                       [(th + qxt * b0 + qyt * b1 + qtt * b2 + math.pi) % two_pi - math.pi]])
        ekf.x = xn
        ekf.P = np.array([[qxx, qxy, qxt], [qxy, qyy, qyt], [qxt, qyt, qtt]])
        return ok

    def update(self, landmarks: Sequence[WallLine]) -> Estimate:
        """Correct the pose with the landmarks of one scan and grow the map.

        Associations are made at the prior (so the order of landmarks does not matter), all of a
        scan's associated landmarks then update the filter in one stacked update (see
        :meth:`_correct`); afterwards the map is refined and extended from the posterior. A
        landmark that matches no wall but lies near one (in angle, offset and extent) is doubtful
        and only rejected: founding a wall from it would put a slightly rotated duplicate in the
        map, which then competes with the original. When every tick has had at least as many
        doubtful landmarks as matching ones for ``relock_after_ticks`` ticks, the estimate has
        left the gates: the covariance is inflated so they open again.

        Args:
            landmarks: walls seen in the current scan (robot frame).

        Returns:
            The estimate after the update.
        """
        mc = self.config.measurement
        rows, rejected = self._prepare(landmarks)
        associated = added = doubtful = 0
        wm = self.wall_map
        if rows:
            idx, near = wm.associate_many(self._map_rows(rows))      # at the prior
            sel = [i for i, j in enumerate(idx) if j >= 0]
            hit = [False] * len(rows)
            if sel:
                for i, h in zip(sel, self._correct([rows[i] for i in sel], [idx[i] for i in sel])):
                    hit[i] = h
            associated = sum(hit)
            doubtful = sum(1 for n, h in zip(near, hit) if n and not h)
            post = self._map_rows(rows) if self.learn_map else []     # at the posterior
            for i in range(len(rows)):
                if hit[i]:
                    if self.learn_map:
                        wm.merge_row(idx[i], post[i])
                    continue
                if near[i] or not self.learn_map:
                    rejected += 1
                    continue
                mo = _map_observation(post[i])
                # against the map as it is now: a wall founded a moment ago from another piece
                # of the same wall in this scan, or a match at the posterior
                idx2, _, near2 = wm.associate(mo)
                if idx2 is not None:
                    wm.merge(idx2, mo)
                elif near2 or mo.length < self.config.map.min_new_length_m:
                    rejected += 1
                else:
                    wm.add(mo)
                    added += 1
        # lost: as many doubtful landmarks as matching ones for a while -> open the gates again
        self._lost = self._lost + 1 if doubtful > 0 and doubtful >= associated else 0
        if self._lost >= mc.relock_after_ticks:
            self._ekf.P = self._ekf.P + np.diag([mc.relock_sigma_xy ** 2, mc.relock_sigma_xy ** 2,
                                                 mc.relock_sigma_theta ** 2])
            self._lost = 0
        return Estimate(self.pose, self.covariance, associated, added, rejected, self._skipped)

    def step(self, odom: Odometry | None, landmarks: Sequence[WallLine] = ()) -> Estimate:
        """One tick: predict from odometry, then correct with the scan's landmarks.

        Args:
            odom: newest odometry (None: no prediction this tick).
            landmarks: walls seen in the newest scan.

        Returns:
            The estimate.
        """
        self._skipped = False
        if odom is not None:
            self._skipped = not self.predict_odometry(odom)
        return self.update(landmarks)
