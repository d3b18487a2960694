"""``mazebt sim drive``: schedule replay semantics, the JSON report, clear errors for bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml

from mazebt.cli import main
from mazebt.cli.sim import parse_schedule, replay
from mazebt.errors import UserError
from mazebt.robot.messages import BaseReference
from mazebt.simulator.worlds import make

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "sim" / "examples" / "drive_corridor.csv"
KEYS = ["outcome", "time_s", "pose", "odometry", "distance_m", "collisions", "door_requests",
        "doors"]
HEADER = "t,vx,vy,omega,door\n"
DT = 1.0 / 30.0


def _drive(capsys, *argv) -> tuple[int, dict | None, str]:
    code = main(["sim", "drive", *map(str, argv)])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if code == 0 else None), err


def _csv(tmp_path, body: str, name: str = "s.csv") -> Path:
    p = tmp_path / name
    p.write_text(body)
    return p


@pytest.fixture
def door_world(tmp_path) -> Path:
    """A 1 m corridor along x closed by door d1 at x = 1.5, the exit behind it."""
    data = {
        "name": "door_test",
        "robot": {"start": [0.4, 0.0, 0.0]},
        "walls": [[[-1, 0.5], [4, 0.5]], [[-1, -0.5], [4, -0.5]], [[-1, -0.5], [-1, 0.5]],
                  [[4, -0.5], [4, 0.5]]],
        "doors": [{"id": "d1", "segment": [[1.5, 0.5], [1.5, -0.5]]}],
        "exit": [[2.5, -0.5], [3.5, -0.5], [3.5, 0.5], [2.5, 0.5]],
    }
    p = tmp_path / "door.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def test_the_shipped_example_reaches_the_corridor_exit(capsys):
    code, rep, _ = _drive(capsys, "corridor_left", "--commands", EXAMPLE)
    assert code == 0 and list(rep) == KEYS
    assert rep["outcome"] == "exit" and rep["collisions"] == 0
    x, y, th = rep["pose"]
    assert x == pytest.approx(4.4, abs=1e-6) and th == 0.0
    assert 3.2 < y < 3.2 + 0.5 * DT + 1e-6  # the whole footprint just inside y > 3.0
    assert rep["door_requests"] == 1 and rep["doors"] == {}
    assert rep["odometry"] == pytest.approx([x, y, th], abs=1e-6)  # no drift by default
    assert rep["distance_m"] == pytest.approx(4.4 + y, abs=1e-6)
    assert rep["time_s"] < 20.0  # ended by the outcome, before the last row


def test_report_matches_driving_the_simulator_directly(capsys, tmp_path):
    sched = _csv(tmp_path, HEADER + "0,0.4,0.05,0.1,0\n1.5,0.3,-0.05,-0.1,0\n3,0,0,0,0\n")
    _, rep, _ = _drive(capsys, "corridor_left", "--commands", sched, "--seed", 4)
    s = make("corridor_left", seed=4)
    s.command(BaseReference(0.4, 0.05, 0.1))
    s.run_for(1.5)
    s.command(BaseReference(0.3, -0.05, -0.1))
    s.run_for(1.5)
    assert rep["time_s"] == pytest.approx(3.0)
    assert rep["pose"] == pytest.approx(list(s.pose), abs=1e-6)
    assert rep["distance_m"] == pytest.approx(s.distance, abs=1e-6)
    assert rep["outcome"] is None


def test_rows_take_effect_at_the_next_physics_instant():
    rows = parse_schedule(HEADER + "0.01,0.5,0,0,0\n0.5,0,0,0,0\n")
    s = make("corridor_left")
    replay(s, rows)
    # Commanded at t = 1/30 s (the first instant >= 0.01 s), so it moved for 14 steps, not 15.
    steps = 14
    expected = sum(min(k * 1.0 * DT, 0.5) * DT for k in range(1, steps + 1))
    assert s.pose[0] == pytest.approx(expected, abs=1e-12)
    assert s.time == pytest.approx(0.5)


def test_the_last_velocity_holds_until_the_next_row():
    rows = parse_schedule(HEADER + "0,0.5,0,0,0\n5,0,0,0,0\n")
    s = make("corridor_left")
    rep = replay(s, rows)
    assert rep["time_s"] == pytest.approx(5.0)
    ramp = sum(k * DT * DT for k in range(1, 16))  # 15 steps at a_max = 1 m/s^2 to 0.5 m/s
    assert rep["pose"][0] == pytest.approx(ramp + 0.5 * (5.0 - 0.5), abs=1e-6)


def test_door_request_after_stopping_opens_the_door(capsys, tmp_path, door_world):
    sched = _csv(tmp_path, HEADER + "0,0,0,0,1\n4,0.5,0,0,0\n12,0,0,0,0\n")
    _, rep, _ = _drive(capsys, door_world, "--commands", sched)
    assert rep["door_requests"] == 1 and rep["doors"] == {"d1": "open"}
    assert rep["outcome"] == "exit"


def test_door_state_is_reported_while_opening(capsys, tmp_path, door_world):
    sched = _csv(tmp_path, HEADER + "0,0,0,0,1\n1,0,0,0,0\n")
    _, rep, _ = _drive(capsys, door_world, "--commands", sched)
    assert rep["doors"] == {"d1": "opening"} and rep["outcome"] is None


def test_door_request_while_moving_only_counts(capsys, tmp_path, door_world):
    sched = _csv(tmp_path, HEADER + "0,0.05,0,0,1\n0.5,0,0,0,0\n4,0,0,0,0\n")
    _, rep, _ = _drive(capsys, door_world, "--commands", sched)
    assert rep["door_requests"] == 1 and rep["doors"] == {"d1": "closed"}


def test_collision_ends_the_run_before_the_last_row(capsys, tmp_path, door_world):
    sched = _csv(tmp_path, HEADER + "0,0.5,0,0,0\n30,0,0,0,0\n")
    _, rep, _ = _drive(capsys, door_world, "--commands", sched)
    assert rep["outcome"] == "collision" and rep["collisions"] == 1
    assert rep["pose"][0] == pytest.approx(1.4, abs=0.006) and rep["time_s"] < 4.0


def test_sim_and_robot_settings_are_used(capsys, tmp_path):
    sched = _csv(tmp_path, HEADER + "0,0.5,0,0,0\n4,0,0,0,0\n")
    sim_yaml = tmp_path / "sim.yaml"
    sim_yaml.write_text("odometry:\n  distance_scale_error: 0.1\n")
    _, rep, _ = _drive(capsys, "corridor_left", "--commands", sched, "--sim", sim_yaml)
    assert rep["odometry"][0] == pytest.approx(1.1 * rep["pose"][0], abs=1e-5)
    robot_yaml = tmp_path / "robot.yaml"
    text = (ROOT / "src" / "mazebt" / "robot" / "robot.yaml").read_text()
    robot_yaml.write_text(text.replace("v_max: 0.5 ", "v_max: 0.25 "))
    _, slow, _ = _drive(capsys, "corridor_left", "--commands", sched, "--robot", robot_yaml)
    ramp = sum(k * DT * DT for k in range(1, 8)) + 0.25 * (4.0 - 7 * DT)  # 0.25 m/s after 7.5 steps
    assert slow["pose"][0] == pytest.approx(ramp, abs=0.01)
    assert slow["pose"][0] < 0.6 * rep["pose"][0]


def test_a_seed_changes_noise_not_truth(capsys, tmp_path):
    sched = _csv(tmp_path, HEADER + "0,0.5,0,0.2,0\n3,0,0,0,0\n")
    noisy = tmp_path / "noisy.yaml"
    noisy.write_text("odometry:\n  noise_sigma: 0.05\n")
    reps = [_drive(capsys, "corridor_left", "--commands", sched, "--sim", noisy, "--seed", s)[1]
            for s in (1, 1, 2)]
    assert reps[0] == reps[1]
    assert reps[0]["pose"] == reps[2]["pose"] and reps[0]["odometry"] != reps[2]["odometry"]


@pytest.mark.parametrize("body, where, what", [
    ("t,vx,vy,omega\n0,0,0,0\n", "s.csv:1: header", "missing column(s) door"),
    ("t,vx,vy,omgea,door\n0,0,0,0,0\n", "s.csv:1: header", "did you mean 'omgea'"),
    (HEADER + "0,0,0,0,0\n1,fast,0,0,0\n", "s.csv:3: column vx", "expected a number, got 'fast'"),
    (HEADER + "0,0,nan,0,0\n", "s.csv:2: column vy", "finite number"),
    (HEADER + "0,0,0,inf,0\n", "s.csv:2: column omega", "finite number"),
    (HEADER + "0,0,0,0,0\n2,0,0,0,0\n1,0,0,0,0\n", "s.csv:4: column t", "times must increase"),
    (HEADER + "0,0,0,0,0\n0,0,0,0,0\n", "s.csv:3: column t", "times must increase"),
    (HEADER + "-1,0,0,0,0\n", "s.csv:2: column t", "must not be negative"),
    (HEADER + "0,0,0,0,yes\n", "s.csv:2: column door", "expected a number"),
    (HEADER + "0,0,0,0,3\n", "s.csv:2: column door", "expected 0 or 1"),
    (HEADER + "0,0,0\n", "s.csv:2", "expected 5 cells"),
    (HEADER, "s.csv:1", "no rows"),
    ("", "s.csv", "empty schedule"),
])
def test_bad_schedules_are_clear_user_errors(capsys, tmp_path, body, where, what):
    sched = _csv(tmp_path, body)
    code, _, err = _drive(capsys, "corridor_left", "--commands", sched)
    assert code == 2 and "Traceback" not in err
    line = err.strip().splitlines()[0]
    assert f"{sched.parent}/{where}" in line and what in line


def test_every_bad_row_is_reported_at_once(tmp_path):
    with pytest.raises(UserError) as exc:
        parse_schedule(HEADER + "0,a,0,0,0\n# a comment\n\n1,0,b,0,0\n", "x.csv")
    assert [(p.line, p.path) for p in exc.value.problems] == [(2, "column vx"), (5, "column vy")]


def test_comments_blank_lines_and_extra_columns_are_ignored():
    rows = parse_schedule("# hello\n\nt,vx,vy,omega,door,note\n0, 0.2 ,0,0,0,go\n1,0,0,0,1,ask\n")
    got = [(r.t, r.vx, r.door, r.line) for r in rows]
    assert got == [(0.0, 0.2, False, 4), (1.0, 0.0, True, 5)]
    rows = parse_schedule("door,omega,vy,vx,t\n1,0,0,0,0\n")  # any column order
    assert rows[0].door and rows[0].t == 0.0


def test_missing_files_and_unknown_worlds_are_user_errors(capsys, tmp_path):
    code, _, err = _drive(capsys, "corridor_left", "--commands", tmp_path / "nope.csv")
    assert code == 2 and "no such schedule file" in err
    code, _, err = _drive(capsys, "corridor_lefft", "--commands", EXAMPLE)
    assert code == 2 and "corridor_left" in err and "Traceback" not in err
    bad_sim = tmp_path / "bad_sim.yaml"
    bad_sim.write_text("laser:\n  noise_sigma: -0.1\n")
    code, _, err = _drive(capsys, "corridor_left", "--commands", EXAMPLE, "--sim", bad_sim)
    assert code == 2 and "bad_sim.yaml:2: laser.noise_sigma" in err


def test_sim_without_subcommand_shows_help(capsys):
    assert main(["sim"]) == 2
    assert "drive" in capsys.readouterr().err


def test_report_floats_are_plain_json(capsys, tmp_path):
    sched = _csv(tmp_path, HEADER + "0,-0.1,0,0,0\n1,0,0,0,0\n")
    _, rep, _ = _drive(capsys, "corridor_left", "--commands", sched)
    assert all(isinstance(v, float) and math.isfinite(v) for v in rep["pose"] + rep["odometry"])
    assert math.copysign(1.0, rep["pose"][1]) == 1.0  # no "-0.0"


@pytest.mark.parametrize("example, world", [("drive_corridor", "corridor_left"),
                                            ("drive_door", "maze_door_shortcut")])
def test_docs_show_the_examples_and_their_real_output(capsys, example, world):
    """docs/simulator.md shows each shipped schedule and what it prints; keep both current."""
    doc = (ROOT / "docs" / "simulator.md").read_text()
    csv_file = ROOT / "sim" / "examples" / f"{example}.csv"
    shipped = [ln for ln in csv_file.read_text().splitlines()
               if ln.strip() and not ln.startswith("#")]
    shown_csvs = [blk.split("```", 1)[0].strip().splitlines() for blk in doc.split("```csv\n")[1:]]
    assert shipped in shown_csvs
    shown = json.loads(doc.split(f"<!-- {example} output -->\n```json\n", 1)[1]
                       .split("```", 1)[0])
    _, rep, _ = _drive(capsys, world, "--commands", csv_file)
    assert shown == rep


def test_door_example_follows_the_course_rule(capsys):
    _, rep, _ = _drive(capsys, "maze_door_shortcut", "--commands",
                       ROOT / "sim" / "examples" / "drive_door.csv")
    assert rep["outcome"] == "exit" and rep["doors"] == {"door1": "open"}
    assert rep["door_requests"] == 1 and rep["collisions"] == 0


def test_ringing_while_driving_opens_nothing(capsys, tmp_path):
    sched = _csv(tmp_path, HEADER + "0,0.5,0,0,0\n2,0.5,0,0,1\n20,0,0,0,0\n")
    _, rep, _ = _drive(capsys, "maze_door_shortcut", "--commands", sched)
    assert rep["door_requests"] == 1 and rep["doors"] == {"door1": "closed"}
    assert rep["outcome"] == "collision" and rep["pose"][0] == pytest.approx(2.9, abs=0.006)
