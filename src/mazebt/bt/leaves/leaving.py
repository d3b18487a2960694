"""Leaving the maze square through the way out, so the whole body ends inside the exit area.

The exit is an area just outside a gap in the maze's outline, about as deep as a metre and as
wide as the gap. A robot that drives at the gap's mouth from the side crosses the area's corner
diagonally and is never wholly inside it; the runs that did that wandered outside for minutes.
The outline's walls run along the map axes, so ``head_out_square`` takes the sides of the
bounding box of the walls seen (the occupied cells of the occupancy grid) as the outline, finds
the gap where the laser has seen through one of them, and drives a path that meets the gap at
its middle square to that side and ends ``out_m`` beyond it.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from py_trees.common import Status

from mazebt.bt import keys
from mazebt.bt.leaf import Leaf, Param
from mazebt.bt.leaves.stillness import Stillness
from mazebt.bt.registry import register
from mazebt.motion.path import follow_path
from mazebt.robot.messages import STOP
from mazebt.solving.frontier import plan_to
from mazebt.runs import true_runs
from mazebt.world_model.occupancy import FREE, OCCUPIED, box_lines, occupied_box

# The outward normals of the bounding box's sides: east, north, west, south.
_SIDES = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))


def square_exit_path(grid, mouth: tuple[float, float], in_m: float, out_m: float,
                     max_gap_m: float = 2.0, min_gap_m: float = 0.3,
                     seen_reach_m: float = 1.5, mouth_inset_m: float = 0.2) -> np.ndarray | None:
    """Two map points: ``in_m`` inside the gap's middle and ``out_m`` outside, square to the side
    of the walls' bounding box the gap is in (None without walls).

    The gap is first looked for where the laser has seen through the outline: along each side's
    wall line (the outermost occupied cells), the runs of cells that are free and whose two
    cells beyond are free too. Along a wall, the cells beyond are unknown or walls even where
    the wall itself was never marked (seen edge-on), so a stretch of unseen wall beside the gap
    no longer widens it, and a gap in a corner does not run on past the box. The run of at
    least ``min_gap_m`` nearest ``mouth`` (within ``seen_reach_m``) is the gap; its middle is the
    mouth's place along the side when that lies ``mouth_inset_m`` or more inside the run, else
    the run's middle. Without one (the outside not yet seen), the gap is the run of cells
    without walls, along the side nearest ``mouth``, that holds the mouth or is nearest it (at
    most ``max_gap_m`` either way).
    """
    win = grid.window(margin=0)
    if win is None:
        return None
    cls = grid.classes(win)
    box = occupied_box(cls)
    if box is None:
        return None
    occ = cls == OCCUPIED
    h = grid.cell_m
    x0 = grid.origin[0] + win[2] * h
    y0 = grid.origin[1] + win[0] * h
    seen = _seen_through(cls, box, min_gap_m / h)
    best = None
    for side, line_i, lo, hi in seen:
        # Along the side the mouth (the two framing returns' midpoint) is exact when both wall
        # ends are in view, and the run seen through may be only part of the gap: the mouth
        # decides when it lies well inside the run (framed by one wall end and a return beyond
        # the gap it sits at the run's end: gen_maze_90), else the run's middle.
        c0, m = (x0, mouth[0]) if side in (1, 3) else (y0, mouth[1])
        inner = mouth_inset_m / h
        along = (m - c0) / h if lo + inner <= (m - c0) / h <= hi - inner else (lo + hi) / 2.0
        if side in (1, 3):
            px, py = x0 + along * h, y0 + (line_i + 0.5) * h
        else:
            px, py = x0 + (line_i + 0.5) * h, y0 + along * h
        d = math.hypot(px - mouth[0], py - mouth[1])
        if d <= seen_reach_m and (best is None or d < best[0]):
            best = (d, side, px, py)
    if best is not None:
        _, side, px, py = best
        n = np.array(_SIDES[side])
        base = np.array([px, py])
        return np.vstack([base - in_m * n, base + out_m * n])
    # The wall lines: the centres of the outermost occupied cells.
    east, north, west, south = box_lines(box, x0, y0, h)
    gaps = (abs(east - mouth[0]), abs(north - mouth[1]), abs(mouth[0] - west),
            abs(mouth[1] - south))
    side = int(np.argmin(gaps))
    nx, ny = _SIDES[side]
    line = (east, north, west, south)[side]
    along_x = side in (1, 3)        # the wall line runs along x on the north and south sides
    # Cells of the wall band (one cell either side of the line), as a 1-d run along the side.
    if along_x:
        iy = int(math.floor((line - y0) / h))
        band = occ[max(0, iy - 1):iy + 2, :].any(axis=0)
        start, c0 = mouth[0], x0
    else:
        ix = int(math.floor((line - x0) / h))
        band = occ[:, max(0, ix - 1):ix + 2].any(axis=1)
        start, c0 = mouth[1], y0
    i = int(math.floor((start - c0) / h))
    mid = start
    # Seen from the side the mouth's midpoint may fall on the wall beside the gap: take the
    # nearest cell of the band without a wall (within max_gap_m / 2).
    open_cells = np.flatnonzero(~band)
    if open_cells.size:
        j = int(open_cells[np.argmin(np.abs(open_cells - i))])
        i = j if abs(j - i) * h <= max_gap_m / 2 else i
    if 0 <= i < band.size and not band[i]:
        reach = int(max_gap_m / h)
        lo = i
        while lo > 0 and i - lo < reach and not band[lo - 1]:
            lo -= 1
        hi = i
        while hi < band.size - 1 and hi - i < reach and not band[hi + 1]:
            hi += 1
        mid = c0 + (lo + hi + 1) * h / 2
    base = np.array([mid, line]) if along_x else np.array([line, mid])
    n = np.array([nx, ny])
    return np.vstack([base - in_m * n, base + out_m * n])


def _seen_through(cls: np.ndarray, box: tuple[int, int, int, int], min_cells: float
                  ) -> list[tuple[int, int, float, float]]:
    """Runs of the box's wall lines the laser has seen through: ``(side, line index, lo, hi)``,
    ``lo``/``hi`` the run's ends along the side in cells (``hi`` exclusive) of ``cls``."""
    r0, r1, c0, c1 = box
    ny, nx = cls.shape
    out = []
    # side -> (the line's index, the step outward, whether the line is a row)
    for side, line_i, step, is_row in ((0, c1, 1, False), (1, r1, 1, True), (2, c0, -1, False),
                                       (3, r0, -1, True)):
        size = ny if is_row else nx
        if not 0 <= line_i + 2 * step < size:
            continue                # nothing beyond the line was ever touched
        lo_a, hi_a = (c0, c1 + 1) if is_row else (r0, r1 + 1)
        through = np.ones(hi_a - lo_a, dtype=bool)
        for k in range(3):
            i = line_i + k * step
            cells = cls[i, lo_a:hi_a] if is_row else cls[lo_a:hi_a, i]
            through &= cells == FREE
        starts, stops = true_runs(through)
        for a, b in zip(starts.tolist(), stops.tolist()):
            if b - a >= min_cells:
                out.append((side, line_i, float(lo_a + a), float(lo_a + b)))
    return out


@register
class HeadOutSquare(Leaf):
    """Drive through the way out square to the maze's outline and stop beyond it.

    On entry it fixes the path from the gap the laser sees (``perception.way_out``) and the walls
    of the occupancy grid; then it follows that path whether or not the gap stays framed (in the
    mouth it is not). The path goes round the walls to a point ``in_m`` inside the gap (the
    frontier planner's costs), then straight out. RUNNING on the way and while standing at the
    end (the run ends there when the robot is inside the exit); FAILURE when there is no gap or
    map to fix the path from, when the guard holds the base for ``stuck_s`` or the path left to
    go gets no shorter for ``gain_s`` (and then at once for ``retry_s``, while exploring moves
    the robot), or after standing
    at the end for ``settle_s`` (that was no exit: exploring takes over).
    """

    TYPE = "head_out_square"
    READS = (keys.PERCEPTION, keys.POSE, keys.OCCUPANCY, keys.TIME, keys.ROBOT_CONFIG,
             keys.MOTION_CONFIG)
    WRITES = (keys.COMMAND,)
    PARAMS = (
        Param("in_m", float, 0.5, "the path meets the outline square from this far inside [m]",
              minimum=0.0),
        Param("out_m", float, 0.55, "and ends this far outside it: the middle of an exit area "
              "about a metre deep [m]", minimum=0.0),
        Param("speed", float, 0.45, "speed along the path [m/s]", minimum=0.0),
        Param("stuck_s", float, 4.0, "no progress (5 cm or 0.1 rad) for this long on the way: "
              "FAILURE, exploring takes over [s]", minimum=0.0),
        Param("gain_s", float, 8.0, "the path left to go not 5 cm shorter than its least for "
              "this long: as held (the guard refused the way through the gap's corner while "
              "the base turned to and fro, never still: gen_maze_15 stood there 180 s) [s]",
              minimum=0.0),
        Param("retry_s", float, 10.0, "after that, FAILURE at once for this long [s]",
              minimum=0.0),
        Param("settle_s", float, 2.0, "standing at the end this long without the run ending: "
              "FAILURE [s]", minimum=0.0),
        Param("max_detour_m", float, 3.0, "the way round the walls to the gap longer than the "
              "straight line by more than this: FAILURE, retried after detour_retry_s (the map "
              "near the gap not yet seen: gen_maze_82 drove 10 m of a 14.7 m way round away "
              "from a gap 1.5 m off) [m]", minimum=0.0),
        Param("detour_retry_s", float, 1.0, "... exploring meanwhile [s]", minimum=0.0),
    )

    def __init__(self, name: str | None = None, remap: dict | None = None, **params) -> None:
        super().__init__(name, remap, **params)
        # Kept across re-entries: after the guard held the base, exploring gets ``retry_s`` to
        # move it (the gap stays in sight, so the tree would re-enter at once and stand again).
        self._held_until = -math.inf

    def initialise(self) -> None:
        self._path: np.ndarray | None = None
        self._clearance: np.ndarray | None = None
        self._progress = Stillness(0.05, 0.1)
        self._arrived: float | None = None
        self._least: tuple[float, float] | None = None     # (least path left [m], when)
        w, pose, grid = self.get("perception"), self.get("pose"), self.get("occupancy")
        w = None if w is None else w.way_out
        if w is None or pose is None or grid is None:
            return
        a = pose[2] + w.bearing_rad
        mouth = (pose[0] + w.distance_m * math.cos(a), pose[1] + w.distance_m * math.sin(a))
        path = square_exit_path(grid, mouth, self.p.in_m, self.p.out_m)
        if path is None:
            return
        # Round the walls to the inner point (a straight line there can clip a wall end), then
        # square through: projected straight onto the square part, the carrot would cut the
        # corner at the gap's edge.
        there = plan_to(grid, pose[:2], tuple(path[0]))
        if there is not None and there.length_m > \
                math.dist(pose[:2], path[0]) + self.p.max_detour_m:
            self._held_until = self.get("time", 0.0) + self.p.detour_retry_s
            return
        lead = np.asarray(pose[:2])[None, :] if there is None else there.path
        self._path = np.vstack([lead, path])
        # The planned clearance lets the follower go short side first where the way is narrow
        # (without it the 0.4 m wide front met a 0.6 m corridor to the gap, and the guard held
        # it there for 8 s: gen_maze_13); the gap is taken to be as wide as the way into it.
        self._clearance = None if there is None or len(there.clearance) == 0 else \
            np.append(there.clearance, [there.clearance[-1]] * 2)
        self._progress.restart(self.get("time", 0.0), pose)

    def update(self) -> Status:
        pose, robot, motion = self.get("pose"), self.get("robot_config"), self.get("motion_config")
        now = self.get("time", 0.0)
        if now < self._held_until:
            self.feedback_message = "held on the way out lately, or the way to the gap is a " \
                                    "long way round: exploring moves the robot first"
            return Status.FAILURE
        if self._path is None or pose is None or robot is None or motion is None:
            self.set("command", STOP)
            self.feedback_message = "no way out to head for"
            return Status.FAILURE
        still = self._progress.update(now, pose)
        params = dataclasses.replace(motion.path, speed=min(motion.path.speed, self.p.speed))
        fp = robot.footprint
        cmd, left = follow_path(pose, self._path, params, robot.limits.v_max,
                                robot.limits.omega_max, robot.gains.get("k_z", 1.0),
                                self._clearance, (fp.length / 2, fp.width / 2))
        if self._least is None or left < self._least[0] - 0.05:
            self._least = (left, now)
        no_gain = now - self._least[1] >= self.p.gain_s
        if (no_gain or (still is not None and still >= self.p.stuck_s)) and \
                self._arrived is None:
            self.set("command", STOP)
            self._held_until = now + self.p.retry_s
            self.feedback_message = "held on the way out"
            return Status.FAILURE
        if left < motion.path.goal_tolerance:
            self._arrived = now if self._arrived is None else self._arrived
            self.set("command", STOP)
            if now - self._arrived >= self.p.settle_s:
                self.feedback_message = "at the end of the way out, and still in the run"
                return Status.FAILURE
            self.feedback_message = "beyond the outline"
            return Status.RUNNING
        self.set("command", cmd)
        self.feedback_message = f"out square, {left:.2f} m to go"
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            self.set("command", STOP)
