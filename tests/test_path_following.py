"""Path following (mazebt.motion.path): a pure function of pose and path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mazebt.motion.config import load_motion_config
from mazebt.motion.path import follow_path, narrow_lean

P = load_motion_config().path
LIM = dict(v_max=0.5, omega_max=1.2, k_heading=2.0)


def test_straight_ahead_drives_forward_at_cruise_speed():
    path = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    cmd, left = follow_path((0.0, 0.0, 0.0), path, P, **LIM)
    assert cmd.vx == pytest.approx(P.speed, abs=1e-6)
    assert cmd.vy == pytest.approx(0.0, abs=1e-9) and cmd.omega == pytest.approx(0.0, abs=1e-9)
    assert left == pytest.approx(3.0)


def test_off_the_path_it_steers_back_sideways_and_turns_to_face_the_carrot():
    path = np.array([[0.0, 0.0], [3.0, 0.0]])
    cmd, _ = follow_path((0.0, -0.3, 0.0), path, P, **LIM)
    assert cmd.vy > 0.1 and cmd.vx > 0.1 and cmd.omega > 0.0


def test_a_path_behind_the_robot_is_turned_to_before_driving():
    path = np.array([[0.0, 0.0], [-3.0, 0.0]])
    cmd, _ = follow_path((0.0, 0.0, 0.0), path, P, **LIM)
    assert (cmd.vx, cmd.vy) == (0.0, 0.0)           # the blind cone: turn first
    assert abs(cmd.omega) == pytest.approx(1.2)      # full rate toward the path
    side = np.array([[0.0, 0.0], [-1.0, 3.0]])        # ~108 deg off: turn first as well
    cmd, _ = follow_path((0.0, 0.0, 0.0), side, P, **LIM)
    assert (cmd.vx, cmd.vy) == (0.0, 0.0) and cmd.omega > 0
    edge = np.array([[0.0, 0.0], [-0.3, 3.0]])        # ~96 deg off: slow, sideways
    cmd, _ = follow_path((0.0, 0.0, 0.0), edge, P, **LIM)
    assert 0.0 < math.hypot(cmd.vx, cmd.vy) < 0.5 * P.speed and cmd.vy > 0


def test_speed_drops_toward_the_goal_and_before_a_right_angle_bend():
    goal = np.array([[0.0, 0.0], [0.05, 0.0]])
    near_goal, _ = follow_path((0.0, 0.0, 0.0), goal, P, **LIM)
    assert near_goal.vx < P.speed * 0.8
    # A right angle 0.1 m ahead: sqrt(v_c^2 + 2 b d) = sqrt(0.25^2 + 2 * 0.6 * 0.1) < 0.45.
    bend = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.2], [0.1, 2.0]])
    at_bend, _ = follow_path((0.0, 0.0, 0.0), bend, P, **LIM)
    straight = np.array([[0.0, 0.0], [0.1, 0.0], [0.3, 0.0], [2.1, 0.0]])
    on_straight, _ = follow_path((0.0, 0.0, 0.0), straight, P, **LIM)
    assert math.hypot(at_bend.vx, at_bend.vy) < math.hypot(on_straight.vx, on_straight.vy) - 0.05


def test_the_reference_is_in_the_robot_frame():
    path = np.array([[0.0, 0.0], [0.0, 3.0]])         # path north, robot faces north
    cmd, _ = follow_path((0.0, 0.0, math.pi / 2), path, P, **LIM)
    assert cmd.vx == pytest.approx(P.speed, abs=1e-6) and abs(cmd.vy) < 1e-9


def test_a_one_point_path_and_standing_on_the_goal():
    cmd, left = follow_path((0.0, 0.0, 0.0), np.array([[1.0, 0.0]]), P, **LIM)
    assert cmd.vx > 0 and left == pytest.approx(1.0)
    cmd, left = follow_path((1.0, 0.0, 0.0), np.array([[1.0, 0.0]]), P, **LIM)
    assert (cmd.vx, cmd.vy, cmd.omega) == (0.0, 0.0, 0.0) and left == pytest.approx(0.0)


def test_where_the_path_is_narrow_the_base_faces_across_it():
    path = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    wide, _ = follow_path((0.0, 0.0, 0.3), path, P, **LIM, clearance=np.array([0.4, 0.4, 0.4]))
    assert wide.omega < 0                               # turn to face along the path
    narrow, _ = follow_path((0.0, 0.0, 0.3), path, P, **LIM,
                            clearance=np.array([0.2, 0.2, 0.4]))
    assert narrow.omega > 0                             # toward +90 deg, the nearer side
    across, _ = follow_path((0.0, 0.0, math.pi / 2), path, P, **LIM,
                            clearance=np.array([0.2, 0.2, 0.2]))
    assert across.omega == pytest.approx(0.0, abs=1e-9)
    assert across.vy < -0.3 and abs(across.vx) < 1e-9    # sideways, along the path


HALF = (0.1, 0.2)   # the default body's half length and half width [m]


def test_where_narrow_the_base_leans_toward_the_way_on_as_far_as_the_body_fits():
    path = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    clear = np.array([0.25, 0.25, 0.25])            # a 0.5 m corridor
    lean = narrow_lean(0.25, HALF, P)
    assert lean == pytest.approx(P.narrow_lead)      # room to lean the whole way
    # Facing across, leaning toward the way on (+x): the carrot sits lean short of 90 degrees,
    # nothing to turn and the full speed (square across it sat at the slow edge of the view).
    a = -(math.pi / 2 - lean)
    cmd, _ = follow_path((0.0, 0.0, a), path, P, **LIM, clearance=clear, half_size=HALF)
    assert cmd.omega == pytest.approx(0.0, abs=1e-9)
    assert math.hypot(cmd.vx, cmd.vy) == pytest.approx(P.speed, abs=1e-6) and cmd.vx > 0
    # Square across, as before the lean, the base turns toward the leaning facing ...
    sq, _ = follow_path((0.0, 0.0, -math.pi / 2), path, P, **LIM, clearance=clear,
                        half_size=HALF)
    assert sq.omega > 0.0
    # ... and a heading lagging 0.1 rad behind its facing no longer slows the base down, where
    # square across it did.
    lag, _ = follow_path((0.0, 0.0, a - 0.1), path, P, **LIM, clearance=clear, half_size=HALF)
    square, _ = follow_path((0.0, 0.0, -math.pi / 2 - 0.1), path, P, **LIM, clearance=clear)
    assert math.hypot(lag.vx, lag.vy) == pytest.approx(P.speed, abs=1e-6)
    assert math.hypot(square.vx, square.vy) < 0.6 * P.speed


@pytest.mark.parametrize("clearance", [0.12, 0.16, 0.18, 0.2, 0.22, 0.25, 0.3])
def test_the_leaning_body_keeps_the_margin_within_the_clearance(clearance):
    lean = narrow_lean(clearance, HALF, P)
    assert 0.0 <= lean <= P.narrow_lead
    reach = HALF[0] * math.cos(lean) + HALF[1] * math.sin(lean)
    if lean > 0.0:
        assert reach <= clearance - P.narrow_lead_margin + 1e-9
    if clearance - P.narrow_lead_margin <= HALF[0]:
        assert lean == 0.0                            # the tightest places: square across


def test_the_plain_float_loop_gives_what_the_formulas_in_numpy_give():
    """The module's formulas written with numpy arrays, on random paths, poses and clearances."""
    rng = np.random.default_rng(3)
    for _ in range(300):
        n = int(rng.integers(1, 30))
        steps = rng.choice([-0.05, 0.0, 0.05], size=(n, 2))
        path = np.cumsum(steps, axis=0) + rng.normal(0, 0.3, 2)
        if rng.random() < 0.2 and n > 2:
            path[1] = path[0]                                 # a zero-length segment
        pose = (float(rng.normal(0, 0.3)), float(rng.normal(0, 0.3)), float(rng.uniform(-4, 4)))
        clearance = rng.uniform(0.1, 0.6, n) if rng.random() < 0.5 else None
        half = HALF if rng.random() < 0.5 else None
        got = follow_path(pose, path, P, **LIM, clearance=clearance, half_size=half)
        want = _follow_path_numpy(pose, path, P, **LIM, clearance=clearance, half_size=half)
        assert got[1] == pytest.approx(want[1], abs=1e-9)
        for g, w in zip((got[0].vx, got[0].vy, got[0].omega),
                        (want[0].vx, want[0].vy, want[0].omega)):
            assert g == pytest.approx(w, abs=1e-9)


def _follow_path_numpy(pose, path, params, v_max, omega_max, k_heading, clearance=None,
                       half_size=None):
    from mazebt.robot.messages import BaseReference

    x, y, a = pose
    pts = np.asarray(path, dtype=float).reshape(-1, 2)
    p = np.array([x, y])
    if len(pts) == 1:
        pts = np.vstack([p, pts])
        clearance = None
    seg = np.diff(pts, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    s_cum = np.concatenate([[0.0], np.cumsum(seg_len)])
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.clip(np.einsum("ij,ij->i", p - pts[:-1], seg) / (seg_len ** 2), 0.0, 1.0)
    t = np.nan_to_num(t)
    proj = pts[:-1] + seg * t[:, None]
    k = int(np.argmin(np.hypot(*(proj - p).T)))
    s0 = s_cum[k] + t[k] * seg_len[k]
    remaining = float(s_cum[-1] - s0)
    narrow, lean = False, 0.0
    if clearance is not None and len(clearance) == len(pts):
        near = (s_cum >= s0 - params.lookahead) & (s_cum <= s0 + params.lookahead)
        narrow = bool(near.any()) and float(np.min(clearance[near])) < params.sideways_below
        if narrow and half_size is not None:
            lean = narrow_lean(float(np.min(clearance[near])), half_size, params)
    reach = params.lookahead_narrow if narrow else params.lookahead
    s = min(s_cum[-1], s0 + reach)
    i = min(max(int(np.searchsorted(s_cum, s, side="right")) - 1, 0), len(pts) - 2)
    span = s_cum[i + 1] - s_cum[i]
    f = 0.0 if span <= 0 else (s - s_cum[i]) / span
    d = pts[i] + f * (pts[i + 1] - pts[i]) - p
    if math.hypot(d[0], d[1]) < 1e-6:
        return BaseReference(0.0, 0.0, 0.0), remaining
    phi = math.atan2(d[1], d[0])
    v = min(params.speed, v_max, math.sqrt(2.0 * params.decel * max(remaining, 0.0)) + 0.05)
    idx = np.arange(k + 1, len(pts) - 1)
    ahead = s_cum[idx] - s0
    idx, ahead = idx[ahead <= 1.5], ahead[ahead <= 1.5]
    if idx.size:
        u, w = seg[idx - 1], seg[idx]
        norm = seg_len[idx - 1] * seg_len[idx]
        with np.errstate(invalid="ignore", divide="ignore"):
            cos = np.where(norm > 1e-12, np.einsum("ij,ij->i", u, w) / norm, 1.0)
        theta = np.arccos(np.clip(cos, -1.0, 1.0))
        vc = params.corner_speed + (params.speed - params.corner_speed) * \
            np.maximum(0.0, 1.0 - theta / params.corner_angle)
        v = min(v, float(np.min(np.sqrt(vc * vc + 2.0 * params.decel * np.maximum(ahead, 0.0)))))
    err = math.remainder(phi - a, math.tau)
    facing = phi
    if narrow:
        facing = min((phi + math.pi / 2 - lean, phi - math.pi / 2 + lean),
                     key=lambda f: abs(math.remainder(f - a, math.tau)))
    turn = math.remainder(facing - a, math.tau)
    if abs(err) > params.turn_first:
        v = 0.0
    elif abs(err) > math.pi / 2 and params.turn_first < math.pi:
        v *= max(0.2, (params.turn_first - abs(err)) / (params.turn_first - math.pi / 2))
    omega = max(-omega_max, min(omega_max, k_heading * turn))
    return BaseReference(v * math.cos(err), v * math.sin(err), omega), remaining
