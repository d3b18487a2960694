"""perceive(): the record, degenerate scans, centring, configuration and the perceive command."""

import json
import math

import numpy as np
import pytest
from test_vision_scenes import exact_scan, junction_world, sim_scan

from mazebt.errors import UserError
from mazebt.robot.messages import LaserScan
from mazebt.vision import JunctionKind, Quality, load_vision_config, perceive

N = 1000
INC = 4.0 / (N - 1)


def _scan(ranges):
    return LaserScan(-2.0, 2.0, INC, 0.01, 10.0, np.asarray(ranges, dtype=float), 1.5)


@pytest.mark.parametrize("fill,flag", [(np.nan, Quality.NO_VALID_BEAMS),
                                       (0.0, Quality.NO_VALID_BEAMS),
                                       (-1.0, Quality.NO_VALID_BEAMS)])
def test_unreadable_scans_give_flags_not_exceptions(fill, flag):
    p = perceive(_scan(np.full(N, fill)))
    assert flag in p.quality
    assert p.junction.kind is JunctionKind.DEAD_END   # never drive ahead blind
    assert p.misalignment_rad is None and p.centre_error_m is None
    json.dumps(p.to_json())


def test_all_beams_beyond_range_is_an_exit():
    p = perceive(_scan(np.full(N, np.inf)))
    assert p.junction.kind is JunctionKind.EXIT
    assert Quality.NO_VALID_BEAMS in p.quality
    assert p.to_json()["min_range_m"] is None


def test_too_few_points():
    r = np.full(N, np.nan)
    r[500:505] = 1.0
    p = perceive(_scan(r))
    assert Quality.TOO_FEW_POINTS in p.quality


def test_mixed_garbage_does_not_raise():
    rng = np.random.default_rng(0)
    r = rng.choice([np.nan, np.inf, -np.inf, 0.0, 1e9, 0.5, 3.0], N)
    p = perceive(_scan(r))
    json.dumps(p.to_json())


def test_empty_and_short_scans():
    assert Quality.NO_VALID_BEAMS in perceive(LaserScan(0, 0, 0.1, 0.01, 10, np.zeros(0), 0)
                                              ).quality
    p = perceive(LaserScan(-1, 1, 2.0, 0.01, 10, np.array([1.0, 1.0]), 0))
    assert Quality.TOO_FEW_POINTS in p.quality


@pytest.mark.parametrize("y", [-0.25, 0.0, 0.15])
def test_centre_error_sign_and_size(y):
    """e_y = (k_left + k_right) / 2: positive when the centre is to the robot's left."""
    world = junction_world({"front"}, w=1.0)
    p = perceive(exact_scan(world, (0.0, y, math.radians(7))))

    assert abs(p.centre_error_m - (-y) * math.cos(math.radians(7))) < 0.01
    # The corridor widths on both sides (a1, a2), measured perpendicular to the walls.
    assert abs(p.wall_left_m - (0.5 - y)) < 0.02 and abs(p.wall_right_m - (0.5 + y)) < 0.02


def test_centre_error_with_noise():
    world = junction_world({"front"}, w=0.7)
    p = perceive(sim_scan(world, (0.0, 0.08, math.radians(-5)), sigma=0.03, dropout=0.05))
    assert abs(p.centre_error_m + 0.08) < 0.015



def test_the_record_json():
    world = junction_world({"left", "front"}, w=1.0, ws=1.0)
    p = perceive(sim_scan(world, (1.5, 0.0, 0.05)))
    j = p.to_json()
    assert set(j) >= {"misalignment_rad", "centre_error_m", "junction", "door_candidate",
                      "landmarks", "quality"}
    assert j["junction"]["kind"] == "junction" and j["junction"]["openings"] == ["front", "left"]
    assert all(set(w) == {"alpha", "p", "start", "end"} for w in j["landmarks"])
    assert p.minimap is not None and p.minimap.shape[0] > 10


def test_config_errors_name_the_key(tmp_path):
    f = tmp_path / "v.yaml"
    f.write_text("minimap:\n  cell_m: -0.1\njunction:\n  reach: 2\n")
    with pytest.raises(UserError) as e:
        load_vision_config(f)
    text = str(e.value)
    assert "junction.reach" in text and "reach_m" in text and "v.yaml:4" in text
    with pytest.raises(UserError) as e:
        load_vision_config(overrides={"minimap": {"cell_m": -0.1}})
    assert "minimap.cell_m" in str(e.value)


def test_config_overrides_take_effect():
    cfg = load_vision_config(overrides={"minimap": {"cell_m": 0.04}})
    assert cfg.minimap.cell_m == 0.04
    assert load_vision_config().minimap.cell_m == 0.05


def test_box_defaults_come_from_the_footprint():
    cfg = load_vision_config(overrides={"junction": {"box_along_m": None, "box_depth_m": None}})
    assert math.isclose(cfg.junction.box_along_m, 0.35) and cfg.junction.box_depth_m == 0.2


def test_perceive_command(capsys, tmp_path):
    from mazebt.cli import main

    png = tmp_path / "p.png"
    assert main(["perceive", "corridor_left", "--pose", "3.6", "0.1", "0.1", "--seed", "2",
                 "--noise", "0.02", "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["junction"]["kind"] == "junction" and "left" in out["junction"]["openings"]
    assert abs(out["misalignment_rad"] + 0.1) < 0.02
    assert png.stat().st_size > 10_000


def test_perceive_command_rejects_a_pose_in_a_wall(capsys):
    from mazebt.cli import main

    assert main(["perceive", "corridor_left", "--pose", "3.6", "0.45", "0"]) == 2
    err = capsys.readouterr().err
    assert "--pose" in err and "touches" in err
    assert main(["perceive", "corridor_left", "--pose", "0", "0", "0", "--noise", "-1"]) == 2
