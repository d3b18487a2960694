"""Scene builders for the vision tests and benchmark: small worlds made in code, with the truth.

A scene is a main corridor along +x (width ``w``, back end closed at x = -3) meeting a decision
point whose side arms span ``[J, J + ws]`` in x. ``shape`` names the arms: any of "left",
"right", "front" (no arms and no front: a dead end, its end wall at x = J + ws). The
``jog`` variant shifts the corridor after the junction sideways (the side arm's far wall no longer
lines up with the main corridor's walls: the parallel-wall-offset junction); ``stagger`` moves the
right arm along x relative to the left one. ``mirror`` flips y (left <-> right).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import pytest

from mazebt.simulator.world import World, parse_world

BACK = -3.0
ARM = 3.0
FRONT = 5.0


@dataclass(frozen=True)
class Truth:
    kind: str
    openings: frozenset
    distance: float | None = None
    door: bool | None = None


def _mirror_pt(p, mirror):
    return (p[0], -p[1]) if mirror else p


def junction_world(shape: set[str], w: float = 1.0, ws: float = 1.0, J: float = 2.0,
                   jog: float = 0.0, stagger: float = 0.0, mirror: bool = False) -> World:
    """The walls of one decision point (see the module docstring)."""
    h = w / 2
    segs = []
    left, right, front = "left" in shape, "right" in shape, "front" in shape
    end = J + max(ws, ws + stagger)
    xf = end + FRONT if front else None
    # Left side.
    if left:
        segs += [((BACK, h), (J, h)), ((J, h), (J, h + ARM)), ((J + ws, h + max(jog, 0)),
                                                               (J + ws, h + ARM))]
        if front:
            segs.append(((J + ws, h + jog), (xf, h + jog)))
        else:
            segs.append(((J + ws, h), (end, h))) if end > J + ws else None
    else:
        if front:
            segs += [((BACK, h), (end, h)), ((end, h), (end, h + jog)),
                     ((end, h + jog), (xf, h + jog))] if jog else [((BACK, h), (xf, h))]
        else:
            segs.append(((BACK, h), (end, h)))
    # Right side (its arm may be staggered along x).
    jr = J + stagger
    if right:
        segs += [((BACK, -h), (jr, -h)), ((jr, -h), (jr, -h - ARM)),
                 ((jr + ws, -h + min(jog, 0)), (jr + ws, -h - ARM))]
        if front:
            if jog > 0:
                segs.append(((jr + ws, -h), (jr + ws, -h + jog)))
            segs.append(((jr + ws, -h + jog), (xf, -h + jog)))
        elif jr + ws < end:
            segs.append(((jr + ws, -h), (end, -h)))
    else:
        if front:
            segs += [((BACK, -h), (end, -h)), ((end, -h), (end, -h + jog)),
                     ((end, -h + jog), (xf, -h + jog))] if jog else [((BACK, -h), (xf, -h))]
        else:
            segs.append(((BACK, -h), (end, -h)))
    if not front:
        segs.append(((end, -h), (end, h)))
    segs.append(((BACK, -h), (BACK, h)))
    segs = [(_mirror_pt(a, mirror), _mirror_pt(b, mirror)) for a, b in segs if a != b]
    return _world(segs)


def step_world(w: float = 1.0, step: float = 0.35, J: float = 2.0, mirror: bool = False) -> World:
    """A straight corridor whose right wall steps out by ``step`` at x = J (it widens; there is
    no way out: the 2015 maze's "junction with the parallel wall offset")."""
    h = w / 2
    segs = [((BACK, h), (J + FRONT, h)), ((BACK, -h), (J, -h)), ((J, -h), (J, -h - step)),
            ((J, -h - step), (J + FRONT, -h - step)), ((BACK, -h), (BACK, h))]
    return _world([(_mirror_pt(a, mirror), _mirror_pt(b, mirror)) for a, b in segs])


def pillar_t_world(w: float = 1.0, wb: float = 1.0, lane: float = 1.0, J: float = 2.0) -> World:
    """A T whose far wall is a pillar: the corridor along +x (width ``w``) meets a crossing
    corridor (the bar, ``x in [J, J + wb]``, reaching ``lane`` beyond the corridor's walls on both
    sides); the bar's far wall is a ``w`` x 1 m pillar ahead of the corridor, beside which two
    lanes ``lane`` wide run on along +x for 2 m and end. From the corridor those lanes look like a
    way ahead shifted sideways by ``(w + lane) / 2``; the way on is left or right (the 2015 maze's
    pillar inside its ring)."""
    h = w / 2
    L = h + lane
    x1 = J + wb            # the pillar's face (the bar's far side)
    x2 = x1 + 2.0          # where the lanes beside the pillar end
    segs = [((BACK, h), (J, h)), ((BACK, -h), (J, -h)), ((BACK, -h), (BACK, h)),
            ((J, h), (J, L)), ((J, -h), (J, -L)), ((J, L), (x2, L)), ((J, -L), (x2, -L)),
            ((x2, -L), (x2, L)),
            ((x1, -h), (x1, h)), ((x1, h), (x1 + 1.0, h)), ((x1, -h), (x1 + 1.0, -h)),
            ((x1 + 1.0, -h), (x1 + 1.0, h))]
    return _world(segs)


def bar_end_world(w: float = 1.0, ws: float = 0.8, J: float = 2.0, extra: float = 0.0,
                  mirror: bool = False) -> World:
    """Driving along a T's bar (width ``w``, along +x) whose stem leaves to the left at
    ``[J, J + ws]``; the bar ends ``extra`` beyond the stem's far wall (0: flush with it)."""
    h = w / 2
    end = J + ws + extra
    segs = [((BACK, h), (J, h)), ((J, h), (J, h + ARM)), ((J + ws, h), (J + ws, h + ARM)),
            ((J + ws, h), (end, h)), ((BACK, -h), (end, -h)), ((end, -h), (end, h)),
            ((BACK, -h), (BACK, h))]
    return _world([(_mirror_pt(a, mirror), _mirror_pt(b, mirror)) for a, b in segs if a != b])


def room_world(size: float = 4.0, door_w: float = 1.0) -> World:
    """A square room [0, size]^2 entered from a corridor along +x at y = size / 2."""
    s, h = size, door_w / 2
    c = s / 2
    segs = [((0, 0), (s, 0)), ((s, 0), (s, s)), ((s, s), (0, s)),
            ((0, s), (0, c + h)), ((0, c - h), (0, 0)),
            ((-3, c + h), (0, c + h)), ((-3, c - h), (0, c - h)), ((-3, c - h), (-3, c + h))]
    return _world(segs)


def open_end_world(w: float = 1.0) -> World:
    """A corridor along +x whose far end at x = 0 opens to nothing (the maze's exit)."""
    h = w / 2
    return _world([((-4, h), (0, h)), ((-4, -h), (0, -h)), ((-4, -h), (-4, h))])


def _world(segs) -> World:
    walls = [[[float(a[0]), float(a[1])], [float(b[0]), float(b[1])]] for a, b in segs]
    return parse_world({"name": "scene", "robot": {"start": [-2.5, 0.0, 0.0]}, "walls": walls,
                        "exit": [[40, 40], [41, 40], [41, 41], [40, 41]]})


def place(world: World, x: float, y: float, theta: float) -> World:
    return replace(world, start=(float(x), float(y), float(theta)))


def junction_truth(shape: set[str], J: float, x_r: float, reach: float = 1.5,
                   mirror: bool = False) -> Truth:
    """What the robot at ``x_r`` facing +x should report for a junction scene."""
    sides = set(shape)
    if mirror:
        sides = {({"left": "right", "right": "left"}.get(s, s)) for s in sides}
    if sides <= {"front"}:
        return Truth("corridor", frozenset({"front"}), 0.0)
    return Truth("junction", frozenset(sides), max(0.0, J - x_r))


# ---- tests of the builders themselves ---------------------------------------------------------

@pytest.mark.parametrize("shape", [set(), {"left"}, {"right"}, {"left", "right"},
                                   {"left", "front"}, {"right", "front"},
                                   {"left", "right", "front"}, {"front"}])
def test_junction_worlds_are_valid_and_closed_behind(shape):
    world = junction_world(shape, w=0.8, ws=0.9)
    assert len(world.walls) >= (3 if shape == {"front"} else 4)
    xs = [p[0] for wl in world.walls for p in wl.segment]
    assert min(xs) == BACK


def test_mirror_flips_the_arms():
    a = junction_world({"left"}, mirror=False)
    b = junction_world({"left"}, mirror=True)
    ya = sorted(max(p[1] for p in wl.segment) for wl in a.walls)
    yb = sorted(-min(p[1] for p in wl.segment) for wl in b.walls)
    assert math.isclose(ya[-1], yb[-1])


def test_pillar_and_bar_end_worlds_are_valid():
    assert len(pillar_t_world().walls) == 12
    xs = [p[0] for wl in bar_end_world(extra=0.2).walls for p in wl.segment]
    assert math.isclose(max(xs), 2.0 + 0.8 + 0.2)


def test_truth_of_a_t_junction_ahead():
    t = junction_truth({"left", "right"}, J=2.0, x_r=1.5)
    assert t.kind == "junction" and t.openings == {"left", "right"} and t.distance == 0.5


# ---- exact and simulated scans ----------------------------------------------------------------

def exact_scan(world: World, pose, beams: int = 1000, a_min: float = -2.0, a_max: float = 2.0,
               range_max: float = 10.0):
    """A noise-free scan from ``pose`` (exact ray casting)."""
    import numpy as np

    from mazebt.robot.messages import LaserScan
    from mazebt.simulator.geometry import raycast

    segs = np.array([[*w.segment[0], *w.segment[1]] for w in world.walls], dtype=float)
    inc = (a_max - a_min) / (beams - 1)
    r = raycast(segs, pose[0], pose[1], pose[2] + a_min, inc, beams, range_max)
    return LaserScan(a_min, a_max, inc, 0.01, range_max, r, 0.0)


def sim_scan(world: World, pose, sigma: float = 0.01, dropout: float = 0.0, seed: int = 0):
    """A simulated scan (noise, dropouts) from ``pose``."""
    from mazebt.simulator import Simulator, load_sim_config

    cfg = load_sim_config(overrides={"laser": {"noise_sigma": sigma, "dropout_rate": dropout}})
    return Simulator(place(world, *pose), config=cfg, seed=seed).scan()
