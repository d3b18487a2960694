"""Benchmark suites: many runs of trees in worlds, in parallel processes, tabulated.

A suite is a YAML file::

    name: corridor
    trees: [corridor]                 # shipped tree names or paths (relative to the suite)
    seeds: 3                          # seeds 0..2 per world, or a list [0, 5, 9]
    sim:                              # simulator overrides for every run (see sim.yaml)
      odometry: {distance_scale_error: 0.02, heading_drift_rad_per_m: 0.002}
    vary:                             # per-run uniform draws [low, high] (seeded by the run)
      laser.noise_sigma: [0.01, 0.02]
    worlds:
      - corridor_left                 # shipped world name or a path
      - generate: {kind: corridor, count: 20, seed: 100}   # generator settings (+ options)

Every (world, tree, seed) is one run; the table has one row per run, the aggregate one row per
tree: success rate, outcome counts, median and p90 time ratio to the oracle, collisions, door
requests and compute per tick.
"""

from __future__ import annotations

import dataclasses

import csv
import json
import math
import multiprocessing as mp
import os
import random
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mazebt import yamlsource
from mazebt.errors import UserError
from mazebt.shipped import DATA, resolve
from mazebt.simulator.generator import resolve_options
from mazebt.validate import Checker

SUITES_DIR = DATA / "suites"


@dataclass(frozen=True)
class RunSpec:
    index: int
    world: Any            # a world file path (str) or generator settings (dict)
    world_label: str
    tree: str
    seed: int
    sim: dict = field(default_factory=dict)
    tree_label: str = ""  # how the tables name the tree (its file name, unless two share it)
    keep: str | None = None  # folder for this run's files (pictures, logs), or None: tables only


@dataclass
class Suite:
    name: str
    runs: list[RunSpec]
    source: str


def resolve_suite(name_or_path: str) -> Path:
    """A suite file's path from a path or a shipped suite's name (``sim/suites/NAME.yaml``)."""
    return resolve(name_or_path, SUITES_DIR, "suite")


def load_suite(path: str | Path) -> Suite:
    """Read and validate a suite file and expand it into its runs."""
    from mazebt.harness import resolve_tree
    from mazebt.simulator import resolve_world
    from mazebt.simulator.config import load_sim_config

    path = Path(path)
    data, source = yamlsource.load(path)
    c = Checker(source)
    top = c.mapping((), data, ["worlds", "trees"], ["name", "seeds", "sim", "vary", "description"])
    c.raise_if_any()
    base = path.parent

    def rel(p: str) -> str:
        q = base / p
        return str(q) if (p.endswith((".yaml", ".yml")) and q.exists()) else p

    trees = []
    for i, t in enumerate(c.sequence(("trees",), top["trees"]) or []):
        name = c.string(("trees", i), t)
        if name is not None:
            try:
                trees.append(str(resolve_tree(rel(name))))
            except UserError as exc:
                c.fail(("trees", i), str(exc.problems[0]))
    seeds_raw = top.get("seeds", 1)
    if isinstance(seeds_raw, list):
        seeds = [c.integer(("seeds", i), s, minimum=0) for i, s in enumerate(seeds_raw)]
        if not seeds_raw:
            c.fail(("seeds",), "an empty list gives no runs; give seeds or a count such as 3")
    else:
        n = c.integer(("seeds",), seeds_raw, minimum=1)
        seeds = list(range(n or 1))
    sim = top.get("sim", {}) or {}
    if not isinstance(sim, dict):
        c.fail(("sim",), "expected a mapping of simulator overrides")
        sim = {}
    vary = c.mapping(("vary",), top.get("vary", {}) or {}, allow_extra=True) or {}
    ranges = {}
    for key, rng in vary.items():
        seq = c.sequence(("vary", key), rng, 2)
        if seq and None not in (lo := c.number(("vary", key, 0), seq[0]),
                                hi := c.number(("vary", key, 1), seq[1])):
            if hi < lo:
                c.fail(("vary", key), "the high end is below the low end")
            ranges[str(key)] = (lo, hi)
    worlds: list[tuple[Any, str]] = []
    for i, w in enumerate(c.sequence(("worlds",), top["worlds"]) or []):
        if isinstance(w, str):
            try:
                worlds.append((str(resolve_world(rel(w))), Path(w).stem))
            except UserError as exc:
                c.fail(("worlds", i), str(exc.problems[0]))
        elif isinstance(w, dict) and "generate" in w:
            g = c.mapping(("worlds", i, "generate"), w["generate"], optional=["count", "seed"],
                          allow_extra=True)
            if g is None:
                continue
            count = c.integer(("worlds", i, "generate", "count"), g.get("count", 1), minimum=1)
            start = c.integer(("worlds", i, "generate", "seed"), g.get("seed", 0), minimum=0)
            opts = {k: v for k, v in g.items() if k not in ("count", "seed")}
            try:
                resolve_options(**opts)
            except UserError as exc:
                for p in exc.problems:
                    key = getattr(p, "path", "")
                    c.fail(("worlds", i, "generate") + ((key,) if key else ()),
                           f"generator: {getattr(p, 'message', p)}")
                continue
            except TypeError as exc:
                c.fail(("worlds", i, "generate"), f"generator: {exc}")
                continue
            for k in range(count or 0):
                s = (start or 0) + k
                worlds.append(({"seed": s, **opts}, f"gen_{opts.get('kind', 'maze')}_{s}"))
        else:
            c.fail(("worlds", i), "expected a world name or path, or {generate: {...}}")
    if not top["worlds"] and isinstance(top["worlds"], list):
        c.fail(("worlds",), "no worlds: the suite would run nothing")
    c.raise_if_any()
    # Validate the overrides, and both ends of every varied setting, with the suite's name.
    for label, ends in [("sim", [{}])] + [(f"vary.{k}", [{k: lo}, {k: hi}])
                                         for k, (lo, hi) in ranges.items()]:
        for end in ends:
            trial = _with_dotted(sim, end)
            try:
                load_sim_config(overrides=trial)
            except UserError as exc:
                key = ("sim",) if label == "sim" else ("vary", label[5:])
                for p in exc.problems:
                    c.fail(key, f"not a valid simulator setting: {getattr(p, 'message', p)}"
                           + (f" ({p.path})" if getattr(p, "path", "") else ""))
                break
    c.raise_if_any()
    stems = [Path(t).stem for t in trees]
    labels = {t: (Path(t).stem if stems.count(Path(t).stem) == 1 else _relative(t, base))
              for t in trees}
    runs = []
    for world, label in worlds:
        for tree in trees:
            for seed in seeds:
                draw = random.Random(f"{label}:{seed}")
                values = {k: lo + (hi - lo) * draw.random() for k, (lo, hi) in ranges.items()}
                runs.append(RunSpec(len(runs), world, label, tree, seed,
                                    _with_dotted(sim, values), labels[tree]))
    return Suite(str(top.get("name", path.stem)), runs, str(path))


def _relative(tree: str, base: Path) -> str:
    """A tree's path relative to the suite's folder when it lies below it, else as given."""
    try:
        return str(Path(tree).resolve().relative_to(base.resolve()))
    except ValueError:
        return str(tree)


def _with_dotted(base: dict, values: dict[str, float]) -> dict:
    """A deep copy of ``base`` with ``{"laser.noise_sigma": 0.02}``-style settings applied."""
    out = json.loads(json.dumps(base))
    for key, value in values.items():
        node = out
        *parents, leaf = str(key).split(".")
        for part in parents:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise UserError(f"vary: '{key}' does not name a setting")
        node[leaf] = value
    return out


def run_one(spec: RunSpec) -> dict:
    """One run in a worker process; never raises (a failure is an ``error`` row)."""
    from mazebt.harness import run
    from mazebt.simulator.config import load_sim_config
    from mazebt.simulator.generator import generate_world

    t0 = time.perf_counter()
    try:
        world = spec.world if isinstance(spec.world, str) else generate_world(**spec.world)
        result = run(world, spec.tree, spec.seed, spec.keep,
                     sim_config=load_sim_config(overrides=spec.sim),
                     pictures=spec.keep is not None, snapshots=False)
        row = dict(result.summary)
    except Exception as exc:  # keep the suite going; the row says what went wrong
        row = {"outcome": "error", "success": False, "error": f"{type(exc).__name__}: {exc}"}
    row.update(run=spec.index, world=spec.world_label, tree=spec.tree_label or Path(spec.tree).stem,
               seed=spec.seed,
               wall_s=round(time.perf_counter() - t0, 2))
    return row


def run_folder(spec: RunSpec) -> str:
    """The folder name of one run's files: index, world, tree and seed."""
    tree = spec.tree_label or Path(spec.tree).stem
    return f"{spec.index:03d}_{spec.world_label}_{tree}_s{spec.seed}"


COLUMNS = ["run", "world", "tree", "seed", "outcome", "time_s", "oracle_time_s", "time_ratio",
           "distance_m", "collisions", "min_clearance_m", "door_requests", "ticks", "tick_ms_mean",
           "tick_ms_p99", "pose_error_m_max", "heading_error_deg_max", "odometry_error_m_max",
           "wall_s", "error"]


def run_suite(suite: Suite, workers: int | None = None, out: str | Path | None = None,
              progress: bool = True, keep_runs: bool = False) -> tuple[list[dict], list[dict]]:
    """Run every run of a suite in ``workers`` processes; write tables and a picture to ``out``.

    With ``keep_runs`` each run also writes its own files (summary, trajectory picture, tick log,
    junction graph) to ``out/runs/NNN_world_tree_sSEED/``.

    Returns:
        ``(rows, aggregate)``: one dict per run and one per tree.
    """
    workers = workers or max(1, (os.cpu_count() or 2))
    if keep_runs and out is not None:
        suite = dataclasses.replace(suite, runs=[
            dataclasses.replace(r, keep=str(Path(out) / "runs" / run_folder(r)))
            for r in suite.runs])
    rows: list[dict] = []
    start = time.perf_counter()
    total = len(suite.runs)
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else mp.get_context()
    with ctx.Pool(workers) as pool:
        for row in pool.imap_unordered(run_one, suite.runs):
            rows.append(row)
            if progress:
                _progress(len(rows), total, start, row)
    if progress:
        print(file=sys.stderr)
    rows.sort(key=lambda r: r["run"])
    agg = aggregate(rows)
    if out is not None:
        write_tables(suite, rows, agg, Path(out))
    return rows, agg


def _progress(done: int, total: int, start: float, row: dict) -> None:
    width = 30
    filled = int(width * done / total)
    elapsed = time.perf_counter() - start
    eta = elapsed / done * (total - done)
    ok = "ok " if row.get("success") else row.get("outcome", "?")[:4]
    line = (f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total}  "
            f"{elapsed:5.0f} s, {eta:4.0f} s left  last: {row['world']} {row['tree']} "
            f"s{row['seed']} {ok:<5}")
    print(line, end="", file=sys.stderr, flush=True)


def _pct(values: list[float], q: float) -> float | None:
    return round(float(np.percentile(values, q)), 3) if values else None


def _median_all(rows: list[dict]) -> float | None:
    """Median time ratio over every run, a failed run counting as slower than any exit (inf):
    trees that fail differently compare on the same worlds, not each on its own easy ones."""
    if not rows:
        return None
    v = sorted(r["time_ratio"] if r.get("success") and r.get("time_ratio") is not None
               else math.inf for r in rows)
    n = len(v)
    m = v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])
    return round(m, 3) if math.isfinite(m) else math.inf


def _max(rows: list[dict], key: str) -> float | None:
    values = [r[key] for r in rows if r.get(key) is not None]
    return round(float(max(values)), 4) if values else None


def aggregate(rows: list[dict]) -> list[dict]:
    out = []
    for tree in sorted({r["tree"] for r in rows}):
        rs = [r for r in rows if r["tree"] == tree]
        ratios = [r["time_ratio"] for r in rs if r.get("time_ratio") is not None]
        outcomes: dict[str, int] = {}
        for r in rs:
            outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
        ticks = [r["tick_ms_mean"] for r in rs if r.get("tick_ms_mean") is not None]
        p99 = [r["tick_ms_p99"] for r in rs if r.get("tick_ms_p99") is not None]
        out.append({
            "tree": tree,
            "runs": len(rs),
            "success_rate": round(sum(bool(r.get("success")) for r in rs) / len(rs), 4),
            "outcomes": " ".join(f"{k}:{v}" for k, v in sorted(outcomes.items())),
            "time_ratio_median": _pct(ratios, 50),
            "time_ratio_p90": _pct(ratios, 90),
            "time_ratio_median_all": _median_all(rs),
            "collisions": sum(int(r.get("collisions") or 0) for r in rs),
            "door_requests": sum(int(r.get("door_requests") or 0) for r in rs),
            "tick_ms_mean": round(float(np.mean(ticks)), 3) if ticks else None,
            "tick_ms_p99_max": round(float(np.max(p99)), 3) if p99 else None,
            "pose_error_m_max": _max(rs, "pose_error_m_max"),
            "odometry_error_m_max": _max(rs, "odometry_error_m_max"),
        })
    return out


def _markdown(rows: list[dict], columns: list[str]) -> str:
    head = "| " + " | ".join(columns) + " |\n|" + "---|" * len(columns) + "\n"
    body = "".join("| " + " | ".join("" if r.get(c) is None else str(r.get(c)) for c in columns)
                   + " |\n" for r in rows)
    return head + body


def read_runs(folders) -> list[dict]:
    """The rows of the ``runs.csv`` that :func:`write_tables` wrote in each of ``folders`` (bench
    ``--out`` folders), in order, as strings keyed by column.

    Raises:
        UserError: a folder without ``runs.csv``.
    """
    rows: list[dict] = []
    for folder in folders:
        path = Path(folder) / "runs.csv"
        if not path.is_file():
            raise UserError(f"{path} not found: give the --out folder of a `mazebt bench` run")
        with path.open(newline="") as f:
            rows += list(csv.DictReader(f))
    return rows


def write_tables(suite: Suite, rows: list[dict], agg: list[dict], out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    agg_cols = list(agg[0]) if agg else ["tree"]
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=agg_cols)
        w.writeheader()
        w.writerows(agg)
    (out / "runs.md").write_text(f"# {suite.name}: every run\n\n" + _markdown(rows, COLUMNS))
    (out / "summary.md").write_text(f"# {suite.name}: per tree\n\n" + _markdown(agg, agg_cols))
    _picture(suite, rows, agg, out / "comparison.png")


def _picture(suite: Suite, rows: list[dict], agg: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trees = [a["tree"] for a in agg]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    try:
        data = [[r["time_ratio"] for r in rows if r["tree"] == t and r.get("time_ratio")]
                or [math.nan] for t in trees]
        ax1.boxplot(data, showfliers=True)
        ax1.set_xticks(range(1, len(trees) + 1), trees)
        ax1.axhline(1.0, color="grey", lw=0.8, ls=":")
        ax1.set_ylabel("time / oracle time (successful runs)")
        ax1.set_title("time ratio")
        ax2.bar(trees, [a["success_rate"] * 100 for a in agg], color="tab:green")
        ax2.set_ylim(0, 105)
        ax2.set_ylabel("exit [%]")
        ax2.set_title("success rate")
        fig.suptitle(f"{suite.name}: {len(rows)} runs")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)
