"""Graph-level comparison of the maze solvers on random grid mazes (no simulator, no motion).

A walker stands in for the robot: at each node it "perceives" the node's true openings
(robot-relative, as perception reports them), "sees" down straight corridors up to the laser's
range (dead ends, door candidates and the exit marked without driving in), feeds all of it to a
:class:`~mazebt.world_model.junction_graph.JunctionGraph` through ``observe`` / ``mark`` /
``traverse``, and asks a solver which way to go. The figure of merit is the walked length
(corridor lengths plus door waits, as driving-distance equivalents) over the oracle's, the
shortest start-to-exit path in the true maze.

Maze model: an n x n grid of 1 m cells; a random spanning tree (Kruskal on random weights) plus
a fraction of the remaining walls removed (loops); the exit one cell outside a boundary cell;
the start a corner or a random cell (``--layout``). Junction nodes are the cells that are not
straight corridor pieces. With ``--door`` a door closes a corridor that the exit cannot be
reached without (a bridge on the shortest path), one cell from its start-side end, so it looks
like a short dead end (a door candidate); real dead ends up to DOOR_DEPTH deep look the same. A
door request costs DOOR_WAIT metres whether or not the door opens; the real door opens.

Run:  /tmp/v/bin/python benchmarks/bench_solvers_graph.py [--sizes 8 16] [--mazes 100]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from dataclasses import dataclass, field

import networkx as nx
import numpy as np

from mazebt.solving import Action, get_solver, solver_options
from mazebt.vision.perception import Junction, JunctionKind
from mazebt.world_model.junction_graph import (
    Direction, JunctionGraph, OpeningState, to_relative,
)

CELL = 1.0          # cell size [m]
RANGE = 10.0        # laser range [m]
DOOR_DEPTH = 1.5    # dead ends up to this deep may be doors [m]
DOOR_WAIT = 2.5     # a door request's stop and bounded wait, as driving distance [m]

_STEP = {Direction.E: (1, 0), Direction.N: (0, 1), Direction.W: (-1, 0), Direction.S: (0, -1)}


@dataclass
class Maze:
    """The truth the walker consults (the solvers never see it).

    Args:
        pos: node -> (x, y).
        ports: node -> {direction: (other node, port at other, length)}.
        start, start_heading, exit: where the walk begins and ends.
        door: (door node, direction it closes) or None.
    """

    pos: dict
    ports: dict
    start: object
    start_heading: Direction
    exit: object
    door: tuple | None = None
    cells: int = 0


def _direction(a, b) -> Direction:
    dx, dy = b[0] - a[0], b[1] - a[1]
    return {v: k for k, v in _STEP.items()}[(int(np.sign(dx)), int(np.sign(dy)))]


def make_maze(n: int, loops: float, seed: int, door: bool = False,
              layout: str = "corner") -> Maze:
    """A random n x n grid maze with loops, contracted to its junction graph.

    Args:
        n: cells per side.
        loops: fraction of the walls left by the spanning tree that are removed.
        seed: random seed.
        door: put a door on the way to the exit when a corridor allows it.
        layout: ``corner``: start in the south-west corner cell, the exit on the north or east
            side in its far half; ``random``: start anywhere, exit anywhere on the boundary.

    Returns:
        The maze.
    """
    rng = np.random.default_rng(seed)
    grid = nx.grid_2d_graph(n, n)
    for u, v in grid.edges:  # Kruskal on random weights: a random spanning tree, fast
        grid.edges[u, v]["w"] = float(rng.random())
    tree = nx.minimum_spanning_tree(grid, weight="w")
    extra = [e for e in grid.edges if not tree.has_edge(*e)]
    for i in rng.permutation(len(extra))[: int(round(loops * len(extra)))]:
        tree.add_edge(*extra[i])
    cells = nx.Graph(tree)
    # the exit: one cell outside a random boundary cell
    if layout == "corner":
        side, k = int(rng.integers(2)), int(rng.integers(n // 2, n))
    else:
        side, k = int(rng.integers(4)), int(rng.integers(n))
    inside, outside = [((k, n - 1), (k, n)), ((n - 1, k), (n, k)),
                       ((k, 0), (k, -1)), ((0, k), (-1, k))][side]
    cells.add_edge(inside, outside)
    start = (0, 0) if layout == "corner" else tuple(int(v) for v in rng.integers(n, size=2))

    def is_node(c) -> bool:
        nb = list(cells.neighbors(c))
        if c in (start, outside) or len(nb) != 2:
            return True
        return _direction(c, nb[0]) != _direction(nb[1], c)  # a corner

    nodes = [c for c in cells if is_node(c)]
    ports: dict = {c: {} for c in nodes}
    for c in nodes:
        for nb in cells.neighbors(c):
            d = _direction(c, nb)
            prev, cur, length = c, nb, CELL
            while not is_node(cur):
                nxt = next(x for x in cells.neighbors(cur) if x != prev)
                prev, cur, length = cur, nxt, length + CELL
            ports[c][d] = (cur, _direction(cur, prev), length)
    heading = Direction(list(ports[start])[int(rng.integers(len(ports[start])))])
    maze = Maze({c: (c[0] * CELL, c[1] * CELL) for c in nodes}, ports, start, heading, outside,
                cells=n * n)
    if door:
        _add_door(maze)
    return maze


def _add_door(maze: Maze) -> None:
    """Close a bridge corridor of the shortest path, one cell from its start-side end."""
    g = _true_graph(maze)
    path = nx.shortest_path(g, maze.start, maze.exit, weight="length")
    bridges = {frozenset(e) for e in nx.bridges(nx.Graph(g))}
    for a, b in zip(path, path[1:]):
        for d, (other, port, length) in list(maze.ports[a].items()):
            if other == b and length >= 2 * CELL and frozenset((a, b)) in bridges \
                    and b != maze.exit:
                ux, uy = _STEP[d]
                door = ("door", a, d)
                maze.pos[door] = (maze.pos[a][0] + ux * CELL, maze.pos[a][1] + uy * CELL)
                maze.ports[a][d] = (door, d.opposite, CELL)
                maze.ports[door] = {d.opposite: (a, d, CELL), d: (b, port, length - CELL)}
                maze.ports[b][port] = (door, d, length - CELL)
                maze.door = (door, d)
                return


def _true_graph(maze: Maze) -> nx.MultiGraph:
    g = nx.MultiGraph()
    for a, ps in maze.ports.items():
        for d, (b, _, length) in ps.items():
            if repr(a) <= repr(b):
                g.add_edge(a, b, length=length)
    return g


def oracle(maze: Maze) -> float:
    """Shortest start-to-exit length in the true maze (plus the door wait if it is on it)."""
    g = _true_graph(maze)
    if maze.door is not None:
        for u, v, k, data in g.edges(keys=True, data=True):
            if maze.door[0] in (u, v):
                data["length"] += DOOR_WAIT / 2  # both halves of the door corridor: one wait
    return nx.shortest_path_length(g, maze.start, maze.exit, weight="length")


@dataclass
class Walk:
    exited: bool
    walked_m: float
    steps: int
    turns: int
    door_requests: int
    reason: str
    graph: JunctionGraph = field(repr=False, default=None)


def walk(maze: Maze, solver: str, options=None, max_steps: int | None = None) -> Walk:
    """Walk the maze with a solver until the exit, "no way out", or the step limit.

    Args:
        maze: the truth.
        solver: solver name.
        options: its options (the defaults when None).
        max_steps: decision limit; 20 per node when None.

    Returns:
        What happened.
    """
    mod = get_solver(solver)
    options = options or solver_options(solver)
    max_steps = max_steps or 20 * len(maze.ports)
    door_open = False
    g = JunctionGraph()

    def open_ports(v) -> dict:
        ps = maze.ports[v]
        if maze.door is not None and not door_open and v == maze.door[0]:
            ps = {d: p for d, p in ps.items() if d != maze.door[1]}
        return ps

    def look(v, d) -> OpeningState | None:
        """What the laser sees down direction d from v: EXIT, DEAD_END, DOOR or nothing."""
        dist, cur, straight = 0.0, v, True
        while True:
            ps = open_ports(cur)
            if d not in ps:
                return None
            nxt, _, length = ps[d]
            dist += length
            if dist > RANGE:
                return None
            if nxt == maze.exit:
                return OpeningState.EXIT
            nps = open_ports(nxt)
            if len(nps) == 1:
                # a dead end ends the opening only if no side way branched off on the way
                if not straight:
                    return None
                return OpeningState.DOOR if dist <= DOOR_DEPTH else OpeningState.DEAD_END
            if d not in nps:
                return None
            straight = straight and set(nps) == {d, d.opposite}
            cur = nxt

    v, heading = maze.start, maze.start_heading
    walked, turns, requests = 0.0, 0, 0
    prev = None  # (node id, direction, length) of the drive that brought the robot here
    for step in range(max_steps):
        ps = open_ports(v)
        x, y = maze.pos[v]
        if v == maze.exit:
            kind = JunctionKind.EXIT
        elif len(ps) == 1:
            kind = JunctionKind.DEAD_END
        elif set(ps) == {heading, heading.opposite}:
            kind = JunctionKind.CORRIDOR
        else:
            kind = JunctionKind.JUNCTION
        rel = frozenset(o for d in ps if (o := to_relative(d, heading)) is not None)
        door_candidate = kind is JunctionKind.DEAD_END and (
            maze.door is not None and v == maze.door[0]
            or next(iter(ps.values()))[2] <= DOOR_DEPTH)
        seen = g.observe((x, y, heading.angle), Junction(kind, rel, 0.0),
                         door_candidate=door_candidate, back_open=heading.opposite in ps)
        g.confident_fix()  # the walker's odometry is exact: this benchmark is about decisions
        node = seen.node
        if prev is not None:
            g.traverse(prev[0], prev[1], node, prev[2], arrival=heading)
        for d, rec in g.openings(node).items():
            if rec.state is OpeningState.UNEXPLORED and rec.edge is None:
                s = look(v, d)
                if s is not None:
                    g.mark(node, d, s)
        if v == maze.exit:
            return Walk(True, walked, step, turns, requests, "exit", g)
        for _attempt in range(5):
            dec = mod.decide(g, node, heading, options)
            if dec.action in (Action.NO_WAY_OUT, Action.AT_EXIT):
                return Walk(False, walked, step, turns, requests, dec.reason, g)
            if dec.direction in ps:
                break
            # the chosen way is a wall here: a door candidate right in front; request it
            requests += 1
            walked += DOOR_WAIT
            if maze.door is not None and v == maze.door[0] and dec.direction == maze.door[1]:
                door_open = True
                ps = open_ports(v)
                g.mark(node, dec.direction, OpeningState.UNEXPLORED)
            else:
                g.mark(node, dec.direction, OpeningState.DEAD_END)
        else:
            return Walk(False, walked, step, turns, requests, "keeps choosing a wall", g)
        if dec.direction != heading:
            turns += 1
        nxt, port, length = ps[dec.direction]
        walked += length
        prev = (node, dec.direction, length)
        v, heading = nxt, port.opposite
    return Walk(False, walked, max_steps, turns, requests, "step limit", g)


SOLVERS = ("explorer", "tremaux", "right_hand")


def run(sizes, mazes: int, loops: float, door: bool, layout: str = "corner",
        seed0: int = 0) -> dict:
    """Walk every solver through the same mazes; return ratios and counts per (size, solver)."""
    out = {}
    for n in sizes:
        for s in SOLVERS:
            out[(n, s)] = {"ratios": [], "fails": 0, "requests": 0, "turns": 0}
        for i in range(mazes):
            maze = make_maze(n, loops, seed0 + 1000 * n + i, door, layout)
            best = oracle(maze)
            for s in SOLVERS:
                w = walk(maze, s)
                r = out[(n, s)]
                r["requests"] += w.door_requests
                r["turns"] += w.turns
                if w.exited:
                    r["ratios"].append(w.walked_m / best)
                else:
                    r["fails"] += 1
    return out


def _table(results: dict, mazes: int) -> str:
    rows = ["| size | solver | exited | median ratio | p90 ratio | max ratio | door requests |",
            "|---|---|---|---|---|---|---|"]
    for (n, s), r in results.items():
        q = np.array(r["ratios"]) if r["ratios"] else np.array([np.nan])
        rows.append(f"| {n}x{n} | {s} | {len(r['ratios'])}/{mazes} | "
                    f"{np.median(q):.2f} | {np.percentile(q, 90):.2f} | {q.max():.2f} | "
                    f"{r['requests']} |")
    return "\n".join(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[8, 16])
    ap.add_argument("--mazes", type=int, default=100)
    ap.add_argument("--loops", type=float, default=0.1)
    ap.add_argument("--door", action="store_true")
    ap.add_argument("--layout", choices=["corner", "random"], default="corner")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    res = run(args.sizes, args.mazes, args.loops, args.door, args.layout)
    cpu = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo")
                if ln.startswith("model name")), platform.processor())
    import os
    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; {os.cpu_count()} cores, "
          f"{cpu}; Python {platform.python_version()}; loops {args.loops}, "
          f"door {args.door}, layout {args.layout}, {args.mazes} mazes per size; "
          f"{time.perf_counter() - t0:.0f} s")
    print(_table(res, args.mazes))
    return 0


if __name__ == "__main__":
    sys.exit(main())
