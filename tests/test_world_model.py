"""The world model: compass-held heading, dead reckoning from odometry increments, path length,
and the hand-over to a localiser.

No simulator: perceptions come from leafkit with chosen misalignments, odometry is scripted. The
compass tests switch localisation off (``WorldModelConfig(localisation=False, ...)``); the grid
invariant checked there: with a trusted compass reading e_z, the published heading a_map
satisfies a_map + e_z = k * pi/2 (the robot turned by e_z would lie along the walls).
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import py_trees
import pytest
from py_trees.common import Access

from leafkit import perception
from mazebt.robot.messages import Odometry
from mazebt.vision.perception import Quality
from mazebt.world_model.junction_graph import JunctionGraph
from mazebt.world_model.model import (WORLD_ANGLE, WorldModel, WorldModelConfig,
                                      load_world_model_config, snap)


def _config(**changes) -> WorldModelConfig:
    """The packaged world-model settings with some changed."""
    return dataclasses.replace(load_world_model_config(), **changes)


def compass_model():
    """The world model without localisation: compass-held dead reckoning only."""
    return WorldModel(_config(localisation=False, compass_gain=1.0, fix_sigma_m=0.05))


Q = math.pi / 2


def off_grid(a: float) -> float:
    """Distance of an angle from the nearest multiple of 90 degrees [rad]."""
    return abs(a - snap(a))


def compass_model(gain: float = 1.0) -> WorldModel:
    """The world model without localisation: compass-held dead reckoning."""
    return WorldModel(_config(localisation=False, compass_gain=gain, fix_sigma_m=0.05))


def reader() -> py_trees.blackboard.Client:
    c = py_trees.blackboard.Client(name="test-reader")
    for k in ("pose", "odometry_m", "graph", "pose_covariance", "wall_map"):
        c.register_key(key=k, access=Access.READ, remap_to="/" + k)
    return c


def drive(wm: WorldModel, odoms, e_z=0.0, quality=frozenset()):
    p = dataclasses.replace(perception(e_z=e_z), quality=frozenset(quality))
    for o in odoms:
        wm.update(p, o)
    return wm.pose


def drifting_odometry(n: int, step: float = 0.1, drift: float = 0.01):
    """The robot drives straight along x; odometry's heading drifts ``drift`` rad per tick, and
    odometry integrates its position along that drifting heading."""
    x = y = 0.0
    out = [Odometry(0.0, 0.0, 0.0, 0.0)]
    for k in range(1, n + 1):
        a_prev = drift * (k - 1)
        x, y = x + step * math.cos(a_prev), y + step * math.sin(a_prev)
        out.append(Odometry(x, y, drift * k, 0.1 * k))
    return out


# ---- snap -------------------------------------------------------------------------------------


def test_snap_to_the_world_angle():
    assert WORLD_ANGLE == pytest.approx(Q)
    assert snap(0.3) == 0.0
    assert snap(1.4) == pytest.approx(Q)
    assert snap(-1.7) == pytest.approx(-Q)
    assert snap(3.0) == pytest.approx(math.pi)


# ---- heading held by the compass --------------------------------------------------------------


def test_first_reading_turns_the_map_frame_onto_the_grid():
    wm = compass_model()
    # Odometry says 0.3 rad; the compass says turning 0.05 rad more would align with a wall.
    drive(wm, [Odometry(1.0, 0.0, 0.3, 0.0)], e_z=0.05)
    x, y, a = wm.pose
    assert a + 0.05 == pytest.approx(0.0, abs=1e-12)       # on the grid
    assert a == pytest.approx(-0.05)
    # The map frame is odometry turned by a - a_odom = -0.35: the start point turns with it.
    assert (x, y) == pytest.approx((math.cos(-0.35), math.sin(-0.35)))


def test_heading_stays_on_the_grid_while_odometry_drifts():
    wm = compass_model()
    odoms = drifting_odometry(40)
    for o in odoms:
        drive(wm, [o], e_z=0.0)
        assert wm.pose[2] == pytest.approx(0.0, abs=1e-12)
    # Odometry's heading is 0.4 rad off by now and its y wandered; the model's did not.
    assert odoms[-1].a == pytest.approx(0.4)
    assert odoms[-1].y > 0.5
    x, y, _ = wm.pose
    assert x == pytest.approx(4.0, abs=0.02)
    assert abs(y) < 0.05


def test_heading_with_a_misaligned_robot_stays_on_the_grid():
    """The robot crabs along at 0.1 rad off the walls while odometry drifts: a_map + e_z stays on
    the grid, so a_map tracks the true 0.1 rad offset, not odometry's."""
    wm = compass_model()
    odoms = drifting_odometry(30, drift=0.02)
    for o in odoms:
        drive(wm, [o], e_z=-0.1)
        assert off_grid(wm.pose[2] + (-0.1)) < 1e-12
        assert wm.pose[2] == pytest.approx(0.1)


def test_without_a_compass_the_heading_follows_odometry():
    wm = compass_model()
    odoms = drifting_odometry(20)
    drive(wm, odoms, e_z=None)
    assert wm.pose[2] == pytest.approx(odoms[-1].a)


@pytest.mark.parametrize("flag", [Quality.LARGE_MISALIGNMENT, Quality.NO_STRONG_LINE])
def test_an_untrusted_compass_is_ignored(flag):
    wm = compass_model()
    odoms = drifting_odometry(10)
    drive(wm, odoms[:1], e_z=0.0)
    drive(wm, odoms[1:], e_z=0.0, quality={flag})
    assert wm.pose[2] == pytest.approx(odoms[-1].a)


def test_a_large_misalignment_is_not_trusted_mid_turn():
    wm = compass_model()
    drive(wm, [Odometry(0, 0, 0.0, 0)], e_z=0.0)
    drive(wm, [Odometry(0, 0, 0.7, 0.1)], e_z=-0.7)   # |e_z| >= 0.35: ambiguous
    assert wm.pose[2] == pytest.approx(0.7)
    drive(wm, [Odometry(0, 0, 1.45, 0.2)], e_z=0.1)   # nearly round: pulled onto pi/2 - 0.1
    assert wm.pose[2] == pytest.approx(Q - 0.1)


def test_compass_gain_applies_a_fraction_of_the_correction():
    wm = compass_model(gain=0.5)
    drive(wm, [Odometry(0, 0, 0.0, 0)], e_z=0.0)
    drive(wm, [Odometry(0, 0, 0.2, 0.1)], e_z=0.0)
    assert wm.pose[2] == pytest.approx(0.1)
    wm0 = compass_model(gain=0.0)
    drive(wm0, [Odometry(0, 0, 0.0, 0), Odometry(0, 0, 0.2, 0.1)], e_z=0.0)
    assert wm0.pose[2] == pytest.approx(0.2)


# ---- dead reckoning ---------------------------------------------------------------------------


def test_pose_integrates_odometry_increments():
    wm = compass_model()
    path = [Odometry(0, 0, 0, 0), Odometry(1, 0, 0, 1), Odometry(1, 0, Q, 2),
            Odometry(1, 1, Q, 3), Odometry(1, 1, math.pi, 4), Odometry(0.5, 1, math.pi, 5)]
    for o in path:
        drive(wm, [o], e_z=0.0)
        x, y, a = wm.pose
        assert (x, y) == pytest.approx((o.x, o.y))
        assert math.cos(a - o.a) == pytest.approx(1.0)   # same angle (pi and -pi alike)


def test_increments_are_taken_in_the_body_frame_and_turned_into_the_map_frame():
    """Odometry's frame is turned 0.3 rad against the map (first compass reading): a step that
    odometry sees along its heading is a step along the map heading."""
    wm = compass_model()
    drive(wm, [Odometry(0, 0, 0.3, 0)], e_z=0.0)         # aligned: map heading 0, odometry 0.3
    assert wm.pose == pytest.approx((0, 0, 0))
    drive(wm, [Odometry(math.cos(0.3), math.sin(0.3), 0.3, 1)], e_z=0.0)    # 1 m ahead
    assert wm.pose == pytest.approx((1.0, 0.0, 0.0))
    # Holonomic: a sideways step (left in the body frame) is a step along map +y.
    drive(wm, [Odometry(math.cos(0.3) - 0.5 * math.sin(0.3), math.sin(0.3) + 0.5 * math.cos(0.3),
                        0.3, 2)], e_z=0.0)
    assert wm.pose == pytest.approx((1.0, 0.5, 0.0))


def test_dead_reckoning_reproduces_odometry_along_an_arc():
    """Map frame = odometry frame and no compass: dead reckoning from exact odometry increments
    along a turn at full speed (0.5 m/s, 1.2 rad/s, 10 Hz) must give back odometry's pose."""
    wm = compass_model()
    v, w, dt = 0.5, 1.2, 0.1
    r = v / w
    for k in range(14):
        th = w * dt * k
        o = Odometry(r * math.sin(th), r * (1 - math.cos(th)), th, dt * k)
        drive(wm, [o], e_z=None)
    x, y, a = wm.pose
    assert a == pytest.approx(o.a)
    assert math.hypot(x - o.x, y - o.y) < 0.005


def test_odometry_length_accumulates():
    wm = compass_model()
    path = [Odometry(0, 0, 0, 0), Odometry(0.3, 0.4, 0, 1), Odometry(0.3, 0.4, 1.0, 2),
            Odometry(0.3, 1.4, 1.0, 3), Odometry(0.3, 1.4, 1.0, 4)]
    lengths = []
    for o in path:
        drive(wm, [o], e_z=None)
        lengths.append(wm.odometry_m)
    assert lengths == pytest.approx([0.0, 0.5, 0.5, 1.5, 1.5])
    # Driving back adds length, it does not subtract it.
    drive(wm, [Odometry(0, 0, 1.0, 5)], e_z=None)
    assert wm.odometry_m == pytest.approx(1.5 + math.hypot(0.3, 1.4))


def test_no_odometry_changes_nothing():
    wm = compass_model()
    wm.update(perception(), None)
    assert wm.pose is None and wm.odometry_m == 0.0
    drive(wm, [Odometry(1, 2, 0, 0)], e_z=0.0)
    wm.update(perception(), None)
    assert wm.pose == pytest.approx((1, 2, 0))


# ---- what it publishes ------------------------------------------------------------------------


def test_pose_length_and_graph_are_on_the_blackboard():
    wm = compass_model()
    bb = reader()
    assert isinstance(bb.graph, JunctionGraph) and bb.graph is wm.graph
    drive(wm, [Odometry(0, 0, 0, 0), Odometry(0.2, 0, 0, 1)], e_z=0.0)
    assert bb.pose == pytest.approx((0.2, 0.0, 0.0))
    assert bb.odometry_m == pytest.approx(0.2)


class FakeLocaliser:
    """Records its inputs; its estimate is the odometry shifted 0.1 m along x."""

    def __init__(self, sigma: float):
        self.calls = []
        self.sigma = sigma
        self.wall_map = object()

    def step(self, odometry, landmarks):
        self.calls.append((odometry, landmarks))
        cov = np.diag([self.sigma ** 2, self.sigma ** 2, 0.01])
        return SimpleNamespace(pose=(odometry.x + 0.1, odometry.y, odometry.a), covariance=cov)


def test_a_localiser_gives_the_published_pose():
    loc = FakeLocaliser(sigma=0.5)
    wm = WorldModel(localiser=loc)
    p = perception(e_z=0.0)
    wm.update(p, Odometry(0.0, 0.0, 0.0, 0.0))
    wm.update(p, Odometry(0.3, 0.0, 0.0, 0.1))
    assert [c[0].x for c in loc.calls] == [0.0, 0.3]
    assert loc.calls[1][1] == p.landmarks
    bb = reader()
    assert bb.pose == pytest.approx((0.4, 0.0, 0.0)) and wm.pose == bb.pose
    assert bb.pose_covariance[0, 0] == pytest.approx(0.25)
    assert bb.wall_map is loc.wall_map
    assert bb.odometry_m == pytest.approx(0.3)


@pytest.mark.parametrize("sigma,fix", [(0.02, True), (0.5, False)])
def test_a_confident_estimate_is_a_fix_for_the_junction_graph(sigma, fix):
    loc = FakeLocaliser(sigma=sigma)
    wm = WorldModel(_config(localisation=True, compass_gain=1.0, fix_sigma_m=0.05), localiser=loc)
    drive(wm, [Odometry(0, 0, 0, 0), Odometry(2.0, 0, 0, 1)], e_z=0.0)
    # After a fix the graph's drift allowance restarts from the current path length.
    assert (wm.graph._fix_m == pytest.approx(2.0)) is fix


def test_localisation_is_on_by_default_and_builds_its_localiser():
    assert load_world_model_config().localisation is True
    wm = WorldModel()
    drive(wm, [Odometry(0, 0, 0, 0), Odometry(0.2, 0, 0, 0.1)], e_z=0.0)
    assert wm.localiser is not None
    assert wm.pose == pytest.approx((0.2, 0.0, 0.0), abs=0.05)
    assert reader().pose_covariance.shape == (3, 3)


_FIRST_UPDATE = """
import sys
from mazebt.robot.messages import Odometry
from mazebt.vision.perception import Junction, JunctionKind, Perception
from mazebt.world_model.model import WorldModel
wm = WorldModel()
before = set(sys.modules)
wm.update(Perception(0.0, 0.0, 0.0, Junction(JunctionKind.CORRIDOR)), Odometry(0, 0, 0, 0))
print(" ".join(sorted(m for m in set(sys.modules) - before if "." not in m)))
"""


def test_the_first_update_imports_nothing_new():
    """Everything the loop needs is loaded when the world model is built, not in a tick."""
    done = subprocess.run([sys.executable, "-c", _FIRST_UPDATE], capture_output=True, text=True,
                          timeout=120, check=True)
    assert done.stdout.split() == []
