"""The perception record: everything laser vision found in one scan, as one immutable value.

The 2015 team lost its final run because junction semantics travelled twice (type codes and
left/right/front booleans) and one went stale. Here a junction is a kind plus a frozenset of
openings, and every consumer reads this record; there is no second encoding.
"""

from __future__ import annotations

import enum
from dataclasses import MISSING, dataclass, field
from typing import Any, Callable

import numpy as np


class Opening(str, enum.Enum):
    """A way out of a decision point, relative to the robot's heading there."""

    LEFT = "left"
    RIGHT = "right"
    FRONT = "front"


class JunctionKind(str, enum.Enum):
    CORRIDOR = "corridor"      # no decision point within reach; the way ahead is open
    DEAD_END = "dead_end"
    JUNCTION = "junction"      # side openings (and maybe front)
    OPEN_SPACE = "open_space"
    EXIT = "exit"              # nothing around the robot: it is outside the maze


@dataclass(frozen=True)
class Corner:
    """Dimensions a turn needs (the seed's d1..d4), robot frame, metres.

    Args:
        entry_near: distance ahead to the near edge of the side opening.
        entry_far: distance ahead to the far edge of the side opening.
        width: the side corridor's width (entry_far - entry_near).
        lateral: distance sideways from the robot to the side opening's mouth.
    """

    entry_near: float
    entry_far: float
    width: float
    lateral: float


@dataclass(frozen=True)
class Junction:
    """The nearest decision point beside or ahead of the robot."""

    kind: JunctionKind
    openings: frozenset[Opening] = frozenset()
    distance_m: float = 0.0
    corners: tuple[tuple[Opening, Corner], ...] = ()

    def corner(self, opening: Opening) -> Corner | None:
        return dict(self.corners).get(opening)


@dataclass(frozen=True)
class WallLine:
    """A wall seen in one scan: the line ``p = x cos(alpha) + y sin(alpha)`` in the robot frame.

    Args:
        alpha: direction of the line's normal from the laser [rad], in (-pi, pi].
        p: distance from the laser to the line [m], >= 0.
        start, end: the observed extent's end points (robot frame) [m].
        points: number of scan points supporting it.
        sigma_alpha, sigma_p: standard deviations of the fit [rad], [m].
    """

    alpha: float
    p: float
    start: tuple[float, float]
    end: tuple[float, float]
    points: int = 0
    sigma_alpha: float = 0.01
    sigma_p: float = 0.01


@dataclass(frozen=True)
class WayOut:
    """A framed gap of no returns: the laser looks out of the maze through it.

    Args:
        bearing_rad: direction of the gap's mouth (its midpoint) in the robot frame [rad].
        distance_m: distance to the mouth's midpoint [m].
        width_m: width of the mouth [m].
    """

    bearing_rad: float
    distance_m: float
    width_m: float


class Quality(str, enum.Enum):
    """Flags saying which parts of a perception are not to be trusted."""

    NO_VALID_BEAMS = "no_valid_beams"
    TOO_FEW_POINTS = "too_few_points"
    NO_STRONG_LINE = "no_strong_line"          # the compass has nothing to align to
    LARGE_MISALIGNMENT = "large_misalignment"  # outside the compass's trusted range


# The fields that come from the world-aligned minimap and its junction analysis (the "scene").
SCENE_FIELDS = ("junction", "door_candidate", "centre_error_m", "minimap", "wall_left_m",
                "wall_right_m")


@dataclass(frozen=True)
class Perception:
    """What laser vision made of one scan.

    A record from :meth:`with_scene_deferred` computes its scene fields (:data:`SCENE_FIELDS`)
    from the same scan the first time any of them is read, once: the frontier tree reads the
    junction only while it waits at a door, and the analysis was a third of vision's time. Either
    way the values are those of this scan; the record never changes once read.

    Args:
        stamp: time of the scan [s].
        misalignment_rad: compass angle e_z the robot must turn to align with the world, or None.
        centre_error_m: corridor centring error e_y (positive: centre is to the left), or None
            when the walls on both sides were not found (no corridor to centre in).
        junction: the nearest decision point.
        door_candidate: the way ahead ends in a wall that may be a door.
        landmarks: walls in view.
        quality: what is not to be trusted.
        min_range_m: nearest valid return [m] (inf if none).
        minimap: world-aligned occupancy grid (read-only; 0 unknown, 1 free, 2 occupied).
        minimap_cell_m: its cell size [m].
        wall_left_m, wall_right_m: lateral distances from the robot to the corridor's left and
            right walls (the seed's a1, a2; None where no wall was found) [m].
        way_out: a gap through which the laser sees out of the maze, or None.
        points: the scan's valid returns as ``(N, 2)`` points in the robot frame (read-only),
            so the skills that need raw geometry (the safety guard) do not recompute them.
    """

    stamp: float
    misalignment_rad: float | None
    centre_error_m: float | None
    junction: Junction
    door_candidate: bool = False
    landmarks: tuple[WallLine, ...] = ()
    quality: frozenset[Quality] = frozenset()
    min_range_m: float = float("inf")
    minimap: np.ndarray | None = field(default=None, compare=False, repr=False)
    minimap_cell_m: float = 0.05
    wall_left_m: float | None = None
    wall_right_m: float | None = None
    way_out: WayOut | None = None
    points: np.ndarray | None = field(default=None, compare=False, repr=False)

    @classmethod
    def with_scene_deferred(cls, scene: Callable[[], dict[str, Any]], **now: Any) -> Perception:
        """A record whose scene fields ``scene()`` computes when one is first read.

        Args:
            scene: returns a value for each name in :data:`SCENE_FIELDS`.
            now: every other field.
        """
        rec = cls.__new__(cls)
        for f in cls.__dataclass_fields__.values():
            if f.name in SCENE_FIELDS:
                continue
            value = now.pop(f.name, f.default)
            if value is MISSING:
                raise TypeError(f"with_scene_deferred() needs {f.name!r}")
            object.__setattr__(rec, f.name, value)
        if now:
            raise TypeError(f"with_scene_deferred() got unexpected fields {sorted(now)}")
        object.__setattr__(rec, "_scene", scene)
        return rec

    @property
    def outside(self) -> bool:
        """Whether the robot is outside the maze (``junction.kind`` is EXIT), read without running
        a deferred scene: vision decides "outside" before the scene, so such a record is not."""
        if self.__dict__.get("_scene") is not None:
            return False
        return self.junction.kind is JunctionKind.EXIT

    def __getattr__(self, name: str) -> Any:
        # Reached only for an attribute not set: a deferred scene field read for the first time.
        scene = self.__dict__.get("_scene")
        if scene is None or name not in SCENE_FIELDS:
            raise AttributeError(f"{type(self).__name__!s} has no attribute {name!r}")
        for key, value in scene().items():
            object.__setattr__(self, key, value)
        object.__setattr__(self, "_scene", None)
        return self.__dict__[name]

    def __getstate__(self) -> dict[str, Any]:
        # Pickled whole: the scene's closure holds the scan's arrays and cannot travel.
        return {f: getattr(self, f) for f in self.__dataclass_fields__}

    def __setstate__(self, state: dict[str, Any]) -> None:
        for key, value in state.items():
            object.__setattr__(self, key, value)

    def to_json(self) -> dict:
        """The record as JSON-ready data (the ``mazebt perceive`` output)."""
        j = self.junction
        return {
            "stamp": self.stamp,
            "misalignment_rad": self.misalignment_rad,
            "centre_error_m": self.centre_error_m,
            "junction": {
                "kind": j.kind.value,
                "openings": sorted(o.value for o in j.openings),
                "distance_m": j.distance_m,
            },
            "door_candidate": self.door_candidate,
            "landmarks": [
                {"alpha": w.alpha, "p": w.p, "start": list(w.start), "end": list(w.end)}
                for w in self.landmarks
            ],
            "quality": sorted(q.value for q in self.quality),
            "min_range_m": self.min_range_m if np.isfinite(self.min_range_m) else None,
            "wall_left_m": self.wall_left_m,
            "wall_right_m": self.wall_right_m,
            "way_out": None if self.way_out is None else {
                "bearing_rad": self.way_out.bearing_rad, "distance_m": self.way_out.distance_m,
                "width_m": self.way_out.width_m},
        }
