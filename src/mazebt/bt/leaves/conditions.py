"""Conditions on the perception record: SUCCESS when it holds, FAILURE otherwise.

They never return RUNNING and have nothing to clean up; a missing perception (before the first
scan) is FAILURE.
"""

from __future__ import annotations

from py_trees.common import Status

from mazebt.bt import keys
from mazebt.bt.leaf import Leaf, Param
from mazebt.bt.registry import register
from mazebt.vision.perception import JunctionKind, Opening, Perception


class _PerceptionCondition(Leaf):
    READS = (keys.PERCEPTION,)

    def holds(self, perception: Perception) -> bool:  # pragma: no cover - abstract
        raise NotImplementedError

    def update(self) -> Status:
        perception = self.get("perception")
        if perception is None:
            self.feedback_message = "no perception yet"
            return Status.FAILURE
        ok = self.holds(perception)
        return Status.SUCCESS if ok else Status.FAILURE


@register
class JunctionIs(_PerceptionCondition):
    """The nearest decision point is of one of the given kinds, within a distance."""

    TYPE = "junction_is"
    PARAMS = (
        Param("kinds", list, doc="junction kinds: corridor, dead_end, junction, open_space, exit"),
        Param("max_distance", float, 1.5, "only decision points this close count [m]", minimum=0.0),
    )

    def __init__(self, name: str | None = None, remap: dict | None = None, **params) -> None:
        super().__init__(name, remap, **params)
        known = [k.value for k in JunctionKind]
        bad = [k for k in self.p.kinds if k not in known]
        if bad or not self.p.kinds:
            raise ValueError(f"parameter 'kinds': each must be one of {known}, got {self.p.kinds}")
        self._kinds = {JunctionKind(k) for k in self.p.kinds}

    def holds(self, perception: Perception) -> bool:
        j = perception.junction
        return j.kind in self._kinds and j.distance_m <= self.p.max_distance


@register
class OpeningSeen(_PerceptionCondition):
    """The decision point within reach has the given opening (``side``: left or right)."""

    TYPE = "opening_seen"
    PARAMS = (
        Param("opening", str, "side", "left, right, front, or side (left or right)",
              choices=("left", "right", "front", "side")),
        Param("max_distance", float, 1.2, "only decision points this close count [m]", minimum=0.0),
    )

    def holds(self, perception: Perception) -> bool:
        j = perception.junction
        if j.kind not in (JunctionKind.JUNCTION, JunctionKind.OPEN_SPACE) \
                or j.distance_m > self.p.max_distance:
            return False
        if self.p.opening == "side":
            return bool(j.openings & {Opening.LEFT, Opening.RIGHT})
        return Opening(self.p.opening) in j.openings


@register
class DoorCandidate(_PerceptionCondition):
    """The way ahead ends in a wall that may be a door."""

    TYPE = "door_candidate"

    def holds(self, perception: Perception) -> bool:
        return perception.door_candidate


@register
class ExitSeen(_PerceptionCondition):
    """The robot is outside the maze: nothing around it."""

    TYPE = "exit_seen"

    def holds(self, perception: Perception) -> bool:
        return perception.outside


@register
class TooClose(_PerceptionCondition):
    """A laser return is nearer than ``distance`` (a wall is about to be touched)."""

    TYPE = "too_close"
    PARAMS = (Param("distance", float, 0.25, "nearest allowed return [m]", minimum=0.0),)

    def holds(self, perception: Perception) -> bool:
        return perception.min_range_m < self.p.distance


@register
class WayOutSeen(_PerceptionCondition):
    """The laser looks out of the maze through a gap between ``min_distance`` and ``max_distance``."""

    TYPE = "way_out_seen"
    PARAMS = (
        Param("max_distance", float, 4.0, "only gaps this close count [m]", minimum=0.0),
        Param("min_distance", float, 0.7, "nearer gaps are left to the maze skills, which turn "
              "into them cleanly [m]", minimum=0.0),
    )

    def holds(self, perception: Perception) -> bool:
        w = perception.way_out
        return w is not None and self.p.min_distance <= w.distance_m <= self.p.max_distance
