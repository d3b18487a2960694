"""Wall landmarks: the walls in view as lines ``p = x cos(alpha) + y sin(alpha)`` with end points.

Two extractors, measured against each other in ``benchmarks/bench_vision.py`` (docs/vision.md):

- ``split_merge``: the valid points in beam order are cut into chains at range jumps; a chain is
  split recursively at the point farthest from the chord between its ends while that distance
  exceeds ``split_m``; neighbouring pieces that are nearly collinear are merged; each piece is fit
  by total least squares.
- ``hough``: the lines at the compass's angles (``e_z + k W`` in the robot frame) are the p-peaks
  of a histogram of ``p_i = x_i cos(alpha) + y_i sin(alpha)``; each peak's inliers are cut into
  walls at gaps along the line and fit by total least squares.

End points are the extreme supporting points projected onto the fitted line.
"""

from __future__ import annotations

import math

import numpy as np

from mazebt.vision.config import LandmarkConfig
from mazebt.vision.lines import LineFit, fit_line, lines_at_angles
from mazebt.vision.perception import WallLine
from mazebt.vision.points import Beams

HOUGH_P_STEP = 0.03   # [m] p-histogram bin, as the compass's
HOUGH_INLIER = 0.04   # [m] support band around a peak, as the compass's


def extract(beams: Beams, e_z: float | None, world_angle: float, cfg: LandmarkConfig,
            method: str | None = None) -> tuple[WallLine, ...]:
    """The walls in view (robot frame), longest first.

    Args:
        beams: the scan's beams and points.
        e_z: compass angle [rad] (the hough method needs it; without it falls back to split-merge).
        world_angle: W [rad].
        cfg: landmark settings; ``method`` overrides ``cfg.method``.
    """
    method = method or cfg.method
    if beams.count < cfg.min_points:
        return ()
    if method == "hough" and e_z is not None:
        return from_fits(hough_fits(beams, e_z, world_angle, cfg), cfg)
    fits = _split_merge(beams, cfg)
    fits = [f for f in fits if f.n >= cfg.min_points and f.length >= cfg.min_length_m]
    fits.sort(key=lambda f: -f.length)
    return tuple(_wall(f) for f in fits[:cfg.max_lines])


def _wall(f: LineFit) -> WallLine:
    sx, sy = f.point(f.t_min)
    ex, ey = f.point(f.t_max)
    return WallLine(f.alpha, f.p, (round(sx, 4), round(sy, 4)), (round(ex, 4), round(ey, 4)),
                    f.n, max(f.sigma_alpha, 1e-4), max(f.sigma_p, 1e-4))


def _chains(beams: Beams, cfg: LandmarkConfig) -> list[np.ndarray]:
    """Index arrays (into the point list) of points that may lie on one wall."""
    idx = np.flatnonzero(beams.hit)
    if len(idx) < 2:
        return []
    r = np.hypot(beams.x, beams.y)
    jump = np.hypot(np.diff(beams.x), np.diff(beams.y))
    gap_beams = np.diff(idx)
    brk = (jump > cfg.break_m + 0.03 * r[1:]) | (gap_beams > 4)
    cuts = np.flatnonzero(brk) + 1
    return [c for c in np.split(np.arange(len(idx)), cuts) if len(c) >= cfg.min_points]


def _split_merge(beams: Beams, cfg: LandmarkConfig) -> list[LineFit]:
    x, y = beams.x, beams.y
    pieces: list[tuple[int, int]] = []
    for chain in _chains(beams, cfg):
        stack = [(int(chain[0]), int(chain[-1]))]
        while stack:
            s, e = stack.pop()
            if e - s + 1 < cfg.min_points:
                pieces.append((s, e))   # a fragment split off by noise: merging may absorb it
                continue
            dx, dy = x[e] - x[s], y[e] - y[s]
            norm = math.hypot(dx, dy)
            if norm < 1e-9:
                continue
            # Distance of every point of the piece to the chord through its end points.
            d = np.abs((x[s:e + 1] - x[s]) * dy - (y[s:e + 1] - y[s]) * dx) / norm
            k = int(d.argmax())
            if d[k] > cfg.split_m and 0 < k < e - s:
                stack.append((s + k, e))
                stack.append((s, s + k))
            else:
                pieces.append((s, e))
    pieces.sort()
    fits = [(s, e, fit_line(x[s:e + 1], y[s:e + 1])) for s, e in pieces]
    fits = [(s, e, f) for s, e, f in fits if f is not None]
    # Fragments' own fits mean nothing: give them the neighbours' angle and spread so that the
    # merge below judges them by whether the union stays straight.
    
    # Merge neighbours that are nearly the same line (a split caused by noise).
    merged: list[tuple[int, int, LineFit]] = []
    tol_a = math.radians(cfg.merge_deg)
    for s, e, f in fits:
        if merged:
            ps, pe, pf = merged[-1]
            fragment = f.n < cfg.min_points
            da = 0.0 if fragment else abs(math.remainder(f.alpha - pf.alpha, 2 * math.pi))
            # Noise splits long walls into short pieces whose own fits scatter: merge when the
            # union is about as straight as its parts (no corner between them), or when the
            # pieces already agree closely.
            if s <= pe + 5 and (da < 4 * tol_a):
                g = fit_line(x[ps:e + 1], y[ps:e + 1])
                ref = pf.rms if fragment else max(f.rms, pf.rms)
                straight = g is not None and g.rms <= 1.3 * ref + 0.002
                close = da < tol_a and abs(f.p - pf.p) < cfg.merge_m
                if g is not None and (straight or (close and g.rms < cfg.split_m)):
                    merged[-1] = (ps, e, g)
                    continue
        merged.append((s, e, f))
    return [f for _, _, f in merged]


def hough_fits(beams: Beams, e_z: float, w: float, cfg: LandmarkConfig) -> dict[str, np.ndarray]:
    """All wall pieces at the compass's angles ``e_z + k W`` (arrays, see ``lines_at_angles``)."""
    angles = e_z + w * np.arange(max(1, int(round(math.pi / w))))
    return lines_at_angles(beams.x, beams.y, angles, HOUGH_P_STEP, HOUGH_INLIER, cfg.min_points,
                           cfg.hough_gap_m)


def from_fits(f: dict[str, np.ndarray], cfg: LandmarkConfig) -> tuple[WallLine, ...]:
    """Wall landmarks from fitted pieces: enough support and extent, longest first."""
    length = f["t_max"] - f["t_min"]
    keep = np.flatnonzero((f["n"] >= cfg.min_points) & (length >= cfg.min_length_m))
    keep = keep[np.argsort(-length[keep])][:cfg.max_lines]
    if len(keep) == 0:
        return ()
    # What _wall(LineFit(...)) makes of each kept piece, from plain floats (a few per scan,
    # where numpy's per-element indexing and the intermediate records were most of the cost).
    cols = [f[k][keep].tolist() for k in ("alpha", "p", "sigma_alpha", "sigma_p", "t_min",
                                          "t_max", "n")]
    out = []
    for a, p, sa, sp, t0, t1, n in zip(*cols):
        c, s = math.cos(a), math.sin(a)
        out.append(WallLine(a, p, (round(p * c - t0 * s, 4), round(p * s + t0 * c, 4)),
                            (round(p * c - t1 * s, 4), round(p * s + t1 * c, 4)), int(n),
                            max(sa, 1e-4), max(sp, 1e-4)))
    return tuple(out)
