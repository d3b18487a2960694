"""Pictures of worlds: walls, doors, exit, start, events and the oracle path.

:func:`draw_world` draws onto a matplotlib ``Axes`` so that other pictures (run trajectories,
perception plots) can draw over the same map; :func:`save_world_picture` writes a PNG. Uses the
Agg backend: no display needed.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrow, Polygon as MplPolygon  # noqa: E402

from mazebt.robot.config import Footprint, load_robot_config  # noqa: E402
from mazebt.simulator.geometry import footprint_corners  # noqa: E402
from mazebt.simulator.world import World  # noqa: E402

WALL = "black"
DOOR = "#8b4513"       # brown
EXIT = "#2e9e44"       # green
START = "#1f5fbf"      # blue
PATH = "#e07b00"       # orange, dashed
EVENT = "#d62728"      # red


def draw_world(ax, world: World, oracle_result=None, footprint: Footprint | None = None,
               events: bool = True, labels: bool = True) -> None:
    """Draw ``world`` onto ``ax`` (equal aspect, metres).

    Args:
        ax: a matplotlib Axes.
        world: the maze.
        oracle_result: an :class:`~mazebt.simulator.oracle.OracleResult` whose path is drawn
            dashed, or None.
        footprint: the robot's footprint drawn at the start (default from robot.yaml).
        events: draw event walls (dashed red) and trigger regions (red, hatched).
        labels: door ids and the legend.
    """
    footprint = footprint or load_robot_config().footprint
    ex = MplPolygon(world.exit, closed=True, facecolor=EXIT, alpha=0.35, edgecolor=EXIT,
                    linewidth=1.5, label="exit", zorder=1)
    ax.add_patch(ex)
    for i, w in enumerate(world.walls):
        (x1, y1), (x2, y2) = w.segment
        ax.plot([x1, x2], [y1, y2], color=WALL, linewidth=2.2, solid_capstyle="round",
                label="wall" if i == 0 else None, zorder=3)
    for i, d in enumerate(world.doors):
        (x1, y1), (x2, y2) = d.segment
        ax.plot([x1, x2], [y1, y2], color=DOOR, linewidth=5, solid_capstyle="butt",
                label="door" if i == 0 else None, zorder=4)
        if labels:
            ax.annotate(d.id, ((x1 + x2) / 2, (y1 + y2) / 2), xytext=(4, 4),
                        textcoords="offset points", color=DOOR, fontsize=8, weight="bold",
                        zorder=6)
    if events:
        _draw_events(ax, world, labels)
    if oracle_result is not None and getattr(oracle_result, "path", None):
        xs, ys = zip(*oracle_result.path)
        ax.plot(xs, ys, linestyle=(0, (5, 3)), color=PATH, linewidth=1.8, label="oracle path",
                zorder=5)
    _draw_start(ax, world.start, footprint)
    ax.set_aspect("equal")
    x0, y0, x1, y1 = world.bounds()
    pad = 0.4
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, color="#dddddd", linewidth=0.5, zorder=0)
    ax.set_axisbelow(True)
    if labels:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)


def _draw_events(ax, world: World, labels: bool) -> None:
    first_wall = first_region = True
    for k, ev in enumerate(world.events):
        trigger = f"t={ev.at:g} s" if ev.at is not None else "robot in region"
        if ev.when_robot_in is not None:
            ax.add_patch(MplPolygon(ev.when_robot_in, closed=True, facecolor=EVENT, alpha=0.12,
                                    edgecolor=EVENT, hatch="//", linewidth=1.0, zorder=1,
                                    label="event trigger" if first_region else None))
            first_region = False
            if labels:
                cx = sum(p[0] for p in ev.when_robot_in) / len(ev.when_robot_in)
                cy = sum(p[1] for p in ev.when_robot_in) / len(ev.when_robot_in)
                ax.annotate(f"event {k}", (cx, cy), color=EVENT, fontsize=7, ha="center",
                            va="center", zorder=6)
        for w in ev.add_walls:
            (x1, y1), (x2, y2) = w.segment
            ax.plot([x1, x2], [y1, y2], color=EVENT, linewidth=2.2, linestyle=(0, (3, 2)),
                    label="event wall" if first_wall else None, zorder=4)
            first_wall = False
            if labels:
                ax.annotate(f"{k}: {trigger}", ((x1 + x2) / 2, (y1 + y2) / 2), xytext=(4, -10),
                            textcoords="offset points", color=EVENT, fontsize=7, zorder=6)
        for wid in ev.remove_walls:
            for w in world.walls:
                if w.id == wid:
                    (x1, y1), (x2, y2) = w.segment
                    ax.plot([x1, x2], [y1, y2], color="white", linewidth=1.0,
                            linestyle=(0, (2, 2)), zorder=4)
                    if labels:
                        ax.annotate(f"{k}: removed ({trigger})", ((x1 + x2) / 2, (y1 + y2) / 2),
                                    color=EVENT, fontsize=7, zorder=6)


def _draw_start(ax, start, footprint: Footprint) -> None:
    x, y, th = start
    corners = footprint_corners(footprint.length / 2, footprint.width / 2, start)
    ax.add_patch(MplPolygon(corners, closed=True, facecolor=START, alpha=0.25, edgecolor=START,
                            linewidth=1.2, zorder=5, label="start"))
    n = 0.45
    ax.add_patch(FancyArrow(x, y, n * math.cos(th), n * math.sin(th), width=0.03,
                            head_width=0.14, head_length=0.12, length_includes_head=True,
                            color=START, zorder=6))


def world_title(world: World, oracle_result=None) -> str:
    """``name: oracle 12.3 m, 24.6 s`` (or ``no way out``)."""
    if oracle_result is None:
        return world.name
    if oracle_result.length_m is None:
        return f"{world.name}: no way out"
    doors = f", through {', '.join(oracle_result.through_doors)}" \
        if oracle_result.through_doors else ""
    return (f"{world.name}: oracle {oracle_result.length_m:.2f} m, "
            f"{oracle_result.time_s:.1f} s{doors}")


def save_world_picture(world: World, path: str | Path, oracle_result=None,
                       footprint: Footprint | None = None, dpi: int = 120) -> Path:
    """Write a PNG of ``world`` (size scaled to the maze) and return its path."""
    x0, y0, x1, y1 = world.bounds()
    w, h = max(x1 - x0, 1.0), max(y1 - y0, 1.0)
    scale = min(9.0 / w, 7.5 / h, 1.6)
    fig, ax = plt.subplots(figsize=(max(4.5, w * scale) + 1.8, max(3.0, h * scale) + 0.8))
    try:
        draw_world(ax, world, oracle_result, footprint)
        ax.set_title(world_title(world, oracle_result), fontsize=10)
        fig.tight_layout()
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=dpi)
    finally:
        plt.close(fig)
    return path
