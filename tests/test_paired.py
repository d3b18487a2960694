"""benchmarks/paired.py: two bench results compared run for run."""

from __future__ import annotations

import csv
import importlib.util
import math
import sys
from pathlib import Path

import pytest

_spec = importlib.util.spec_from_file_location(
    "paired", Path(__file__).resolve().parents[1] / "benchmarks" / "paired.py")
paired = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("paired", paired)
_spec.loader.exec_module(paired)


def _write(folder: Path, runs: list[tuple[str, str, float]]) -> str:
    folder.mkdir()
    with (folder / "runs.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, ["world", "tree", "seed", "outcome", "time_s", "time_ratio",
                               "collisions"])
        w.writeheader()
        for world, outcome, t in runs:
            w.writerow(dict(world=world, tree="maze", seed="0", outcome=outcome, time_s=t,
                            time_ratio=round(t / 10, 3), collisions=0))
    return str(folder)


def test_the_ratio_is_the_geometric_mean_over_runs_both_exit(tmp_path):
    a = paired.load_runs(_write(tmp_path / "a", [("w1", "exit", 10.0), ("w2", "exit", 20.0),
                                                  ("w3", "exit", 30.0), ("w4", "timeout", 9.0)]))
    b = paired.load_runs(_write(tmp_path / "b", [("w1", "exit", 20.0), ("w2", "exit", 10.0),
                                                  ("w3", "exit", 30.0), ("w4", "exit", 5.0)]))
    r, se, per_run = paired.paired_ratio(a, b)
    # Twice as slow, twice as fast and the same: no change; w4 (A did not exit) is left out.
    assert r == pytest.approx(1.0)
    assert len(per_run) == 3 and per_run[0][0] == pytest.approx(0.5)
    assert se == pytest.approx(math.log(2) / math.sqrt(3))


def test_a_folder_without_runs_csv_is_a_clear_exit(tmp_path, capsys):
    with pytest.raises(SystemExit) as err:
        paired.load_runs(str(tmp_path))
    assert "runs.csv not found" in str(err.value)


def test_main_prints_the_ratio_and_the_runs_not_exited(tmp_path, capsys):
    a = _write(tmp_path / "a", [("w1", "exit", 10.0), ("w2", "exit", 10.0)])
    b = _write(tmp_path / "b", [("w1", "exit", 9.0), ("w2", "no_exit", 60.0)])
    c = _write(tmp_path / "c", [("w1", "exit", 9.0), ("w2", "exit", 9.0)])
    assert paired.main([a, c]) == 0
    out = capsys.readouterr().out
    assert "0.900 +- 0.000" in out
    paired.main([a, b])
    out = capsys.readouterr().out
    assert "w2 s0 (no_exit)" in out and "no ratio" in out
