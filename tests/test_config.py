"""robot.yaml and sim.yaml: documented defaults load, and every bad value is a clear UserError."""

from __future__ import annotations

import pytest

from mazebt.errors import UserError
from mazebt.robot.config import DEFAULT_PATH as ROBOT_YAML
from mazebt.robot.config import load_robot_config
from mazebt.simulator.config import load_sim_config

ROBOT_TEXT = ROBOT_YAML.read_text()


def _robot(tmp_path, *replacements: tuple[str, str]):
    text = ROBOT_TEXT
    for old, new in replacements:
        assert old in text, old
        text = text.replace(old, new, 1)
    p = tmp_path / "robot.yaml"
    p.write_text(text)
    return p


def _line_of(path, needle: str) -> int:
    return next(i + 1 for i, ln in enumerate(path.read_text().splitlines()) if needle in ln)


def _problems(exc) -> list[str]:
    return [str(p) for p in exc.value.problems]


# ---- robot.yaml -------------------------------------------------------------------------------
def test_default_robot_is_the_documented_pico():
    r = load_robot_config()
    assert (r.limits.v_max, r.limits.omega_max) == (0.5, 1.2)
    assert (r.footprint.length, r.footprint.width) == (0.2, 0.4)
    assert (r.laser.beams, r.laser.angle_min, r.laser.angle_max) == (1000, -2.0, 2.0)
    assert (r.laser.range_min, r.laser.range_max) == (0.01, 10.0)
    assert r.control_rate_hz == 10 and r.profile == "sim" and r.gains["k_y"] == 1.2


def test_a_copy_of_the_default_loads_the_same(tmp_path):
    assert load_robot_config(_robot(tmp_path)) == load_robot_config()


@pytest.mark.parametrize("old, new, key, what", [
    ("v_max: 0.5 ", "v_max: -0.5 ", "limits.v_max", "must be positive"),
    ("omega_max: 1.2 ", "omega_max: fast ", "limits.omega_max", "expected a number"),
    ("a_max: 1.0 ", "a_max: .nan ", "limits.a_max", "finite"),
    ("length: 0.2 ", "length: 0 ", "footprint.length", "must be positive"),
    ("beams: 1000", "beams: 10.5", "laser.beams", "whole number"),
    ("beams: 1000", "beams: 1", "laser.beams", "at least 2"),
    ("angle_min: -2.0 ", "angle_min: -4.0 ", "laser.angle_min", "at least -3.2"),
    ("angle_max: 2.0 ", "angle_max: -2.5 ", "laser.angle_max", "larger than angle_min"),
    ("range_max: 10.0", "range_max: 0.005", "laser.range_max", "larger than range_min"),
    ("control_rate_hz: 10", "control_rate_hz: -1", "control_rate_hz", "must be positive"),
    ("profile: sim", "profile: simm", "profile", "no gains profile 'simm'"),
    ("k_y: 1.2 ", "k_y: -1 ", "gains.sim.k_y", "at least 0"),
])
def test_bad_robot_values_name_their_key_and_line(tmp_path, old, new, key, what):
    p = _robot(tmp_path, (old, new))
    with pytest.raises(UserError) as exc:
        load_robot_config(p)
    msgs = _problems(exc)
    line = _line_of(p, new.strip().split(":")[0] + ": " + new.split(": ", 1)[1].strip())
    assert any(f"{p}:{line}: {key}: " in m and what in m for m in msgs), msgs


def test_a_misspelt_robot_key_is_named_with_a_hint(tmp_path):
    """Found by this test: a misspelt key replacing a required one raised a TypeError."""
    p = _robot(tmp_path, ("width: 0.4 ", "widht: 0.4 "))
    with pytest.raises(UserError) as exc:
        load_robot_config(p)
    msgs = _problems(exc)
    assert any("footprint.widht: unknown key 'widht' (did you mean 'width'?)" in m for m in msgs)
    assert any("footprint: missing required key 'width'" in m for m in msgs)


def test_every_robot_problem_is_reported_at_once(tmp_path):
    p = _robot(tmp_path, ("v_max: 0.5 ", "v_max: -1 "), ("beams: 1000", "beams: x"),
               ("profile: sim", "profile: nope"))
    with pytest.raises(UserError) as exc:
        load_robot_config(p)
    assert len(exc.value.problems) == 3


@pytest.mark.parametrize("text, what", [
    ("", "expected a mapping"),
    ("- 1\n- 2\n", "expected a mapping, got a list"),
    ("limits: [\n", "malformed YAML"),
    ("limits: {}\n", "missing required key 'footprint'"),
    (ROBOT_TEXT + "colour: red\n", "unknown key 'colour'"),
])
def test_malformed_robot_files_are_user_errors(tmp_path, text, what):
    p = tmp_path / "robot.yaml"
    p.write_text(text)
    with pytest.raises(UserError) as exc:
        load_robot_config(p)
    assert any(what in m for m in _problems(exc)), _problems(exc)


def test_missing_robot_file(tmp_path):
    with pytest.raises(UserError, match="no such file"):
        load_robot_config(tmp_path / "none.yaml")


# ---- sim.yaml ---------------------------------------------------------------------------------
def test_default_sim_settings_are_the_documented_ones():
    c = load_sim_config()
    assert c.physics_rate_hz == 30
    assert (c.laser.noise_sigma, c.laser.dropout_rate) == (0.01, 0.0)
    od = c.odometry
    assert (od.distance_scale_error, od.heading_scale_error, od.heading_drift_rad_per_m,
            od.noise_sigma) == (0.0, 0.0, 0.0, 0.0)
    r = c.rules
    assert (r.time_limit_s, r.idle_limit_s, r.idle_speed) == (420.0, 30.0, 0.01)
    assert (r.door_request_range_m, r.door_speed_mps) == (1.3, 0.3)


def test_a_partial_sim_file_keeps_the_other_defaults(tmp_path):
    p = tmp_path / "sim.yaml"
    p.write_text("laser:\n  dropout_rate: 0.1\nrules:\n  idle_limit_s: 5\n")
    c = load_sim_config(p)
    assert c.laser.dropout_rate == 0.1 and c.laser.noise_sigma == 0.01
    assert c.rules.idle_limit_s == 5.0 and c.rules.time_limit_s == 420.0
    empty = tmp_path / "empty.yaml"
    empty.write_text("# nothing\n")
    assert load_sim_config(empty) == load_sim_config()


def test_overrides_apply_on_top_of_a_file(tmp_path):
    p = tmp_path / "sim.yaml"
    p.write_text("laser:\n  noise_sigma: 0.02\n")
    c = load_sim_config(p, overrides={"laser": {"dropout_rate": 0.5}})
    assert (c.laser.noise_sigma, c.laser.dropout_rate) == (0.02, 0.5)
    assert c.with_overrides({"rules": {"time_limit_s": 60}}).rules.time_limit_s == 60.0


@pytest.mark.parametrize("text, key, what", [
    ("physics_rate_hz: 2\n", "physics_rate_hz", "at least 5"),
    ("laser:\n  noise_sigma: -0.01\n", "laser.noise_sigma", "at least 0"),
    ("laser:\n  dropout_rate: 1.5\n", "laser.dropout_rate", "at most 1"),
    ("laser:\n  noise_sigma: one\n", "laser.noise_sigma", "expected a number"),
    ("laser:\n  noise_sigmaa: 0.1\n", "laser.noise_sigmaa", "did you mean 'noise_sigma'"),
    ("odometry:\n  distance_scale_error: -1.0\n", "odometry.distance_scale_error",
     "larger than -1"),
    ("odometry:\n  noise_sigma: .inf\n", "odometry.noise_sigma", "finite"),
    ("rules:\n  door_speed_mps: 0\n", "rules.door_speed_mps", "must be positive"),
    ("rules:\n  time_limit_s: 0\n", "rules.time_limit_s", "must be positive"),
    ("rulez:\n  time_limit_s: 10\n", "rulez", "did you mean 'rules'"),
    ("odometry: 5\n", "odometry", "expected a mapping"),
])
def test_bad_sim_values_name_their_key_and_line(tmp_path, text, key, what):
    p = tmp_path / "sim.yaml"
    p.write_text(text)
    with pytest.raises(UserError) as exc:
        load_sim_config(p)
    msgs = _problems(exc)
    line = len(text.splitlines())  # the bad value is on the file's last line
    assert any(m.startswith(f"{p}:{line}: {key}") and what in m for m in msgs), msgs


def test_every_sim_problem_is_reported_at_once(tmp_path):
    p = tmp_path / "sim.yaml"
    p.write_text("lazer: {}\nlaser:\n  noise_sigma: -1\n  dropout_rate: 2\nrules:\n"
                 "  door_speed_mps: 0\n")
    with pytest.raises(UserError) as exc:
        load_sim_config(p)
    assert len(exc.value.problems) == 4


@pytest.mark.parametrize("text, what", [("- 1\n", "expected a mapping, got a list"),
                                        ("laser: [\n", "malformed YAML")])
def test_malformed_sim_files_are_user_errors(tmp_path, text, what):
    p = tmp_path / "sim.yaml"
    p.write_text(text)
    with pytest.raises(UserError) as exc:
        load_sim_config(p)
    assert any(what in m for m in _problems(exc))


def test_bad_overrides_are_named_as_overrides():
    with pytest.raises(UserError) as exc:
        load_sim_config(overrides={"rules": {"idle_limit_s": "soon"}})
    assert _problems(exc) == ["<overrides>: rules.idle_limit_s: expected a number, "
                              "got a string ('soon')"]
