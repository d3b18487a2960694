"""Total-least-squares line fitting, shared by the compass and the landmark extractors.

A line is ``p = x cos(alpha) + y sin(alpha)`` (Hesse normal form). For points with centroid
``(xm, ym)`` and centred second moments ``Sxx, Syy, Sxy``, the squared perpendicular residual
``J(alpha) = Sxx cos^2 a + 2 Sxy sin a cos a + Syy sin^2 a`` is smallest at

    alpha = 1/2 atan2(-2 Sxy, Syy - Sxx),     p = xm cos(alpha) + ym sin(alpha).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LineFit:
    """A fitted line with its support.

    Args:
        alpha, p: the normal form, ``p >= 0`` and ``alpha`` in (-pi, pi].
        sigma_alpha, sigma_p: standard deviations from the residual spread [rad], [m].
        t_min, t_max: extent of the points along the line direction ``(-sin a, cos a)``.
        n: number of points.
        rms: residual root mean square [m].
    """

    alpha: float
    p: float
    sigma_alpha: float
    sigma_p: float
    t_min: float
    t_max: float
    n: int
    rms: float

    def point(self, t: float) -> tuple[float, float]:
        """The point at parameter ``t`` along the line."""
        c, s = math.cos(self.alpha), math.sin(self.alpha)
        return (self.p * c - t * s, self.p * s + t * c)

    @property
    def length(self) -> float:
        return self.t_max - self.t_min


def fit_line(x: np.ndarray, y: np.ndarray) -> LineFit | None:
    """Total-least-squares line through points (None for fewer than 2 distinct points)."""
    n = len(x)
    if n < 2:
        return None
    # Sums in one pass each (this runs for every candidate line of every scan).
    sx, sy = float(x.sum()), float(y.sum())
    xm, ym = sx / n, sy / n
    sxx = float(x @ x) - sx * xm
    syy = float(y @ y) - sy * ym
    sxy = float(x @ y) - sx * ym
    if sxx + syy <= 1e-12:
        return None
    a = 0.5 * math.atan2(-2.0 * sxy, syy - sxx)
    c, s = math.cos(a), math.sin(a)
    p = xm * c + ym * s
    if p < 0:  # keep p >= 0 by turning the normal around
        a, p, c, s = a + math.pi, -p, -c, -s
    a = math.atan2(math.sin(a), math.cos(a))
    # Residual and along-line spread from the moments: J(alpha) and the orthogonal moment.
    j_res = max(sxx * c * c + 2 * sxy * s * c + syy * s * s, 0.0)
    spread = max(sxx * s * s - 2 * sxy * s * c + syy * c * c, 0.0)
    t = y * c - x * s
    dof = max(n - 2, 1)
    rms = math.sqrt(j_res / dof)
    sig_a = rms / math.sqrt(spread) if spread > 0 else math.pi
    return LineFit(a, p, sig_a, rms / math.sqrt(n), float(t.min()), float(t.max()), n, rms)


def fit_groups(x: np.ndarray, y: np.ndarray, starts: np.ndarray,
               sizes: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Total-least-squares fits of consecutive groups of points, all at once.

    Args:
        x, y: points ordered so that each group is contiguous.
        starts: index of each group's first point (increasing; the last group runs to the end).
        sizes: each group's number of points, when the caller has them already.

    Returns:
        Arrays (one entry per group): ``alpha``, ``p`` (>= 0), ``n``, ``rms``, ``sigma_alpha``,
        ``sigma_p``, ``t_min``, ``t_max`` (extent along ``(-sin a, cos a)``), as in
        :func:`fit_line`.
    """
    if sizes is None:
        sizes = np.append(starts[1:], len(x)) - starts
    n = sizes.astype(float)
    sx, sy = np.add.reduceat(x, starts), np.add.reduceat(y, starts)
    xm, ym = sx / n, sy / n
    sxx = np.add.reduceat(x * x, starts) - sx * xm
    syy = np.add.reduceat(y * y, starts) - sy * ym
    sxy = np.add.reduceat(x * y, starts) - sx * ym
    a = 0.5 * np.arctan2(-2.0 * sxy, syy - sxx)
    c, s = np.cos(a), np.sin(a)
    p = xm * c + ym * s
    flip = p < 0
    a = np.where(flip, a + np.pi, a)
    c, s, p = np.where(flip, -c, c), np.where(flip, -s, s), np.abs(p)
    a = np.arctan2(np.sin(a), np.cos(a))
    j_res = np.maximum(sxx * c * c + 2 * sxy * s * c + syy * s * s, 0.0)
    spread = np.maximum(sxx * s * s - 2 * sxy * s * c + syy * c * c, 1e-12)
    rms = np.sqrt(j_res / np.maximum(n - 2, 1))
    t = y * np.repeat(c, sizes) - x * np.repeat(s, sizes)
    return {"alpha": a, "p": p, "n": n, "rms": rms, "sigma_alpha": rms / np.sqrt(spread),
            "sigma_p": rms / np.sqrt(n), "t_min": np.minimum.reduceat(t, starts),
            "t_max": np.maximum.reduceat(t, starts)}


def lines_at_angles(x: np.ndarray, y: np.ndarray, angles: np.ndarray, p_step: float,
                    inlier: float, min_points: int, gap: float | None
                    ) -> dict[str, np.ndarray]:
    """Lines whose normal lies near the given angles, found as p-histogram peaks and fit.

    For each angle ``a`` the points' ``p_i = x_i cos a + y_i sin a`` are histogrammed; every
    local maximum with at least ``min_points`` votes is a line, and the points within ``inlier``
    of it are its support (a point goes to its nearest peak). With ``gap`` the support is cut
    where consecutive points along the line are farther apart than ``gap``. Each piece with at
    least ``min_points`` points is fit by total least squares (:func:`fit_groups`).

    Returns:
        The :func:`fit_groups` arrays, empty when nothing qualifies.
    """
    n_a, n_pts = len(angles), len(x)
    if n_a == 0 or n_pts == 0:
        return _empty()
    # All angles at once: row k holds p_i = x_i cos a_k + y_i sin a_k (and t_i along the line).
    cs, sn = np.cos(angles), np.sin(angles)
    P = np.multiply.outer(cs, x)
    P += np.multiply.outer(sn, y)                                     # (A, N)
    lo = P.min(axis=1)
    bins = ((P - lo[:, None]) * (1.0 / p_step) + 0.5).astype(np.int64)
    # One histogram for every angle: block k spans [k nb, (k+1) nb) with an empty bin at each
    # end, so a peak never spans two angles (as if each histogram were padded with zeros).
    nb = int(bins.max()) + 3
    bins += (np.arange(n_a) * nb + 1)[:, None]
    hist = np.bincount(bins.ravel(), minlength=n_a * nb)
    # Peaks: bins with min_points votes (few) that are local maxima.
    pk = np.flatnonzero(hist[1:-1] >= min_points) + 1
    pk = pk[(hist[pk] >= hist[pk - 1]) & (hist[pk] > hist[pk + 1])]
    if len(pk) == 0:
        return _empty()
    ak = pk // nb                                                     # each peak's angle
    centres = lo[ak] + (pk % nb - 1) * p_step
    # Nearest peak of every point among its own angle's peaks: row k is shifted by k * span
    # (more than any row's extent), so the midpoints between consecutive shifted peaks split
    # each row's points among that row's peaks only, and no other row's peak is near.
    span = float((lo + (nb - 2) * p_step).max() - lo.min()) + 1.0
    shifted = centres + ak * span
    q = P + (np.arange(n_a) * span)[:, None]
    q = q.ravel()
    if len(pk) > 1:
        idx = np.searchsorted(0.5 * (shifted[1:] + shifted[:-1]), q, side="right")
    else:
        idx = np.zeros(len(q), dtype=np.int64)
    inl = np.abs(q - shifted[idx]) < inlier
    sel = np.flatnonzero(inl)
    if len(sel) == 0:
        return _empty()
    pt = sel % n_pts
    T = np.multiply.outer(-sn, x)
    T += np.multiply.outer(cs, y)                                     # t_i = y c - x s, (A, N)
    t_sel = T.ravel()[sel]
    # One sort key per point: line label first, position along the line second (|t| < 100 m).
    lab = idx[inl]
    key = lab * 200.0 + t_sel
    order = np.argsort(key)
    key = key[order]
    po = pt[order]
    xx, yy = x[po], y[po]
    lab = lab[order]            # = floor((key + 100) / 200): |t| < 100 m
    brk = lab[1:] != lab[:-1]
    if gap is not None:
        brk |= (key[1:] - key[:-1]) > gap
    starts = np.concatenate(([0], np.flatnonzero(brk) + 1))
    sizes = np.append(starts[1:], len(key)) - starts
    keep = sizes >= min_points
    if not keep.any():
        return _empty()
    if not keep.all():
        # Drop small pieces before fitting: keep the kept groups' points contiguous.
        sel = np.repeat(keep, sizes)
        xx, yy = xx[sel], yy[sel]
        sizes = sizes[keep]
        starts = np.concatenate(([0], np.cumsum(sizes)[:-1]))
    return fit_groups(xx, yy, starts, sizes)


def _empty() -> dict[str, np.ndarray]:
    """The :func:`fit_groups` arrays of no line."""
    return {k: np.zeros(0) for k in ("alpha", "p", "n", "rms", "sigma_alpha", "sigma_p",
                                     "t_min", "t_max")}
