"""Finding worlds: shipped ones by name (``sim/worlds/NAME.yaml``) or any file by path."""

from __future__ import annotations

from pathlib import Path

from mazebt.shipped import DATA, names, resolve

WORLDS_DIR = DATA / "worlds"
DEFAULT_WORLD = "maze_2015"


def shipped_worlds() -> list[str]:
    return names(WORLDS_DIR)


def resolve_world(name_or_path: str | None) -> Path:
    """A world file's path from a path or a shipped world's name (default: the 2015 maze)."""
    return resolve(name_or_path or DEFAULT_WORLD, WORLDS_DIR, "world")


def make(name_or_path: str | None = None, seed: int = 0, robot=None, config=None):
    """A :class:`~mazebt.simulator.Simulator` for a shipped world name or a world file."""
    from mazebt.robot.config import load_robot_config
    from mazebt.simulator.simulator import Simulator
    from mazebt.simulator.world import load_world

    robot = robot or load_robot_config()
    return Simulator(load_world(resolve_world(name_or_path), robot.footprint), robot, config, seed)
