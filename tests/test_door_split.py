"""benchmarks/door_split.py: where the oracle's path passes the door."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

_spec = importlib.util.spec_from_file_location(
    "door_split", Path(__file__).resolve().parents[1] / "benchmarks" / "door_split.py")
door_split = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("door_split", door_split)
_spec.loader.exec_module(door_split)


def test_along_is_the_arc_length_at_the_nearest_point_of_the_path():
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 3.0]])
    assert door_split.along(path, (1.0, 0.4)) == pytest.approx(1.0)
    assert door_split.along(path, (2.5, 1.0)) == pytest.approx(3.0)
    assert door_split.along(path, (-1.0, 0.0)) == pytest.approx(0.0)


def test_door_time_is_the_first_pass_near_the_door_else_the_nearest(tmp_path):
    f = tmp_path / "trajectory.csv"
    f.write_text("t,x,y\n0.0,0,0\n0.1,0.9,0\n0.2,1.0,0.05\n0.3,1.0,0.0\n")
    assert door_split.door_time(f, (1.0, 0.0)) == pytest.approx(0.1)
    assert door_split.door_time(f, (1.0, 1.0)) == pytest.approx(0.2)
