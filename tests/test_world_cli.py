"""`mazebt world ...`: check (every class of bad file), generate, oracle, show."""

import json

import pytest
import yaml

from mazebt.cli import main
from mazebt.simulator.world import load_world
from mazebt.simulator.worlds import shipped_worlds

BASE = """\
name: t
robot: {start: [0.5, 0.5, 0.0]}
walls:
  - [[0.0, 0.0], [3.0, 0.0]]
  - {id: w1, segment: [[0.0, 1.0], [3.0, 1.0]]}
exit: [[3.0, 0.0], [4.0, 0.0], [4.0, 1.0], [3.0, 1.0]]
"""


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


# (name, file text, expected fragments: "FILE:LINE: key.path: message")
BAD = [
    ("malformed", BASE.replace("[0.5, 0.5, 0.0]}", "[0.5, 0.5, 0.0]"),
     [":3: malformed YAML"]),
    ("missing_key", "\n".join(l for l in BASE.splitlines() if not l.startswith("exit")),
     [":1: missing required key 'exit'"]),
    ("wrong_type", BASE.replace("[[0.0, 0.0], [3.0, 0.0]]", '"abc"'),
     [":4: walls[0]: expected a list, got a string"]),
    ("wrong_type_number", BASE.replace("[0.5, 0.5, 0.0]", "[0.5, yes, 0.0]"),
     [":2: robot.start[1]: expected a number, got a boolean"]),
    ("nan_inf", BASE.replace("[[0.0, 0.0], [3.0, 0.0]]", "[[.nan, 0.0], [3.0, .inf]]"),
     [":4: walls[0][0][0]: expected a finite number, got nan",
      ":4: walls[0][1][1]: expected a finite number, got inf"]),
    ("zero_length", BASE.replace("[[0.0, 1.0], [3.0, 1.0]]", "[[2.0, 1.0], [2.0, 1.0]]"),
     [":5: walls[1].segment: zero-length segment"]),
    ("exit_bowtie", BASE.replace("[[3.0, 0.0], [4.0, 0.0], [4.0, 1.0], [3.0, 1.0]]",
                                 "[[3.0, 0.0], [4.0, 1.0], [4.0, 0.0], [3.0, 1.0]]"),
     [":6: exit: not a valid polygon (Self-intersection"]),
    ("exit_two_points", BASE.replace("[[3.0, 0.0], [4.0, 0.0], [4.0, 1.0], [3.0, 1.0]]",
                                     "[[3.0, 0.0], [4.0, 0.0]]"),
     [":6: exit: a polygon needs at least 3 points"]),
    ("start_in_wall", BASE.replace("[0.5, 0.5, 0.0]", "[0.5, 0.9, 0.0]"),
     [":2: robot.start: the robot's footprint at the start pose [0.5, 0.9, 0.0] "
      "touches wall 'w1'"]),
    ("unknown_ids", BASE + "events:\n  - {at: 3.0, remove_walls: [w2]}\n"
     "  - {when_robot_in: [[0, 0], [1, 0], [1, 1]], close_doors: [d1]}\n",
     [":8: events[0].remove_walls[0]: unknown wall id 'w2' (did you mean 'w1'?)",
      ":9: events[1].close_doors[0]: unknown door id 'd1'"]),
    ("duplicate_id", BASE + "doors:\n  - {id: w1, segment: [[3.0, 0.0], [3.0, 1.0]]}\n",
     [":8: doors[0].id: duplicate id 'w1'"]),
    ("event_two_triggers",
     BASE + "events:\n  - {at: 1.0, when_robot_in: [[0, 0], [1, 0], [1, 1]]}\n",
     [":8: events[0]: an event needs exactly one trigger"]),
    ("empty_file", "", [": expected a mapping, got nothing"]),
]


@pytest.mark.parametrize("name,text,expected", BAD, ids=[b[0] for b in BAD])
def test_check_reports_each_problem_with_file_line_and_key(name, text, expected, tmp_path,
                                                           capsys):
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    code, out, err = run(["world", "check", str(path)], capsys)
    assert code == 2
    assert out == ""
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == len(expected)  # one line per problem, nothing else
    for frag, line in zip(expected, lines):
        assert line.startswith(f"mazebt: {path}")
        assert frag in line, line


def test_check_missing_file_and_unknown_name(tmp_path, capsys):
    code, _, err = run(["world", "check", str(tmp_path / "nope.yaml")], capsys)
    assert code == 2 and "no such world file" in err
    code, _, err = run(["world", "check", "maze_2051"], capsys)
    assert code == 2 and "did you mean 'maze_2015'" in err


@pytest.mark.parametrize("name", shipped_worlds())
def test_every_shipped_world_checks_ok(name, capsys):
    code, out, err = run(["world", "check", name], capsys)
    assert code == 0, err
    assert out.count("\n") == 1 and ": OK: " in out


def test_generate_stdout_and_file_round_trip(tmp_path, capsys):
    code, out, err = run(["world", "generate", "--seed", "4", "--rows", "4", "--cols", "5",
                          "--no-open-space", "--loops", "1"], capsys)
    assert code == 0, err
    data = yaml.safe_load(out)
    assert data["name"] == "generated_maze_4" and len(data["doors"]) == 1
    path = tmp_path / "g.yaml"
    code, out2, err = run(["world", "generate", "--seed", "4", "--rows", "4", "--cols", "5",
                           "--no-open-space", "--loops", "1", "-o", str(path)], capsys)
    assert code == 0 and out2 == ""
    assert path.read_text() == out  # deterministic
    world = load_world(path)
    assert world.doors and world.name == "generated_maze_4"
    code, out, _ = run(["world", "check", str(path)], capsys)
    assert code == 0


def test_generate_corridor_kind(capsys):
    code, out, _ = run(["world", "generate", "--seed", "2", "--kind", "corridor"], capsys)
    assert code == 0
    assert {w["id"] for w in yaml.safe_load(out)["walls"]} >= {"back", "exit_near", "exit_far"}


def test_generate_bad_option_is_clear(capsys):
    code, out, err = run(["world", "generate", "--rows", "1"], capsys)
    assert code == 2 and out == ""
    assert "rows" in err and "outside [2, 40]" in err and "Traceback" not in err


def test_oracle_json(capsys):
    code, out, _ = run(["world", "oracle", "corridor_left"], capsys)
    assert code == 0
    res = json.loads(out)
    assert res["length_m"] == pytest.approx(6.77, abs=0.02)
    assert res["time_s"] == pytest.approx(res["length_m"] / 0.5, abs=1e-3)
    assert res["through_doors"] == []
    assert res["path"][0] == [0.0, 0.0]


def test_oracle_through_door(capsys):
    code, out, _ = run(["world", "oracle", "maze_2015", "--no-path"], capsys)
    res = json.loads(out)
    assert code == 0 and res["through_doors"] == ["door1"] and "path" not in res
    assert res["time_s"] > res["length_m"] / 0.5 + 3.0  # the door's 1 m at 0.3 m/s


def test_oracle_no_way_out(capsys):
    code, out, err = run(["world", "oracle", "maze_no_exit"], capsys)
    assert code == 1
    res = json.loads(out)
    assert res["length_m"] is None and res["time_s"] is None
    assert "no way out" in err


def test_show_writes_png(tmp_path, capsys):
    out_png = tmp_path / "pics" / "m.png"
    code, _, err = run(["world", "show", "maze_dynamic", "-o", str(out_png)], capsys)
    assert code == 0, err
    data = out_png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    code, _, err = run(["world", "show", "maze_no_exit", "-o", str(tmp_path / "n.png")], capsys)
    assert code == 0 and "no way out" in err
