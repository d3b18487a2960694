"""The task context: the seed's serial, PLC-like 10 Hz loop around a behaviour tree.

Each tick runs, in this order and nothing concurrently:

1. communicate: read the laser and odometry through the robot abstraction;
2. coordinate: laser vision turns the scan into one perception record; the world model (when a
   tree uses one) is updated; the tick's inputs go on the blackboard;
3. tick the tree: condition leaves read the perception, one motion skill writes ``command``, the
   safety guard writes ``command_safe``;
4. act: send ``command_safe`` (and a door request when a leaf asked for one);
5. log: status changes, the active behaviour, timing.

It runs against :class:`~mazebt.robot.protocol.Robot` only, so a real-robot adapter drops in.
"""

from __future__ import annotations

import gc
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import py_trees
from py_trees.common import Access, Status

from mazebt.bt import display, keys
from mazebt.motion.config import MotionConfig, load_motion_config
from mazebt.robot.config import RobotConfig, load_robot_config
from mazebt.robot.messages import STOP, BaseReference
from mazebt.robot.protocol import Robot


@dataclass
class StatusChange:
    tick: int
    time: float
    node: str
    old: str
    new: str


@dataclass
class TickRecord:
    """What happened in one tick (kept for logs and statistics). The tick's perception is on the
    blackboard (``perception``) until the next tick: a run's log holding every scan's record kept
    78 MB in a 2 608-tick run (peak RSS 206 -> 128 MB)."""

    tick: int
    time: float
    active: str
    command: BaseReference
    door_request: bool
    ms: dict[str, float]
    request: BaseReference = STOP  # what the task asked before the safety guard (``command``)
    feedback: str = ""             # the active leaf's feedback message


@dataclass
class SupervisorLog:
    ticks: list[TickRecord] = field(default_factory=list)
    changes: list[StatusChange] = field(default_factory=list)
    snapshots: list[tuple[int, float, str, str]] = field(default_factory=list)  # tick, t, active, text
    door_requests: int = 0
    finished: str | None = None  # why the tree ended the run itself (``task_done``), if it did

    def tick_ms(self) -> np.ndarray:
        return np.array([t.ms["total"] for t in self.ticks]) if self.ticks else np.zeros(1)


class Supervisor:
    """Runs a tree against a robot.

    Args:
        robot: any implementation of the robot protocol.
        root: the tree's root behaviour (built from YAML by :mod:`mazebt.bt.loader`).
        perceive: laser vision, ``perceive(scan, odometry) -> Perception`` (odometry read with
            the scan, or None).
        robot_config: limits, footprint and gains (default: the packaged robot.yaml).
        motion_config: motion-skill parameters (default: the packaged motion.yaml).
        world_model: optional :class:`~mazebt.world_model.model.WorldModel` (anything with
            ``update(perception, odometry, scan)``), called in the coordinate step; it publishes the
            pose estimate, the junction graph and the occupancy grid.
        snapshot: render a tree snapshot (text) whenever the active behaviour changes.

    Raises:
        ValueError: the tree has no ``safety_guard`` leaf (nothing would stop a wall contact).
    """

    def __init__(
        self,
        robot: Robot,
        root: py_trees.behaviour.Behaviour,
        perceive: Callable,
        robot_config: RobotConfig | None = None,
        motion_config: MotionConfig | None = None,
        world_model=None,
        snapshot: bool = True,
    ):
        self.robot = robot
        self.root = root
        self.perceive = perceive
        self.robot_config = robot_config or load_robot_config()
        self.motion_config = motion_config or load_motion_config()
        self.world_model = world_model
        self.snapshot = snapshot
        if not any(getattr(n, "TYPE", None) == "safety_guard" for n in root.iterate()):
            raise ValueError("the tree has no 'safety_guard' leaf, so nothing keeps the robot off "
                             "the walls; put one in a parallel beside the task (see trees/corridor.yaml)")
        self.bb = py_trees.blackboard.Client(name="Supervisor")
        for key in (keys.PERCEPTION, keys.ODOMETRY, keys.SCAN, keys.TIME, keys.ROBOT_CONFIG,
                    keys.MOTION_CONFIG, keys.COMMAND, keys.DOOR_REQUEST, keys.TASK_DONE):
            self.bb.register_key(key=key.name, access=Access.WRITE, remap_to="/" + key.name)
        self.bb.register_key(key=keys.COMMAND_SAFE.name, access=Access.WRITE,
                             remap_to="/" + keys.COMMAND_SAFE.name)
        self.bb.robot_config = self.robot_config
        self.bb.motion_config = self.motion_config
        self.bb.command = STOP
        self.bb.command_safe = STOP
        self.bb.door_request = False
        self.bb.task_done = None
        self.log = SupervisorLog()
        self._tracker = display.StatusTracker(root)
        # The task's leaves, in tree order (the tree is built once; the guard always runs).
        self._task_leaves = [(n, p) for n, p in self._tracker.nodes
                             if not n.children and getattr(n, "TYPE", "") != "safety_guard"]
        self._active = ""
        self.count = 0

    def tick(self) -> TickRecord:
        """One pass of the loop (without waiting for the next period)."""
        t0 = time.perf_counter()
        scan = self.robot.read_laser()
        odom = self.robot.read_odometry()
        t1 = time.perf_counter()
        perception = self.perceive(scan, odom) if scan is not None else None
        t2 = time.perf_counter()
        bb = self.bb
        bb.scan, bb.odometry, bb.perception = scan, odom, perception
        bb.time = self.robot.now()
        if self.world_model is not None and perception is not None:
            self.world_model.update(perception, odom, scan)
        t3 = time.perf_counter()
        # The root's own tick generator: py_trees' BehaviourTree would also walk the whole tree
        # for visitors every tick, and this loop has none.
        for _ in self.root.tick():
            pass
        t4 = time.perf_counter()
        cmd = bb.command_safe
        request = bb.command
        self.robot.send_base_reference(cmd)
        door = bool(bb.door_request)
        if door:
            self.robot.send_open_door_request()
            self.log.door_requests += 1
            bb.door_request = False
        t5 = time.perf_counter()
        active, feedback = self._record_changes()
        ms = {"io": (t1 - t0) * 1e3, "vision": (t2 - t1) * 1e3, "world_model": (t3 - t2) * 1e3,
              "tree": (t4 - t3) * 1e3, "act": (t5 - t4) * 1e3}
        ms["total"] = sum(ms.values())
        record = TickRecord(self.count, bb.time, active, cmd, door, ms, request, feedback)
        self.log.ticks.append(record)
        self.count += 1
        return record

    def run(self, max_ticks: int | None = None, on_tick: Callable[[TickRecord], None] | None = None,
            ) -> SupervisorLog:
        """Tick at the robot's control rate until the robot is no longer ok, a leaf has set
        ``task_done``, or ``max_ticks``."""
        period = self.robot_config.period
        # Everything built so far (tree, configs, imported modules) lives as long as the loop:
        # move it out of the collector's reach, so a full collection mid-run walks only what
        # the loop itself made (unfrozen, a full one took 40 ms, eight control ticks' budget).
        # Only the young generations are collected first: a full collection of everything
        # imported took 31 ms, a tenth of a whole corridor run; old garbage frozen with the rest
        # is collected after the loop, when it is unfrozen.
        gc.collect(1)
        gc.freeze()
        try:
            while self.robot.ok() and (max_ticks is None or self.count < max_ticks):
                record = self.tick()
                if on_tick is not None:
                    on_tick(record)
                if self.bb.task_done:
                    # A leaf ended the attempt (e.g. the solver found no way out).
                    self.log.finished = str(self.bb.task_done)
                    break
                self.robot.wait(period)
        finally:
            # Whatever ends the loop (an error, Ctrl-C), a real base would keep driving on
            # its last reference: stop it.
            self.robot.send_base_reference(STOP)
            gc.unfreeze()
        return self.log

    def _record_changes(self) -> tuple[str, str]:
        """Log the status changes of this tick; the active behaviour's path and feedback."""
        tick, now = self.count, self.bb.time
        for path, old, new in self._tracker.changes():
            self.log.changes.append(StatusChange(tick, now, path, old.value, new.value))
        # The guard always runs; the active behaviour is the task's running leaf.
        active, feedback = "", ""
        for node, path in self._task_leaves:
            if node.status == Status.RUNNING:
                active, feedback = path, node.feedback_message
                break
        if active != self._active:
            self._active = active
            if self.snapshot:
                text = display.text(self.root, status=True, unicode=True)
                self.log.snapshots.append((tick, now, active, text))
        return active, feedback
