"""The world model the supervisor keeps: the pose in the map frame and the junction graph.

The map frame is the odometry frame turned so its axes lie along the maze's walls (the compass's
first reading fixes the turn). Each tick the odometry increment is applied with the map heading,
and the compass pulls the heading back onto the world grid::

    a_map <- snap(a_map + e_z) - e_z        snap(.) = nearest multiple of the world angle

so heading drift cannot build up while walls are in view (the seed's compass, used as a heading
sensor). With localisation enabled (the default, ``world_model.yaml``) the EKF on wall landmarks
(:mod:`mazebt.world_model.localisation`) takes over: it predicts from the same odometry and
corrects heading and position with every wall it sees, building the wall map as it goes.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import py_trees
from py_trees.common import Access

from mazebt import yamlsource
from mazebt.bt import keys
from mazebt.validate import Checker
from mazebt.robot.messages import LaserScan, Odometry
from mazebt.vision.perception import Perception, Quality
from mazebt.vision.perception import JunctionKind
from mazebt.world_model.junction_graph import Direction, GraphConfig, JunctionGraph, OpeningState
from mazebt.world_model.localisation import Localiser
from mazebt.world_model.motion_model import wrap_angle
from mazebt.world_model.occupancy import OccupancyGrid
from mazebt.world_model.pockets import EAST, NORTH, SOUTH, WEST, find_pockets
from mazebt.vision.config import load_vision_config

WORLD_ANGLE = math.pi / 2
# The door watch's geometry: the wall's middle looked at (either side of its centre), the
# fewest of its points in view that count, and the band of the door's line set free once it is
# seen open (wait_door_open's door_line_m) [m].
_WATCH_HALF_M, _WATCH_MIN_POINTS, _DOOR_LINE_M = 0.25, 8, 0.8

DEFAULT_PATH = Path(str(resources.files("mazebt.world_model") / "world_model.yaml"))


def snap(a: float, w: float = WORLD_ANGLE) -> float:
    """The multiple of ``w`` nearest to ``a``."""
    return w * round(a / w)


@dataclass(frozen=True)
class WorldModelConfig:
    localisation: bool
    compass_gain: float
    fix_sigma_m: float
    occupancy: bool
    occupancy_every: int
    door_merge_m: float
    door_search_every: int
    door_search_radius_m: float
    door_search_full_every: int
    door_stand_m: float
    door_open_share: float
    door_watch_m: float
    door_watch_deg: float
    door_side_seen: float
    door_wall_gap_m: float
    vision_doors_every: int


def load_world_model_config(path: str | Path | None = None) -> WorldModelConfig:
    """Load and validate ``world_model.yaml`` (the packaged defaults when ``path`` is None)."""
    return _load(Path(path)) if path is not None else _default()


@functools.lru_cache(maxsize=1)
def _default() -> WorldModelConfig:
    return _load(DEFAULT_PATH)


def _load(path: Path) -> WorldModelConfig:
    data, source = yamlsource.load(path)
    c = Checker(source)
    top = c.mapping((), data, ["localisation", "compass_gain", "fix_sigma_m", "occupancy",
                               "occupancy_every", "door_merge_m", "door_search_every",
                               "door_search_radius_m", "door_search_full_every", "door_stand_m",
                               "door_open_share", "door_watch_m", "door_watch_deg",
                               "door_side_seen", "door_wall_gap_m", "vision_doors_every"])
    c.raise_if_any()
    for key in ("localisation", "occupancy"):
        if not isinstance(top[key], bool):
            c.fail((key,), "expected true or false")
    gain = c.number(("compass_gain",), top["compass_gain"], minimum=0.0, maximum=1.0)
    sigma = c.number(("fix_sigma_m",), top["fix_sigma_m"], positive=True)
    merge = c.number(("door_merge_m",), top["door_merge_m"], positive=True)
    every = c.integer(("door_search_every",), top["door_search_every"], minimum=1)
    occ_every = c.integer(("occupancy_every",), top["occupancy_every"], minimum=1)
    stand = c.number(("door_stand_m",), top["door_stand_m"], positive=True)
    open_share = c.number(("door_open_share",), top["door_open_share"], minimum=0.0,
                          maximum=1.0)
    watch = c.number(("door_watch_m",), top["door_watch_m"], minimum=0.0)
    watch_deg = c.number(("door_watch_deg",), top["door_watch_deg"], minimum=0.0,
                         maximum=90.0)
    radius = c.number(("door_search_radius_m",), top["door_search_radius_m"], positive=True)
    full = c.integer(("door_search_full_every",), top["door_search_full_every"], minimum=1)
    side = c.number(("door_side_seen",), top["door_side_seen"], minimum=0.0, maximum=1.0)
    gap = c.number(("door_wall_gap_m",), top["door_wall_gap_m"], minimum=0.0)
    vision_every = c.integer(("vision_doors_every",), top["vision_doors_every"], minimum=0)
    c.raise_if_any()
    return WorldModelConfig(top["localisation"], gain, sigma, top["occupancy"], occ_every, merge,
                            every, radius, full, stand, open_share, watch, watch_deg, side,
                            gap, vision_every)


def door_wall(stand: tuple[float, float], facing: Direction, stand_m: float,
              ) -> tuple[float, float]:
    """The middle of a door candidate's end wall: ``stand_m`` (``door_stand_m``) beyond the
    place to stand, in the direction it faces."""
    ux, uy = facing.unit
    return stand[0] + stand_m * ux, stand[1] + stand_m * uy


class WorldModel:
    """Pose estimate, odometry path length and junction graph, published on the blackboard.

    Args:
        config: world-model settings (the packaged ``world_model.yaml`` when None).
        graph_config: junction-graph settings (the packaged defaults when None).
        localiser: an EKF localiser to use (one is made from ``localisation.yaml`` when the
            config enables localisation and none is given).
    """

    WRITES = (keys.POSE, keys.POSE_COVARIANCE, keys.ODOMETRY_M, keys.GRAPH, keys.WALL_MAP,
              keys.OCCUPANCY, keys.WEAK_DOORS)

    def __init__(self, config: WorldModelConfig | None = None,
                 graph_config: GraphConfig | None = None, localiser=None):
        self.config = config or load_world_model_config()
        self.graph = JunctionGraph(graph_config)
        self.localiser = localiser
        self._use_localiser = localiser is not None or self.config.localisation
        self.pose: tuple[float, float, float] | None = None
        self.covariance = None
        self.turn = 0.0  # map frame = odometry frame turned by this [rad]
        self.odometry_m = 0.0
        self._last: Odometry | None = None
        self.bb = py_trees.blackboard.Client(name="WorldModel")
        for key in self.WRITES:
            self.bb.register_key(key=key.name, access=Access.WRITE, remap_to="/" + key.name)
        self.bb.graph = self.graph
        self.bb.wall_map = None
        self.bb.pose_covariance = None
        self.occupancy: OccupancyGrid | None = None
        self._scans = 0
        self._door_due = False
        self._door_facings: list[float] = []     # directions of the search under way
        self._door_window = None
        self._searches = 0
        self._door_rule = load_vision_config().door
        self.bb.occupancy = None
        self.weak_doors: frozenset[str] = frozenset()
        self.bb.weak_doors = self.weak_doors

    def update(self, perception: Perception, odometry: Odometry | None,
               scan: LaserScan | None = None) -> None:
        """One coordinate step: predict from odometry, correct with the compass or the EKF,
        then fold the scan into the occupancy grid at the corrected pose."""
        if odometry is None:
            return
        e_z = perception.misalignment_rad
        # Mid-turn the world angle is ambiguous: only trust small misalignments.
        trusted = e_z is not None and abs(e_z) < 0.35 \
            and Quality.LARGE_MISALIGNMENT not in perception.quality \
            and Quality.NO_STRONG_LINE not in perception.quality
        if self.pose is None:
            # The map frame: odometry turned by the compass so that walls run along its axes.
            a0 = snap(odometry.a + (e_z or 0.0)) - (e_z or 0.0) if trusted else odometry.a
            self.turn = wrap_angle(a0 - odometry.a)
            c, s = math.cos(self.turn), math.sin(self.turn)
            self.pose = (c * odometry.x - s * odometry.y, s * odometry.x + c * odometry.y, a0)
            if self._use_localiser and self.localiser is None:
                self.localiser = Localiser(pose=self.pose)
        else:
            last = self._last
            dx, dy = odometry.x - last.x, odometry.y - last.y
            da = wrap_angle(odometry.a - last.a)
            # The increment in the body frame at mid-step, then applied at the map's mid-step
            # heading: both sides use the same (midpoint) convention.
            ca, sa = math.cos(last.a + da / 2), math.sin(last.a + da / 2)
            bx, by = ca * dx + sa * dy, -sa * dx + ca * dy
            x, y, a = self.pose
            am = a + da / 2
            x += math.cos(am) * bx - math.sin(am) * by
            y += math.sin(am) * bx + math.cos(am) * by
            a = wrap_angle(a + da)
            if trusted and self.localiser is None:
                gain = self.config.compass_gain
                a = wrap_angle(a + gain * wrap_angle(snap(a + e_z) - e_z - a))
            self.pose = (x, y, a)
            self.odometry_m += math.hypot(dx, dy)
        self._last = odometry
        if self.localiser is not None:
            est = self.localiser.step(odometry, perception.landmarks)
            self.pose, self.covariance = est.pose, est.covariance
            if math.sqrt(max(est.covariance[0, 0], est.covariance[1, 1])) < self.config.fix_sigma_m:
                self.graph.confident_fix(self.odometry_m)
            self.bb.wall_map = self.localiser.wall_map
            self.bb.pose_covariance = est.covariance
        if scan is not None and self.config.occupancy:
            if self.occupancy is None:
                self.occupancy = OccupancyGrid(centre=self.pose[:2])
                self.bb.occupancy = self.occupancy
            self._scans += 1
            every = self.config.occupancy_every
            if (self._scans - 1) % every == 0:
                self.occupancy.integrate(self.pose, scan)
                self._watch_doors(scan)
                if self.occupancy.scans % self.config.door_search_every == 0:
                    self._door_due = True
            # The search runs on a tick that did not integrate (when there is one); a search of
            # all the grid has seen runs one direction a tick over four such ticks, so that no
            # tick carries it whole (the tick's p99 budget: it took 3 ms in the 2015 maze). The
            # search near the robot runs whole: spread, its candidates came up to 0.6 s late,
            # and the 2015 maze's median rose from 2.8 to 3.8 x the oracle (20 seeds).
            if self._door_due and (every == 1 or (self._scans - 1) % every != 0):
                self._door_due = False
                self._start_door_search()
            elif self._door_facings and (every == 1 or (self._scans - 1) % every != 0):
                self._search_doors(self._door_window, (self._door_facings.pop(0),))
        every_v = self.config.vision_doors_every
        if self.config.occupancy and every_v and self._scans % every_v == 0:
            # On the ticks that fold in no scan (with the defaults): reading the door candidate
            # runs vision's junction analysis.
            self._note_door(perception)
        self.bb.pose = self.pose
        self.bb.odometry_m = self.odometry_m

    def _watch_doors(self, scan: LaserScan) -> None:
        """A door candidate whose end wall the scan sees through has opened, whoever asked: its
        wall cells turn free at once (ten folded scans otherwise, and a robot driving past
        sees it for a moment) and the node's door opening becomes EXPLORED.

        Seen through: from in front (within ``door_watch_deg`` of the wall's normal: at a
        grazing angle beams pass beside a wall's cells), at least ``door_open_share`` of the
        points along the wall's middle 0.5 m that lie in the laser's view, and at least 8 of
        them, were occupied cells and the beam toward each (and its neighbours) reaches two
        cells beyond it.
        """
        grid, c = self.occupancy, self.config
        if c.door_open_share <= 0:
            return
        x, y, a = self.pose
        occ = grid.config.occupied_above
        for node in self.graph.nodes:
            if self.graph.kind(node) is not JunctionKind.DEAD_END:
                continue
            for d, rec in self.graph.openings(node).items():
                if rec.state is not OpeningState.DOOR:
                    continue
                ux, uy = d.unit
                wx, wy = door_wall(self.graph.position(node), d, c.door_stand_m)
                dw = math.hypot(wx - x, wy - y)
                # Seen from in front only: at a grazing angle beams pass beside a wall's cells.
                if dw > c.door_watch_m or dw < 1e-6 or ((wx - x) * ux + (wy - y) * uy) / dw \
                        < math.cos(math.radians(c.door_watch_deg)):
                    continue
                t = np.arange(-_WATCH_HALF_M, _WATCH_HALF_M + 1e-9, 0.5 * grid.cell_m)
                qx, qy = wx - uy * t, wy + ux * t
                iy, ix, inside = grid.cells_of(qx, qy)
                if not inside.all():
                    continue
                wall = grid.log_odds[iy, ix] > occ
                in_view, through = grid.seen_through(self.pose, scan, qx, qy, 2 * grid.cell_m)
                seen = wall & in_view
                if seen.sum() < _WATCH_MIN_POINTS or \
                        (through & seen).sum() < c.door_open_share * seen.sum():
                    continue
                # Open: the band of the door's line turns free where seen (as the wait's).
                grid.clear_band_seen_through(self.pose, scan, (wx, wy), d.angle, (-0.1, 0.35),
                                             _DOOR_LINE_M)
                self.graph.mark(node, d, OpeningState.EXPLORED)

    def _note_door(self, perception: Perception) -> None:
        """Vision's door candidate ahead becomes a door node where the robot would stand."""
        j = perception.junction
        if not perception.door_candidate or j.kind is not JunctionKind.DEAD_END:
            return
        facing = Direction.from_angle(self.pose[2])
        ux, uy = facing.unit
        self._add_door(self.pose[0] + j.distance_m * ux, self.pose[1] + j.distance_m * uy, facing)

    def _start_door_search(self) -> None:
        """Search near the robot at once, or (every ``door_search_full_every``-th time) start a
        search of all the grid has seen, its first direction now and the others on the next
        free ticks."""
        grid = self.occupancy
        win = grid.window()
        if win is None:
            return
        self._searches += 1
        if self._searches % self.config.door_search_full_every:
            # Around the robot, where the grid changes most; now and then all of it.
            iy, ix = grid.cell_of(self.pose[0], self.pose[1])
            r = int(self.config.door_search_radius_m / grid.cell_m)
            win = (max(win[0], iy - r), min(win[1], iy + r), max(win[2], ix - r),
                   min(win[3], ix + r))
            self._door_facings = []
            self._search_doors(win, (EAST, WEST, NORTH, SOUTH))
        else:
            self._door_window, self._door_facings = win, [WEST, NORTH, SOUTH]
            self._search_doors(win, (EAST,))

    def _search_doors(self, win: tuple[int, int, int, int], facings: tuple[float, ...]) -> None:
        """Door-sized dead ends facing ``facings`` in the grid window ``win`` become door nodes
        (weak ones too, see :meth:`_add_door`)."""
        grid = self.occupancy
        if win[0] >= win[1] or win[2] >= win[3]:
            return
        d = self._door_rule
        x0, y0 = grid.centre_of(win[0], win[2])
        origin = (float(x0) - grid.cell_m / 2, float(y0) - grid.cell_m / 2)
        for p in find_pockets(grid.classes(win), origin, grid.cell_m, d.end_wall_min_m,
                              d.end_wall_max_m, d.side_wall_min_m, d.tolerance_m,
                              self.config.door_stand_m, d.wall_seen_fraction,
                              self.config.door_side_seen, self.config.door_wall_gap_m,
                              facings=facings, weak=True):
            self._add_door(p.xy[0], p.xy[1], Direction.from_angle(p.facing_rad), p.weak)

    def _add_door(self, x: float, y: float, facing: Direction, weak: bool = False) -> None:
        """A door node (kind dead end, one DOOR opening) unless one is known there already.

        Weak candidates are kept apart: a plain one is matched against plain ones only (so
        it stands where it was found), and retires a weak one near it (marked a dead end)."""
        near = [node for node in self.graph.nodes
                if facing in self.graph.openings(node)
                and math.dist(self.graph.position(node), (x, y)) < self.config.door_merge_m]
        plain = [node for node in near if node not in self.weak_doors]
        if plain or (weak and near):
            return
        node = self.graph.add_node(x, y, JunctionKind.DEAD_END, {facing: OpeningState.DOOR})
        if weak:
            self.weak_doors = self.weak_doors | {node}
        else:
            for old in near:          # weak ones: this is the same dead end, seen better
                if self.graph.opening(old, facing).state is OpeningState.DOOR:
                    self.graph.mark(old, facing, OpeningState.DEAD_END)
            self.weak_doors = self.weak_doors - set(near)
        self.bb.weak_doors = self.weak_doors
