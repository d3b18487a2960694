"""The names a tree file may use: registered leaf types and the decorators built from py_trees.

Leaves register themselves with the :func:`register` class decorator when their module in
``mazebt.bt.leaves`` is imported; :func:`leaf_types` imports every such module first, so a new
leaf module needs no other wiring. Decorators are py_trees' own, listed in :data:`DECORATORS` with
their arguments declared as :class:`~mazebt.bt.leaf.Param` so the loader validates them like leaf
parameters and the catalogue documents them.
"""

from __future__ import annotations

import importlib
import pkgutil
import time
from dataclasses import dataclass
from typing import Any, Callable

import py_trees
from py_trees.common import Status

from mazebt.bt.leaf import KEY_PATTERN, REQUIRED, Leaf, Param, absolute_key

_LEAVES: dict[str, type[Leaf]] = {}
_IMPORTED = False


def register(cls: type[Leaf]) -> type[Leaf]:
    """Class decorator: make a leaf type available to tree files under its ``TYPE``.

    The declarations are checked here, at import time, so a mistake in a leaf's code shows up
    as soon as its module is imported rather than when some tree happens to use it.

    Args:
        cls: a subclass of :class:`~mazebt.bt.leaf.Leaf`.

    Returns:
        ``cls`` unchanged.

    Raises:
        TypeError: not a Leaf, a missing or duplicate ``TYPE``, or inconsistent declarations.
    """
    if not (isinstance(cls, type) and issubclass(cls, Leaf)):
        raise TypeError(f"@register expects a Leaf subclass, got {cls!r}")
    type_ = cls.__dict__.get("TYPE")
    if not isinstance(type_, str) or not type_.isidentifier():
        raise TypeError(f"{cls.__qualname__}.TYPE must be a name like 'follow_corridor', got {type_!r}")
    old = _LEAVES.get(type_)
    if old is not None and (old.__module__, old.__qualname__) != (cls.__module__, cls.__qualname__):
        raise TypeError(
            f"leaf type '{type_}' is registered twice: {old.__module__}.{old.__qualname__}"
            f" and {cls.__module__}.{cls.__qualname__}"
        )
    names = [p.name for p in cls.PARAMS]
    if len(set(names)) != len(names):
        raise TypeError(f"{cls.__qualname__}.PARAMS has duplicate names: {names}")
    reserved = {"name", "remap"}
    if reserved & set(names):
        raise TypeError(f"{cls.__qualname__}.PARAMS may not use the names {sorted(reserved)}")
    for p in cls.PARAMS:
        if not isinstance(p, Param):
            raise TypeError(f"{cls.__qualname__}.PARAMS must hold Param, got {p!r}")
        if not p.required and p.default is not None:
            try:
                p.check(p.default)
            except (TypeError, ValueError) as exc:
                raise TypeError(f"{cls.__qualname__}: default of '{p.name}' is invalid: {exc}") from None
    for group in ("READS", "WRITES"):
        keys = [k.name for k in getattr(cls, group)]
        if len(set(keys)) != len(keys):
            raise TypeError(f"{cls.__qualname__}.{group} has duplicate keys: {keys}")
        for k in keys:
            if not KEY_PATTERN.match(k):
                raise TypeError(f"{cls.__qualname__}.{group}: '{k}' is not a valid key name")
    _LEAVES[type_] = cls
    return cls


def _import_leaf_modules() -> None:
    global _IMPORTED
    if _IMPORTED:
        return
    import mazebt.bt.leaves as package

    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if not info.name.startswith("_"):
            importlib.import_module(f"{package.__name__}.{info.name}")
    _IMPORTED = True


def leaf_types() -> dict[str, type[Leaf]]:
    """Every registered leaf type by name (sorted), after importing ``mazebt.bt.leaves.*``."""
    _import_leaf_modules()
    return dict(sorted(_LEAVES.items()))


# -- decorators ------------------------------------------------------------------------------


class ClockTimeout(py_trees.decorators.Timeout):
    """py_trees' Timeout measured on the tree's clock instead of the wall clock.

    The simulator runs many times faster than real time, so the deadline must be on the same
    clock as the robot's messages: ``t_deadline = clock() + duration`` at entry, and the child is
    stopped with FAILURE once ``clock() > t_deadline`` while it is still RUNNING.
    """

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, duration: float,
                 clock: Callable[[], float]):
        super().__init__(name=name, child=child, duration=duration)
        self.clock = clock

    def initialise(self) -> None:
        self.finish_time = self.clock() + self.duration
        self.feedback_message = ""

    def update(self) -> Status:
        now = self.clock()
        if self.decorated.status == Status.RUNNING and now > self.finish_time:
            self.feedback_message = "timed out"
            self.decorated.stop(Status.INVALID)
            return Status.FAILURE
        if self.decorated.status == Status.RUNNING:
            self.feedback_message = f"{self.finish_time - now:.1f} s left"
        else:
            self.feedback_message = "child finished in time"
        return self.decorated.status


@dataclass(frozen=True)
class BuildContext:
    """What a decorator factory may need besides its arguments.

    Args:
        clock: the tree's clock in seconds (simulated time in the simulator).
        key: maps a key name written in the tree to its blackboard location, applying the
            remaps of the enclosing nodes.
    """

    clock: Callable[[], float] = time.monotonic
    key: Callable[[str], str] = absolute_key


@dataclass(frozen=True)
class DecoratorType:
    """A decorator a tree file can name.

    Args:
        name: the name used in YAML (``decorator: timeout``).
        doc: one line for the catalogue.
        params: its arguments (the ``args`` mapping).
        make: ``(node name, child, checked args, context) -> behaviour``.
        keys: names of the arguments that are blackboard keys (remapped like leaf keys).
    """

    name: str
    doc: str
    params: tuple[Param, ...]
    make: Callable[[str, py_trees.behaviour.Behaviour, dict[str, Any], BuildContext],
                   py_trees.behaviour.Behaviour]
    keys: tuple[str, ...] = ()


def _plain(cls: type) -> Callable:
    return lambda name, child, args, ctx: cls(name=name, child=child)


def _guard(name: str, child: py_trees.behaviour.Behaviour, args: dict, ctx: BuildContext):
    where = ctx.key(args["key"])
    expected = args["equals"]

    def condition(blackboard: py_trees.blackboard.Client) -> bool:
        # A missing key fails the guard: the guarded work may only run while the fact holds.
        return blackboard.exists("value") and blackboard.get("value") == expected

    guard = py_trees.decorators.EternalGuard(name=name, child=child, condition=condition)
    guard.blackboard.register_key("value", py_trees.common.Access.READ, remap_to=where)
    return guard


_STATUS = {"success": Status.SUCCESS, "failure": Status.FAILURE, "running": Status.RUNNING}
_ONESHOT = {
    "on_completion": py_trees.common.OneShotPolicy.ON_COMPLETION,
    "on_successful_completion": py_trees.common.OneShotPolicy.ON_SUCCESSFUL_COMPLETION,
}

_DECORATOR_LIST = (
    DecoratorType("inverter", "SUCCESS <-> FAILURE; RUNNING unchanged.", (),
                  _plain(py_trees.decorators.Inverter)),
    DecoratorType("success_is_failure", "Child's SUCCESS becomes FAILURE.", (),
                  _plain(py_trees.decorators.SuccessIsFailure)),
    DecoratorType("success_is_running", "Child's SUCCESS becomes RUNNING.", (),
                  _plain(py_trees.decorators.SuccessIsRunning)),
    DecoratorType("failure_is_success", "Child's FAILURE becomes SUCCESS.", (),
                  _plain(py_trees.decorators.FailureIsSuccess)),
    DecoratorType("failure_is_running", "Child's FAILURE becomes RUNNING.", (),
                  _plain(py_trees.decorators.FailureIsRunning)),
    DecoratorType("running_is_success", "Child's RUNNING becomes SUCCESS.", (),
                  _plain(py_trees.decorators.RunningIsSuccess)),
    DecoratorType("running_is_failure", "Child's RUNNING becomes FAILURE.", (),
                  _plain(py_trees.decorators.RunningIsFailure)),
    DecoratorType("passthrough", "Child's status unchanged (a labelled wrapper).", (),
                  _plain(py_trees.decorators.PassThrough)),
    DecoratorType(
        "retry", "Re-run a failing child until it has failed num_failures times, then FAILURE.",
        (Param("num_failures", int, REQUIRED, "failures allowed before giving up", minimum=1),),
        lambda name, child, a, ctx: py_trees.decorators.Retry(name, child, a["num_failures"]),
    ),
    DecoratorType(
        "repeat", "Re-run a succeeding child until it has succeeded num_success times (-1: forever).",
        (Param("num_success", int, REQUIRED, "successes needed; -1 repeats forever", minimum=-1),),
        lambda name, child, a, ctx: py_trees.decorators.Repeat(name, child, a["num_success"]),
    ),
    DecoratorType(
        "timeout", "FAILURE (and the child stopped) if the child is still RUNNING after duration.",
        (Param("duration", float, REQUIRED, "time allowed, seconds of the tree's clock", minimum=0.0),),
        lambda name, child, a, ctx: ClockTimeout(name, child, a["duration"], ctx.clock),
    ),
    DecoratorType(
        "one_shot", "Run the child to completion once; afterwards return that result without ticking it.",
        (Param("policy", str, "on_successful_completion", "when the shot counts as taken",
               choices=tuple(_ONESHOT)),),
        lambda name, child, a, ctx: py_trees.decorators.OneShot(name, child, _ONESHOT[a["policy"]]),
    ),
    DecoratorType(
        "condition", "RUNNING until the child returns status, then SUCCESS.",
        (Param("status", str, REQUIRED, "the child status awaited", choices=tuple(_STATUS)),),
        lambda name, child, a, ctx: py_trees.decorators.Condition(name, child, _STATUS[a["status"]]),
    ),
    DecoratorType(
        "status_to_blackboard", "Child's status unchanged; also written to a blackboard key.",
        (Param("key", str, REQUIRED, "blackboard key that receives the py_trees Status"),),
        lambda name, child, a, ctx: py_trees.decorators.StatusToBlackboard(name, child, ctx.key(a["key"])),
        keys=("key",),
    ),
    DecoratorType(
        "eternal_guard",
        "Before every tick, check key == equals; if not, stop the child and return FAILURE.",
        (Param("key", str, REQUIRED, "blackboard key checked before every tick"),
         Param("equals", object, True, "value the key must hold for the child to run")),
        _guard,
        keys=("key",),
    ),
)

DECORATORS: dict[str, DecoratorType] = {d.name: d for d in _DECORATOR_LIST}
"""Every decorator a tree file can name, by name."""
