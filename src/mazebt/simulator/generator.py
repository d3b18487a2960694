"""Random worlds like the course's: grid mazes and corridor-challenge corridors.

``generate_world(seed, **options) -> World`` is a pure function of its arguments: the same seed
and options give the same world. Defaults live in ``generator.yaml`` beside this module.

**Mazes** (``kind: maze``) are built on a grid of ``rows x cols`` cells whose column widths
``w_c`` and row heights ``h_r`` are drawn in ``[min_width, max_width]`` (rounded to 5 cm), so
every corridor is 0.5 to 1.5 m wide and all walls are axis-aligned (before the optional
rotation of the whole maze):

1. an optional *open space*: a block of cells whose interior walls are removed, optionally with
   a free-standing wall in its middle (at least ``min_width`` clear at both ends);
2. a spanning tree of the cells by randomised depth-first search from the start cell (the open
   space counts as one cell), which gives long corridors and dead ends;
3. the *exit*: an opening in the outer wall of a boundary cell far (in tree steps) from the
   start, with an exit rectangle ``exit_depth`` deep outside it;
4. at most one *door*, placed at a dead end: a straight corridor cell on the way (or, with
   ``door_required: false``, anywhere) whose far end becomes the door, so the robot sees a dead
   end whose end wall (0.5..1.5 m) is the door and whose side walls are a whole cell long;
5. ``loops`` extra openings in interior walls, each closing a loop; none touches the door's dead
   end and, when the door is required, none bypasses it;
6. walls are merged along each grid line into as few segments as possible.

Because the passages form a connected graph containing start and exit, every maze is solvable
(the tests check this with the oracle).

**Corridors** (``kind: corridor``) follow the corridor challenge: a corridor of width
``W in [0.5, 1.5]``, each wall tilted by up to ``max_skew_deg``, one side exit to the left or right
at ``D in [1, 10]`` m from the start, the far end open, and the exit region at the end of the
side corridor.
"""

from __future__ import annotations

import functools
import math
import random
from collections import deque
from importlib import resources
from pathlib import Path
from typing import Any

from mazebt import yamlsource
from mazebt.errors import Problem, UserError, closest
from mazebt.simulator.world import Door, Wall, World
from mazebt.validate import Checker

DEFAULT_PATH = Path(str(resources.files("mazebt.simulator") / "generator.yaml"))
KINDS = ("maze", "corridor")

Cell = tuple[int, int]  # (row, col)
Edge = tuple[str, int, int]  # ("v", row, x-line index) or ("h", y-line index, col)

_BOOL = {"door", "door_required", "open_space", "middle_wall"}
_INT = {"rows", "cols", "loops", "open_space_rows", "open_space_cols"}
_LIMITS = {  # option: (minimum, maximum)
    "rows": (2, 40), "cols": (2, 40), "loops": (0, 1000),
    "open_space_rows": (1, 40), "open_space_cols": (1, 40),
    "min_width": (0.5, 3.0), "max_width": (0.5, 3.0),
    "side_width_min": (0.5, 3.0), "side_width_max": (0.5, 3.0),
    "min_exit_distance": (0.5, 50.0), "max_exit_distance": (0.5, 50.0),
    "rotation_deg": (-45.0, 45.0), "max_skew_deg": (0.0, 5.0),
    "exit_depth": (0.5, 5.0), "beyond_exit": (0.0, 50.0), "side_length": (1.0, 20.0),
    "behind_start": (0.3, 5.0),
}


@functools.lru_cache(maxsize=1)
def default_options() -> dict[str, dict[str, Any]]:
    """The documented defaults from generator.yaml: ``{"kind": ..., "maze": {...}, ...}``."""
    data, source = yamlsource.load(DEFAULT_PATH)
    c = Checker(source)
    c.mapping((), data, ["kind", *KINDS])
    c.raise_if_any()
    return data


def resolve_options(kind: str | None = None, **options: Any) -> tuple[str, dict[str, Any]]:
    """The kind and the full option set (defaults plus ``options``), validated.

    Raises:
        UserError: an unknown option, a value of the wrong type or out of range.
    """
    defaults = default_options()
    kind = kind or defaults["kind"]
    if kind not in KINDS:
        raise UserError(Problem("generator", "kind", f"unknown kind {kind!r}; use one of {KINDS}"
                                + closest(str(kind), KINDS)))
    opts = dict(defaults[kind])
    problems = []
    for key, value in options.items():
        if value is None:
            continue
        if key not in opts:
            problems.append(Problem("generator", key, f"unknown option for kind '{kind}'"
                                    + closest(key, opts) + f"; known: {', '.join(sorted(opts))}"))
            continue
        if key in _BOOL:
            ok = isinstance(value, bool)
        elif key in _INT:
            ok = isinstance(value, int) and not isinstance(value, bool)
        else:
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) \
                and math.isfinite(value)
        if not ok:
            problems.append(Problem("generator", key, f"wrong type: {value!r}"))
            continue
        lim = _LIMITS.get(key)
        if lim and not (lim[0] <= value <= lim[1]):
            problems.append(Problem("generator", key, f"{value} is outside [{lim[0]}, {lim[1]}]"))
            continue
        opts[key] = value
    for lo, hi in (("min_width", "max_width"), ("side_width_min", "side_width_max"),
                   ("min_exit_distance", "max_exit_distance")):
        if lo in opts and opts[lo] > opts[hi]:
            problems.append(Problem("generator", lo, f"{lo} {opts[lo]} exceeds {hi} {opts[hi]}"))
    if problems:
        raise UserError(problems)
    return kind, opts


def generate_world(seed: int, kind: str | None = None, name: str | None = None,
                   **options: Any) -> World:
    """A random world, the same for the same seed and options.

    Args:
        seed: the random seed.
        kind: ``maze`` or ``corridor`` (default from generator.yaml).
        name: the world's name (default ``generated_<kind>_<seed>``).
        **options: overrides of the generator.yaml defaults of that kind.

    Returns:
        A valid, solvable :class:`World`; ``extra["generator"]`` records seed and options.
    """
    kind, opts = resolve_options(kind, **options)
    rng = random.Random(f"{kind}:{seed}")
    name = name or f"generated_{kind}_{seed}"
    meta = {"generator": {"kind": kind, "seed": seed, **opts}}
    if kind == "corridor":
        return _corridor(rng, name, opts, meta)
    for _ in range(50):  # a door needs a straight dead-end cell; redraw the rare maze without one
        world = _maze(rng, name, opts, meta)
        if world is not None:
            return world
    raise UserError(Problem("generator", "door", "could not place a door at a dead end in 50 "
                            "tries; use more rows/cols or --no-door"))


# ---- grid mazes ------------------------------------------------------------------------------
def _widths(rng: random.Random, n: int, lo: float, hi: float) -> list[float]:
    # Rounded to 5 cm, but never outside [lo, hi].
    out = []
    for _ in range(n):
        w = round(rng.uniform(lo, hi) / 0.05) * 0.05
        out.append(min(hi, max(lo, w)))
    return out


def _edge_between(a: Cell, b: Cell) -> Edge:
    (r1, c1), (r2, c2) = sorted((a, b))
    return ("v", r1, c2) if r1 == r2 else ("h", r2, c1)


def _neighbours(cell: Cell, rows: int, cols: int) -> list[Cell]:
    r, c = cell
    out = [(r + dr, c + dc) for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))]
    return [(rr, cc) for rr, cc in out if 0 <= rr < rows and 0 <= cc < cols]


def _maze(rng: random.Random, name: str, o: dict, meta: dict) -> World | None:
    rows, cols = o["rows"], o["cols"]
    ws = _widths(rng, cols, o["min_width"], o["max_width"])
    hs = _widths(rng, rows, o["min_width"], o["max_width"])
    xs = [0.0]
    for w in ws:
        xs.append(round(xs[-1] + w, 6))
    ys = [0.0]
    for h in hs:
        ys.append(round(ys[-1] + h, 6))
    cells = [(r, c) for r in range(rows) for c in range(cols)]
    opened: set[Edge] = set()

    # 1. Open space: a block of cells with no interior walls.
    block: set[Cell] = set()
    if o["open_space"]:
        br, bc = min(o["open_space_rows"], rows), min(o["open_space_cols"], cols)
        if br * bc >= 2 and br * bc < rows * cols:
            r0, c0 = rng.randrange(rows - br + 1), rng.randrange(cols - bc + 1)
            block = {(r, c) for r in range(r0, r0 + br) for c in range(c0, c0 + bc)}
            for cell in block:
                for nb in _neighbours(cell, rows, cols):
                    if nb in block:
                        opened.add(_edge_between(cell, nb))
    start = rng.choice([cl for cl in cells if cl not in block])

    # 2. Spanning tree by randomised depth-first search; the block is entered as a whole.
    tree: dict[Cell, list[Cell]] = {cl: [] for cl in cells}
    for e in opened:
        a, b = _edge_cells(e)
        tree[a].append(b)
        tree[b].append(a)
    seen = {start}
    stack = [start]
    while stack:
        cur = stack[-1]
        options = [nb for nb in _neighbours(cur, rows, cols) if nb not in seen]
        if not options:
            stack.pop()
            continue
        nb = rng.choice(options)
        opened.add(_edge_between(cur, nb))
        tree[cur].append(nb)
        tree[nb].append(cur)
        if nb in block:
            seen |= block
            stack.extend(sorted(block, key=lambda _: rng.random()))
        else:
            seen.add(nb)
            stack.append(nb)

    # 3. Exit: a boundary side of a cell far from the start.
    dist, parent = _bfs(tree, start)
    sides = []
    for (r, c) in cells:
        for side in ("S", "N", "W", "E"):
            if (side == "S" and r == 0) or (side == "N" and r == rows - 1) or \
                    (side == "W" and c == 0) or (side == "E" and c == cols - 1):
                sides.append(((r, c), side))
    far = max(dist[cl] for cl, _ in sides)
    choices = [s for s in sides if dist[s[0]] >= 0.7 * far and s[0] != start]
    exit_cell, exit_side = rng.choice(choices or sides)

    # 4. Door at a dead end: a straight cell whose far end becomes the door.
    door_edge: Edge | None = None
    dead_end: Cell | None = None
    if o["door"]:
        path = [exit_cell]
        while path[-1] != start:
            path.append(parent[path[-1]])
        path.reverse()
        steps = list(zip(path, path[1:], path[2:]))
        if not o["door_required"]:
            steps = [(p, a, b) for a in cells for p in tree[a] for b in tree[a] if p != b]
        cands = []
        for prev, a, b in steps:
            straight = (prev[0] - a[0], prev[1] - a[1]) == (a[0] - b[0], a[1] - b[1])
            if straight and len(tree[a]) == 2 and a not in block and a != start \
                    and b not in block and a != exit_cell:
                cands.append((a, b))
        if not cands:
            return None
        dead_end, beyond = rng.choice(sorted(cands))
        door_edge = _edge_between(dead_end, beyond)
        opened.discard(door_edge)

    # 5. Loops: extra openings in interior walls (none at the dead end, none bypassing the door).
    side_of: dict[Cell, int] = {}
    if door_edge is not None and o["door_required"]:
        a, b = _edge_cells(door_edge)
        cut = {cl: [n for n in ns if {cl, n} != {a, b}] for cl, ns in tree.items()}
        near, _ = _bfs(cut, start)
        side_of = {cl: (0 if cl in near else 1) for cl in cells}
    walls_left = sorted(e for e in _interior_edges(rows, cols)
                        if e not in opened and e != door_edge)
    rng.shuffle(walls_left)
    added = 0
    for e in walls_left:
        if added >= o["loops"]:
            break
        a, b = _edge_cells(e)
        if dead_end in (a, b):
            continue
        if side_of and side_of[a] != side_of[b]:
            continue
        opened.add(e)
        added += 1

    # 6. Walls: every closed edge, merged along grid lines; the exit edge stays open.
    exit_edge = _boundary_edge(exit_cell, exit_side)
    closed = [e for e in _all_edges(rows, cols)
              if e not in opened and e != door_edge and e != exit_edge]
    segments = _merge(closed, xs, ys)
    if block and o["middle_wall"]:
        mw = _middle_wall(block, xs, ys, o["min_width"])
        if mw is not None:
            segments.append(mw)

    # The exit rectangle outside the opening.
    (x0, y0), (x1, y1) = _edge_segment(exit_edge, xs, ys)
    dpt = o["exit_depth"]
    ex = {"S": [(x0, y0 - dpt), (x1, y0 - dpt), (x1, y0), (x0, y0)],
          "N": [(x0, y0), (x1, y0), (x1, y0 + dpt), (x0, y0 + dpt)],
          "W": [(x0 - dpt, y0), (x0, y0), (x0, y1), (x0 - dpt, y1)],
          "E": [(x0, y0), (x0 + dpt, y0), (x0 + dpt, y1), (x0, y1)]}[exit_side]

    # Start at the centre of its cell, facing its first passage.
    r, c = start
    sx, sy = (xs[c] + xs[c + 1]) / 2, (ys[r] + ys[r + 1]) / 2
    nb = sorted(tree[start])[0]
    heading = math.atan2(nb[0] - r, nb[1] - c)

    rot = math.radians(o["rotation_deg"])
    walls = tuple(Wall(None, (_rot(p, rot), _rot(q, rot))) for p, q in segments)
    doors = ()
    if door_edge is not None:
        p, q = _edge_segment(door_edge, xs, ys)
        doors = (Door("door1", (_rot(p, rot), _rot(q, rot))),)
    sxr, syr = _rot((sx, sy), rot)
    return World(name, (sxr, syr, _wrap(heading + rot)), walls,
                 tuple(_rot(p, rot) for p in ex), doors, (), dict(meta))


def _edge_cells(e: Edge) -> tuple[Cell, Cell]:
    kind, i, j = e
    return ((i, j - 1), (i, j)) if kind == "v" else ((i - 1, j), (i, j))


def _interior_edges(rows: int, cols: int) -> list[Edge]:
    return [("v", r, c) for r in range(rows) for c in range(1, cols)] + \
           [("h", r, c) for r in range(1, rows) for c in range(cols)]


def _all_edges(rows: int, cols: int) -> list[Edge]:
    return [("v", r, c) for r in range(rows) for c in range(cols + 1)] + \
           [("h", r, c) for r in range(rows + 1) for c in range(cols)]


def _boundary_edge(cell: Cell, side: str) -> Edge:
    r, c = cell
    return {"S": ("h", r, c), "N": ("h", r + 1, c), "W": ("v", r, c), "E": ("v", r, c + 1)}[side]


def _edge_segment(e: Edge, xs, ys):
    kind, i, j = e
    if kind == "v":
        return (xs[j], ys[i]), (xs[j], ys[i + 1])
    return (xs[j], ys[i]), (xs[j + 1], ys[i])


def _merge(edges: list[Edge], xs, ys) -> list:
    """Collinear neighbouring edges joined into one segment each."""
    out = []
    lines: dict[tuple[str, int], list[int]] = {}
    for kind, i, j in edges:
        key, along = ((kind, j), i) if kind == "v" else ((kind, i), j)
        lines.setdefault(key, []).append(along)
    for (kind, fixed), runs in sorted(lines.items()):
        runs.sort()
        start = prev = runs[0]
        for k in runs[1:] + [None]:
            if k is not None and k == prev + 1:
                prev = k
                continue
            if kind == "v":
                out.append(((xs[fixed], ys[start]), (xs[fixed], ys[prev + 1])))
            else:
                out.append(((xs[start], ys[fixed]), (xs[prev + 1], ys[fixed])))
            if k is not None:
                start = prev = k
    return out


def _middle_wall(block: set[Cell], xs, ys, clear: float):
    """A free-standing wall along the block's longer axis, ``clear`` free at both ends."""
    r0, r1 = min(r for r, _ in block), max(r for r, _ in block) + 1
    c0, c1 = min(c for _, c in block), max(c for _, c in block) + 1
    width, height = xs[c1] - xs[c0], ys[r1] - ys[r0]
    if height >= width and c1 - c0 >= 2:
        x = xs[(c0 + c1) // 2]
        gap = max(clear, height / 4)
        if height - 2 * gap >= 0.3:
            return ((x, ys[r0] + gap), (x, ys[r1] - gap))
    if r1 - r0 >= 2:
        y = ys[(r0 + r1) // 2]
        gap = max(clear, width / 4)
        if width - 2 * gap >= 0.3:
            return ((xs[c0] + gap, y), (xs[c1] - gap, y))
    return None


def _bfs(graph: dict[Cell, list[Cell]], start: Cell):
    dist, parent = {start: 0}, {start: start}
    queue = deque([start])
    while queue:
        cur = queue.popleft()
        for nb in graph[cur]:
            if nb not in dist:
                dist[nb] = dist[cur] + 1
                parent[nb] = cur
                queue.append(nb)
    return dist, parent


def _rot(p, a: float):
    # Rounded to 1 nm: short in the YAML, and shared corners stay shared.
    if a == 0.0:
        return (round(p[0], 9), round(p[1], 9))
    c, s = math.cos(a), math.sin(a)
    return (round(c * p[0] - s * p[1], 9), round(s * p[0] + c * p[1], 9))


def _wrap(a: float) -> float:
    return round((a + math.pi) % (2 * math.pi) - math.pi, 9)


# ---- corridor challenge ----------------------------------------------------------------------
def _corridor(rng: random.Random, name: str, o: dict, meta: dict) -> World:
    """Corridor challenge: straight corridor, one side exit, far end open.

    Wall k is the line y = y_k + x tan(a_k) with y_1 = -W/2 (right) and y_2 = +W/2 (left), so the
    width at the start is W and stays in [min_width, max_width] along the whole corridor.
    """
    w = rng.uniform(o["min_width"], o["max_width"])
    dist = rng.uniform(o["min_exit_distance"], o["max_exit_distance"])
    side_w = rng.uniform(o["side_width_min"], o["side_width_max"])
    left = rng.random() < 0.5
    x_back, x_far = -o["behind_start"], dist + side_w + o["beyond_exit"]
    skew = math.radians(o["max_skew_deg"])
    for _ in range(20):  # keep the width in range at both ends
        a_r, a_l = rng.uniform(-skew, skew), rng.uniform(-skew, skew)
        widths = [w + x * (math.tan(a_l) - math.tan(a_r)) for x in (x_back, x_far)]
        if all(o["min_width"] <= v <= o["max_width"] for v in widths):
            break
    else:
        a_r = a_l = 0.0

    def y_right(x):
        return -w / 2 + x * math.tan(a_r)

    def y_left(x):
        return w / 2 + x * math.tan(a_l)

    def pt(x, y):
        return (round(x, 6), round(y, 6))

    exit_wall, other = (y_left, y_right) if left else (y_right, y_left)
    sgn = 1.0 if left else -1.0
    xa, xb = dist, dist + side_w
    ya, yb = exit_wall(xa), exit_wall(xb)
    far_y = (max(ya, yb) if left else min(ya, yb)) + sgn * o["side_length"]
    walls = [
        Wall("back", (pt(x_back, y_right(x_back)), pt(x_back, y_left(x_back)))),
        Wall("opposite", (pt(x_back, other(x_back)), pt(x_far, other(x_far)))),
        Wall("side_near", (pt(x_back, exit_wall(x_back)), pt(xa, ya))),
        Wall("side_far", (pt(xb, yb), pt(x_far, exit_wall(x_far)))),
        Wall("exit_near", (pt(xa, ya), pt(xa, far_y))),
        Wall("exit_far", (pt(xb, yb), pt(xb, far_y))),
    ]
    depth = o["exit_depth"]
    y_in, y_out = far_y - sgn * depth, far_y + sgn * 0.5
    ex = (pt(xa - 0.1, y_in), pt(xb + 0.1, y_in), pt(xb + 0.1, y_out), pt(xa - 0.1, y_out))
    meta["generator"].update(width=round(w, 4), exit_distance=round(dist, 4),
                             side="left" if left else "right", side_width=round(side_w, 4))
    return World(name, (0.0, 0.0, 0.0), tuple(walls), ex, (), (), dict(meta))


# ---- writing ---------------------------------------------------------------------------------
def world_to_yaml(world: World, header: str = "") -> str:
    """The world as compact YAML in the file schema: one line per wall, door and event.

    Args:
        world: any world.
        header: comment lines put first (without the ``#``).
    """
    import yaml

    def flow(value: Any) -> str:
        text = yaml.safe_dump(value, default_flow_style=True, width=10_000, sort_keys=False)
        text = text.strip()
        return text[:-3].strip() if text.endswith("...") else text  # a scalar's document end

    data = world.to_dict()
    order = ["name", "robot", "walls", "doors", "exit", "events"]
    keys = [k for k in order if k in data] + [k for k in data if k not in order]
    lines = [f"# {h}" if h else "#" for h in header.splitlines()]
    for key in keys:
        value = data[key]
        if isinstance(value, list) and key in ("walls", "doors", "events"):
            lines.append(f"{key}:")
            lines.extend(f"  - {flow(item)}" for item in value)
        elif isinstance(value, dict) and key != "robot":
            lines.append(yaml.safe_dump({key: value}, sort_keys=False, width=100).rstrip())
        else:
            lines.append(f"{key}: {flow(value)}")
    return "\n".join(lines) + "\n"
