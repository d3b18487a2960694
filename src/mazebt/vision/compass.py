"""Compass: the robot's angular misalignment e_z with a world of walls at multiples of W.

Method (after the seed's compass function, refined by a line fit):

1. Points ``(x_i, y_i)`` inside the trust area (a square around the robot, robot-aligned) vote in
   a Hough space: ``p(alpha) = x_i cos(alpha) + y_i sin(alpha)``. Because walls cross at
   multiples of the world angle W, the space is folded: alpha in [-W/2, W/2) and its K = 180/W
   rotated copies ``alpha + k W`` share one accumulator row, so every wall of the world votes for
   the same folded angle.
2. The strongest cell gives the coarse folded angle alpha*.
3. The peak cell's wall is fit by total least squares (a better angle than the cell's), then
   the strongest p-peaks at each ``e + k W`` are fit on their inliers (|p_i - p| < inlier
   distance); the misalignment is their count-weighted mean, each folded into [-W/2, W/2):

       e_z = sum_j n_j fold(alpha_j) / sum_j n_j,   fold(a) = ((a + W/2) mod W) - W/2.

A wall's normal is alpha_w - theta in the robot frame, so fold(alpha) = -theta (mod W): e_z is the
rotation that aligns the robot (omega = K_z e_z). The result is only meaningful while
|theta| << W/2; beyond ``large_misalignment_deg`` it is flagged.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from mazebt.vision.config import CompassConfig
from mazebt.vision.lines import LineFit, fit_line, lines_at_angles
from mazebt.vision.perception import Quality


@dataclass(frozen=True)
class CompassResult:
    """The compass's answer.

    Args:
        misalignment: e_z [rad], None when the compass has nothing to align to.
        flags: quality flags raised.
        lines: the refined lines used (robot frame).
        votes: the strongest Hough cell's count.
    """

    misalignment: float | None
    flags: frozenset[Quality]
    lines: tuple[LineFit, ...] = ()
    votes: int = 0


def fold(a: np.ndarray | float, w: float) -> np.ndarray | float:
    """Angle folded into [-w/2, w/2)."""
    if isinstance(a, float):
        # Python's float % has np.mod's sign rule (the divisor's) and result, without the array.
        return (a + w / 2) % w - w / 2
    return np.mod(np.asarray(a) + w / 2, w) - w / 2


def compass(x: np.ndarray, y: np.ndarray, cfg: CompassConfig) -> CompassResult:
    """Misalignment from the points of one scan (robot frame): :func:`coarse_angle` on the
    trust area's points, then :func:`refine_angle` with the lines found there.

    Args:
        x, y: valid scan points [m].
        cfg: compass settings.

    Returns:
        A :class:`CompassResult`; never raises for few or no points.
    """
    xt, yt = trust_points(x, y, cfg)
    e1, flags, votes = coarse_angle(xt, yt, cfg)
    if e1 is None:
        return CompassResult(None, flags, votes=votes)
    w = math.radians(cfg.world_angle_deg)
    fams = e1 + w * np.arange(max(1, int(round(math.pi / w))))
    f = lines_at_angles(xt, yt, fams, cfg.p_step_m, cfg.inlier_m, cfg.min_line_points, None)
    return refine_angle(e1, f, votes, cfg)


def trust_points(x: np.ndarray, y: np.ndarray, cfg: CompassConfig
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The points inside the trust area (a robot-aligned square around the laser)."""
    h = cfg.trust_half_m
    m = (np.abs(x) <= h) & (np.abs(y) <= h)
    return x[m], y[m]


def coarse_angle(xt: np.ndarray, yt: np.ndarray, cfg: CompassConfig,
                 around: float | None = None) -> tuple[float | None, frozenset[Quality], int]:
    """Steps 1 and 2 plus a first fit: the folded angle of the strongest wall.

    Args:
        xt, yt: the trust area's points.
        cfg: compass settings.
        around: if given, only folded angles within ``track_half_deg`` of it are searched
            (tracking: the previous scan's e_z, which the base cannot have turned far from).

    Returns:
        ``(e_1, flags, votes)``; ``e_1`` is None (with a flag) when there is no strong line.
    """
    if len(xt) < cfg.min_points:
        return None, frozenset({Quality.TOO_FEW_POINTS}), 0
    w = math.radians(cfg.world_angle_deg)
    step = math.radians(cfg.angle_step_deg)
    k_fam, base, cos_i, sin_i, offset, pmax, n_p = _hough_table(cfg)
    if around is not None:
        cols = _band(cfg, round(float(fold(float(around), w)), 3))
        if cols is not None:
            cos_i, sin_i, offset = cos_i[cols], sin_i[cols], offset[:, cols]
    # p for every (voting point, angle); rows of the folded accumulator are the base angles.
    # Only every vote_stride-th point votes: the peak need only be coarse, the fit uses all.
    xv, yv = xt[::cfg.vote_stride], yt[::cfg.vote_stride]
    inv = 1.0 / cfg.p_step_m
    p = np.multiply.outer(xv, cos_i)
    p += np.multiply.outer(yv, sin_i)          # (N, K*A): p_i(alpha) / p_step
    h = cfg.trust_half_m
    if len(xv) and max(float(np.abs(xv).max()), float(np.abs(yv).max())) > h:
        # Points outside the trust area (|p| may exceed pmax): keep every vote in its row.
        p += pmax * inv + 0.5
        np.clip(p, 0, n_p - 1, out=p)
        p += offset
    else:
        # Inside it |p| <= sqrt(2) h = pmax, so the p cell lies in [0, n_p - 1] unclipped; the
        # row offset (a whole number) joins the shift before the truncation.
        p += offset + (pmax * inv + 0.5)
    cell = p.astype(np.int64)
    # Each vote weighs r_i / 1 m: beams are spread evenly in angle, so a wall at range r gets
    # points ~1/r apart; the weight makes a cell's votes measure wall length, and a dense blob of
    # points just in front of the robot (which votes alike for every angle) cannot win.
    wts = np.broadcast_to(np.maximum(np.hypot(xv, yv), 0.05)[:, None], cell.shape)
    acc = np.bincount(cell.ravel(), weights=wts.ravel(), minlength=len(base) * n_p)
    best = int(acc.argmax())
    votes = int(acc[best])
    if votes * cfg.vote_stride < cfg.min_line_points:
        return None, frozenset({Quality.NO_STRONG_LINE}), votes
    a_star = float(base[best // n_p])
    p_star = (best % n_p) * cfg.p_step_m - pmax
    e_z = float(fold(a_star, w))
    # The peak cell's own wall (the family that holds most points at p*), fit by total least
    # squares, turns the coarse angle into a good one cheaply.
    sel, n_sel = None, -1
    for k in range(k_fam):
        a = a_star + k * w
        m = np.abs(xt * math.cos(a) + yt * math.sin(a) - p_star) < 1.5 * cfg.inlier_m
        n_m = int(np.count_nonzero(m))
        if n_m > n_sel:
            sel, n_sel = m, n_m
    first = fit_line(xt[sel], yt[sel])
    if first is not None and first.length >= cfg.min_line_length_m and \
            abs(float(fold(first.alpha - a_star, w))) <= step:
        e_z = float(fold(first.alpha, w))
    return e_z, frozenset(), votes


@functools.lru_cache(maxsize=256)
def _band(cfg: CompassConfig, around: float) -> np.ndarray | None:
    """The Hough table's columns (every family's) whose folded angle lies within
    ``track_half_deg`` of ``around``; None when that is all of them. Cached per 1 mrad of
    ``around`` (a robot standing still asks for the same band every scan)."""
    w = math.radians(cfg.world_angle_deg)
    half = math.radians(cfg.track_half_deg)
    if half >= w / 2:
        return None
    k_fam, base = _hough_table(cfg)[:2]
    near = np.flatnonzero(np.abs(fold(base - around, w)) <= half)
    cols = (near[None, :] + len(base) * np.arange(k_fam)[:, None]).ravel()
    cols.setflags(write=False)
    return cols


@functools.lru_cache(maxsize=8)
def _hough_table(cfg: CompassConfig):
    """The Hough space's fixed parts, cached per configuration: folded base angles, the scaled
    cosines and sines of every searched angle, each angle's accumulator-row offset."""
    h = cfg.trust_half_m
    w = math.radians(cfg.world_angle_deg)
    k_fam = max(1, int(round(math.pi / w)))
    step = math.radians(cfg.angle_step_deg)
    base = np.arange(-w / 2, w / 2 - 1e-12, step)                     # (A,)
    alphas = (base[None, :] + w * np.arange(k_fam)[:, None]).ravel()   # (K*A,)
    pmax = h * math.sqrt(2.0)
    n_p = int(math.ceil(2 * pmax / cfg.p_step_m)) + 1
    inv = 1.0 / cfg.p_step_m
    cos_i, sin_i = np.cos(alphas) * inv, np.sin(alphas) * inv
    offset = (np.arange(len(alphas)) % len(base) * n_p)[None, :]
    for a in (base, cos_i, sin_i, offset):
        a.setflags(write=False)
    return k_fam, base, cos_i, sin_i, offset, pmax, n_p


def refine_angle(e1: float, f: dict[str, np.ndarray], votes: int,
                 cfg: CompassConfig, among: np.ndarray | None = None) -> CompassResult:
    """Step 3: the count-weighted mean angle of the strong lines found at ``e_1 + k W``.

    Args:
        e1: the coarse angle from :func:`coarse_angle`.
        f: lines from :func:`~mazebt.vision.lines.lines_at_angles` at ``e_1 + k W``; inliers
            taken around a good angle keep long walls' bands whole (around the Hough cell's
            angle they would be truncated and biased).
        votes: the Hough peak's votes (reported).
        cfg: compass settings.
        among: only these lines of ``f`` count (a mask; as if ``f`` held only them).
    """
    w = math.radians(cfg.world_angle_deg)
    step = math.radians(cfg.angle_step_deg)
    # Only real walls: long enough, supported enough and at the angle searched (a band across a
    # perpendicular wall near the robot holds many points but is a short, wrongly turned stub).
    ok = ((f["t_max"] - f["t_min"] >= cfg.min_line_length_m) & (f["n"] >= cfg.min_line_points)
          & (np.abs(fold(f["alpha"] - e1, w)) <= step))
    good = np.flatnonzero(ok if among is None else ok & among)
    if len(good) == 0:
        # The strongest cell is no wall (no line long and straight enough): clutter.
        return CompassResult(None, frozenset({Quality.NO_STRONG_LINE}), votes=votes)
    top = good[np.argsort(-f["n"][good])][:cfg.max_lines]
    wts = f["n"][top]
    # Average deviations from e_1 (not folded angles, which wrap at +-W/2).
    dev = fold(f["alpha"][top] - e1, w)
    e_z = float(fold(e1 + float(wts @ dev) / float(wts.sum()), w))
    flags = set()
    if abs(e_z) > math.radians(cfg.large_misalignment_deg):
        flags.add(Quality.LARGE_MISALIGNMENT)
    cols = [f[k][top].tolist() for k in ("alpha", "p", "sigma_alpha", "sigma_p", "t_min",
                                         "t_max", "n", "rms")]
    lines = tuple(LineFit(a, p, sa, sp, t0, t1, int(n), rms)
                  for a, p, sa, sp, t0, t1, n, rms in zip(*cols))
    return CompassResult(e_z, frozenset(flags), lines, votes)
