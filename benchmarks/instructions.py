"""Instructions a control tick executes, counted by valgrind: a speed figure machine load cannot
move, for comparing two versions of the code side by side.

Timings on a shared machine move by 1.5 x between passes a minute apart; the count of executed
instructions of the same deterministic run does not move at all. It is not time (cache misses
and branch mispredictions are not counted), but for two versions of the same Python and numpy
code it tracks time closely (in the 2015 maze about 6.4 G instructions per CPU second).

For each checkout, the run is made once and twice in one process under ``valgrind
--tool=callgrind``; the difference is one run's loop (imports, world, oracle and tree set-up
cancel out), divided by its ticks::

    python benchmarks/instructions.py --src /path/a/src /path/b/src [--world maze_2015] [--tree T]

needs valgrind (``apt-get install valgrind``) and takes about 25 minutes per checkout for the
2015 maze (valgrind runs code some 50 x slower); the checkouts run one after another.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

RUNS = """
import sys
from mazebt import harness
tree = sys.argv[3] or None
for _ in range(int(sys.argv[2])):
    s = harness.run(sys.argv[1], tree, 0, None, pictures=False, snapshots=False).summary
print("ticks", s["ticks"])
"""


def count(src: str, world: str, tree: str, runs: int, tmp: Path) -> tuple[int, int]:
    """Instructions of the whole process and the run's ticks, for ``runs`` runs."""
    script = tmp / "runs.py"
    script.write_text(RUNS)
    out = tmp / f"callgrind.{runs}.out"
    env = dict(os.environ, PYTHONPATH=src)
    proc = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                           sys.executable, str(script), world, str(runs), tree],
                          env=env, capture_output=True, text=True)
    refs = re.search(r"I\s+refs:\s+([\d,]+)", proc.stderr)
    ticks = re.search(r"ticks (\d+)", proc.stdout)
    if proc.returncode != 0 or refs is None or ticks is None:
        raise SystemExit(f"valgrind run failed for {src}:\n{proc.stderr[-2000:]}")
    return int(refs.group(1).replace(",", "")), int(ticks.group(1))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", nargs="+", required=True,
                    help="the src/ folder of each checkout to measure")
    ap.add_argument("--world", default="maze_2015")
    ap.add_argument("--tree", default="", help="tree name or file (default: the default tree)")
    args = ap.parse_args()
    if shutil.which("valgrind") is None:
        print("valgrind not found: apt-get install valgrind", file=sys.stderr)
        return 2
    rows = []
    for src in args.src:
        if not (Path(src) / "mazebt").is_dir():
            print(f"{src}: no mazebt package here (give a checkout's src/ folder)",
                  file=sys.stderr)
            return 2
        with tempfile.TemporaryDirectory() as d:
            one, ticks = count(src, args.world, args.tree, 1, Path(d))
            two, _ = count(src, args.world, args.tree, 2, Path(d))
        loop = two - one
        rows.append((src, ticks, loop))
        print(f"{src}: {loop / 1e9:.3f} G instructions a run of {ticks} ticks, "
              f"{loop / ticks / 1e6:.2f} M a tick", flush=True)
    base = rows[0][2] / rows[0][1]
    for src, ticks, loop in rows[1:]:
        print(f"{src} / {rows[0][0]}: {loop / ticks / base:.3f} of the instructions a tick")
    return 0


if __name__ == "__main__":
    sys.exit(main())
