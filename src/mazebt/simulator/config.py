"""Simulator settings (noise, drift, rules) from YAML; defaults in ``sim.yaml`` beside this module."""

from __future__ import annotations

import functools
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path
from typing import Any

from mazebt import yamlsource
from mazebt.validate import Checker

DEFAULT_PATH = Path(str(resources.files("mazebt.simulator") / "sim.yaml"))


@dataclass(frozen=True)
class LaserNoise:
    noise_sigma: float
    dropout_rate: float
    wall_thickness_m: float


@dataclass(frozen=True)
class OdometryDrift:
    distance_scale_error: float
    heading_scale_error: float
    heading_drift_rad_per_m: float
    noise_sigma: float


@dataclass(frozen=True)
class Rules:
    time_limit_s: float
    idle_limit_s: float
    idle_speed: float
    door_request_range_m: float
    door_speed_mps: float


@dataclass(frozen=True)
class SimConfig:
    """Simulator settings; build with :func:`load_sim_config` (defaults documented in sim.yaml)."""

    physics_rate_hz: float
    laser: LaserNoise
    odometry: OdometryDrift
    rules: Rules

    def with_overrides(self, overrides: dict[str, Any], name: str = "<overrides>") -> "SimConfig":
        """A copy with ``{"laser": {"noise_sigma": 0.02}, ...}`` applied and validated."""
        return parse_sim_config(_merge(self.as_dict(), overrides), yamlsource.Source(name))

    def as_dict(self) -> dict:
        out: dict[str, Any] = {"physics_rate_hz": self.physics_rate_hz}
        for sec in ("laser", "odometry", "rules"):
            obj = getattr(self, sec)
            out[sec] = {f.name: getattr(obj, f.name) for f in fields(obj)}
        return out


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in (over or {}).items():
        out[k] = _merge(base[k], v) if isinstance(v, dict) and isinstance(base.get(k), dict) else v
    return out


SECTIONS = {"laser": LaserNoise, "odometry": OdometryDrift, "rules": Rules}


# Settings that must be strictly positive (a zero would end every attempt at once or stall doors).
POSITIVE = {"time_limit_s", "idle_limit_s", "door_request_range_m", "door_speed_mps"}
# Signed errors; a scale error must stay above -1 or odometry would run backwards.
SIGNED = {"distance_scale_error", "heading_scale_error", "heading_drift_rad_per_m"}


def parse_sim_config(data: Any, source: yamlsource.Source) -> SimConfig:
    """Validate complete simulator settings (every key present), collecting every problem.

    Raises:
        UserError: one problem per bad value, with key path (and line when ``source`` knows it).
    """
    c = Checker(source)
    top = c.mapping((), data, optional=["physics_rate_hz", *SECTIONS])
    if top is None:
        c.raise_if_any()
    rate = c.number(("physics_rate_hz",), top.get("physics_rate_hz"), minimum=5.0)
    parts = {}
    for sec, cls in SECTIONS.items():
        raw = c.mapping((sec,), top.get(sec), required=[f.name for f in fields(cls)])
        vals = {}
        for k, v in (raw or {}).items():
            if k in SIGNED:
                x = c.number((sec, k), v)
                if x is not None and k != "heading_drift_rad_per_m" and x <= -1.0:
                    c.fail((sec, k), f"must be larger than -1 (a scale factor 1 + error), got {v}")
            else:
                x = c.number((sec, k), v, minimum=0.0, positive=k in POSITIVE)
            if x is not None:
                vals[k] = x
        if sec == "laser" and vals.get("dropout_rate", 0.0) > 1.0:
            c.fail((sec, "dropout_rate"), "is a fraction, must be at most 1")
        parts[sec] = cls(**vals) if set(vals) == {f.name for f in fields(cls)} else None
    c.raise_if_any()
    return SimConfig(rate, **parts)


def load_sim_config(path: str | Path | None = None,
                    overrides: dict[str, Any] | None = None) -> SimConfig:
    """Load and validate simulator settings.

    Args:
        path: a YAML file holding some or all settings; missing ones take the packaged defaults.
        overrides: nested settings applied on top, e.g. ``{"laser": {"noise_sigma": 0.02}}``.

    Returns:
        The validated settings.

    Raises:
        UserError: every bad value, named by file, line and key path (e.g. ``laser.noise_sigma``).
    """
    if path is None and not overrides:
        return _default_config()
    base, _ = _defaults()
    data: dict = base
    source = yamlsource.Source("<overrides>")
    if path is not None:
        user, source = yamlsource.load(path)
        if user is None:
            user = {}  # an empty file changes nothing
        if not isinstance(user, dict):
            parse_sim_config(user, source)  # raises the clear error
        data = _merge(base, user)
    if overrides:
        if path is not None:
            source = yamlsource.Source(f"{path} (with overrides)", source.lines)
        data = _merge(data, overrides)
    return parse_sim_config(data, source)


@functools.lru_cache(maxsize=1)
def _defaults() -> tuple[dict, yamlsource.Source]:
    return yamlsource.load(DEFAULT_PATH)


@functools.lru_cache(maxsize=1)
def _default_config() -> SimConfig:
    data, source = _defaults()
    return parse_sim_config(data, source)
