"""Small checks for user-written YAML that collect every problem instead of stopping at one.

A :class:`Checker` wraps a :class:`~mazebt.yamlsource.Source`; each ``check`` method returns the
value converted (or ``None`` when it is wrong) and records a problem with the key path and line.
"""

from __future__ import annotations

import math
from typing import Any, Iterable

from mazebt import yamlsource
from mazebt.errors import Problem, UserError, closest
from mazebt.yamlsource import KeyPath, Source


class Checker:
    """Collects problems found while reading one YAML document."""

    def __init__(self, source: Source):
        self.source = source
        self.problems: list[Problem] = []

    def fail(self, path: KeyPath, message: str) -> None:
        self.problems.append(self.source.problem(path, message))

    def raise_if_any(self) -> None:
        if self.problems:
            raise UserError(self.problems)

    def mapping(
        self,
        path: KeyPath,
        value: Any,
        required: Iterable[str] = (),
        optional: Iterable[str] = (),
        allow_extra: bool = False,
    ) -> dict | None:
        """A mapping with the given keys; unknown keys are problems unless ``allow_extra``."""
        if not isinstance(value, dict):
            self.fail(path, f"expected a mapping, got {describe(value)}")
            return None
        required, optional = list(required), list(optional)
        for key in required:
            if key not in value:
                self.fail(path, f"missing required key '{key}'")
        if not allow_extra:
            known = required + optional
            for key in value:
                if key not in known:
                    self.fail(path + (key,), f"unknown key '{key}'{closest(str(key), known)}")
        return value

    def number(
        self,
        path: KeyPath,
        value: Any,
        minimum: float | None = None,
        maximum: float | None = None,
        positive: bool = False,
    ) -> float | None:
        """A finite real number, optionally bounded."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(path, f"expected a number, got {describe(value)}")
            return None
        x = float(value)
        if not math.isfinite(x):
            self.fail(path, f"expected a finite number, got {value}")
            return None
        if positive and x <= 0:
            self.fail(path, f"must be positive, got {value}")
            return None
        if minimum is not None and x < minimum:
            self.fail(path, f"must be at least {minimum}, got {value}")
            return None
        if maximum is not None and x > maximum:
            self.fail(path, f"must be at most {maximum}, got {value}")
            return None
        return x

    def integer(self, path: KeyPath, value: Any, minimum: int | None = None) -> int | None:
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(path, f"expected a whole number, got {describe(value)}")
            return None
        if minimum is not None and value < minimum:
            self.fail(path, f"must be at least {minimum}, got {value}")
            return None
        return value

    def string(self, path: KeyPath, value: Any) -> str | None:
        if not isinstance(value, str) or not value:
            self.fail(path, f"expected a non-empty string, got {describe(value)}")
            return None
        return value

    def sequence(self, path: KeyPath, value: Any, length: int | None = None) -> list | None:
        if not isinstance(value, list):
            self.fail(path, f"expected a list, got {describe(value)}")
            return None
        if length is not None and len(value) != length:
            self.fail(path, f"expected {length} items, got {len(value)}")
            return None
        return value

    def point(self, path: KeyPath, value: Any) -> tuple[float, float] | None:
        """``[x, y]`` in metres."""
        seq = self.sequence(path, value, 2)
        if seq is None:
            return None
        x, y = self.number(path + (0,), seq[0]), self.number(path + (1,), seq[1])
        return None if x is None or y is None else (x, y)


def describe(value: Any) -> str:
    """How a user's value reads in an error message: ``a string ('x')``, ``a list``..."""
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"a boolean ({value})"
    if isinstance(value, str):
        return f"a string ({value!r})"
    if isinstance(value, (int, float)):
        return f"a number ({value})"
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def flat_numbers(path, numbers: Iterable[str], integers: Iterable[str] = (),
                 minimum: float | None = None) -> tuple[dict, "Checker"]:
    """Read a YAML file that is one mapping of number keys (and whole-number keys, at least 1).

    Args:
        path: the file.
        numbers: keys holding real numbers (at least ``minimum`` when given).
        integers: keys holding whole numbers >= 1.
        minimum: lower bound for the real numbers, or None.

    Returns:
        ``(values, checker)``: the values by key, and the checker for the caller's own
        cross-key checks (call ``checker.raise_if_any()`` after them).

    Raises:
        UserError: a key missing, unknown (with the closest known name) or of the wrong type.
    """
    numbers, integers = list(numbers), list(integers)
    data, source = yamlsource.load(path)
    c = Checker(source)
    top = c.mapping((), data, numbers + integers)
    c.raise_if_any()
    values = {k: c.number((k,), top[k], minimum=minimum) for k in numbers}
    values.update({k: c.integer((k,), top[k], minimum=1) for k in integers})
    c.raise_if_any()
    return values, c
