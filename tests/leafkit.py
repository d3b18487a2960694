"""Helpers for leaf unit tests: a blackboard fixture with no simulator.

``Board`` writes the keys the supervisor would write each tick; ``perception`` builds a record;
``scan_box`` makes a laser scan of the robot standing in an axis-aligned corridor.
"""

from __future__ import annotations

import numpy as np
import py_trees
from py_trees.common import Access, Status

from mazebt.motion.config import load_motion_config
from mazebt.robot.config import load_robot_config
from mazebt.robot.messages import STOP, LaserScan, Odometry
from mazebt.vision.perception import Corner, Junction, JunctionKind, Opening, Perception

SUPERVISOR_KEYS = ("perception", "odometry", "scan", "time", "robot_config", "motion_config",
                   "command", "command_safe", "door_request", "chosen_opening")


class Board:
    """Plays the supervisor's part on the blackboard."""

    def __init__(self):
        self.c = py_trees.blackboard.Client(name="test-supervisor")
        for k in SUPERVISOR_KEYS:
            self.c.register_key(key=k, access=Access.WRITE, remap_to="/" + k)
        self.c.robot_config = load_robot_config()
        self.c.motion_config = load_motion_config()
        self.c.command = STOP
        self.c.command_safe = STOP
        self.c.door_request = False
        self.c.time = 0.0
        self.c.chosen_opening = None
        self.c.scan = scan_corridor(1.0)
        self.c.odometry = Odometry(0.0, 0.0, 0.0, 0.0)
        self.c.perception = perception()

    def __getattr__(self, k):
        return getattr(self.c, k)

    def put(self, **kw):
        for k, v in kw.items():
            setattr(self.c, k, v)


def perception(kind=JunctionKind.CORRIDOR, openings=(), distance=0.0, e_z=0.0, e_y=0.0,
               door=False, min_range=1.0, corners=()) -> Perception:
    return Perception(stamp=0.0, misalignment_rad=e_z, centre_error_m=e_y,
                      junction=Junction(kind, frozenset(Opening(o) for o in openings), distance,
                                        tuple(corners)),
                      door_candidate=door, min_range_m=min_range)


def corner(near=0.8, far=1.6, lateral=0.5) -> Corner:
    return Corner(entry_near=near, entry_far=far, width=far - near, lateral=lateral)


def scan_from_points(fn, beams: int = 1000) -> LaserScan:
    """A scan whose beam at angle a reads fn(a) (vectorised)."""
    a = -2.0 + 4.0 / (beams - 1) * np.arange(beams)
    return LaserScan(-2.0, 2.0, 4.0 / (beams - 1), 0.01, 10.0, fn(a), 0.0)


def scan_corridor(width: float, front: float = np.inf, offset: float = 0.0) -> LaserScan:
    """Robot in an x-aligned corridor of ``width``, ``offset`` left of its centre, wall ``front``
    metres ahead (inf: open)."""
    left, right = width / 2 - offset, width / 2 + offset

    def fn(a):
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.full_like(a, np.inf)
            s, c = np.sin(a), np.cos(a)
            r = np.where(s > 1e-9, left / s, r)
            r = np.where(s < -1e-9, np.minimum(r, -right / s), r)
            r = np.where(c > 1e-9, np.minimum(r, front / c), r)
        return np.where(r > 10.0, np.inf, r)

    return scan_from_points(fn)


def tick(leaf, n: int = 1) -> Status:
    """Tick a lone leaf n times; returns its last status."""
    for _ in range(n):
        for _ in leaf.tick():
            pass
    return leaf.status
