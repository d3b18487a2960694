"""Robot configuration: limits, footprint, laser geometry and gains, from YAML.

The defaults live in ``robot.yaml`` beside this module; :func:`load_robot_config` reads that file
or a user's copy and validates every value.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from mazebt import yamlsource
from mazebt.validate import Checker

DEFAULT_PATH = Path(str(resources.files("mazebt.robot") / "robot.yaml"))


@dataclass(frozen=True)
class Limits:
    v_max: float
    omega_max: float
    a_max: float
    alpha_max: float


@dataclass(frozen=True)
class Footprint:
    """Rectangle centred on the robot: ``length`` along x (forward), ``width`` along y."""

    length: float
    width: float

    def corners(self) -> list[tuple[float, float]]:
        hx, hy = self.length / 2, self.width / 2
        return [(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)]


@dataclass(frozen=True)
class LaserSpec:
    beams: int
    angle_min: float
    angle_max: float
    range_min: float
    range_max: float

    @property
    def angle_increment(self) -> float:
        return (self.angle_max - self.angle_min) / (self.beams - 1)


@dataclass(frozen=True)
class RobotConfig:
    """Everything robot software knows about its robot. Build it with :func:`load_robot_config`;
    its defaults are the documented ones in ``robot.yaml``."""

    limits: Limits
    footprint: Footprint
    laser: LaserSpec
    control_rate_hz: float
    profile: str
    gains: dict[str, float]

    @property
    def period(self) -> float:
        return 1.0 / self.control_rate_hz


def load_robot_config(path: str | Path | None = None) -> RobotConfig:
    """Load and validate a robot configuration (the packaged default when ``path`` is None).

    Raises:
        UserError: listing every problem with its key path and line.
    """
    if path is None:
        return _default()
    return _load(Path(path))


@functools.lru_cache(maxsize=1)
def _default() -> RobotConfig:
    return _load(DEFAULT_PATH)


def _load(path: Path) -> RobotConfig:
    data, source = yamlsource.load(path)
    c = Checker(source)
    top = c.mapping((), data, ["limits", "footprint", "laser", "gains"],
                    ["control_rate_hz", "profile"])
    c.raise_if_any()

    def section(key, cls, ints=()):
        names = list(cls.__dataclass_fields__)
        raw = c.mapping((key,), top[key], required=names)
        if raw is None:
            return None
        vals = {}
        for name, value in raw.items():
            if name in ints:
                v = c.integer((key, name), value, minimum=2)
            elif name.startswith("angle_"):
                v = c.number((key, name), value, minimum=-3.2, maximum=3.2)
            else:
                v = c.number((key, name), value, positive=True)
            if v is not None:
                vals[name] = v
        return cls(**vals) if set(vals) == set(names) else None  # unknown or bad keys: no record

    limits = section("limits", Limits)
    footprint = section("footprint", Footprint)
    laser = section("laser", LaserSpec, ints=("beams",))
    if laser is not None and laser.angle_max <= laser.angle_min:
        c.fail(("laser", "angle_max"), "must be larger than angle_min")
    if laser is not None and laser.range_max <= laser.range_min:
        c.fail(("laser", "range_max"), "must be larger than range_min")
    rate = c.number(("control_rate_hz",), top.get("control_rate_hz", 10.0), positive=True)
    profile = c.string(("profile",), top.get("profile", "sim"))
    gains: dict[str, float] = {}
    profiles = c.mapping(("gains",), top["gains"], allow_extra=True)
    if profiles is not None and profile is not None:
        if profile not in profiles:
            c.fail(("profile",), f"no gains profile '{profile}'; have {sorted(profiles)}")
        else:
            chosen = c.mapping(("gains", profile), profiles[profile], allow_extra=True) or {}
            for name, value in chosen.items():
                v = c.number(("gains", profile, name), value, minimum=0.0)
                if v is not None:
                    gains[str(name)] = v
    c.raise_if_any()
    return RobotConfig(limits, footprint, laser, rate or 10.0, profile or "sim", gains)
