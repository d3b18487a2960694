"""Small worlds and simulators built in code for the simulator tests (a plain module, no fixtures).

Every world goes through :func:`mazebt.simulator.world.parse_world`, so the tests exercise the same
validation as a world file. Distances are in metres, angles in radians.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Iterable

import numpy as np

from mazebt.robot.config import RobotConfig, load_robot_config
from mazebt.robot.messages import BaseReference
from mazebt.simulator.config import SimConfig, load_sim_config
from mazebt.simulator.simulator import Simulator
from mazebt.simulator.world import World, parse_world

# An exit nobody reaches: worlds that are not about the exit put it far away.
FAR_EXIT = [[100.0, 100.0], [101.0, 100.0], [101.0, 101.0], [100.0, 101.0]]
# A lone wall far away, for worlds that should be empty near the robot.
FAR_WALL = [[-90.0, -90.0], [-90.0, -89.0]]


def box(half: float = 2.0, cx: float = 0.0, cy: float = 0.0) -> list:
    """The four walls of a square room of side ``2 * half`` centred on ``(cx, cy)``."""
    a, b, c, d = (cx - half, cy - half), (cx + half, cy - half), (cx + half, cy + half), \
        (cx - half, cy + half)
    return [[list(a), list(b)], [list(b), list(c)], [list(c), list(d)], [list(d), list(a)]]


def world(
    walls: Iterable | None = None,
    start: tuple[float, float, float] = (0.0, 0.0, 0.0),
    exit: list | None = None,
    doors: list | None = None,
    events: list | None = None,
) -> World:
    """A validated world from plain data (walls default to one far-away wall)."""
    data: dict[str, Any] = {
        "name": "test",
        "robot": {"start": list(start)},
        "walls": list(walls) if walls is not None else [FAR_WALL],
        "exit": exit or FAR_EXIT,
    }
    if doors:
        data["doors"] = doors
    if events:
        data["events"] = events
    return parse_world(data)


def config(**sections: dict) -> SimConfig:
    """Simulator settings with a noise-free laser and walls without end caps (the exact
    geometry of the world file), unless a ``laser`` section says otherwise.

    Example: ``config(rules={"idle_limit_s": 2.0})``.
    """
    over: dict[str, Any] = {"laser": {"noise_sigma": 0.0, "wall_thickness_m": 0.0}}
    for key, value in sections.items():
        over[key] = {**over.get(key, {}), **value}
    return load_sim_config(overrides=over)


def robot(**changes: dict) -> RobotConfig:
    """The default robot with some fields of its sections replaced.

    Example: ``robot(limits={"v_max": 9.0, "a_max": 1000.0})``.
    """
    base = load_robot_config()
    kw = {name: dataclasses.replace(getattr(base, name), **vals) for name, vals in changes.items()}
    return dataclasses.replace(base, **kw)


def sim(w: World, seed: int = 0, cfg: SimConfig | None = None,
        rob: RobotConfig | None = None) -> Simulator:
    """A simulator in ``w``; noise-free laser by default."""
    return Simulator(w, rob or load_robot_config(), cfg or config(), seed)


def drive(s: Simulator, vx: float = 0.0, vy: float = 0.0, omega: float = 0.0,
          seconds: float = 1.0) -> str | None:
    """Command one reference and run for ``seconds``; returns the outcome so far."""
    s.command(BaseReference(vx, vy, omega))
    return s.run_for(seconds)


def settle(s: Simulator, vx: float = 0.0, vy: float = 0.0, omega: float = 0.0) -> None:
    """Command a reference and step until the base has reached it (acceleration limits)."""
    s.command(BaseReference(vx, vy, omega))
    for _ in range(10_000):
        if np.allclose(s.velocity, (s.reference.vx, s.reference.vy, s.reference.omega),
                       atol=1e-12):
            return
        s.step()
    raise AssertionError("the base never reached its reference")


def arc(pose, vx: float, vy: float, omega: float, t: float) -> tuple[float, float, float]:
    """Analytic pose after ``t`` s at constant body-frame velocity, independent of the simulator.

    With heading theta(t) = theta0 + omega t and R the rotation matrix, p' = R(theta) v, so
    p(t) = p0 + (R(theta1 - pi/2) - R(theta0 - pi/2)) v / omega   (omega != 0),
    p(t) = p0 + t R(theta0) v                                      (omega == 0).
    """
    x, y, th = pose
    if omega == 0.0:
        c, s = math.cos(th), math.sin(th)
        return (x + t * (c * vx - s * vy), y + t * (s * vx + c * vy), th)
    th1 = th + omega * t

    def rot(a):  # R(a - pi/2) applied to (vx, vy)
        return (math.sin(a) * vx + math.cos(a) * vy, -math.cos(a) * vx + math.sin(a) * vy)

    p1, p0 = rot(th1), rot(th)
    return (x + (p1[0] - p0[0]) / omega, y + (p1[1] - p0[1]) / omega, th1)


def wrap(a: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def box_ranges(x: float, y: float, angles: np.ndarray, half: float = 2.0) -> np.ndarray:
    """Analytic ray lengths from ``(x, y)`` inside a square room of half side ``half``.

    A ray p + t u leaves the room through the first wall it meets: t = min over the walls ahead of
    (±half - p_k) / u_k for k in {x, y}.
    """
    ux, uy = np.cos(angles), np.sin(angles)
    with np.errstate(divide="ignore"):
        tx = np.where(ux > 0, (half - x) / ux, np.where(ux < 0, (-half - x) / ux, np.inf))
        ty = np.where(uy > 0, (half - y) / uy, np.where(uy < 0, (-half - y) / uy, np.inf))
    return np.minimum(tx, ty)
