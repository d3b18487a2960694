"""Finding worlds: shipped ones by name (``sim/worlds/NAME.yaml``) or any file by path."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from mazebt.errors import Problem, UserError, closest

WORLDS_DIR = Path(str(resources.files("mazebt") / "data" / "worlds"))
DEFAULT_WORLD = "maze_2015"


def shipped_worlds() -> list[str]:
    return sorted(p.stem for p in WORLDS_DIR.glob("*.yaml"))


def resolve_world(name_or_path: str | None) -> Path:
    """A world file's path from a path or a shipped world's name (default: the 2015 maze)."""
    name_or_path = name_or_path or DEFAULT_WORLD
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        if not p.exists():
            raise UserError(Problem(str(p), "", "no such world file"))
        return p
    cand = WORLDS_DIR / f"{name_or_path}.yaml"
    if cand.exists():
        return cand
    raise UserError(Problem(name_or_path, "", "neither a file nor a shipped world"
                            + closest(name_or_path, shipped_worlds())
                            + f"; shipped: {', '.join(shipped_worlds())}"))


def make(name_or_path: str | None = None, seed: int = 0, robot=None, config=None):
    """A :class:`~mazebt.simulator.Simulator` for a shipped world name or a world file."""
    from mazebt.robot.config import load_robot_config
    from mazebt.simulator.simulator import Simulator
    from mazebt.simulator.world import load_world

    robot = robot or load_robot_config()
    return Simulator(load_world(resolve_world(name_or_path), robot.footprint), robot, config, seed)
