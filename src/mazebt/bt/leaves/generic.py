"""Generic leaves: fixed results, waiting, and reading or writing one blackboard value.

They carry no robot knowledge; they exist to build test trees and to glue real leaves together
(set a flag, check a flag, wait a few ticks). The keys are generic (``value``, ``counter``); a tree
points them at a real key with ``remap``, e.g. ``remap: {value: door_open}``.
"""

from __future__ import annotations

from py_trees.common import Status

from mazebt.bt import keys
from mazebt.bt.leaf import Key, Leaf, Param
from mazebt.bt.registry import register

_RESULTS = {"success": Status.SUCCESS, "failure": Status.FAILURE}


@register
class Succeed(Leaf):
    """Always SUCCESS."""

    TYPE = "succeed"

    def update(self) -> Status:
        return Status.SUCCESS


@register
class Fail(Leaf):
    """Always FAILURE."""

    TYPE = "fail"

    def update(self) -> Status:
        return Status.FAILURE


@register
class Running(Leaf):
    """Always RUNNING (until a parent stops it)."""

    TYPE = "running"

    def update(self) -> Status:
        return Status.RUNNING


@register
class WaitTicks(Leaf):
    """RUNNING for `ticks` ticks, then `result`.

    The count restarts whenever the leaf is entered again, including after being preempted.
    """

    TYPE = "wait_ticks"
    PARAMS = (
        Param("ticks", int, 1, "number of ticks to stay RUNNING", minimum=0),
        Param("result", str, "success", "status after waiting", choices=tuple(_RESULTS)),
    )

    def initialise(self) -> None:
        self.count = 0

    def update(self) -> Status:
        if self.count >= self.p.ticks:
            self.feedback_message = "done"
            return _RESULTS[self.p.result]
        self.count += 1
        self.feedback_message = f"{self.count}/{self.p.ticks}"
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:  # preempted: forget progress, the next entry starts over
            self.count = 0


@register
class BlackboardEquals(Leaf):
    """SUCCESS if the value equals `equals`, FAILURE otherwise or when the key is not yet written."""

    TYPE = "blackboard_equals"
    PARAMS = (Param("equals", object, True, "value to compare with"),)
    READS = (Key("value", "the value compared", "any"),)

    def update(self) -> Status:
        missing = object()
        value = self.get("value", missing)
        if value is missing:
            self.feedback_message = "not written yet"
            return Status.FAILURE
        self.feedback_message = f"{value!r}"
        return Status.SUCCESS if value == self.p.equals else Status.FAILURE


@register
class BlackboardExists(Leaf):
    """SUCCESS if the key has been written, FAILURE otherwise."""

    TYPE = "blackboard_exists"
    READS = (Key("value", "the key checked", "any"),)

    def update(self) -> Status:
        missing = object()
        return Status.FAILURE if self.get("value", missing) is missing else Status.SUCCESS


@register
class SetBlackboard(Leaf):
    """Write `value` to the key, then SUCCESS."""

    TYPE = "set_blackboard"
    PARAMS = (Param("value", object, True, "value written"),)
    WRITES = (Key("value", "receives the value", "any"),)

    def update(self) -> Status:
        self.set("value", self.p.value)
        return Status.SUCCESS


@register
class CountTicks(Leaf):
    """Add one to a counter each tick; RUNNING until it reaches `until`, then SUCCESS.

    A counter not yet written starts at 0. With `until: 0` it counts forever and stays RUNNING.
    """

    TYPE = "count_ticks"
    PARAMS = (Param("until", int, 0, "counter value that ends the count (0: never)", minimum=0),)
    READS = (Key("counter", "current count", "int"),)
    WRITES = (Key("counter", "count plus one", "int"),)

    def update(self) -> Status:
        count = self.get("counter", 0) + 1
        self.set("counter", count)
        self.feedback_message = f"counter={count}"
        if self.p.until and count >= self.p.until:
            return Status.SUCCESS
        return Status.RUNNING


@register
class EndRun(Leaf):
    """End the attempt: the supervisor stops after this tick and reports ``reason``."""

    TYPE = "end_run"
    WRITES = (keys.TASK_DONE,)
    PARAMS = (Param("reason", str, "no_exit", "why the run ends (the summary's outcome)"),)

    def update(self) -> Status:
        self.set("task_done", self.p.reason)
        return Status.SUCCESS
