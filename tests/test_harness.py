"""The run harness: one attempt in the simulator, scored, and its files; `mazebt run` errors.

Runs are short (the corridor challenge takes about 16 s simulated, under 2 s of wall time here);
the one written run is shared by the tests that inspect its files.
"""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mazebt import harness
from mazebt.bt.leaves.motion import FollowCorridor
from mazebt.cli import main
from mazebt.errors import UserError
from mazebt.robot.config import load_robot_config
from mazebt.simulator.config import load_sim_config
from mazebt.simulator.world import parse_world

KEYS = {
    "world": str, "tree": str, "seed": int, "outcome": str, "success": bool, "time_s": float,
    "oracle_time_s": float, "time_ratio": float, "distance_m": float, "collisions": int,
    "min_clearance_m": float, "door_requests": int, "ticks": int, "tick_ms_mean": float,
    "tick_ms_p99": float,
}
FILES = ("summary.json", "trajectory.png", "tree.txt", "tree.dot", "ticks.log", "snapshots.txt",
         "trajectory.csv", "ticks.csv")
WALL_CLOCK = {"tick_ms_mean", "tick_ms_p99", "wall_time_s", "realtime_factor"}
PERIOD = load_robot_config().period
SHORT = {"rules": {"time_limit_s": 20.0}}


@pytest.fixture(scope="module")
def corridor_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("corridor_left")
    lines: list[str] = []
    result = harness.run("corridor_left", "corridor", seed=0, out=out, progress=lines.append)
    return result, out, lines


def closed_box():
    """A 3 x 1 m room with no way out (the exit lies outside its walls)."""
    return parse_world({
        "name": "closed_box",
        "robot": {"start": [0.5, 0.5, 0.0]},
        "walls": [[[0, 0], [3, 0]], [[3, 0], [3, 1]], [[3, 1], [0, 1]], [[0, 1], [0, 0]]],
        "exit": [[4, 0], [5, 0], [5, 1], [4, 1]],
    })


# ---- one run's summary and files --------------------------------------------------------------


def test_summary_has_every_key_with_its_type(corridor_run):
    result, out, _ = corridor_run
    s = json.loads((out / "summary.json").read_text())
    assert s == result.summary
    for key, kind in KEYS.items():
        assert key in s, key
        # JSON writes whole floats as ints at times; accept an int where a float is expected.
        ok = (float, int) if kind is float else kind
        assert isinstance(s[key], ok) and not (kind is not bool and isinstance(s[key], bool)), key
    assert s["world"] == "corridor_left"
    assert Path(s["tree"]).name == "corridor.yaml"
    assert s["seed"] == 0


def test_summary_is_consistent(corridor_run):
    result, _, _ = corridor_run
    s = result.summary
    assert s["success"] == (s["outcome"] == "exit")
    assert s["time_ratio"] == pytest.approx(s["time_s"] / s["oracle_time_s"], abs=2e-3)
    assert s["ticks"] == len(result.log.ticks) == len(result.trajectory)
    # One tick per control period: simulated time is the number of ticks times the period.
    assert abs(s["time_s"] - s["ticks"] * PERIOD) <= PERIOD + 1e-9
    ms = result.log.tick_ms()
    assert s["tick_ms_mean"] == pytest.approx(ms.mean(), abs=1e-3) and s["tick_ms_mean"] > 0.0
    assert s["tick_ms_p99"] == pytest.approx(np.percentile(ms, 99), abs=1e-3)
    assert s["door_requests"] == 0
    assert s["distance_m"] >= 0.9 * s["oracle_length_m"]


def test_the_corridor_run_exits_without_touching_a_wall(corridor_run):
    result, _, lines = corridor_run
    s = result.summary
    assert s["outcome"] == "exit" and s["success"] is True
    assert s["collisions"] == 0
    assert s["min_clearance_m"] > 0.0
    # The robot took the side exit: it ends up the side corridor (x 4.0..4.8, y > 0.5).
    x, y = result.trajectory[-1, 1:3]
    assert 4.0 < x < 4.8 and y > 2.0
    assert lines and all("t=" in line for line in lines)


def test_the_run_writes_its_files(corridor_run):
    result, out, _ = corridor_run
    for name in FILES:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    assert (out / "trajectory.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (out / "error.txt").exists()
    tree_txt = (out / "tree.txt").read_text()
    for name in ("Pico", "CorridorChallenge", "FollowCorridor", "Safety"):
        assert name in tree_txt
    assert "digraph" in (out / "tree.dot").read_text()


def test_ticks_log_and_snapshots_match_the_log(corridor_run):
    result, out, _ = corridor_run
    lines = (out / "ticks.log").read_text().splitlines()
    assert lines[0].startswith("#")
    assert len(lines) - 1 == len(result.log.changes) > 0
    assert "Pico/CorridorChallenge/TakeFirstExit/Turn: INVALID -> RUNNING" in "\n".join(lines)
    snaps = (out / "snapshots.txt").read_text()
    assert snaps.count("=== tick ") == len(result.log.snapshots) >= 2
    actives = [s[2] for s in result.log.snapshots]
    assert actives[0].endswith("FollowCorridor")
    assert any(a.endswith("TakeFirstExit/Turn") for a in actives)
    # Consecutive snapshots are of different active behaviours.
    assert all(a != b for a, b in zip(actives, actives[1:]))


def test_trajectory_csv_holds_truth_and_odometry_per_tick(corridor_run):
    result, out, _ = corridor_run
    with open(out / "trajectory.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["t", "x", "y", "theta", "odom_x", "odom_y", "odom_a", "est_x", "est_y",
                       "est_a"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (result.summary["ticks"], 10)
    assert np.all(np.diff(data[:, 0]) > 0)
    np.testing.assert_allclose(data[:, :4], result.trajectory, atol=1e-4)
    assert data[0, 1:3] == pytest.approx([0.0, 0.0], abs=1e-4)


def test_ticks_csv_holds_the_request_and_what_the_guard_sent_per_tick(corridor_run):
    result, out, _ = corridor_run
    with open(out / "ticks.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(result.log.ticks)
    for row, rec in zip(rows, result.log.ticks):
        assert row["active"] == rec.active.split("/")[-1]
        assert float(row["vx"]) == pytest.approx(rec.command.vx, abs=1e-4)
        assert float(row["req_vx"]) == pytest.approx(rec.request.vx, abs=1e-4)
        assert row["feedback"] == rec.feedback
    assert any(r["active"] == "FollowCorridor" and float(r["req_vx"]) > 0 for r in rows)


# ---- determinism, no way out, errors ----------------------------------------------------------


def test_same_seed_gives_the_same_run(corridor_run):
    first, _, _ = corridor_run
    again = harness.run("corridor_left", "corridor", seed=0)
    a = {k: v for k, v in first.summary.items() if k not in WALL_CLOCK}
    b = {k: v for k, v in again.summary.items() if k not in WALL_CLOCK}
    assert a == b
    np.testing.assert_array_equal(first.trajectory, again.trajectory)
    assert again.files == {}  # no out: nothing written


SYMMETRIC_T = {
    # A stem north into a T whose two arms bend north after 2 m: from the T both look alike.
    "name": "symmetric_t",
    "robot": {"start": [0.5, 0.5, math.pi / 2]},
    "walls": [[[0, 0], [1, 0]], [[0, 0], [0, 3]], [[1, 0], [1, 3]], [[0, 3], [-2, 3]],
              [[1, 3], [3, 3]], [[-2, 3], [-2, 6]], [[-1, 4], [-1, 6]], [[-1, 4], [2, 4]],
              [[2, 4], [2, 6]], [[3, 3], [3, 6]], [[-2, 6], [-1, 6]]],
    "exit": [[1.9, 5.5], [3.1, 5.5], [3.1, 7], [1.9, 7]],
}
_RUN_IN_CHILD = (
    "import json, sys\n"
    "from mazebt import harness\n"
    "s = harness.run(sys.argv[1], 'maze', seed=0, pictures=False, snapshots=False).summary\n"
    "print(json.dumps(s))\n"
)


def test_same_seed_gives_the_same_run_in_another_process(tmp_path):
    world = tmp_path / "symmetric_t.yaml"
    world.write_text(json.dumps(SYMMETRIC_T))     # JSON is YAML
    summaries = []
    for hash_seed in ("0", "1"):
        env = dict(os.environ, PYTHONHASHSEED=hash_seed)
        done = subprocess.run([sys.executable, "-c", _RUN_IN_CHILD, str(world)], env=env,
                              capture_output=True, text=True, timeout=120, check=True)
        s = json.loads(done.stdout.strip().splitlines()[-1])
        summaries.append({k: v for k, v in s.items() if k not in WALL_CLOCK})
    assert summaries[0]["outcome"] == "exit"
    assert summaries[0] == summaries[1]


def test_another_seed_gives_other_noise(corridor_run):
    first, _, _ = corridor_run
    other = harness.run("corridor_left", "corridor", seed=1)
    n = min(len(first.trajectory), len(other.trajectory))
    assert not np.array_equal(first.trajectory[:n], other.trajectory[:n])
    assert other.summary["seed"] == 1


@pytest.mark.parametrize("tree", ["corridor", "maze"])
def test_a_world_with_no_way_out_ends_cleanly(tree, tmp_path):
    sim = load_sim_config(overrides=SHORT)
    result = harness.run(closed_box(), tree, seed=0, out=tmp_path, sim_config=sim)
    s = result.summary
    # no_exit: the maze tree tried every door candidate of the box and gave up.
    assert s["outcome"] in ("idle", "timeout", "no_exit")
    assert s["success"] is False and s["collisions"] == 0
    assert s["oracle_time_s"] is None and s["time_ratio"] is None
    assert s["time_s"] <= 20.0 + PERIOD
    assert "error" not in s
    assert json.loads((tmp_path / "summary.json").read_text())["outcome"] == s["outcome"]
    assert (tmp_path / "trajectory.png").is_file()


def test_the_shipped_no_exit_maze_ends_cleanly():
    sim = load_sim_config(overrides=SHORT)
    s = harness.run("maze_no_exit", "maze", seed=0, sim_config=sim).summary
    assert s["outcome"] in ("idle", "timeout") and s["collisions"] == 0


def test_a_door_is_requested_and_counted_once_per_request():
    """A corridor whose only way on is a door: the maze tree stops, rings and drives through;
    the simulator's count of requests and the supervisor's agree."""
    world = parse_world({
        "name": "door_only",
        "robot": {"start": [0.5, 0.5, 0.0]},
        "walls": [[[0, 0], [5, 0]], [[0, 1], [5, 1]], [[0, 0], [0, 1]]],
        "doors": [{"id": "door1", "segment": [[2.5, 0], [2.5, 1]]}],
        "exit": [[4, 0], [5.5, 0], [5.5, 1], [4, 1]],
    })
    sim = load_sim_config(overrides={"rules": {"time_limit_s": 60.0}})
    result = harness.run(world, "maze", seed=0, sim_config=sim)
    s = result.summary
    assert s["outcome"] == "exit" and s["collisions"] == 0
    assert s["door_requests"] >= 1
    assert s["door_requests"] == result.log.door_requests
    assert sum(t.door_request for t in result.log.ticks) == s["door_requests"]
    # Every request went out while the robot stood still (the course's rule).
    for t in result.log.ticks:
        if t.door_request:
            assert t.command.is_zero


def test_a_bug_in_a_leaf_ends_the_attempt_as_error(tmp_path, monkeypatch):
    def broken(self):
        raise RuntimeError("leaf bug for the test")

    monkeypatch.setattr(FollowCorridor, "update", broken)
    result = harness.run("corridor_left", "corridor", seed=0, out=tmp_path)
    s = result.summary
    assert s["outcome"] == "error" and s["success"] is False
    assert "leaf bug for the test" in s["error"]
    assert "RuntimeError" in (tmp_path / "error.txt").read_text()


def test_a_missing_world_file_is_a_user_error():
    with pytest.raises(UserError, match="nowhere.yaml"):
        harness.run("/nonexistent/nowhere.yaml", "corridor")


def test_a_bad_world_file_is_a_user_error(tmp_path):
    bad = tmp_path / "bad_world.yaml"
    bad.write_text("name: bad\nrobot: {start: [0, 0]}\nwalls: nope\n")
    with pytest.raises(UserError) as info:
        harness.run(bad, "corridor")
    assert "bad_world.yaml" in str(info.value)


def test_an_unknown_tree_name_is_a_user_error_with_a_suggestion():
    with pytest.raises(UserError, match="corridor"):
        harness.run("corridor_left", "corridr")


def test_a_bad_tree_file_is_a_user_error(tmp_path):
    bad = tmp_path / "bad_tree.yaml"
    bad.write_text("tree:\n  leaf: folow_corridor\n")
    with pytest.raises(UserError) as info:
        harness.run("corridor_left", bad)
    text = str(info.value)
    assert "bad_tree.yaml" in text and "follow_corridor" in text


def test_a_missing_tree_file_is_a_user_error(tmp_path):
    with pytest.raises(UserError, match="no such tree file"):
        harness.run("corridor_left", tmp_path / "missing.yaml")


def test_resolve_tree_finds_shipped_trees():
    assert harness.resolve_tree("corridor").name == "corridor.yaml"
    assert harness.resolve_tree(None).stem == harness.DEFAULT_TREE


# ---- mazebt run --------------------------------------------------------------------------------


def test_mazebt_run_with_a_bad_world_exits_2_with_one_line(tmp_path, capsys):
    code = main(["run", str(tmp_path / "no_such_world.yaml"), "--out", str(tmp_path / "o"),
                 "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("mazebt: ")
    assert "no_such_world.yaml" in lines[0]
    assert "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_mazebt_run_with_a_bad_tree_exits_2(tmp_path, capsys):
    code = main(["run", "corridor_left", "--tree", "no_such_tree", "--quiet",
                 "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and "no_such_tree" in err


def test_mazebt_run_with_a_bad_sim_file_exits_2(tmp_path, capsys):
    bad = tmp_path / "sim_bad.yaml"
    bad.write_text("laser: {noise_sigma: -1}\n")
    code = main(["run", "corridor_left", "--sim", str(bad), "--quiet", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and "sim_bad.yaml" in err and "noise_sigma" in err
    assert "Traceback" not in err


def test_mazebt_run_writes_a_run(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["run", "corridor_left", "--tree", "corridor", "--seed", "0", "--out", str(out),
                 "--quiet"])
    captured = capsys.readouterr()
    assert code == 0
    s = json.loads(captured.out)
    assert s["outcome"] == "exit" and s == json.loads((out / "summary.json").read_text())
    assert "trajectory.png" in captured.err
    assert math.isfinite(s["time_s"])


def test_a_folder_named_like_a_shipped_tree_does_not_shadow_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "corridor").mkdir()
    assert harness.resolve_tree("corridor") == harness.TREES_DIR / "corridor.yaml"


def test_mazebt_run_with_a_negative_seed_exits_2(tmp_path, capsys):
    # Refused by argparse (SystemExit 2 with usage) or as a UserError (return 2): either is fine.
    try:
        code = main(["run", "corridor_left", "--tree", "corridor", "--seed", "-1", "--quiet",
                     "--out", str(tmp_path / "o")])
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and "seed" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()
