"""Door handling after the course's rule: stand still near the door, ask, wait, drive through.

A door request only works when the base's commanded velocity is zero, so the door subtree is
``stop -> request_door -> wait_door_open``; the wait has a timeout on the robot's clock and fails
so the tree can move on (and the solver marks the place a dead end).
"""

from __future__ import annotations

from py_trees.common import Status

from mazebt.bt import keys
from mazebt.bt.leaf import Leaf, Param
from mazebt.bt.registry import register
from mazebt.motion.corridor import front_distance
from mazebt.robot.messages import STOP
from mazebt.vision.perception import JunctionKind, Opening
from mazebt.world_model.frames import transform_points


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
class WaitDoorOpen(Leaf):
    """Stand still until the way ahead opens; FAILURE after ``timeout`` seconds.

    The door counts as open when the decision point ahead is no longer a dead end (or the front
    is open), or when the free distance toward the door has grown by ``opened_by`` since the wait
    began (a door that opens onto another dead end or a bend). Toward the door is the door
    candidate's facing when the frontier solver targets one (a robot held short of turning
    square to the door still sees it open), else straight ahead.
    """

    TYPE = "wait_door_open"
    READS = (keys.PERCEPTION, keys.TIME, keys.TARGET, keys.POSE)
    WRITES = (keys.COMMAND,)
    PARAMS = (Param("timeout", float, 8.0, "seconds to wait before giving up", minimum=0.0),
              Param("opened_by", float, 0.3, "growth of the free distance ahead that means the "
                    "door opened [m]", minimum=0.0),
              Param("half_width", float, 0.15, "half width of the band straight ahead whose "
                    "nearest return is the free distance [m]", minimum=0.0))

    def initialise(self) -> None:
        self._start = self.get("time", 0.0)
        self._front0 = self._front()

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

    def update(self) -> Status:
        self.set("command", STOP)
        perception = self.get("perception")
        if perception is not None:
            j = perception.junction
            if j.kind is not JunctionKind.DEAD_END and not perception.door_candidate and (
                    j.kind is JunctionKind.CORRIDOR or Opening.FRONT in j.openings):
                self.feedback_message = "door open"
                return Status.SUCCESS
        front = self._front()
        if front is not None and self._front0 is not None and \
                front >= self._front0 + self.p.opened_by:
            self.feedback_message = f"door open: {front:.2f} m free ahead"
            return Status.SUCCESS
        waited = self.get("time", 0.0) - self._start
        if waited >= self.p.timeout:
            self.feedback_message = f"no door opened in {self.p.timeout:.0f} s"
            return Status.FAILURE
        self.feedback_message = f"waiting {waited:.1f} s"
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        self.set("command", STOP)
