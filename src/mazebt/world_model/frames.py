"""Planar homogeneous transforms: poses as 3 x 3 matrices, composition, inversion, local frames.

A pose ``(x, y, a)`` of frame B in frame A is the matrix that maps B-coordinates to A-coordinates::

    H(x, y, a) = [ cos a  -sin a  x ]        q_A = H q_B   (q homogeneous: [q_x, q_y, 1]^T)
                 [ sin a   cos a  y ]
                 [ 0       0      1 ]

Composition ``a (+) b = H(a) H(b)``, inversion ``H^-1 = [[R^T, -R^T t], [0, 1]]``.

The seed's local frame (2015 wiki, "Homogeneous transformation") is placed at the odometry pose
``(x_0, y_0, alpha)`` when a manoeuvre starts (e.g. just before a corner) and maps later odometry
into it with ``T = H(x_0, y_0, alpha)^-1``::

    T = [  cos a   sin a   -cos a x_0 - sin a y_0 ]
        [ -sin a   cos a    sin a x_0 - cos a y_0 ]
        [  0       0        1                     ]

so a turn can be driven "on odometry" relative to where it began, whatever the global drift.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mazebt.world_model.motion_model import wrap_angle

Pose = tuple[float, float, float]


def pose_to_matrix(pose: Pose) -> np.ndarray:
    """H(x, y, a) for a pose.

    Args:
        pose: (x, y, a) [m, m, rad].

    Returns:
        The 3 x 3 homogeneous matrix.
    """
    x, y, a = (float(v) for v in pose)
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]])


def matrix_to_pose(h: np.ndarray) -> Pose:
    """The pose of a homogeneous matrix (heading wrapped to [-pi, pi)).

    Args:
        h: a 3 x 3 rigid-motion matrix.

    Returns:
        (x, y, a).
    """
    return (float(h[0, 2]), float(h[1, 2]), float(wrap_angle(math.atan2(h[1, 0], h[0, 0]))))


def compose(a: Pose, b: Pose) -> Pose:
    """``a (+) b``: pose b, given in frame a, expressed in a's parent frame.

    ``[x_a + c x_b - s y_b, y_a + s x_b + c y_b, a_a + a_b]`` with c, s of a's heading.

    Args:
        a: pose of frame A in the parent frame.
        b: pose in frame A.

    Returns:
        b in the parent frame.
    """
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1],
            float(wrap_angle(a[2] + b[2])))


def invert(a: Pose) -> Pose:
    """``(-)a``: the parent frame's pose seen from frame a, so that ``a (+) (-)a = 0``.

    Args:
        a: a pose.

    Returns:
        ``(-c x - s y, s x - c y, -a)``.
    """
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-c * a[0] - s * a[1], s * a[0] - c * a[1], float(wrap_angle(-a[2])))


def relative(a: Pose, b: Pose) -> Pose:
    """``(-)a (+) b``: pose b (parent frame) expressed in frame a.

    Args:
        a: the reference pose.
        b: the pose to express.

    Returns:
        b relative to a.
    """
    return compose(invert(a), b)


def transform_points(pose: Pose, points: np.ndarray) -> np.ndarray:
    """Map points from the frame at ``pose`` into its parent: ``q' = R(a) q + t``.

    Args:
        pose: (x, y, a) of the points' frame.
        points: (N, 2) array.

    Returns:
        (N, 2) array in the parent frame.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    rot = np.array([[c, -s], [s, c]])
    return pts @ rot.T + np.array([pose[0], pose[1]])


@dataclass(frozen=True)
class LocalFrame:
    """The seed's ad-hoc frame: placed at an odometry pose, maps later odometry into it.

    Args:
        origin: odometry pose (x_0, y_0, alpha) at which the frame was placed.
    """

    origin: Pose

    @property
    def matrix(self) -> np.ndarray:
        """The seed's T = H(origin)^-1 (odometry coordinates -> local coordinates)."""
        return pose_to_matrix(invert(self.origin))

    def to_local(self, pose: Pose) -> Pose:
        """An odometry pose in this frame (x ahead of the origin, y to its left).

        Args:
            pose: (x, y, a) in the odometry frame.

        Returns:
            (x, y, a) in the local frame; the heading is relative to the origin's.
        """
        return relative(self.origin, pose)

    def point_to_local(self, x: float, y: float) -> tuple[float, float]:
        """An odometry-frame point in this frame (``T [x, y, 1]^T``)."""
        q = self.matrix @ np.array([x, y, 1.0])
        return float(q[0]), float(q[1])

    def to_parent(self, pose: Pose) -> Pose:
        """A local pose back in the odometry frame (the inverse of :meth:`to_local`)."""
        return compose(self.origin, pose)
