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

import py_trees
from py_trees.common import Access

from mazebt import yamlsource
from mazebt.bt import keys
from mazebt.validate import Checker
from mazebt.robot.messages import Odometry
from mazebt.vision.perception import Perception, Quality
from mazebt.world_model.junction_graph import GraphConfig, JunctionGraph
from mazebt.world_model.localisation import Localiser
from mazebt.world_model.motion_model import wrap_angle

WORLD_ANGLE = math.pi / 2
DEFAULT_PATH = Path(str(resources.files("mazebt.world_model") / "world_model.yaml"))


def snap(a: float, w: float = WORLD_ANGLE) -> float:
    """The multiple of ``w`` nearest to ``a``."""
    return w * round(a / w)


@dataclass(frozen=True)
class WorldModelConfig:
    localisation: bool
    compass_gain: float
    fix_sigma_m: float


def load_world_model_config(path: str | Path | None = None) -> WorldModelConfig:
    """Load and validate ``world_model.yaml`` (the packaged defaults when ``path`` is None)."""
    return _load(Path(path)) if path is not None else _default()


@functools.lru_cache(maxsize=1)
def _default() -> WorldModelConfig:
    return _load(DEFAULT_PATH)


def _load(path: Path) -> WorldModelConfig:
    data, source = yamlsource.load(path)
    c = Checker(source)
    top = c.mapping((), data, ["localisation", "compass_gain", "fix_sigma_m"])
    c.raise_if_any()
    if not isinstance(top["localisation"], bool):
        c.fail(("localisation",), "expected true or false")
    gain = c.number(("compass_gain",), top["compass_gain"], minimum=0.0, maximum=1.0)
    sigma = c.number(("fix_sigma_m",), top["fix_sigma_m"], positive=True)
    c.raise_if_any()
    return WorldModelConfig(top["localisation"], gain, sigma)


class WorldModel:
    """Pose estimate, odometry path length and junction graph, published on the blackboard.

    Args:
        config: world-model settings (the packaged ``world_model.yaml`` when None).
        graph_config: junction-graph settings (the packaged defaults when None).
        localiser: an EKF localiser to use (one is made from ``localisation.yaml`` when the
            config enables localisation and none is given).
    """

    WRITES = (keys.POSE, keys.POSE_COVARIANCE, keys.ODOMETRY_M, keys.GRAPH, keys.WALL_MAP)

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

    def update(self, perception: Perception, odometry: Odometry | None, _bb=None) -> None:
        """One coordinate step: predict from odometry, correct with the compass or the EKF."""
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
        self.bb.pose = self.pose
        self.bb.odometry_m = self.odometry_m
