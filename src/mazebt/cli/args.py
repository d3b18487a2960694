"""Argument types shared by the sub-commands."""

from __future__ import annotations

import argparse


def seed(text: str) -> int:
    """A simulator seed: a whole number >= 0 (argparse reports anything else, exit 2)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, got {value}")
    return value
