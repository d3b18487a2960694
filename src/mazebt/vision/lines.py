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
