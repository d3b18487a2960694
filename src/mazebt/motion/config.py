"""Motion-skill parameters from ``motion.yaml`` (documented defaults beside this module)."""

from __future__ import annotations

import functools
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path

from mazebt import yamlsource
from mazebt.validate import Checker

DEFAULT_PATH = Path(str(resources.files("mazebt.motion") / "motion.yaml"))


@dataclass(frozen=True)
class CorridorParams:
    speed: float
    slow_distance: float
    stop_distance: float
    max_misalignment: float


@dataclass(frozen=True)
class TurnParams:
    speed: float
    depth: float
    min_radius: float
    done_tolerance: float
    corner_margin: float
    align_distance: float
    handover_heading: float


@dataclass(frozen=True)
class TurnAroundParams:
    tolerance: float
    clearance: float


@dataclass(frozen=True)
class SafetyParams:
    margin: float
    horizon: float
    steps: float
    blind_bearing: float
    blind_project_rad: float
    median_beams: float
    median_keep_m: float
    turn_rate_gap: float
    covered_turn_halvings: float
    blind_covered_speed: float


@dataclass(frozen=True)
class PathParams:
    speed: float
    lookahead: float
    lookahead_narrow: float
    corner_speed: float
    corner_angle: float
    decel: float
    goal_tolerance: float
    turn_first: float
    sideways_below: float
    narrow_lead: float
    narrow_lead_margin: float


@dataclass(frozen=True)
class MotionConfig:
    corridor: CorridorParams
    turn: TurnParams
    turn_around: TurnAroundParams
    safety: SafetyParams
    path: PathParams


_SECTIONS = {"corridor": CorridorParams, "turn": TurnParams, "turn_around": TurnAroundParams,
             "safety": SafetyParams, "path": PathParams}


# Settings for which 0 is meaningful (it turns the feature off); every other one is positive.
_ZERO_OK = {"blind_project_rad", "covered_turn_halvings", "blind_covered_speed", "narrow_lead",
            "narrow_lead_margin"}


def load_motion_config(path: str | Path | None = None) -> MotionConfig:
    """Load and validate motion parameters (the packaged defaults when ``path`` is None)."""
    return _load(Path(path)) if path is not None else _default()


@functools.lru_cache(maxsize=1)
def _default() -> MotionConfig:
    return _load(DEFAULT_PATH)


def _load(path: Path) -> MotionConfig:
    data, source = yamlsource.load(path)
    c = Checker(source)
    top = c.mapping((), data, required=list(_SECTIONS))
    c.raise_if_any()
    parts = {}
    for sec, cls in _SECTIONS.items():
        names = [f.name for f in fields(cls)]
        raw = c.mapping((sec,), top[sec], required=names) or {}
        vals = {k: c.number((sec, k), v, minimum=0.0) if k in _ZERO_OK else
                c.number((sec, k), v, positive=True) for k, v in raw.items() if k in names}
        parts[sec] = cls(**vals) if None not in vals.values() and len(vals) == len(names) else None
    c.raise_if_any()
    return MotionConfig(**parts)
