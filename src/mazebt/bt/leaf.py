"""The base class of every leaf a YAML tree can name, and its parameter and key declarations.

A leaf type declares, as class attributes, everything a tree file may say about it:

* ``TYPE``: the name used in YAML (``leaf: follow_corridor``);
* ``PARAMS``: typed parameters with defaults and meanings (:class:`Param`);
* ``READS`` / ``WRITES``: the blackboard keys it reads and writes (:class:`Key`).

The loader validates a tree file against these declarations before anything runs, and the leaf
catalogue (``docs/leaves.md``) is generated from them, so the documentation cannot drift from the
code.

Blackboard keys are plain names in the blackboard's root namespace: a key declared as
``perception`` lives at ``/perception``. A tree may remap a key per node (``remap: {value:
door_open}``), which only changes where the value is stored; the leaf's code keeps using the
declared name. Each leaf owns one py_trees blackboard client that has READ access to every
``READS`` key and WRITE access to every ``WRITES`` key, so a key declared nowhere cannot be read or
written (py_trees raises ``AttributeError``).
"""

from __future__ import annotations

import enum
import math
import re
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, ClassVar

import py_trees

from mazebt.errors import closest
from mazebt.validate import describe


class _Required:
    """Marker for a parameter without a default: the tree must give it."""

    _instance: "_Required | None" = None

    def __new__(cls) -> "_Required":
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()

# A blackboard key (declared or remap target): one or more identifiers separated by '/',
# optionally with a leading '/'. Dots are excluded because py_trees reads 'a.b' as attribute b of a.
KEY_PATTERN = re.compile(r"^/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$")


def absolute_key(name: str) -> str:
    """The blackboard location of a key name: ``perception`` -> ``/perception``."""
    return name if name.startswith("/") else "/" + name


def type_name(kind: type | tuple) -> str:
    """How a parameter type reads in messages and in the catalogue."""
    if isinstance(kind, tuple):
        return " or ".join(type_name(k) for k in kind)
    if kind is object:
        return "any"
    if kind is float:
        return "number"
    if kind is int:
        return "integer"
    if kind is bool:
        return "boolean"
    if kind is str:
        return "string"
    if kind is list:
        return "list"
    if kind is dict:
        return "mapping"
    if isinstance(kind, type) and issubclass(kind, enum.Enum):
        return "one of " + ", ".join(repr(m.value) for m in kind)
    return getattr(kind, "__name__", str(kind))


def _accepts(kind: type, value: Any) -> tuple[bool, Any]:
    """Whether ``value`` fits the single type ``kind``, and the value converted to it."""
    if kind is object:
        return True, value
    if kind is bool:
        return isinstance(value, bool), value
    if kind is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return math.isfinite(value), float(value)
        return False, value
    if kind is int:
        return isinstance(value, int) and not isinstance(value, bool), value
    if isinstance(kind, type) and issubclass(kind, enum.Enum):
        if isinstance(value, kind):
            return True, value
        for member in kind:
            if value == member.value or value == member.name:
                return True, member
        return False, value
    if kind is list and isinstance(value, tuple):
        return True, list(value)
    return isinstance(value, kind), value


@dataclass(frozen=True)
class Param:
    """One parameter of a leaf (or of a decorator).

    Args:
        name: the key used in the tree file's ``params`` mapping.
        type: a type or a tuple of types; ``float`` accepts whole numbers too, ``object`` accepts
            anything, an ``enum.Enum`` subclass accepts its members' values (or names).
        default: the value used when the tree does not give one; :data:`REQUIRED` if it must.
        doc: what the parameter means, with its unit.
        choices: if not empty, the only values allowed (for a ``list`` parameter: the only
            values allowed as items).
        minimum: if given, the smallest value allowed (numbers only).
        maximum: if given, the largest value allowed (numbers only).
    """

    name: str
    type: type | tuple
    default: Any = REQUIRED
    doc: str = ""
    choices: tuple = ()
    minimum: float | None = None
    maximum: float | None = None

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def check(self, value: Any) -> Any:
        """The value converted to the parameter's type.

        Args:
            value: the value given in a tree file (or in Python).

        Returns:
            the value, converted (whole numbers become floats for a ``float`` parameter, strings
            become enum members for an enum parameter).

        Raises:
            TypeError: the value has the wrong type.
            ValueError: the value is of the right type but not allowed (choices, range).
        """
        if value is None and self.default is None:
            return None  # an optional parameter left out explicitly
        kinds = self.type if isinstance(self.type, tuple) else (self.type,)
        for kind in kinds:
            ok, converted = _accepts(kind, value)
            if ok:
                break
        else:
            raise TypeError(f"expected {type_name(self.type)}, got {describe(value)}")
        if self.choices:
            # For a list parameter the choices constrain each item ("kinds: [dead_end, exit]").
            items = converted if isinstance(converted, list) else [converted]
            bad = [v for v in items if v not in self.choices]
            if bad:
                allowed = ", ".join(repr(c) for c in self.choices)
                what = "each item must" if isinstance(converted, list) else "must"
                raise ValueError(f"{what} be one of {allowed}, got {bad[0]!r}")
        if self.minimum is not None and converted < self.minimum:
            raise ValueError(f"must be at least {self.minimum}, got {value!r}")
        if self.maximum is not None and converted > self.maximum:
            raise ValueError(f"must be at most {self.maximum}, got {value!r}")
        return converted


@dataclass(frozen=True)
class Key:
    """A blackboard key a leaf reads or writes.

    Args:
        name: the key's name as the leaf's code uses it, e.g. ``perception``.
        doc: what the value means.
        type: the value's type as documentation, e.g. ``Perception``.
    """

    name: str
    doc: str = ""
    type: str = ""


def param_problems(
    declared: tuple[Param, ...], values: dict[str, Any], owner: str
) -> list[tuple[str | None, str]]:
    """Every problem with parameter values against their declarations.

    Args:
        declared: the parameters of a leaf or decorator.
        values: parameter name -> value as written.
        owner: how messages name the owner, e.g. ``leaf 'wait_ticks'``.

    Returns:
        ``(parameter name or None, message)`` pairs; the name is None for a missing parameter.
    """
    problems: list[tuple[str | None, str]] = []
    known = [p.name for p in declared]
    for name in values:
        if name not in known:
            hint = closest(str(name), known) or (
                f" (its parameters: {', '.join(known)})" if known else " (it takes none)"
            )
            problems.append((name, f"unknown parameter '{name}' for {owner}{hint}"))
    for p in declared:
        if p.name not in values:
            if p.required:
                meaning = f": {p.doc}" if p.doc else ""
                problems.append(
                    (None, f"missing required parameter '{p.name}' ({type_name(p.type)}{meaning})")
                )
            continue
        try:
            p.check(values[p.name])
        except (TypeError, ValueError) as exc:
            problems.append((p.name, f"parameter '{p.name}': {exc}"))
    return problems


class Leaf(py_trees.behaviour.Behaviour):
    """Base class of the leaves a tree file can name by ``TYPE``.

    Subclasses set ``TYPE``, ``PARAMS``, ``READS`` and ``WRITES``, register themselves with
    :func:`mazebt.bt.registry.register`, and implement the usual py_trees hooks (``initialise``,
    ``update``, ``terminate``). The first line of the class docstring is the leaf's summary in the
    catalogue; the rest of the docstring is its description there.

    Args:
        name: the node's name in the tree (default: ``TYPE``).
        remap: declared key name -> blackboard key where it is stored.
        **params: values for ``PARAMS``; missing ones take their defaults.

    Raises:
        TypeError: a parameter has the wrong type.
        ValueError: an unknown or missing parameter, a value out of range, or a bad remap.
    """

    TYPE: ClassVar[str]
    PARAMS: ClassVar[tuple[Param, ...]] = ()
    READS: ClassVar[tuple[Key, ...]] = ()
    WRITES: ClassVar[tuple[Key, ...]] = ()

    def __init__(self, name: str | None = None, remap: dict[str, str] | None = None, **params: Any):
        super().__init__(name or self.TYPE)
        self.p = SimpleNamespace(**self.check_params(params))
        remap = dict(remap or {})
        declared = {k.name for k in self.READS} | {k.name for k in self.WRITES}
        for key, target in remap.items():
            if key not in declared:
                raise ValueError(
                    f"leaf '{self.TYPE}' has no key '{key}' to remap"
                    f" (its keys: {', '.join(sorted(declared)) or 'none'})"
                )
            if not isinstance(target, str) or not KEY_PATTERN.match(target):
                raise ValueError(f"remap target for '{key}' must be a key name, got {target!r}")
        self.remap: dict[str, str] = remap
        self.blackboard = self.attach_blackboard_client(name=self.name)
        for key in self.READS:
            self.blackboard.register_key(
                key=key.name,
                access=py_trees.common.Access.READ,
                remap_to=absolute_key(remap.get(key.name, key.name)),
            )
        for key in self.WRITES:
            self.blackboard.register_key(
                key=key.name,
                access=py_trees.common.Access.WRITE,
                remap_to=absolute_key(remap.get(key.name, key.name)),
            )
        # Where each declared key lives in the blackboard's storage: the access rights were
        # checked when the keys were registered, so get and set can go straight to the storage
        # (py_trees' checks on every access were ~2.5 us each, some 30 times a tick).
        self._reads = {k.name: absolute_key(remap.get(k.name, k.name))
                       for k in self.READS + self.WRITES}
        self._writes = {k.name: absolute_key(remap.get(k.name, k.name)) for k in self.WRITES}

    # -- declarations -------------------------------------------------------------------------

    @classmethod
    def summary(cls) -> str:
        """First line of the class docstring."""
        doc = (cls.__doc__ or "").strip()
        return doc.splitlines()[0].strip() if doc else ""

    @classmethod
    def param(cls, name: str) -> Param | None:
        for p in cls.PARAMS:
            if p.name == name:
                return p
        return None

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        """Names of every declared key, reads first."""
        names = [k.name for k in cls.READS]
        return tuple(names + [k.name for k in cls.WRITES if k.name not in names])

    @classmethod
    def param_problems(cls, params: dict[str, Any]) -> list[tuple[str | None, str]]:
        """Every problem with a set of parameter values, without constructing the leaf.

        Args:
            params: parameter name -> value.

        Returns:
            ``(parameter name or None, message)`` pairs; empty when the values are fine.
        """
        return param_problems(cls.PARAMS, params, f"leaf '{cls.TYPE}'")

    @classmethod
    def check_params(cls, params: dict[str, Any]) -> dict[str, Any]:
        """Parameter values converted and completed with defaults.

        Raises:
            TypeError: a value has the wrong type (and nothing else is wrong).
            ValueError: any other problem; all problems are in the message.
        """
        problems = cls.param_problems(params)
        if problems:
            message = "; ".join(m for _, m in problems)
            type_only = all(
                n is not None and n in params and isinstance(_type_error(cls.param(n), params[n]), TypeError)
                for n, _ in problems
            )
            raise (TypeError if type_only else ValueError)(message)
        out: dict[str, Any] = {}
        for p in cls.PARAMS:
            out[p.name] = p.check(params[p.name]) if p.name in params else p.default
        return out

    # -- blackboard ---------------------------------------------------------------------------

    def get(self, key: str, default: Any = None) -> Any:
        """Value of a declared key (by its declared name), or ``default`` if not yet written.

        Raises:
            AttributeError: the key is not declared in ``READS`` or ``WRITES``.
        """
        path = self._reads.get(key)
        if path is not None and py_trees.blackboard.Blackboard.activity_stream is None:
            return py_trees.blackboard.Blackboard.storage.get(path, default)
        try:
            return getattr(self.blackboard, key)
        except KeyError:
            return default

    def set(self, key: str, value: Any) -> None:
        """Write a key declared in ``WRITES`` (by its declared name).

        Raises:
            AttributeError: the key is not declared in ``WRITES``.
        """
        path = self._writes.get(key)
        if path is not None and py_trees.blackboard.Blackboard.activity_stream is None:
            py_trees.blackboard.Blackboard.storage[path] = value
        else:
            setattr(self.blackboard, key, value)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, status={self.status.value})"


def _type_error(param: Param | None, value: Any) -> Exception | None:
    if param is None:
        return None
    try:
        param.check(value)
    except (TypeError, ValueError) as exc:
        return exc
    return None


def tree_reads(root, key: Key) -> bool:
    """Whether any leaf of the tree below ``root`` declares that it reads ``key``.

    The harness asks this to keep only the world-model parts a tree uses (the occupancy grid).
    """
    return any(key in getattr(type(node), "READS", ()) for node in root.iterate())
