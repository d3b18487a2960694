"""Hand-made occupancy grids for the planner and pocket tests: paint rectangles of known cells."""

from __future__ import annotations

import dataclasses

from mazebt.world_model.occupancy import OccupancyGrid, load_occupancy_config

FREE_L, OCC_L = -1.5, 3.0


def grid(extent: float = 8.0) -> OccupancyGrid:
    """An empty (all unknown) 5 cm grid of side ``extent`` centred at the origin."""
    cfg = dataclasses.replace(load_occupancy_config(), extent_m=extent)
    return OccupancyGrid(cfg, centre=(0.0, 0.0))


def paint(g: OccupancyGrid, x0: float, y0: float, x1: float, y1: float, value: float) -> None:
    """Set the cells whose centres lie in [x0, x1] x [y0, y1] to log-odds ``value``."""
    iy0, ix0 = g.cell_of(x0 + 1e-9, y0 + 1e-9)
    iy1, ix1 = g.cell_of(x1 - 1e-9, y1 - 1e-9)
    g.log_odds[iy0:iy1 + 1, ix0:ix1 + 1] = value
    b = (iy0, iy1 + 1, ix0, ix1 + 1)
    g.bounds = b if g.bounds is None else (min(b[0], g.bounds[0]), max(b[1], g.bounds[1]),
                                           min(b[2], g.bounds[2]), max(b[3], g.bounds[3]))


def corridor_x(g: OccupancyGrid, x0: float, x1: float, yc: float, width: float,
               wall: float = 0.05) -> None:
    """A free x-aligned corridor from x0 to x1 between occupied walls, centred on ``yc``."""
    h = width / 2
    paint(g, x0, yc - h, x1, yc + h, FREE_L)
    paint(g, x0, yc - h - wall, x1, yc - h, OCC_L)
    paint(g, x0, yc + h, x1, yc + h + wall, OCC_L)
