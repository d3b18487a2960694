"""The world model the supervisor keeps: the pose in the map frame and the junction graph.

The map frame is the odometry frame turned so its axes lie along the maze's walls (the compass's
first reading fixes the turn). Each tick the odometry increment is applied with the map heading,
and the compass pulls the heading back onto the world grid::

    a_map <- snap(a_map + e_z) - e_z        snap(.) = nearest multiple of the world angle

so heading drift cannot build up while walls are in view (the seed's compass, used as a heading
sensor). Position drift remains; the localisation (EKF on wall landmarks) removes it when enabled.
"""

from __future__ import annotations

import math

import py_trees
from py_trees.common import Access

from mazebt.bt import keys
from mazebt.robot.messages import Odometry
from mazebt.vision.perception import Perception, Quality
from mazebt.world_model.junction_graph import GraphConfig, JunctionGraph
from mazebt.world_model.motion_model import wrap_angle

WORLD_ANGLE = math.pi / 2


def snap(a: float, w: float = WORLD_ANGLE) -> float:
    """The multiple of ``w`` nearest to ``a``."""
    return w * round(a / w)


class WorldModel:
    """Pose estimate, odometry path length and junction graph, published on the blackboard.

    Args:
        graph_config: junction-graph settings (the packaged defaults when None).
        compass_gain: fraction of the compass's heading correction applied per tick (0..1).
        localiser: optional EKF localiser (``mazebt.world_model.localisation``) that refines the
            pose from wall landmarks; when given, its estimate is the published pose.
    """

    WRITES = (keys.POSE, keys.ODOMETRY_M, keys.GRAPH)

    def __init__(self, graph_config: GraphConfig | None = None, compass_gain: float = 1.0,
                 localiser=None):
        self.graph = JunctionGraph(graph_config)
        self.compass_gain = compass_gain
        self.localiser = localiser
        self.pose: tuple[float, float, float] | None = None
        self.turn = 0.0  # map frame = odometry frame turned by this [rad]
        self.odometry_m = 0.0
        self._last: Odometry | None = None
        self.bb = py_trees.blackboard.Client(name="WorldModel")
        for key in self.WRITES:
            self.bb.register_key(key=key.name, access=Access.WRITE, remap_to="/" + key.name)
        self.bb.graph = self.graph

    def update(self, perception: Perception, odometry: Odometry | None, _bb=None) -> None:
        """One coordinate step: dead reckoning with the compass-held heading."""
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
            self._turn = wrap_angle(a0 - odometry.a)
            c, s = math.cos(self._turn), math.sin(self._turn)
            self.pose = (c * odometry.x - s * odometry.y, s * odometry.x + c * odometry.y, a0)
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
            if trusted:
                a = wrap_angle(a + self.compass_gain * wrap_angle(snap(a + e_z) - e_z - a))
            self.pose = (x, y, a)
            self.odometry_m += math.hypot(dx, dy)
        self._last = odometry
        if self.localiser is not None:
            self.pose = self.localiser.step(self.pose, perception, odometry)
        self.bb.pose = self.pose
        self.bb.odometry_m = self.odometry_m
