"""Minimap: a small world-aligned occupancy grid around the robot.

The aligned frame has its origin at the laser and is turned by the compass angle so walls run
along its axes; the robot's heading in it is ``-e_z`` and a beam's angle is
``theta_i - e_z`` (the seed's ``theta_i = theta_inc i + theta_min - e_z``):

    x_i = r_i cos(theta_i - e_z),   y_i = r_i sin(theta_i - e_z).

Cells holding a hit are OCCUPIED. A cell is FREE when the beam that passes through its centre (the
nearest beam in angle k, found by index arithmetic, so no per-beam tracing loop is needed) reaches
beyond the centre by a margin: ``rho_cell < max(r_{k-1}, r_k, r_{k+1}) - margin``. This clears
exactly the cells a beam-by-beam line search would: each cell's centre is tested against the beam
nearest to it, and at the grid's border a cell spans several beams, so no beam gap is left
uncleared. Everything else is UNKNOWN.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from mazebt.vision.config import MinimapConfig
from mazebt.vision.points import Beams

UNKNOWN, FREE, OCCUPIED = 0, 1, 2   # build_minimap relies on FREE == 1 (a bool mask's 1)


@dataclass(frozen=True)
class Minimap:
    """A world-aligned occupancy grid; ``grid[i, j]`` is the cell at x_i, y_j (aligned frame).

    Args:
        grid: ``(nx, ny)`` uint8 of UNKNOWN, FREE, OCCUPIED (read-only).
        cell: cell size [m].
        i0, j0: indices of the robot's cell (x = 0, y = 0 is that cell's centre).
        e_z: the rotation applied (aligned = robot turned by -e_z).
        hx, hy: the hits in the aligned frame.
    """

    grid: np.ndarray
    cell: float
    i0: int
    j0: int
    e_z: float
    hx: np.ndarray
    hy: np.ndarray

    @property
    def xs(self) -> np.ndarray:
        """x of each row of cells [m]."""
        return (np.arange(self.grid.shape[0]) - self.i0) * self.cell

    @property
    def ys(self) -> np.ndarray:
        """y of each column of cells [m]."""
        return (np.arange(self.grid.shape[1]) - self.j0) * self.cell

    def ix(self, x: float) -> int:
        """Row index of x, clipped to the grid."""
        return int(min(max(round(x / self.cell) + self.i0, 0), self.grid.shape[0] - 1))

    def jy(self, y: float) -> int:
        """Column index of y, clipped to the grid."""
        return int(min(max(round(y / self.cell) + self.j0, 0), self.grid.shape[1] - 1))


@functools.lru_cache(maxsize=8)
def _cells(cell: float, behind: float, ahead: float, half: float):
    """Cell-centre polar coordinates, cached per grid geometry (they never change)."""
    i0 = int(round(behind / cell))
    j0 = int(round(half / cell))
    nx = i0 + int(round(ahead / cell)) + 1
    ny = 2 * j0 + 1
    xc = (np.arange(nx) - i0) * cell
    yc = (np.arange(ny) - j0) * cell
    X, Y = np.meshgrid(xc, yc, indexing="ij")
    rng = np.hypot(X, Y)
    ang = np.arctan2(Y, X)
    rng.setflags(write=False)
    ang.setflags(write=False)
    return i0, j0, nx, ny, rng, ang


@functools.lru_cache(maxsize=8)
def _beam_pos(cell: float, behind: float, ahead: float, half: float, a0: float, inc: float
              ) -> np.ndarray:
    """``(phi_cell - theta_0) / inc`` of every cell centre, cached per grid and scan geometry."""
    ang = _cells(cell, behind, ahead, half)[5]
    out = (ang - a0) / inc
    out.setflags(write=False)
    return out


def build_minimap(beams: Beams, e_z: float, cfg: MinimapConfig) -> Minimap:
    """The world-aligned occupancy grid of one scan.

    Args:
        beams: the scan's beams (dropouts already filled).
        e_z: compass misalignment [rad] (0 when unknown).
        cfg: grid settings.

    Returns:
        The :class:`Minimap`.
    """
    cell = cfg.cell_m
    i0, j0, nx, ny, rng, ang = _cells(cell, cfg.behind_m, cfg.ahead_m, cfg.half_width_m)
    n = len(beams.ranges)
    if n < 2:
        grid = np.zeros((nx, ny), dtype=np.uint8)
    else:
        a0 = float(beams.angles[0])
        inc = float(beams.angles[1] - beams.angles[0])
        # Beam through each cell centre: its robot-frame angle is the aligned angle + e_z,
        # k = rint((phi_cell + e_z - theta_0) / inc); cells outside the fan take no beam.
        pos = _beam_pos(cell, cfg.behind_m, cfg.ahead_m, cfg.half_width_m, a0, inc)
        k = np.rint(pos + e_z / inc).astype(np.int64)
        # The farthest of the beam and its two neighbours (NaN ignored): a lone dropout or a
        # short neighbour at a grazing wall leaves no uncleared streak. Padded with NaN at both
        # ends, so that a cell outside the fan (k < 0 or k >= n, clipped onto the padding)
        # takes NaN and stays unknown.
        rr = beams.ranges
        r3 = np.empty(n + 2)
        r3[0] = r3[-1] = np.nan
        r3[1:-1] = rr
        np.fmax(r3[2:-1], rr[:-1], out=r3[2:-1])
        np.fmax(r3[1:-2], rr[1:], out=r3[1:-2])
        k += 1
        r = r3.take(k, mode="clip")
        r -= cfg.free_margin_m
        free = rng < r                   # NaN (unreadable, or outside the fan) compares False
        grid = free.view(np.uint8)       # FREE == 1, the rest UNKNOWN == 0
        grid[i0, j0] = FREE  # the robot stands there
    c, s = math.cos(-e_z), math.sin(-e_z)
    hx = c * beams.x - s * beams.y
    hy = s * beams.x + c * beams.y
    ii = np.rint(hx / cell).astype(np.int64) + i0
    jj = np.rint(hy / cell).astype(np.int64) + j0
    ok = (ii >= 0) & (ii < nx) & (jj >= 0) & (jj < ny)
    grid[ii[ok], jj[ok]] = OCCUPIED
    grid.setflags(write=False)
    return Minimap(grid, cell, i0, j0, float(e_z), hx, hy)
