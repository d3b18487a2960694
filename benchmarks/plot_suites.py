"""Compare suite results side by side: each variant's time ratios to the oracle, sorted.

Each variant is one or more `mazebt bench` output folders (their `runs.csv`), for example the same
suite at two seeds. The picture draws, per variant, the fraction of generated worlds that exited
within a given time ratio (a curve that ends below 1 has failures), with the issue's targets
(median 1.5, p90 2.5) marked; the table printed gives exits, collisions, median and p90.

    python benchmarks/plot_suites.py -o cmp.png "before=out/a_s0,out/a_s1" "after=out/b_s0,out/b_s1"
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from mazebt.bench import read_runs
from mazebt.errors import UserError


def _load(folders: list[str]) -> list[dict]:
    try:
        return read_runs(folders)
    except UserError as exc:
        sys.exit(f"plot_suites: {exc}")


def _figures(rows: list[dict]) -> dict:
    gen = [r for r in rows if r["world"].startswith("gen_")] or rows
    ratios = np.sort([float(r["time_ratio"]) for r in gen if r["outcome"] == "exit"])
    return {"runs": len(gen), "exits": len(ratios),
            "collisions": sum(int(r["collisions"]) for r in rows),
            "median": float(np.median(ratios)) if len(ratios) else float("nan"),
            "p90": float(np.percentile(ratios, 90)) if len(ratios) else float("nan"),
            "ratios": ratios,
            "failed": sorted(f"{r['world']} s{r['seed']}" for r in gen if r["outcome"] != "exit")}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("variants", nargs="+", help="LABEL=FOLDER[,FOLDER...]")
    ap.add_argument("-o", "--out", help="write the picture here (PNG)")
    ap.add_argument("--title", default="generated mazes: time to the exit over the oracle's")
    args = ap.parse_args(argv)
    figs = {}
    for spec in args.variants:
        label, sep, folders = spec.partition("=")
        if not sep or not folders:
            ap.error(f"'{spec}': expected LABEL=FOLDER[,FOLDER...]")
        figs[label] = _figures(_load(folders.split(",")))
    print("| variant | exits (generated) | collisions | median | p90 | failed |")
    print("| --- | --- | --- | --- | --- | --- |")
    for label, f in figs.items():
        print(f"| {label} | {f['exits']} / {f['runs']} | {f['collisions']} | {f['median']:.2f} | "
              f"{f['p90']:.2f} | {', '.join(f['failed']) or '-'} |")
    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7.5, 4.2))
        for label, f in figs.items():
            y = np.arange(1, len(f["ratios"]) + 1) / f["runs"]
            ax.step(f["ratios"], y, where="post",
                    label=f"{label}: {f['exits']}/{f['runs']} exits, median {f['median']:.2f}")
        for x, name in ((1.5, "median target"), (2.5, "p90 target")):
            ax.axvline(x, color="grey", ls="--", lw=0.8)
            ax.text(x, 0.55, f" {name}", color="grey", fontsize=8, rotation=90, va="bottom")
        ax.axhline(0.98, color="grey", ls=":", lw=0.8)
        ax.text(1.02, 0.985, "98 % exits", color="grey",
                fontsize=8)
        ax.set_xlabel("time ratio to the oracle")
        ax.set_ylabel("share of runs exited within it")
        ax.set_ylim(0, 1.02)
        ax.set_xlim(1.0, max(float(f["ratios"].max()) for f in figs.values() if len(f["ratios"])))
        ax.set_title(args.title, fontsize=10)
        ax.legend(fontsize=8, loc="lower right")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(args.out, dpi=110)
        print(f"plot_suites: picture in {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
