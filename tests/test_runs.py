"""Runs of True in a 1-D mask."""

import numpy as np

from mazebt.runs import true_runs


def test_runs_start_and_stop_in_order():
    starts, stops = true_runs(np.array([1, 1, 0, 0, 1, 0, 1, 1, 1], dtype=bool))
    assert starts.tolist() == [0, 4, 6] and stops.tolist() == [2, 5, 9]


def test_no_run_and_all_one_run():
    assert [a.tolist() for a in true_runs(np.zeros(4, dtype=bool))] == [[], []]
    assert [a.tolist() for a in true_runs(np.ones(3, dtype=bool))] == [[0], [3]]
    assert [a.tolist() for a in true_runs(np.zeros(0, dtype=bool))] == [[], []]
