"""Ending an attempt from the tree: end_run sets task_done and the supervisor stops there."""

from py_trees.common import Status

from leafkit import Board, tick
from mazebt.bt.leaves.generic import EndRun
from mazebt.harness import run


def test_end_run_sets_the_reason():
    b = Board()
    b.c.register_key(key="task_done", access=__import__("py_trees").common.Access.WRITE,
                     remap_to="/task_done")
    b.c.task_done = None
    assert tick(EndRun(reason="no_exit")) == Status.SUCCESS
    assert b.c.task_done == "no_exit"


def test_a_maze_without_a_way_out_ends_cleanly_as_no_exit():
    s = run("maze_no_exit", "maze", 0, None, pictures=False, snapshots=False).summary
    assert s["outcome"] == "no_exit" and not s["success"]
    assert s["collisions"] == 0 and s["time_s"] < 420.0
