"""Occupancy grid: the metric free-space map the frontier solver plans on.

The junction graph (:mod:`mazebt.world_model.junction_graph`) says what the places of the maze
*mean*; this grid says where the robot *can drive* and what it has not seen yet. Each cell holds
the log-odds of being occupied,

    l(m) = log p(m | z_1:t) / (1 - p(m | z_1:t)),

updated per scan with the inverse sensor model of a beam: the cells a beam passes through get
``l += l_free`` (< 0), the cell it ends in gets ``l += l_hit`` (> 0), and l is clamped to
``[l_min, l_max]`` so that a wall that appears (or a door that opens) flips its cells within a
few scans. A beam without a return frees ``no_return_free_m`` of its line: at a dropout this may
wrongly clear a wall cell, which the next scans set back. A run of ``no_return_run`` beams without
a return looks out of the maze through the exit and frees ``no_return_run_free_m``.

The grid is fixed in size (``extent_m`` square, centred at the first pose) and lives in the map
frame of the world model's pose, so it inherits the localiser's corrections as they come.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from mazebt.robot.messages import LaserScan
from mazebt.runs import true_runs
from mazebt.validate import flat_numbers

DEFAULT_PATH = Path(str(resources.files("mazebt.world_model") / "occupancy.yaml"))

UNKNOWN, FREE, OCCUPIED = 0, 1, 2


@dataclass(frozen=True)
class OccupancyConfig:
    """Occupancy-grid parameters; defaults documented in ``occupancy.yaml``."""

    cell_m: float
    extent_m: float
    beam_stride: int
    free_range_m: float
    no_return_free_m: float
    no_return_run: int
    no_return_run_free_m: float
    l_hit: float
    l_free: float
    l_min: float
    l_max: float
    occupied_above: float
    free_below: float


_NUMBERS = ("cell_m", "extent_m", "free_range_m", "no_return_free_m", "no_return_run_free_m",
            "l_hit", "l_free",
            "l_min", "l_max", "occupied_above", "free_below")


def load_occupancy_config(path: str | Path | None = None) -> OccupancyConfig:
    """Load and validate an occupancy-grid configuration (the packaged default when None).

    Raises:
        UserError: listing every problem with its key path and line.
    """
    return _default() if path is None else _load(Path(path))


@functools.lru_cache(maxsize=1)
def _default() -> OccupancyConfig:
    return _load(DEFAULT_PATH)


def _load(path: Path) -> OccupancyConfig:
    values, c = flat_numbers(path, _NUMBERS, ("beam_stride", "no_return_run"))
    for key in ("cell_m", "extent_m", "free_range_m", "l_hit"):
        if values[key] <= 0:
            c.fail((key,), f"must be positive, got {values[key]}")
    if values["l_free"] >= 0:
        c.fail(("l_free",), f"must be negative (a pass-through lowers the odds), got "
                            f"{values['l_free']}")
    if not values["l_min"] < values["free_below"] < values["occupied_above"] < values["l_max"]:
        c.fail(("free_below",), "need l_min < free_below < occupied_above < l_max")
    c.raise_if_any()
    return OccupancyConfig(**values)


def occupied_box(cls: np.ndarray) -> tuple[int, int, int, int] | None:
    """The index bounds ``(row0, row1, col0, col1)`` (inclusive) of the OCCUPIED cells of a class
    array, None without any: the maze's outline as far as its walls were seen (its walls run
    along the map axes)."""
    occ = cls == OCCUPIED
    rows, cols = np.flatnonzero(occ.any(axis=1)), np.flatnonzero(occ.any(axis=0))
    if rows.size == 0:
        return None
    return int(rows[0]), int(rows[-1]), int(cols[0]), int(cols[-1])


def box_lines(box: tuple[int, int, int, int], x0: float, y0: float, h: float
              ) -> tuple[float, float, float, float]:
    """The map lines ``(east, north, west, south)`` of an :func:`occupied_box`: the centres of its
    outermost cells, for a class array whose cell (0, 0) has its lower-left corner at
    ``(x0, y0)`` and whose cells are ``h`` wide."""
    row0, row1, col0, col1 = box
    return (x0 + (col1 + 0.5) * h, y0 + (row1 + 0.5) * h, x0 + (col0 + 0.5) * h,
            y0 + (row0 + 0.5) * h)


class OccupancyGrid:
    """A log-odds occupancy grid in the map frame.

    Args:
        config: grid parameters (the packaged ``occupancy.yaml`` when None).
        centre: map-frame point the grid is centred on [m].
    """

    def __init__(self, config: OccupancyConfig | None = None,
                 centre: tuple[float, float] = (0.0, 0.0)):
        self.config = config or load_occupancy_config()
        c = self.config
        self.cell_m = c.cell_m
        self.n = int(math.ceil(c.extent_m / c.cell_m))
        self.origin = (centre[0] - self.n * c.cell_m / 2, centre[1] - self.n * c.cell_m / 2)
        self.log_odds = np.zeros((self.n, self.n), dtype=np.float32)  # [iy, ix]
        self.scans = 0
        # Row/column span of every cell ever touched, so planners can work on that window only.
        self.bounds: tuple[int, int, int, int] | None = None
        self._trig_key: tuple | None = None
        self._cos = self._sin = None

    # ---- geometry -------------------------------------------------------------------------

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """(iy, ix) of the cell holding map point (x, y) (may be outside the grid)."""
        return (int(math.floor((y - self.origin[1]) / self.cell_m)),
                int(math.floor((x - self.origin[0]) / self.cell_m)))

    def centre_of(self, iy: np.ndarray | int, ix: np.ndarray | int):
        """Map coordinates of cell centres."""
        return (self.origin[0] + (np.asarray(ix) + 0.5) * self.cell_m,
                self.origin[1] + (np.asarray(iy) + 0.5) * self.cell_m)

    def classes(self, window: tuple[int, int, int, int] | None = None) -> np.ndarray:
        """UNKNOWN / FREE / OCCUPIED per cell (of ``window`` = (iy0, iy1, ix0, ix1) if given)."""
        lo = self.log_odds if window is None else \
            self.log_odds[window[0]:window[1], window[2]:window[3]]
        out = np.full(lo.shape, UNKNOWN, dtype=np.uint8)
        out[lo < self.config.free_below] = FREE
        out[lo > self.config.occupied_above] = OCCUPIED
        return out

    def cells_of(self, x, y) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`cell_of` for arrays of map points: ``(iy, ix, inside)``, ``inside`` the
        points on the grid."""
        ix = np.floor((np.asarray(x, dtype=float) - self.origin[0]) / self.cell_m).astype(np.intp)
        iy = np.floor((np.asarray(y, dtype=float) - self.origin[1]) / self.cell_m).astype(np.intp)
        return iy, ix, (ix >= 0) & (iy >= 0) & (ix < self.n) & (iy < self.n)

    def all_free(self, x: np.ndarray, y: np.ndarray) -> bool:
        """Whether every map point (x, y) lies in a FREE cell (False if one is off the grid)."""
        iy, ix, inside = self.cells_of(x, y)
        if not inside.all():
            return False
        return bool(np.all(self.log_odds[iy, ix] < self.config.free_below))

    @staticmethod
    def seen_through(pose: tuple[float, float, float], scan: LaserScan, x, y,
                     beyond_m: float) -> tuple[np.ndarray, np.ndarray]:
        """For map points (x, y) and ``scan`` taken at map pose ``pose``: which lie in the
        laser's view (a beam on each side of theirs), and which of those the beam toward them
        and both its neighbours reach at least ``beyond_m`` past (or return nothing)."""
        r = np.where(scan.valid, scan.ranges, np.inf)
        dx, dy = np.asarray(x, dtype=float) - pose[0], np.asarray(y, dtype=float) - pose[1]
        dist = np.hypot(dx, dy)
        bearing = np.remainder(np.arctan2(dy, dx) - pose[2] - scan.angle_min, 2 * math.pi)
        k = np.rint(bearing / scan.angle_increment).astype(np.intp)
        in_view = (k >= 1) & (k < r.size - 1)
        k = np.where(in_view, k, 1)
        through = in_view.copy()
        for j in (-1, 0, 1):
            through &= r[k + j] >= dist + beyond_m
        return in_view, through

    def clear_band_seen_through(self, pose: tuple[float, float, float], scan: LaserScan,
                                centre: tuple[float, float], heading: float,
                                along: tuple[float, float], half_width: float) -> int:
        """:meth:`clear_seen_through` over a band: ``along`` (from, to) metres from ``centre``
        in direction ``heading``, ``half_width`` either side, sampled at half a cell (a door's
        line: ``wait_door_open`` and the world model's door watch)."""
        step = 0.5 * self.cell_m
        a, b = np.meshgrid(np.arange(along[0], along[1] + 1e-9, step),
                           np.arange(-half_width, half_width + 1e-9, step))
        c, s = math.cos(heading), math.sin(heading)
        return self.clear_seen_through(pose, scan, centre[0] + c * a - s * b,
                                       centre[1] + s * a + c * b)

    def clear_seen_through(self, pose: tuple[float, float, float], scan: LaserScan,
                           x: np.ndarray, y: np.ndarray) -> int:
        """Set the cells holding map points (x, y) that ``scan``, taken at map pose ``pose``,
        sees through to just free (``free_below + l_free``); returns how many cells changed.

        A point is seen through when the beam toward it and both its neighbours reach at least
        a cell beyond it (or return nothing). For a door seen opening (``wait_door_open``): a
        wall cell seen many times sits at ``l_max`` and would take ten folded scans to turn
        free once the door has slid away; cells hidden behind walls are left as they are.
        """
        _, through = self.seen_through(pose, scan, x, y, self.cell_m)
        iy, ix, inside = self.cells_of(np.asarray(x)[through], np.asarray(y)[through])
        flat = np.unique(iy[inside] * self.n + ix[inside])
        lo = self.log_odds.reshape(-1)
        free = self.config.free_below + self.config.l_free
        changed = flat[lo[flat] > free]
        lo[changed] = free
        return int(changed.size)

    # ---- update ---------------------------------------------------------------------------

    def integrate(self, pose: tuple[float, float, float], scan: LaserScan) -> None:
        """Fold one scan taken at map pose ``(x, y, a)`` into the grid."""
        c = self.config
        r = np.asarray(scan.ranges, dtype=float)[::c.beam_stride]
        key = (scan.angle_min, scan.angle_increment, r.size, c.beam_stride)
        if key != self._trig_key:
            ang = scan.angle_min + scan.angle_increment * c.beam_stride * np.arange(r.size)
            self._trig_key, self._cos, self._sin = key, np.cos(ang), np.sin(ang)
        x, y, a = pose
        ca, sa = math.cos(a), math.sin(a)
        # Beam directions in the map frame.
        ux = ca * self._cos - sa * self._sin
        uy = sa * self._cos + ca * self._sin
        valid = (r >= scan.range_min) & (r <= scan.range_max) & np.isfinite(r)
        # Free length per beam: up to one cell short of the return, or no_return_free_m; the
        # samples (one per cell length) are generated for what each beam needs only.
        # A run of beams with no return looks out through the exit: its line clears farther.
        no_return = np.where(_long_runs(~np.isfinite(r) | (r > scan.range_max),
                                        math.ceil(c.no_return_run / c.beam_stride)),
                             c.no_return_run_free_m, c.no_return_free_m)
        free_len = np.where(valid, np.minimum(r - c.cell_m, c.free_range_m), no_return)
        n = np.maximum(0, np.ceil(free_len / c.cell_m)).astype(np.intp)
        # Sample index along its beam, as floats (exact: small integers) for the products below.
        k = np.arange(float(n.sum())) - np.repeat((np.cumsum(n) - n).astype(float), n)
        # In cell units: cell = floor(p0 + k * u), one cell length per sample.
        gx, gy = (x - self.origin[0]) / self.cell_m, (y - self.origin[1]) / self.cell_m
        if k.size:
            # A beam's samples are monotone in k, so their extent is that of its end samples
            # (the same arithmetic): some 500 values to reduce instead of every sample.
            m = n > 0
            ex, ey = gx + ux[m] * (n[m] - 1), gy + uy[m] * (n[m] - 1)
            box = (min(gx, float(ex.min())), max(gx, float(ex.max())),
                   min(gy, float(ey.min())), max(gy, float(ey.max())))
            self._add(gx + np.repeat(ux, n) * k, gy + np.repeat(uy, n) * k, c.l_free, box)
        rv = r[valid] / self.cell_m
        self._add(gx + ux[valid] * rv, gy + uy[valid] * rv, c.l_hit)
        self.scans += 1

    def _add(self, fx: np.ndarray, fy: np.ndarray, delta: float,
             box: tuple[float, float, float, float] | None = None) -> None:
        """Add ``delta`` once to each cell holding a point given in cell units (``box``: the
        points' ``(x_min, x_max, y_min, y_max)`` when the caller knows it)."""
        if fx.size == 0:
            return
        ix = fx.astype(np.intp)          # truncation = floor inside the grid (coordinates > 0)
        iy = fy.astype(np.intp)
        lo_x, hi_x, lo_y, hi_y = box if box is not None else (fx.min(), fx.max(), fy.min(),
                                                               fy.max())
        if lo_x < 0 or lo_y < 0 or hi_x >= self.n or hi_y >= self.n:
            ok = (fx >= 0) & (fx < self.n) & (fy >= 0) & (fy < self.n)
            ix, iy = ix[ok], iy[ok]
            if ix.size == 0:
                return
            lo_x, hi_x, lo_y, hi_y = max(lo_x, 0), min(hi_x, self.n - 1), max(lo_y, 0), \
                min(hi_y, self.n - 1)
        flat = iy * self.n + ix
        lo = self.log_odds.reshape(-1)
        # Fancy-index assignment writes once per distinct cell: one scan is one piece of evidence.
        if delta < 0:
            lo[flat] = np.maximum(lo[flat] + delta, self.config.l_min)
        else:
            lo[flat] = np.minimum(lo[flat] + delta, self.config.l_max)
        b = (int(lo_y), int(hi_y) + 1, int(lo_x), int(hi_x) + 1)
        self.bounds = b if self.bounds is None else (
            min(b[0], self.bounds[0]), max(b[1], self.bounds[1]),
            min(b[2], self.bounds[2]), max(b[3], self.bounds[3]))

    def window(self, margin: int = 2) -> tuple[int, int, int, int] | None:
        """The touched cells' bounding window, grown by ``margin`` cells (None before a scan)."""
        if self.bounds is None:
            return None
        b = self.bounds
        return (max(0, b[0] - margin), min(self.n, b[1] + margin),
                max(0, b[2] - margin), min(self.n, b[3] + margin))

    def draw(self, ax) -> None:
        """Draw the known cells (free light, occupied dark) into a matplotlib axes."""
        w = self.window()
        if w is None:
            return
        cls = self.classes(w)
        img = np.full(cls.shape + (4,), 0.0)
        img[cls == FREE] = (0.55, 0.75, 0.95, 0.25)
        img[cls == OCCUPIED] = (0.2, 0.2, 0.2, 0.5)
        x0, y0 = self.centre_of(w[0], w[2])
        h = self.cell_m / 2
        ax.imshow(img, origin="lower", interpolation="nearest", zorder=0,
                  extent=(x0 - h, x0 - h + cls.shape[1] * self.cell_m,
                          y0 - h, y0 - h + cls.shape[0] * self.cell_m))


def _long_runs(mask: np.ndarray, length: int) -> np.ndarray:
    """The elements of ``mask`` in runs of at least ``length`` consecutive True."""
    out = np.zeros(mask.shape, dtype=bool)
    for start, stop in zip(*true_runs(mask)):
        if stop - start >= length:
            out[start:stop] = True
    return out
