"""Laser-vision parameters from YAML; the documented defaults live in ``vision.yaml`` beside this.

:func:`load_vision_config` reads the packaged defaults, optionally overlaid by a user's file or a
nested ``overrides`` mapping, and validates every value with :class:`~mazebt.validate.Checker`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path
from typing import Any

from mazebt import yamlsource
from mazebt.validate import Checker

DEFAULT_PATH = Path(str(resources.files("mazebt.vision") / "vision.yaml"))


@dataclass(frozen=True)
class ScanConfig:
    dropout_neighbours: int
    min_points: int


@dataclass(frozen=True)
class CompassConfig:
    world_angle_deg: float
    trust_half_m: float
    angle_step_deg: float
    vote_stride: int
    p_step_m: float
    min_points: int
    min_line_points: int
    inlier_m: float
    min_line_length_m: float
    max_lines: int
    large_misalignment_deg: float
    track_half_deg: float
    track_full_every: int
    track_odometry: bool


@dataclass(frozen=True)
class MinimapConfig:
    cell_m: float
    behind_m: float
    ahead_m: float
    half_width_m: float
    free_margin_m: float


@dataclass(frozen=True)
class JunctionConfig:
    box_along_m: float
    box_depth_m: float
    side_depth_m: float
    close_across_m: float
    reach_m: float
    wall_min_m: float
    wall_window_m: tuple[float, float]
    mouth_offset_m: float
    seen_min_m: float
    front_min_m: float
    front_width_m: float
    front_lateral_m: float
    group_gap_m: float
    max_corridor_m: float
    open_space_m: float
    open_space_free_fraction: float
    dead_end_stop_m: float


@dataclass(frozen=True)
class DoorConfig:
    end_wall_min_m: float
    end_wall_max_m: float
    side_wall_min_m: float
    wall_seen_fraction: float
    tolerance_m: float


@dataclass(frozen=True)
class ExitConfig:
    range_m: float
    max_fraction: float


@dataclass(frozen=True)
class WayOutConfig:
    min_beams: int
    min_width_m: float
    max_distance_m: float
    clear_half_width_m: float


@dataclass(frozen=True)
class CentringConfig:
    window_m: tuple[float, float]
    band_m: float


@dataclass(frozen=True)
class LandmarkConfig:
    method: str
    min_points: int
    min_length_m: float
    split_m: float
    break_m: float
    merge_deg: float
    merge_m: float
    hough_gap_m: float
    max_lines: int


@dataclass(frozen=True)
class VisionConfig:
    """All laser-vision parameters; build with :func:`load_vision_config`."""

    scan: ScanConfig
    compass: CompassConfig
    minimap: MinimapConfig
    junction: JunctionConfig
    door: DoorConfig
    exit: ExitConfig
    centring: CentringConfig
    landmarks: LandmarkConfig
    way_out: WayOutConfig


SECTIONS = {"scan": ScanConfig, "compass": CompassConfig, "minimap": MinimapConfig,
            "junction": JunctionConfig, "door": DoorConfig, "exit": ExitConfig,
            "centring": CentringConfig, "landmarks": LandmarkConfig, "way_out": WayOutConfig}
INTEGERS = {"vote_stride", "track_full_every", "dropout_neighbours", "min_points",
            "min_line_points", "max_lines",
            "min_beams"}
RANGES = {"wall_window_m", "window_m"}          # [lo, hi] pairs
BOOLEANS = {"track_odometry"}
FRACTIONS = {"open_space_free_fraction", "max_fraction", "wall_seen_fraction"}
SIGNED = {"mouth_offset_m"}
METHODS = ("split_merge", "hough")
BOX_KEYS = ("box_along_m", "box_depth_m")       # may be null: derived from the robot footprint


def parse_vision_config(data: Any, source: yamlsource.Source) -> VisionConfig:
    """Validate already-parsed vision settings (every section and key required).

    Raises:
        UserError: every problem found, with key path and line.
    """
    c = Checker(source)
    top = c.mapping((), data, required=list(SECTIONS))
    c.raise_if_any()
    parts: dict[str, Any] = {}
    for sec, cls in SECTIONS.items():
        names = [f.name for f in fields(cls)]
        raw = c.mapping((sec,), top[sec], required=names)
        if raw is None:
            continue
        vals: dict[str, Any] = {}
        for k in names:
            if k not in raw:
                continue
            v, path = raw[k], (sec, k)
            if k in BOX_KEYS and v is None:
                vals[k] = _box_from_footprint(k)
            elif k in INTEGERS:
                x = c.integer(path, v, minimum=0 if k == "dropout_neighbours" else 1)
                if x is not None:
                    vals[k] = x
            elif k in BOOLEANS:
                if isinstance(v, bool):
                    vals[k] = v
                else:
                    c.fail(path, f"expected true or false, got {v!r}")
            elif k in RANGES:
                seq = c.sequence(path, v, 2)
                if seq is not None:
                    lo, hi = c.number(path + (0,), seq[0]), c.number(path + (1,), seq[1])
                    if lo is not None and hi is not None:
                        if hi <= lo:
                            c.fail(path, f"expected [lo, hi] with lo < hi, got {v}")
                        else:
                            vals[k] = (lo, hi)
            elif k == "method":
                s = c.string(path, v)
                if s is not None and s not in METHODS:
                    c.fail(path, f"unknown method '{s}'; use one of {', '.join(METHODS)}")
                elif s is not None:
                    vals[k] = s
            else:
                x = c.number(path, v, minimum=None if k in SIGNED else 0.0,
                             maximum=1.0 if k in FRACTIONS else None,
                             positive=k not in SIGNED and k not in FRACTIONS)
                if x is not None:
                    vals[k] = x
        if len(vals) == len(names):
            parts[sec] = cls(**vals)
    c.raise_if_any()
    cfg = VisionConfig(**parts)
    m = cfg.minimap
    if m.cell_m > min(m.behind_m, m.ahead_m, m.half_width_m) / 4:
        c.fail(("minimap", "cell_m"), "is too coarse for the grid extent (need >= 4 cells a side)")
    if cfg.door.end_wall_max_m < cfg.door.end_wall_min_m:
        c.fail(("door", "end_wall_max_m"), "must be at least end_wall_min_m")
    c.raise_if_any()
    return cfg


def _box_from_footprint(key: str) -> float:
    """The box from the robot's footprint: width less one default cell, and its length."""
    from mazebt.robot.config import load_robot_config

    fp = load_robot_config().footprint
    return fp.width - 0.05 if key == "box_along_m" else fp.length


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in (over or {}).items():
        out[k] = _merge(base[k], v) if isinstance(v, dict) and isinstance(base.get(k), dict) else v
    return out


def load_vision_config(path: str | Path | None = None,
                       overrides: dict[str, Any] | None = None) -> VisionConfig:
    """Load and validate the vision settings.

    Args:
        path: a YAML file with some or all settings; missing ones keep the packaged defaults.
        overrides: nested settings applied on top, e.g. ``{"minimap": {"cell_m": 0.04}}``.

    Returns:
        The validated configuration (the packaged default is cached).

    Raises:
        UserError: listing every problem with its key path and line.
    """
    if path is None and not overrides:
        return _default()
    base, source = _defaults()
    data, name = base, str(DEFAULT_PATH)
    if path is not None:
        user, source = yamlsource.load(path)
        if not isinstance(user, dict):
            return parse_vision_config(user, source)  # raises the clear error
        data, name = _merge(base, user), str(path)
        # Unknown sections or keys in the user's file are reported against that file.
        c = Checker(source)
        c.mapping((), user, optional=list(SECTIONS))
        for sec, val in user.items():
            if sec in SECTIONS and isinstance(val, dict):
                c.mapping((sec,), val, optional=[f.name for f in fields(SECTIONS[sec])])
        c.raise_if_any()
    if overrides:
        data = _merge(data, overrides)
    return parse_vision_config(data, source if path is not None else yamlsource.Source(name))


@functools.lru_cache(maxsize=1)
def _defaults() -> tuple[dict, yamlsource.Source]:
    return yamlsource.load(DEFAULT_PATH)


@functools.lru_cache(maxsize=1)
def _default() -> VisionConfig:
    data, source = _defaults()
    return parse_vision_config(data, source)
