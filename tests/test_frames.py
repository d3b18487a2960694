"""Homogeneous transforms and the seed's local frame."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mazebt.world_model import frames as fr

pose = st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(-4, 4))


def close(a, b):
    return (a[0] == pytest.approx(b[0], abs=1e-9) and a[1] == pytest.approx(b[1], abs=1e-9)
            and fr.wrap_angle(a[2] - b[2]) == pytest.approx(0.0, abs=1e-9))


@settings(max_examples=50, deadline=None)
@given(pose, pose)
def test_compose_is_matrix_product(a, b):
    h = fr.pose_to_matrix(a) @ fr.pose_to_matrix(b)
    assert close(fr.compose(a, b), fr.matrix_to_pose(h))


@settings(max_examples=50, deadline=None)
@given(pose)
def test_inverse(a):
    assert close(fr.compose(a, fr.invert(a)), (0.0, 0.0, 0.0))
    assert np.allclose(fr.pose_to_matrix(fr.invert(a)), np.linalg.inv(fr.pose_to_matrix(a)))


def test_seed_T_matrix_is_the_inverse_pose():
    x0, y0, a = 1.5, -2.0, 0.6
    c, s = math.cos(a), math.sin(a)
    seed_t = np.array([[c, s, -c * x0 - s * y0], [-s, c, s * x0 - c * y0], [0, 0, 1]])
    frame = fr.LocalFrame((x0, y0, a))
    assert np.allclose(frame.matrix, seed_t)


def test_local_frame_maps_odometry_relative_to_its_origin():
    frame = fr.LocalFrame((2.0, 1.0, math.pi / 2))       # placed facing +y
    # 1 m further along +y is 1 m ahead in the frame; 1 m towards -x is 1 m to its left
    assert close(frame.to_local((2.0, 2.0, math.pi / 2)), (1.0, 0.0, 0.0))
    assert close(frame.to_local((1.0, 1.0, math.pi)), (0.0, 1.0, math.pi / 2))
    assert frame.point_to_local(1.0, 1.0) == pytest.approx((0.0, 1.0))
    assert close(frame.to_parent(frame.to_local((0.3, -0.2, 1.0))), (0.3, -0.2, 1.0))


def test_transform_points():
    pts = fr.transform_points((1.0, 0.0, math.pi / 2), np.array([[1.0, 0.0], [0.0, 2.0]]))
    assert np.allclose(pts, [[1.0, 1.0], [-1.0, 0.0]])
