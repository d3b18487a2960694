"""Holonomic motion model of the base: the EKF's state transition and its Jacobians.

State and input (map frame pose, body-frame velocities)::

    x = [x, y, alpha]^T          position [m] and heading [rad] in the map frame
    u = [v_x, v_y, omega]^T      forward, leftward [m/s] and turn rate [rad/s] in the body frame

One Euler step of length dt rotates the body velocity into the map frame with R(alpha)::

    f(x, u, dt) = [ x + dt (v_x cos(alpha) - v_y sin(alpha)) ]
                  [ y + dt (v_x sin(alpha) + v_y cos(alpha)) ]
                  [ alpha + dt omega                         ]

The seed (2015 wiki, "Extended Kalman Filter") writes the second row as
``y + dt (v_x sin(alpha) - v_y cos(alpha))``: that sign slip makes a leftward velocity move the
robot to the right. The second row of R(alpha) = [[c, -s], [s, c]] is (s, c), hence the ``+``.
(The seed's Jacobian already matches the corrected row: its d y'/d alpha is
``dt (v_x cos(alpha) - v_y sin(alpha))``, the derivative of the row above.)

With ``u dt = d`` a body-frame odometry increment (d_x, d_y, d_theta) measured from the previous
odometry heading, f is exactly the pose composition ``x (+) d``, so the same model serves both
commanded velocities and odometry increments.
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_angle(a: float | np.ndarray) -> float | np.ndarray:
    """Angle(s) wrapped to [-pi, pi).

    Args:
        a: angle or array of angles [rad].

    Returns:
        The same angle(s) mapped into [-pi, pi).
    """
    return (a + math.pi) % TWO_PI - math.pi


def f(x: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
    """State transition ``x_{k+1} = f(x_k, u_k)`` (heading wrapped).

    Args:
        x: state [x, y, alpha], shape (3,) or (3, 1).
        u: body-frame velocities [v_x, v_y, omega], shape (3,) or (3, 1).
        dt: step length [s].

    Returns:
        The next state, in the shape of ``x``.
    """
    x0, x1, x2 = np.asarray(x, dtype=float).reshape(3).tolist()   # floats: scalar math
    vx, vy, om = np.asarray(u, dtype=float).reshape(3).tolist()
    c, s = math.cos(x2), math.sin(x2)
    out = np.array([
        x0 + dt * (vx * c - vy * s),
        x1 + dt * (vx * s + vy * c),   # + vy cos(alpha): the seed's "-" was a slip
        wrap_angle(x2 + dt * om),
    ])
    return out.reshape(np.shape(x))


def jacobian_x(x: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
    """F = df/dx, the Jacobian used to propagate the covariance ``P' = F P F^T + Q``.

    ::

        F = [ 1  0  -dt (v_x sin(alpha) + v_y cos(alpha)) ]
            [ 0  1   dt (v_x cos(alpha) - v_y sin(alpha)) ]
            [ 0  0   1                                    ]

    Args:
        x: state [x, y, alpha].
        u: body-frame velocities [v_x, v_y, omega].
        dt: step length [s].

    Returns:
        The 3 x 3 Jacobian.
    """
    a = float(np.asarray(x, dtype=float).reshape(3)[2])
    vx, vy, _ = np.asarray(u, dtype=float).reshape(3).tolist()
    c, s = math.cos(a), math.sin(a)
    return np.array([
        [1.0, 0.0, -dt * (vx * s + vy * c)],
        [0.0, 1.0, dt * (vx * c - vy * s)],
        [0.0, 0.0, 1.0],
    ])


def jacobian_u(x: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
    """df/du, which maps body-frame input noise into the state: ``Q = (df/du) M (df/du)^T``.

    ::

        df/du = dt [ cos(alpha)  -sin(alpha)  0 ]
                   [ sin(alpha)   cos(alpha)  0 ]
                   [ 0            0           1 ]

    Args:
        x: state [x, y, alpha].
        u: body-frame velocities (unused: f is linear in u).
        dt: step length [s].

    Returns:
        The 3 x 3 Jacobian.
    """
    del u
    a = float(np.asarray(x, dtype=float).reshape(3)[2])
    c, s = math.cos(a), math.sin(a)
    return dt * np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def odometry_increment(prev: tuple[float, float, float],
                       cur: tuple[float, float, float]) -> np.ndarray:
    """Body-frame increment d = (d_x, d_y, d_theta) between two odometry poses.

    ``d = [R(a_prev)^T (p_cur - p_prev), wrap(a_cur - a_prev)]``, so that ``f(prev, d, 1) = cur``.

    Args:
        prev: previous odometry pose (x, y, a).
        cur: current odometry pose (x, y, a).

    Returns:
        The increment, shape (3,).
    """
    c, s = math.cos(prev[2]), math.sin(prev[2])
    dx, dy = cur[0] - prev[0], cur[1] - prev[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy, wrap_angle(cur[2] - prev[2])])
