"""Benchmark suites: validation of suite files, a tiny suite end to end, the aggregate maths, and
``mazebt bench`` errors.

Suite files are written into ``tmp_path``; the one real suite run uses one corridor world, one
seed and one worker (about 2 s).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

from mazebt import bench
from mazebt.bench import COLUMNS, aggregate, load_suite, run_suite
from mazebt.cli import main
from mazebt.errors import UserError

AGG_COLUMNS = ["tree", "runs", "success_rate", "outcomes", "time_ratio_median", "time_ratio_p90",
               "time_ratio_median_all", "collisions", "door_requests", "tick_ms_mean", "tick_ms_p99_max",
               "pose_error_m_max", "odometry_error_m_max"]
OUT_FILES = ("runs.csv", "runs.md", "summary.csv", "summary.md", "comparison.png")


def suite_file(tmp_path: Path, body: str, name: str = "suite.yaml") -> Path:
    p = tmp_path / name
    p.write_text(body)
    return p


TINY = """\
name: tiny
trees: [corridor]
seeds: 1
worlds:
  - corridor_left
"""


def problems(path: Path) -> str:
    with pytest.raises(UserError) as info:
        load_suite(path)
    return "\n".join(str(p) for p in info.value.problems)


# ---- load_suite: what a suite expands into ----------------------------------------------------


def test_a_suite_expands_into_world_tree_seed_runs(tmp_path):
    p = suite_file(tmp_path, """\
name: grid
trees: [corridor, maze]
seeds: [3, 7]
worlds:
  - corridor_left
  - generate: {kind: corridor, count: 2, seed: 10}
""")
    s = load_suite(p)
    assert s.name == "grid" and s.source == str(p)
    assert len(s.runs) == 3 * 2 * 2
    assert [r.index for r in s.runs] == list(range(12))
    labels = sorted({r.world_label for r in s.runs})
    assert labels == ["corridor_left", "gen_corridor_10", "gen_corridor_11"]
    assert {Path(r.tree).stem for r in s.runs} == {"corridor", "maze"}
    assert {r.seed for r in s.runs} == {3, 7}
    gen = [r for r in s.runs if r.world_label == "gen_corridor_11"][0]
    assert gen.world == {"seed": 11, "kind": "corridor"}


def test_seeds_as_a_count_and_the_name_default(tmp_path):
    p = suite_file(tmp_path, "trees: [corridor]\nseeds: 3\nworlds: [corridor_left]\n",
                   name="counted.yaml")
    s = load_suite(p)
    assert s.name == "counted"
    assert [r.seed for r in s.runs] == [0, 1, 2]


def test_vary_draws_are_per_run_in_range_and_reproducible(tmp_path):
    p = suite_file(tmp_path, """\
trees: [corridor]
seeds: 4
sim:
  odometry: {distance_scale_error: 0.02}
vary:
  laser.noise_sigma: [0.01, 0.02]
worlds: [corridor_left, corridor_right_near]
""")
    runs = load_suite(p).runs
    sigmas = [r.sim["laser"]["noise_sigma"] for r in runs]
    assert all(0.01 <= s <= 0.02 for s in sigmas)
    assert len(set(sigmas)) == len(runs)           # one draw per (world, seed)
    assert all(r.sim["odometry"] == {"distance_scale_error": 0.02} for r in runs)
    assert sigmas == [r.sim["laser"]["noise_sigma"] for r in load_suite(p).runs]


def test_world_files_resolve_relative_to_the_suite(tmp_path):
    (tmp_path / "worlds").mkdir()
    src = Path(bench.__file__).parent / "data" / "worlds" / "corridor_left.yaml"
    (tmp_path / "worlds" / "mine.yaml").write_text(src.read_text())
    p = suite_file(tmp_path, "trees: [corridor]\nworlds: [worlds/mine.yaml]\n")
    run = load_suite(p).runs[0]
    assert Path(run.world) == tmp_path / "worlds" / "mine.yaml"
    assert run.world_label == "mine"


def test_the_shipped_corridor_suite_loads():
    s = load_suite(bench.resolve_suite("corridor"))
    assert s.name == "corridor"
    assert len(s.runs) == 6 + 20
    assert all(0.01 <= r.sim["laser"]["noise_sigma"] <= 0.02 for r in s.runs)


# ---- load_suite: validation -------------------------------------------------------------------


def test_an_unknown_world_names_the_file_key_and_a_suggestion(tmp_path):
    p = suite_file(tmp_path, "trees: [corridor]\nworlds:\n  - corridor_lef\n")
    text = problems(p)
    assert "suite.yaml:3" in text and "worlds[0]" in text
    assert "corridor_left" in text


def test_an_unknown_tree_is_an_error(tmp_path):
    p = suite_file(tmp_path, "trees: [corridr]\nworlds: [corridor_left]\n")
    text = problems(p)
    assert "suite.yaml" in text and "trees[0]" in text and "corridor" in text


@pytest.mark.parametrize("seeds,key", [
    ("0", "seeds"), ("-2", "seeds"), ("two", "seeds"), ("[0, x]", "seeds[1]"),
    ("[1, -1]", "seeds[1]"),
])
def test_bad_seeds_are_errors(tmp_path, seeds, key):
    p = suite_file(tmp_path, f"trees: [corridor]\nseeds: {seeds}\nworlds: [corridor_left]\n")
    text = problems(p)
    assert "suite.yaml:2" in text and f"{key}:" in text


@pytest.mark.parametrize("rng,message", [
    ("[0.02, 0.01]", "below the low end"),
    ("[0.02]", "2 items"),
    ("[low, 0.02]", "vary.laser.noise_sigma[0]"),
    ("0.02", "vary.laser.noise_sigma"),
])
def test_bad_vary_ranges_are_errors(tmp_path, rng, message):
    p = suite_file(tmp_path, "trees: [corridor]\nworlds: [corridor_left]\nvary:\n"
                             f"  laser.noise_sigma: {rng}\n")
    text = problems(p)
    assert "suite.yaml" in text and message in text


@pytest.mark.parametrize("sim,key,hint", [
    ("{laser: {noise_sigmaa: 0.1}}", "laser.noise_sigmaa", "noise_sigma"),
    ("{lasers: {noise_sigma: 0.1}}", "lasers", "laser"),
    ("{laser: {noise_sigma: -1}}", "laser.noise_sigma", "at least"),
])
def test_bad_sim_overrides_name_the_suite_and_the_key(tmp_path, sim, key, hint):
    p = suite_file(tmp_path, f"trees: [corridor]\nworlds: [corridor_left]\nsim: {sim}\n")
    text = problems(p)
    assert "suite.yaml" in text and "sim" in text and key in text and hint in text


def test_unknown_and_missing_top_level_keys(tmp_path):
    text = problems(suite_file(tmp_path, "trees: [corridor]\nworlds: [corridor_left]\nbogus: 1\n"))
    assert "suite.yaml:3" in text and "bogus" in text
    text = problems(suite_file(tmp_path, "trees: [corridor]\n"))
    assert "worlds" in text


def test_a_bad_world_entry_and_bad_generator_count(tmp_path):
    text = problems(suite_file(tmp_path, "trees: [corridor]\nworlds:\n  - {kind: corridor}\n"))
    assert "worlds[0]" in text and "generate" in text
    text = problems(suite_file(
        tmp_path, "trees: [corridor]\nworlds:\n  - generate: {kind: corridor, count: 0}\n"))
    assert "worlds[0].generate.count" in text


def test_every_problem_is_reported_at_once(tmp_path):
    text = problems(suite_file(tmp_path, "trees: [corridr]\nseeds: 0\nworlds: [nowhere]\n"))
    assert "trees[0]" in text and "seeds" in text and "worlds[0]" in text


def test_a_vary_key_that_is_no_sim_setting_is_an_error(tmp_path):
    p = suite_file(tmp_path, "trees: [corridor]\nworlds: [corridor_left]\nvary:\n"
                             "  laser.noise_sigmaa: [0.01, 0.02]\n")
    text = problems(p)
    assert "suite.yaml" in text and "laser.noise_sigmaa" in text


def test_a_vary_range_outside_the_settings_limits_is_an_error(tmp_path):
    p = suite_file(tmp_path, "trees: [corridor]\nworlds: [corridor_left]\nvary:\n"
                             "  laser.noise_sigma: [-0.5, -0.1]\n")
    text = problems(p)
    assert "suite.yaml" in text and "laser.noise_sigma" in text


def test_bad_generator_settings_are_an_error_at_load_time(tmp_path):
    p = suite_file(tmp_path, "trees: [corridor]\nworlds:\n"
                             "  - generate: {kind: corridr, count: 2}\n")
    text = problems(p)
    assert "suite.yaml" in text and "corridr" in text


def test_a_suite_without_runs_is_an_error(tmp_path):
    p = suite_file(tmp_path, "trees: [corridor]\nseeds: []\nworlds: [corridor_left]\n")
    assert "seeds" in problems(p)


def test_resolve_suite_errors_name_the_shipped_suites():
    with pytest.raises(UserError) as info:
        bench.resolve_suite("corridr")
    text = str(info.value.problems[0])
    assert "corridr" in text and "corridor" in text


# ---- a tiny suite end to end --------------------------------------------------------------------


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("tiny")
    suite = load_suite(suite_file(root, TINY))
    out = root / "out"
    rows, agg = run_suite(suite, workers=1, out=out, progress=False, keep_runs=True)
    return suite, rows, agg, out


def test_keep_runs_writes_each_runs_files(tiny_run):
    _, rows, _, out = tiny_run
    (folder,) = (out / "runs").iterdir()
    assert folder.name == "000_corridor_left_corridor_s0"
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["outcome"] == rows[0]["outcome"]
    assert (folder / "trajectory.png").read_bytes()[:4] == b"\x89PNG"


def test_tiny_suite_rows_and_aggregate(tiny_run):
    suite, rows, agg, _ = tiny_run
    assert len(rows) == 1
    row = rows[0]
    assert row["run"] == 0 and row["world"] == "corridor_left" and row["tree"] == "corridor"
    assert row["seed"] == 0 and row["outcome"] == "exit" and row["collisions"] == 0
    assert row["time_ratio"] == pytest.approx(row["time_s"] / row["oracle_time_s"], abs=2e-3)
    assert "error" not in row
    assert len(agg) == 1
    a = agg[0]
    assert list(a) == AGG_COLUMNS
    assert a["tree"] == "corridor" and a["runs"] == 1 and a["success_rate"] == 1.0
    assert a["outcomes"] == "exit:1"
    assert a["time_ratio_median"] == a["time_ratio_p90"] == pytest.approx(row["time_ratio"])


def test_read_runs_gives_back_the_rows_written_and_names_a_missing_folder(tiny_run, tmp_path):
    _, rows, _, out = tiny_run
    (got,) = bench.read_runs([out])
    assert got["world"] == rows[0]["world"] and got["outcome"] == rows[0]["outcome"]
    assert float(got["time_s"]) == pytest.approx(rows[0]["time_s"])
    assert len(bench.read_runs([out, out])) == 2
    with pytest.raises(UserError) as info:
        bench.read_runs([out, tmp_path / "nothing"])
    assert "runs.csv not found" in str(info.value)


def test_tiny_suite_writes_its_tables_and_picture(tiny_run):
    suite, rows, agg, out = tiny_run
    for name in OUT_FILES:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    assert (out / "comparison.png").read_bytes()[:4] == b"\x89PNG"
    with open(out / "runs.csv") as f:
        table = list(csv.DictReader(f))
    assert list(table[0]) == COLUMNS
    assert len(table) == 1
    assert table[0]["world"] == "corridor_left" and table[0]["outcome"] == "exit"
    assert float(table[0]["time_ratio"]) == pytest.approx(rows[0]["time_ratio"])
    with open(out / "summary.csv") as f:
        summary = list(csv.DictReader(f))
    assert list(summary[0]) == AGG_COLUMNS
    assert summary[0]["success_rate"] == "1.0" and summary[0]["runs"] == "1"
    runs_md = (out / "runs.md").read_text().splitlines()
    assert runs_md[0] == "# tiny: every run"
    header = [c.strip() for c in runs_md[2].strip("|").split("|")]
    assert header == COLUMNS
    assert len([line for line in runs_md if line.startswith("| 0 |")]) == 1
    summary_md = (out / "summary.md").read_text()
    assert summary_md.startswith("# tiny: per tree")
    assert "| corridor | 1 | 1.0 | exit:1 |" in summary_md


def test_run_one_never_raises():
    spec = bench.RunSpec(0, "/nonexistent/world.yaml", "ghost", "corridor", 0)
    row = bench.run_one(spec)
    assert row["outcome"] == "error" and row["success"] is False
    assert "world.yaml" in row["error"]
    assert row["world"] == "ghost" and row["tree"] == "corridor" and row["run"] == 0


# ---- aggregate on hand-made rows ----------------------------------------------------------------


def row(tree, outcome, ratio=None, collisions=0, doors=0, ms=(1.0, 2.0)):
    return {"tree": tree, "outcome": outcome, "success": outcome == "exit", "time_ratio": ratio,
            "collisions": collisions, "door_requests": doors, "tick_ms_mean": ms[0],
            "tick_ms_p99": ms[1]}


def test_aggregate_success_rate_median_and_p90():
    rows = [row("a", "exit", r) for r in (1.0, 1.2, 1.4, 2.0, 3.0)]
    rows += [row("a", "timeout", collisions=0), row("a", "collision", collisions=2, doors=1)]
    rows += [row("b", "exit", 1.5, ms=(3.0, 9.0)), row("b", "idle", ms=(1.0, 4.0))]
    agg = {a["tree"]: a for a in aggregate(rows)}
    assert list(agg) == ["a", "b"]
    a = agg["a"]
    assert a["runs"] == 7
    assert a["success_rate"] == pytest.approx(5 / 7, abs=1e-4)
    assert a["outcomes"] == "collision:1 exit:5 timeout:1"
    # Ratios of successful runs only: median 1.4; p90 by linear interpolation between the
    # 4th and 5th of five values: 2.0 + 0.6 * (3.0 - 2.0) = 2.6.
    assert a["time_ratio_median"] == pytest.approx(1.4)
    assert a["time_ratio_p90"] == pytest.approx(2.6)
    # Over all seven runs, the two failures counting as inf: the 4th of seven sorted values.
    assert a["time_ratio_median_all"] == pytest.approx(sorted(
        r["time_ratio"] for r in rows[:7] if r["outcome"] == "exit")[3])
    assert a["collisions"] == 2 and a["door_requests"] == 1
    b = agg["b"]
    assert b["success_rate"] == 0.5
    assert b["time_ratio_median"] == b["time_ratio_p90"] == pytest.approx(1.5)
    assert b["tick_ms_mean"] == pytest.approx(2.0)
    assert b["tick_ms_p99_max"] == pytest.approx(9.0)


def test_aggregate_of_failures_only_and_error_rows():
    rows = [row("t", "timeout"), {"tree": "t", "outcome": "error", "success": False,
                                  "error": "boom"}]
    (a,) = aggregate(rows)
    assert a["success_rate"] == 0.0 and a["runs"] == 2
    assert a["time_ratio_median"] is None and a["time_ratio_p90"] is None
    assert a["time_ratio_median_all"] == math.inf
    assert a["outcomes"] == "error:1 timeout:1"
    assert a["collisions"] == 0
    assert a["tick_ms_mean"] == pytest.approx(1.0)


def test_aggregate_median_of_an_even_count():
    rows = [row("t", "exit", r) for r in (1.0, 2.0, 4.0, 8.0)]
    (a,) = aggregate(rows)
    assert a["time_ratio_median"] == pytest.approx(3.0)
    assert a["time_ratio_p90"] == pytest.approx(4.0 + 0.7 * 4.0)
    assert not math.isnan(a["tick_ms_p99_max"])


# ---- mazebt bench -------------------------------------------------------------------------------


def test_mazebt_bench_with_a_missing_suite_exits_2(tmp_path, capsys):
    code = main(["bench", str(tmp_path / "no_such_suite.yaml"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert "no_such_suite.yaml" in err and "Traceback" not in err
    assert err.startswith("mazebt: ")


def test_mazebt_bench_with_a_bad_suite_exits_2(tmp_path, capsys):
    p = suite_file(tmp_path, "trees: [corridor]\nseeds: 0\nworlds: [corridor_left]\n")
    code = main(["bench", str(p), "--quiet", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "seeds" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_mazebt_bench_refuses_zero_workers(tmp_path, capsys):
    code = main(["bench", "corridor", "--workers", "0", "--quiet"])
    assert code == 2 and "--workers" in capsys.readouterr().err


def test_mazebt_bench_runs_a_tiny_suite(tmp_path, capsys):
    p = suite_file(tmp_path, TINY)
    out = tmp_path / "out"
    code = main(["bench", str(p), "--workers", "1", "--quiet", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 0
    assert "| tree | runs | success_rate |" in captured.out
    assert "| corridor | 1 | 1.0 | exit:1 |" in captured.out
    for name in OUT_FILES:
        assert (out / name).is_file(), name


def test_a_folder_named_like_a_shipped_suite_does_not_shadow_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "corridor").mkdir()
    assert bench.resolve_suite("corridor") == bench.SUITES_DIR / "corridor.yaml"


IN_EXIT_WORLD = """\
name: in_exit
robot: {start: [0.5, 0.5, 0.0]}
walls: [[[5, 5], [6, 5]]]
exit: [[0, 0], [1, 0], [1, 1], [0, 1]]
"""


def test_two_trees_with_the_same_file_name_are_not_merged(tmp_path):
    (tmp_path / "variant").mkdir()
    shipped = Path(bench.__file__).parent / "data" / "trees" / "corridor.yaml"
    (tmp_path / "variant" / "corridor.yaml").write_text(shipped.read_text())
    (tmp_path / "in_exit.yaml").write_text(IN_EXIT_WORLD)   # ends after one tick
    p = suite_file(tmp_path, "trees: [corridor, variant/corridor.yaml]\nworlds: [in_exit.yaml]\n")
    try:
        suite = load_suite(p)
    except UserError as exc:   # refusing the clash is a fix too
        assert "corridor" in str(exc)
        return
    rows = [bench.run_one(spec) for spec in suite.runs]
    assert len({r["tree"] for r in rows}) == 2
    assert len(aggregate(rows)) == 2
