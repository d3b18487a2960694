"""The supervisor against a fake robot: no simulator, which shows a real-robot adapter drops in.

The fake robot plays back scripted scans and odometry through the :class:`Robot` protocol and
records everything the supervisor does to it; the fake perception, world model and leaves append
to the same event list, so the order of one tick can be checked step by step.
"""

from __future__ import annotations

import math

import py_trees
import pytest
from py_trees.common import Status

from leafkit import perception, scan_corridor
from mazebt.bt import keys
from mazebt.bt.leaf import Leaf
from mazebt.bt.leaves.motion import SafetyGuard
from mazebt.bt.loader import build, load_tree
from mazebt.harness import resolve_tree
from mazebt.robot.config import load_robot_config
from mazebt.robot.messages import STOP, BaseReference, Odometry
from mazebt.robot.protocol import Robot
from mazebt.supervisor import Supervisor
from mazebt.vision import Vision
from mazebt.vision.perception import JunctionKind

MS_KEYS = {"io", "vision", "world_model", "tree", "act", "total"}
PERIOD = load_robot_config().period


class FakeRobot:
    """Plays back one scan and odometry per tick; records what it is sent.

    Args:
        events: the shared event log (appended in call order).
        scans: scan per tick (the last one repeats).
        ticks_ok: ``ok()`` is True for this many ticks (None: always).
    """

    def __init__(self, events: list, scans=None, ticks_ok: int | None = None):
        self.events = events
        self.scans = scans or [scan_corridor(1.0)]
        self.ticks_ok = ticks_ok
        self.t = 0.0
        self.k = 0             # ticks elapsed (advanced by wait)
        self.sent: list[BaseReference] = []
        self.door_requests = 0
        self.waits: list[float] = []

    def ok(self) -> bool:
        return self.ticks_ok is None or self.k < self.ticks_ok

    def read_laser(self):
        self.events.append("read_laser")
        return self.scans[min(self.k, len(self.scans) - 1)]

    def read_odometry(self):
        self.events.append("read_odometry")
        # Drives along x at 0.1 m per tick.
        return Odometry(0.1 * self.k, 0.0, 0.0, self.t)

    def send_base_reference(self, reference: BaseReference) -> None:
        self.events.append("send_base_reference")
        self.sent.append(reference)

    def send_open_door_request(self) -> None:
        self.events.append("send_open_door_request")
        self.door_requests += 1

    def wait(self, period: float) -> None:
        self.events.append("wait")
        self.waits.append(period)
        self.k += 1
        self.t += period

    def now(self) -> float:
        return self.t


class FakeWorldModel:
    def __init__(self, events: list):
        self.events = events
        self.calls: list[tuple] = []

    def update(self, perception, odometry, scan) -> None:
        self.events.append("world_model")
        self.calls.append((perception, odometry, scan))


class Recorder(Leaf):
    """Task leaf: notes the tick, what it saw, asks for ``ask``; door request on chosen ticks."""

    TYPE = "test_recorder"
    READS = (keys.PERCEPTION, keys.ODOMETRY, keys.TIME)
    WRITES = (keys.COMMAND, keys.DOOR_REQUEST)

    def __init__(self, events: list, ask: BaseReference, door_on: tuple[int, ...] = (),
                 name: str = "Task"):
        super().__init__(name)
        self.events, self.ask, self.door_on = events, ask, door_on
        self.seen: list[tuple] = []
        self.door_seen: list[bool] = []
        self.n = 0

    def update(self) -> Status:
        self.events.append("tree")
        self.seen.append((self.get("perception"), self.get("odometry"), self.get("time")))
        self.set("command", self.ask)
        if self.n in self.door_on:
            self.set("door_request", True)
        self.n += 1
        return Status.RUNNING


class FakeGuard(Leaf):
    """Counts as the safety guard (TYPE) and halves the command, so sent != asked is visible."""

    TYPE = "safety_guard"
    READS = (keys.COMMAND,)
    WRITES = (keys.COMMAND_SAFE,)

    def update(self) -> Status:
        c = self.get("command")
        self.set("command_safe", BaseReference(c.vx / 2, c.vy / 2, c.omega / 2))
        return Status.RUNNING


class Steps(Leaf):
    """RUNNING for ``n`` ticks, then SUCCESS."""

    TYPE = "test_steps"

    def __init__(self, name: str, n: int):
        super().__init__(name)
        self.n, self.k = n, 0

    def update(self) -> Status:
        self.k += 1
        return Status.RUNNING if self.k <= self.n else Status.SUCCESS


def parallel(*children) -> py_trees.behaviour.Behaviour:
    policy = py_trees.common.ParallelPolicy.SuccessOnOne()
    return py_trees.composites.Parallel("Pico", policy=policy, children=list(children))


def make(events, task=None, guard=None, world_model=None, perceive=None, **robot_kw):
    robot = FakeRobot(events, **robot_kw)
    task = task or Recorder(events, BaseReference(0.4, 0.0, 0.2))
    guard = guard or FakeGuard("Safety")
    percepts: list = []

    def fake_perceive(scan, odometry):
        events.append("perceive")
        p = perception(JunctionKind.CORRIDOR, distance=float(len(percepts)))
        percepts.append((scan, p))
        return p

    sup = Supervisor(robot, parallel(task, guard), perceive or fake_perceive,
                     world_model=world_model)
    return sup, robot, task, percepts


def test_fake_robot_satisfies_the_protocol():
    assert isinstance(FakeRobot([]), Robot)


def test_one_tick_runs_its_steps_in_order():
    events: list = []
    wm = FakeWorldModel(events)
    sup, robot, task, percepts = make(events, world_model=wm)
    sup.tick()
    assert events == ["read_laser", "read_odometry", "perceive", "world_model", "tree",
                      "send_base_reference"]


def test_the_tree_sees_this_ticks_inputs():
    events: list = []
    wm = FakeWorldModel(events)
    sup, robot, task, percepts = make(events, world_model=wm)
    for _ in range(3):
        sup.tick()
        robot.wait(PERIOD)
    # Perception from this tick's scan, this tick's odometry and clock.
    for k, (p, odom, t) in enumerate(task.seen):
        assert percepts[k][0] is robot.scans[0]
        assert p is percepts[k][1]
        assert odom == Odometry(0.1 * k, 0.0, 0.0, pytest.approx(k * PERIOD))
        assert t == pytest.approx(k * PERIOD)
        assert wm.calls[k] == (percepts[k][1], odom, robot.scans[0])


def test_it_sends_command_safe_not_command():
    events: list = []
    sup, robot, task, _ = make(events)
    rec = sup.tick()
    assert robot.sent == [BaseReference(0.2, 0.0, 0.1)]
    assert rec.command == BaseReference(0.2, 0.0, 0.1)
    assert sup.bb.command == BaseReference(0.4, 0.0, 0.2)  # the request stayed unsent


def test_the_real_guard_stops_a_drive_into_a_wall_and_that_is_what_is_sent():
    """A wall 0.14 m ahead (4 cm off the footprint's front): the task asks full speed ahead, the
    real guard's answer is what goes out."""
    events: list = []
    wall = scan_corridor(1.0, front=0.14)
    task = Recorder(events, BaseReference(0.5, 0.0, 0.0))
    sup, robot, _, _ = make(events, task=task, guard=SafetyGuard(name="Safety"), scans=[wall])
    for _ in range(3):
        sup.tick()
        robot.wait(PERIOD)
    assert len(robot.sent) == 3
    assert all(cmd.vx < 0.5 for cmd in robot.sent)
    assert robot.sent[-1] == sup.bb.command_safe
    assert robot.sent[-1].vx <= 0.05


def test_door_request_is_sent_once_and_reset():
    events: list = []
    task = Recorder(events, BaseReference(), door_on=(1,))
    sup, robot, _, _ = make(events, task=task)
    records = []
    for _ in range(4):
        records.append(sup.tick())
        robot.wait(PERIOD)
    assert robot.door_requests == 1
    assert sup.log.door_requests == 1
    assert [r.door_request for r in records] == [False, True, False, False]
    assert sup.bb.door_request is False
    # The request goes out after the base reference of the same tick.
    tick1 = events[events.index("wait") + 1:]
    tick1 = tick1[:tick1.index("wait")]
    assert tick1[-2:] == ["send_base_reference", "send_open_door_request"]


def test_a_tree_without_a_safety_guard_is_refused():
    events: list = []
    root = parallel(Recorder(events, STOP), Steps("Other", 3))
    with pytest.raises(ValueError, match="safety_guard"):
        Supervisor(FakeRobot(events), root, lambda s, o: perception())


def test_per_tick_timing_statistics():
    events: list = []
    sup, robot, _, _ = make(events)
    for _ in range(5):
        rec = sup.tick()
        robot.wait(PERIOD)
        assert set(rec.ms) == MS_KEYS
        assert all(v >= 0.0 for v in rec.ms.values())
        parts = sum(v for k, v in rec.ms.items() if k != "total")
        assert rec.ms["total"] == pytest.approx(parts)
    ms = sup.log.tick_ms()
    assert ms.shape == (5,)
    assert list(ms) == [t.ms["total"] for t in sup.log.ticks]
    assert [t.tick for t in sup.log.ticks] == [0, 1, 2, 3, 4]


def test_status_changes_and_snapshots_follow_the_active_behaviour():
    events: list = []
    seq = py_trees.composites.Sequence("Task", memory=True,
                                       children=[Steps("A", 2), Steps("B", 100)])
    sup, robot, _, _ = make(events, task=seq)
    active = []
    for _ in range(5):
        active.append(sup.tick().active)
        robot.wait(PERIOD)
    assert active == ["Pico/Task/A"] * 2 + ["Pico/Task/B"] * 3
    # One snapshot per change of the active behaviour (the first counts as a change).
    snaps = sup.log.snapshots
    assert [(s[0], s[2]) for s in snaps] == [(0, "Pico/Task/A"), (2, "Pico/Task/B")]
    assert snaps[1][1] == pytest.approx(2 * PERIOD)
    assert "A" in snaps[1][3] and "B" in snaps[1][3]
    changes = [(c.tick, c.node, c.old, c.new) for c in sup.log.changes]
    assert (0, "Pico/Task/A", "INVALID", "RUNNING") in changes
    assert (2, "Pico/Task/A", "RUNNING", "SUCCESS") in changes
    assert (2, "Pico/Task/B", "INVALID", "RUNNING") in changes
    # Nothing changes in the ticks where B keeps running.
    assert not [c for c in changes if c[0] in (3, 4)]


def test_no_snapshots_when_disabled():
    events: list = []
    robot = FakeRobot(events)
    sup = Supervisor(robot, parallel(Recorder(events, STOP), FakeGuard("Safety")),
                     lambda s, o: perception(), snapshot=False)
    sup.tick()
    assert sup.log.snapshots == []
    assert sup.log.ticks[0].active == "Pico/Task"


def test_run_stops_when_the_robot_is_no_longer_ok_and_sends_a_final_stop():
    events: list = []
    sup, robot, task, _ = make(events, ticks_ok=4)
    log = sup.run()
    assert len(log.ticks) == 4 and sup.count == 4
    assert robot.waits == [PERIOD] * 4
    assert len(robot.sent) == 5
    assert robot.sent[:4] == [BaseReference(0.2, 0.0, 0.1)] * 4
    assert robot.sent[-1] == STOP
    assert events[-1] == "send_base_reference"


def test_run_respects_max_ticks_and_reports_each_tick():
    events: list = []
    sup, robot, _, _ = make(events)
    seen = []
    log = sup.run(max_ticks=3, on_tick=lambda r: seen.append(r.tick))
    assert seen == [0, 1, 2]
    assert len(log.ticks) == 3
    assert robot.sent[-1] == STOP


def test_a_missing_scan_skips_vision_and_the_world_model():
    events: list = []
    wm = FakeWorldModel(events)
    sup, robot, task, _ = make(events, world_model=wm, scans=[None])
    rec = sup.tick()
    assert "perceive" not in events and "world_model" not in events
    assert sup.bb.perception is None
    assert task.seen[0][0] is None


def test_the_shipped_corridor_tree_runs_on_the_fake_robot():
    """A real tree with real vision on scripted scans: the adapter is all a real robot needs."""
    events: list = []
    robot = FakeRobot(events, scans=[scan_corridor(1.0)])
    py_trees.blackboard.Blackboard.clear()
    root = build(load_tree(resolve_tree("corridor")), clock=robot.now)
    sup = Supervisor(robot, root, Vision())
    log = sup.run(max_ticks=10)
    assert len(log.ticks) == 10
    assert log.ticks[-1].active.endswith("FollowCorridor")
    # Following an open corridor: forward, no wall in reach, no door request.
    assert robot.sent[-2].vx > 0.05
    assert abs(robot.sent[-2].vy) < 0.05
    assert robot.sent[-1] == STOP
    assert robot.door_requests == 0
    assert all(math.isfinite(t.ms["total"]) for t in log.ticks)


class Boom(Leaf):
    """Drives on for ``n`` ticks, then raises (a bug in robot software)."""

    TYPE = "test_boom"
    WRITES = (keys.COMMAND,)

    def __init__(self, n: int, exc: type[BaseException] = RuntimeError):
        super().__init__("Task")
        self.n, self.exc, self.k = n, exc, 0

    def update(self) -> Status:
        self.k += 1
        if self.k > self.n:
            raise self.exc("bug in a leaf")
        self.set("command", BaseReference(0.4, 0.0, 0.0))
        return Status.RUNNING


@pytest.mark.parametrize("exc", [RuntimeError, KeyboardInterrupt])
def test_run_stops_the_base_when_a_tick_raises(exc):
    events: list = []
    sup, robot, _, _ = make(events, task=Boom(2, exc))
    with pytest.raises(exc):
        sup.run(max_ticks=10)
    assert robot.sent[:2] == [BaseReference(0.2, 0.0, 0.0)] * 2
    assert robot.sent[-1] == STOP
