"""Door handling after the course's rule: stand still near the door, ask, wait, drive through.

A door request only works when the base's commanded velocity is zero, so the door subtree is
``stop -> request_door -> wait_door_open``; the wait has a timeout on the robot's clock and fails
so the tree can move on (and the solver marks the place a dead end).
"""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from mazebt.bt import keys
from mazebt.bt.leaf import Leaf, Param
from mazebt.bt.registry import register
from mazebt.motion.corridor import front_distance
from mazebt.robot.messages import STOP
from mazebt.runs import true_runs
from mazebt.solving.frontier import plan_to
from mazebt.vision.perception import JunctionKind, Opening
from mazebt.world_model.junction_graph import OpeningState
from mazebt.world_model.frames import transform_points
from mazebt.world_model.model import door_wall, load_world_model_config

_PAST_LINE_M = 0.1   # a path end this far past where the door stood is on its far side (its
                     # thickness plus a cell)


@register
class RequestDoor(Leaf):
    """Ask for the door ahead to open (sent by the supervisor this tick); SUCCESS at once."""

    TYPE = "request_door"
    WRITES = (keys.DOOR_REQUEST, keys.COMMAND)

    def update(self) -> Status:
        self.set("command", STOP)
        self.set("door_request", True)
        return Status.SUCCESS


@register
class AskInPassing(Leaf):
    """Ask once for each door candidate the robot passes within reach of, its end wall in
    view; RUNNING always.

    Asking costs one control tick of zero command (the base loses about 0.1 m/s), and the
    course's door opens for a robot wholly within 1.3 m of it, whatever it is doing. The world
    model sees a candidate's end wall slide away while it is in view and marks it opened, so
    the robot need not drive into the pocket, turn, stop and wait to find out. Put it after the
    task and before the safety guard in a parallel.
    """

    TYPE = "ask_in_passing"
    READS = (keys.POSE, keys.GRAPH, keys.ROBOT_CONFIG)
    WRITES = (keys.COMMAND, keys.DOOR_REQUEST)
    PARAMS = (Param("reach_m", float, 1.2, "every footprint corner this near the end wall's "
                    "middle (the course's 1.3 m, less a margin) [m]", minimum=0.0),
              Param("view", float, 1.6, "... and at most this far off the heading, so the "
                    "laser sees it slide [rad]", minimum=0.0))

    def __init__(self, name: str | None = None, remap: dict | None = None, **params) -> None:
        super().__init__(name, remap, **params)
        self._asked: set[str] = set()
        self._stand_m = load_world_model_config().door_stand_m   # where the end wall lies

    def update(self) -> Status:
        pose, graph, robot = self.get("pose"), self.get("graph"), self.get("robot_config")
        if pose is None or graph is None or robot is None:
            return Status.RUNNING
        x, y, a = pose
        c, s = math.cos(a), math.sin(a)
        corners = [(x + c * u - s * v, y + s * u + c * v) for u, v in robot.footprint.corners()]
        for node in graph.nodes:
            if node in self._asked or graph.kind(node) is not JunctionKind.DEAD_END:
                continue
            for d, rec in graph.openings(node).items():
                if rec.state is not OpeningState.DOOR:
                    continue
                wx, wy = door_wall(graph.position(node), d, self._stand_m)
                if any(math.hypot(wx - qx, wy - qy) > self.p.reach_m for qx, qy in corners):
                    continue
                if abs(math.remainder(math.atan2(wy - y, wx - x) - a, math.tau)) > self.p.view:
                    continue
                self._asked.add(node)
                self.set("command", STOP)
                self.set("door_request", True)
                self.feedback_message = f"asked in passing at {node}"
                return Status.RUNNING
        return Status.RUNNING


@register
class WaitDoorOpen(Leaf):
    """Stand still until the way ahead opens; FAILURE after ``timeout`` seconds.

    The door counts as open when the decision point ahead is no longer a dead end (or the front
    is open), or when the free distance toward the door has grown by ``opened_by`` since the wait
    began (a door that opens onto another dead end or a bend). Toward the door is the door
    candidate's facing when the frontier solver targets one (a robot held short of turning
    square to the door still sees it open), else straight ahead.

    It also counts as open when, anywhere in the scan, ``slid_beams`` neighbouring beams that
    hit something within ``slid_near_m`` when the wait began now reach ``opened_by`` farther (or
    find no return): the robot stands still, so only a door sliding away changes the scan. That
    sees a door start to slide within a few ticks, wherever it is (a request opens any door the
    whole robot is within 1.3 m of, not only the candidate aimed at), so a short ``timeout``
    tells a wall from a door.

    However it was seen opening, it then waits, facing the door, until the occupancy grid sees
    the way through (the frontier planner, with its clearances, finds a path past where the
    door stood), at most ``slid_settle_s``; meanwhile the cells of the door's line that the
    scan sees through are set free at once (``door_line_m``). The grid needs
    about ten scans to see a wall cell free, and a robot that left at once planned with the door
    still closed on its map and drove away from it (gen_maze_59, seed 1: the free distance grew
    1.2 s after the request, the door's cells stayed occupied and the run ended ``no_exit``).
    Without a grid (the junction-graph trees) the free distance or the junction ends the wait
    at once, and a slide seen in the scan after ``slid_settle_s``.
    """

    TYPE = "wait_door_open"
    READS = (keys.PERCEPTION, keys.TIME, keys.TARGET, keys.POSE, keys.SCAN, keys.OCCUPANCY)
    WRITES = (keys.COMMAND,)
    PARAMS = (Param("timeout", float, 8.0, "seconds to wait before giving up", minimum=0.0),
              Param("opened_by", float, 0.3, "growth of the free distance ahead that means the "
                    "door opened [m]", minimum=0.0),
              Param("half_width", float, 0.15, "half width of the band straight ahead whose "
                    "nearest return is the free distance [m]", minimum=0.0),
              Param("slid_beams", int, 5, "this many neighbouring beams reaching opened_by "
                    "farther than when the wait began mean a door slid away (0: off)",
                    minimum=0),
              Param("slid_near_m", float, 2.0, "... counting only beams that first hit "
                    "something this near (a door the request can open) [m]", minimum=0.0),
              Param("slid_settle_s", float, 3.5, "once a door is seen opening, wait at most this "
                    "long for the map to see the way through it (no timeout meanwhile) [s]",
                    minimum=0.0),
              Param("door_line_m", float, 0.8, "meanwhile the cells of the door's line (this far "
                    "either side of the way toward it, from 0.1 m before where it stood to "
                    "opened_by past) that the scan sees through are free at once in the map, not "
                    "after ten scans (0: off) [m]", minimum=0.0))

    def initialise(self) -> None:
        self._start = self.get("time", 0.0)
        self._front0 = self._front()
        scan = self.get("scan")
        self._ranges0 = None if scan is None else self._ranges(scan)
        self._slid_at: float | None = None
        self._open_at: float | None = None

    @staticmethod
    def _ranges(scan) -> np.ndarray:
        """The scan's ranges, inf where a beam has no valid return."""
        return np.where(scan.valid, scan.ranges, np.inf)

    def _slid(self) -> int:
        """The longest run of neighbouring beams that now reach ``opened_by`` farther than at
        the start of the wait, among those that first hit within ``slid_near_m``."""
        scan = self.get("scan")
        r0 = self._ranges0
        if self.p.slid_beams == 0 or scan is None or r0 is None or len(scan.ranges) != len(r0):
            return 0
        grown = (r0 <= self.p.slid_near_m) & (self._ranges(scan) >= r0 + self.p.opened_by)
        if not grown.any():
            return 0
        starts, stops = true_runs(grown)
        return int(np.max(stops - starts))

    def _front(self) -> float | None:
        perception = self.get("perception")
        if perception is None or perception.points is None:
            return None
        pts = perception.points
        target, pose = self.get("target"), self.get("pose")
        if target is not None and target.door is not None and pose is not None:
            # The points in the frame turned so that the door's direction is its x axis.
            pts = transform_points((0.0, 0.0, pose[2] - target.door.facing_rad), pts)
        return front_distance(pts, self.p.half_width)

    def _toward(self) -> float | None:
        """The map-frame direction toward the door: the targeted candidate's facing, else the
        heading (None without a pose)."""
        target, pose = self.get("target"), self.get("pose")
        if pose is None:
            return None
        return target.door.facing_rad if target is not None and target.door is not None \
            else pose[2]

    def _map_through(self) -> bool | None:
        """Whether the occupancy grid sees the way through the door: the frontier planner
        (its clearances) finds a path from the robot past the door's line toward the point
        ``opened_by`` beyond where the door stood. None without a grid, a pose or a door seen
        in the band toward it when the wait began."""
        grid, pose, toward = self.get("occupancy"), self.get("pose"), self._toward()
        if grid is None or pose is None or toward is None or not self._door_seen():
            return None
        c, s = math.cos(toward), math.sin(toward)
        beyond = self._front0 + self.p.opened_by
        found = plan_to(grid, pose[:2], (pose[0] + c * beyond, pose[1] + s * beyond))
        if found is None:
            return False
        end = found.path[-1]
        return (end[0] - pose[0]) * c + (end[1] - pose[1]) * s >= self._front0 + _PAST_LINE_M

    def _door_seen(self) -> bool:
        """Whether the wait began with the door in the band toward it (a finite free distance:
        the door's line is known)."""
        return self._front0 is not None and math.isfinite(self._front0)

    def _clear_door_line(self) -> None:
        """The cells of the door's line the scan sees through: free in the map at once."""
        grid, scan, pose, toward = self.get("occupancy"), self.get("scan"), self.get("pose"), \
            self._toward()
        if grid is None or scan is None or pose is None or toward is None or \
                not self._door_seen() or self.p.door_line_m <= 0:
            return
        grid.clear_band_seen_through(pose, scan, pose[:2], toward,
                                     (max(0.0, self._front0 - 0.1),
                                      self._front0 + self.p.opened_by), self.p.door_line_m)

    def _opened(self, now: float, how: str) -> Status:
        """The door was seen opening (``how``): SUCCESS once the map sees the way through (or
        without a map), else RUNNING until ``slid_settle_s`` after it was first seen."""
        if self._open_at is None:
            self._open_at = now if self._slid_at is None else self._slid_at
        self._clear_door_line()
        through = self._map_through()
        if through is None or through:
            self.feedback_message = how
            return Status.SUCCESS
        if now - self._open_at >= self.p.slid_settle_s:
            self.feedback_message = f"{how}; the map not through it in {self.p.slid_settle_s} s"
            return Status.SUCCESS
        self.feedback_message = f"{how}, {now - self._open_at:.1f} s: waiting for the map"
        return Status.RUNNING

    def update(self) -> Status:
        self.set("command", STOP)
        now = self.get("time", 0.0)
        perception = self.get("perception")
        if perception is not None:
            j = perception.junction
            if j.kind is not JunctionKind.DEAD_END and not perception.door_candidate and (
                    j.kind is JunctionKind.CORRIDOR or Opening.FRONT in j.openings):
                return self._opened(now, "door open")
        front = self._front()
        if front is not None and self._door_seen() and front >= self._front0 + self.p.opened_by:
            return self._opened(now, f"door open: {front:.2f} m free ahead")
        if self._open_at is not None:
            # Seen open before (the way ahead may close again as the door's edge passes).
            return self._opened(now, "door open")
        if self._slid_at is None and self.p.slid_beams and self._slid() >= self.p.slid_beams:
            self._slid_at = now
        if self._slid_at is not None:
            self._clear_door_line()
            if self._map_through() or now - self._slid_at >= self.p.slid_settle_s:
                self.feedback_message = "door open: seen sliding"
                return Status.SUCCESS
            self.feedback_message = f"door sliding open, {now - self._slid_at:.1f} s"
            return Status.RUNNING
        waited = now - self._start
        if waited >= self.p.timeout:
            self.feedback_message = f"no door opened in {self.p.timeout:.0f} s"
            return Status.FAILURE
        self.feedback_message = f"waiting {waited:.1f} s"
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        self.set("command", STOP)
