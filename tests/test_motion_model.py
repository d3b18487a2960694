"""Holonomic motion model: values, the seed's sign slip, Jacobians against finite differences."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mazebt.world_model import motion_model as mm

finite = st.floats(-3.0, 3.0, allow_nan=False)


def numeric_jacobian(fun, v, eps=1e-6):
    v = np.asarray(v, dtype=float)
    cols = []
    for i in range(len(v)):
        d = np.zeros_like(v)
        d[i] = eps
        diff = np.asarray(fun(v + d)) - np.asarray(fun(v - d))
        diff[2] = mm.wrap_angle(diff[2])  # the heading output wraps
        cols.append(diff / (2 * eps))
    return np.column_stack(cols)


def test_leftward_velocity_moves_left_of_the_heading():
    # facing +x, a leftward v_y must increase y (the seed's "- v_y cos" would decrease it)
    x1 = mm.f(np.array([0.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), 0.5)
    assert x1 == pytest.approx([0.0, 0.5, 0.0])
    # facing +y, forward moves +y and leftward moves -x
    x2 = mm.f(np.array([1.0, 2.0, math.pi / 2]), np.array([1.0, 1.0, 0.2]), 0.1)
    assert x2 == pytest.approx([0.9, 2.1, math.pi / 2 + 0.02])


def test_shape_is_kept():
    x = np.zeros((3, 1))
    assert mm.f(x, np.array([1.0, 0, 0]), 0.1).shape == (3, 1)


@settings(max_examples=60, deadline=None)
@given(finite, finite, st.floats(-4, 4), finite, finite, finite, st.floats(0.01, 1.0))
def test_jacobians_match_finite_differences(x, y, a, vx, vy, om, dt):
    xv, u = np.array([x, y, a]), np.array([vx, vy, om])
    fx = numeric_jacobian(lambda s: mm.f(s, u, dt), xv)
    fu = numeric_jacobian(lambda q: mm.f(xv, q, dt), u)
    assert np.allclose(mm.jacobian_x(xv, u, dt), fx, atol=1e-6)
    assert np.allclose(mm.jacobian_u(xv, u, dt), fu, atol=1e-6)


def test_seed_jacobian_third_column_matches_the_corrected_model():
    a, vx, vy, dt = 0.7, 0.4, -0.3, 0.1
    F = mm.jacobian_x(np.array([0, 0, a]), np.array([vx, vy, 0]), dt)
    assert F[0, 2] == pytest.approx(-dt * (vy * math.cos(a) + vx * math.sin(a)))
    assert F[1, 2] == pytest.approx(dt * (vx * math.cos(a) - vy * math.sin(a)))


@pytest.mark.parametrize("a, expected", [
    (math.pi, -math.pi), (-math.pi, -math.pi), (math.pi + 0.1, -math.pi + 0.1),
    (-math.pi - 0.1, math.pi - 0.1), (3 * math.pi, -math.pi), (0.0, 0.0), (7.0, 7.0 - 2 * math.pi),
])
def test_wrap_angle_at_plus_minus_pi(a, expected):
    assert mm.wrap_angle(a) == pytest.approx(expected)
    arr = mm.wrap_angle(np.array([a]))
    assert arr[0] == pytest.approx(expected)


def test_heading_wraps_across_pi():
    x = mm.f(np.array([0.0, 0.0, math.pi - 0.05]), np.array([0.0, 0.0, 1.0]), 0.1)
    assert x[2] == pytest.approx(-math.pi + 0.05)


@settings(max_examples=40, deadline=None)
@given(finite, finite, st.floats(-4, 4), finite, finite, st.floats(-4, 4))
def test_odometry_increment_composes_back(x0, y0, a0, x1, y1, a1):
    d = mm.odometry_increment((x0, y0, a0), (x1, y1, a1))
    out = mm.f(np.array([x0, y0, a0]), d, 1.0)
    assert out[:2] == pytest.approx([x1, y1], abs=1e-9)
    assert mm.wrap_angle(out[2] - a1) == pytest.approx(0.0, abs=1e-9)
