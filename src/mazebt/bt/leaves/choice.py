"""Simple choices of where to go at a junction (the maze solvers add graph-based ones)."""

from __future__ import annotations

from py_trees.common import Status

from mazebt.bt import keys
from mazebt.bt.leaf import Leaf, Param
from mazebt.bt.registry import register
from mazebt.vision.perception import Opening


@register
class ChooseOpening(Leaf):
    """Pick the first opening of the junction ahead in a fixed order of preference.

    Writes ``chosen_opening``; FAILURE when the junction has none of them. With the order
    ``[right, front, left]`` this is the right-hand rule without memory.
    """

    TYPE = "choose_opening"
    READS = (keys.PERCEPTION,)
    WRITES = (keys.CHOSEN_OPENING,)
    PARAMS = (Param("preference", list, ["left", "right", "front"],
                    "openings in order of preference: left, right, front"),)

    def __init__(self, name: str | None = None, remap: dict | None = None, **params) -> None:
        super().__init__(name, remap, **params)
        known = [o.value for o in Opening]
        bad = [o for o in self.p.preference if o not in known]
        if bad or not self.p.preference:
            raise ValueError(f"parameter 'preference': each must be one of {known}, "
                             f"got {self.p.preference}")
        self._order = [Opening(o) for o in self.p.preference]

    def update(self) -> Status:
        perception = self.get("perception")
        if perception is None:
            return Status.FAILURE
        for opening in self._order:
            if opening in perception.junction.openings:
                self.set("chosen_opening", opening)
                self.feedback_message = opening.value
                return Status.SUCCESS
        self.feedback_message = "no preferred opening"
        return Status.FAILURE
