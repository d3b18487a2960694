"""benchmarks/time_split.py: the classes of a tick and the bands of explore's asks."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

_spec = importlib.util.spec_from_file_location(
    "time_split", Path(__file__).resolve().parents[1] / "benchmarks" / "time_split.py")
ts = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("time_split", ts)
_spec.loader.exec_module(ts)


def _row(req=(0.0, 0.0, 0.0), sent=None, active="Explore", feedback="to frontier (1.0, 0.0)"):
    sent = req if sent is None else sent
    return {"active": active, "feedback": feedback,
            **dict(zip(("req_vx", "req_vy", "req_omega"), map(str, req))),
            **dict(zip(("vx", "vy", "omega"), map(str, sent)))}


def test_asks_are_banded_by_the_carrot_bearing_with_their_mean_speed():
    asks: dict = {}
    ts.ask_band(_row((0.5, 0.0, 0.0)), asks)                 # straight ahead
    ts.ask_band(_row((-0.015, 0.149, -0.2)), asks)           # 1.67 rad off: the narrow creep
    ts.ask_band(_row((-0.015, 0.149, -0.2)), asks)
    ts.ask_band(_row((0.0, 0.0, 1.2)), asks)                 # a spot turn
    ts.ask_band(_row((0.1, 0.0, 0.0), feedback="stuck: edging away"), asks)   # not counted
    ts.ask_band(_row((0.5, 0.0, 0.0), active="HeadOutSquare"), asks)          # not explore
    assert asks["0.00-0.50 rad"] == (1, pytest.approx(0.5))
    n, v = asks["1.65-1.75 rad"]
    assert n == 2 and v / n == pytest.approx(0.15, abs=0.01)
    assert asks["spot turn or stop"] == (1, 0.0)
    assert sum(n for n, _ in asks.values()) == 4


def test_a_translation_past_the_blind_bearing_that_the_guard_drops_is_held():
    c, why = ts.tick_class(_row((-0.2, 0.05, 0.0), sent=(0.0, 0.0, 0.0)), 0.0, 0.0)
    assert c == "frontier: guard holding" and why == "translation past the blind bearing"
    c, why = ts.tick_class(_row((0.5, 0.0, 0.0)), 0.45, 0.0)
    assert c == "frontier: fast" and why is None
