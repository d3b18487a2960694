"""Wall map: observations into the map frame, association gates, merging partial observations."""

import math

import numpy as np
import pytest

from _landmarks import seen
from mazebt.world_model.localisation import load_localisation_config
from mazebt.world_model.wall_map import WallMap, observation_to_map

CFG = load_localisation_config().map
P_SMALL = np.diag([1e-6, 1e-6, 1e-6])
R = np.diag([0.002 ** 2, 0.003 ** 2])


def to_map(segment, pose, p=P_SMALL):
    w = seen(segment, pose)
    return observation_to_map(w.alpha, w.p, w.start, w.end, np.array(pose), p, R)


def test_observation_lands_on_the_world_line():
    seg = ((1.0, 2.0), (4.0, 2.0))                      # the line y = 2
    for pose in [(0.0, 0.0, 0.0), (2.0, 0.5, 1.2), (3.0, 5.0, -2.5)]:
        mo = to_map(seg, pose)
        n = np.array([math.cos(mo.alpha), math.sin(mo.alpha)])
        # both end points satisfy q . n = r_w in the map frame
        assert np.allclose(mo.points @ n, mo.r, atol=1e-9)
        assert np.allclose(mo.points, seg, atol=1e-9)


def test_propagated_covariance_matches_finite_difference_jacobians():
    pose = np.array([1.0, -0.5, 0.4])
    w = seen(((2.0, 3.0), (5.0, 1.0)), tuple(pose))

    def fw(v):  # (alpha, p, x, y, theta) -> (alpha_w, r_w)
        aw = v[0] + v[4]
        return np.array([aw, v[1] + v[2] * math.cos(aw) + v[3] * math.sin(aw)])

    v0 = np.array([w.alpha, w.p, *pose])
    J = np.column_stack([(fw(v0 + e) - fw(v0 - e)) / 2e-6 for e in np.eye(5) * 1e-6])
    p = np.diag([0.01, 0.02, 0.003]) ** 2
    full = np.zeros((5, 5))
    full[:2, :2], full[2:, 2:] = R, p
    mo = observation_to_map(w.alpha, w.p, w.start, w.end, pose, p, R)
    assert np.allclose(mo.cov, J @ full @ J.T, rtol=1e-5, atol=1e-12)


def test_two_halves_become_one_wall_with_the_union_extent():
    m = WallMap(CFG)
    m.add(to_map(((0.0, 2.0), (2.0, 2.0)), (0.0, 0.0, 0.0)))
    half = to_map(((1.9, 2.0), (4.0, 2.0)), (3.0, 0.2, 0.3))   # seen later, from elsewhere
    idx, d2, _ = m.associate(half)
    assert idx == 0 and d2 < CFG.gate_chi2
    w = m.merge(idx, half)
    assert len(m) == 1 and w.hits == 2
    ends = sorted([w.start, w.end])
    assert ends[0] == pytest.approx((0.0, 2.0), abs=1e-6)
    assert ends[1] == pytest.approx((4.0, 2.0), abs=1e-6)
    assert w.length == pytest.approx(4.0, abs=1e-6)


def test_merging_refines_the_line_and_shrinks_its_covariance():
    m = WallMap(CFG)
    m.add(to_map(((0.0, 2.0), (2.0, 2.0)), (0.0, 0.0, 0.0)))
    before = m[0].cov.copy()
    rng = np.random.default_rng(3)
    matched = 0
    for k in range(20):
        pose = (0.1 * k, 0.0, 0.0)
        w = seen(((0.0, 2.0), (2.0, 2.0)), pose, rng=rng)
        mo = observation_to_map(w.alpha, w.p, w.start, w.end, np.array(pose), P_SMALL, R)
        idx, _, near = m.associate(mo)
        assert near                      # never a candidate for a new wall
        if idx is not None:              # a 99 % gate lets a few honest draws fail
            matched += 1
            m.merge(idx, mo)
    assert matched >= 16
    assert m[0].cov[1, 1] < before[1, 1] / 5
    assert m[0].r == pytest.approx(2.0, abs=0.003)
    assert m[0].alpha == pytest.approx(math.pi / 2, abs=0.002)


def test_parallel_wall_half_a_metre_away_stays_separate():
    m = WallMap(CFG)
    m.add(to_map(((0.0, 2.0), (4.0, 2.0)), (0.0, 0.0, 0.0)))
    other = to_map(((0.0, 2.5), (4.0, 2.5)), (0.0, 0.0, 0.0))
    idx, d2, near = m.associate(other)
    assert idx is None and not near
    m.add(other)
    assert len(m) == 2


def test_parallel_wall_stays_separate_even_with_an_uncertain_pose():
    m = WallMap(CFG)
    m.add(to_map(((0.0, 2.0), (4.0, 2.0)), (0.0, 0.0, 0.0)))
    big_p = np.diag([0.3, 0.3, 0.1]) ** 2          # Mahalanobis alone would accept it
    idx, _, _ = m.associate(to_map(((0.0, 2.5), (4.0, 2.5)), (0.0, 0.0, 0.0), big_p))
    assert idx is None


def test_collinear_wall_across_a_one_metre_gap_stays_separate():
    m = WallMap(CFG)
    m.add(to_map(((0.0, 2.0), (2.0, 2.0)), (0.0, 0.0, 0.0)))
    beyond = to_map(((3.0, 2.0), (5.0, 2.0)), (2.5, 0.0, 0.0))
    idx, _, near = m.associate(beyond)
    assert idx is None and not near
    m.add(beyond)
    assert len(m) == 2
    ends = sorted(sorted(s) for s in m.segments())
    assert np.allclose(ends, [[(0, 2), (2, 2)], [(3, 2), (5, 2)]], atol=1e-6)


def test_wall_seen_from_its_other_side_associates():
    m = WallMap(CFG)
    m.add(to_map(((0.0, 2.0), (4.0, 2.0)), (1.0, 0.0, 0.0)))     # from below
    above = to_map(((0.0, 2.0), (4.0, 2.0)), (2.0, 3.5, math.pi))  # from above, facing -x
    assert abs(abs(above.alpha - m[0].alpha) - math.pi) < 1e-6   # opposite normals
    idx, d2, _ = m.associate(above)
    assert idx == 0 and d2 < 1.0
    w = m.merge(idx, above)
    assert w.r == pytest.approx(m[0].r) and w.alpha == pytest.approx(math.pi / 2, abs=1e-6)


def test_association_wraps_the_angle_at_pi():
    # a wall x = -2 has its normal at alpha = pi; tiny rotations put observations either side
    m = WallMap(CFG)
    m.add(to_map(((-2.0, -1.0), (-2.0, 1.0)), (0.0, 0.0, 0.004)))
    other = to_map(((-2.0, -1.0), (-2.0, 1.0)), (0.0, 0.0, -0.004))
    assert m[0].alpha * other.alpha < 0            # one near +pi, the other near -pi
    idx, d2, _ = m.associate(other)
    assert idx == 0 and d2 < 1.0
    w = m.merge(idx, other)
    assert abs(w.alpha) == pytest.approx(math.pi, abs=1e-6)


def test_segments_and_known_map():
    segs = [((0.0, 0.0), (3.0, 0.0)), ((3.0, 0.0), (3.0, 2.0))]
    m = WallMap.from_segments(CFG, segs, 0.001, 0.001)
    out = m.segments()
    assert len(out) == 2
    for (a, b), (c, d) in zip(out, segs):
        assert np.allclose(sorted([a, b]), sorted([c, d]), atol=1e-9)
    js = m.to_json()
    assert js[0]["sigma_r"] == pytest.approx(0.001)


def test_two_pieces_of_one_new_wall_in_one_scan_found_one_wall():
    from _landmarks import seen as seen_line
    from mazebt.world_model.localisation import Localiser

    L = Localiser()
    pieces = [seen_line(((0.5, 1.0), (2.0, 1.0)), (0.0, 0.0, 0.0)),
              seen_line(((2.1, 1.0), (4.0, 1.0)), (0.0, 0.0, 0.0))]   # split by a 10 cm gap
    est = L.update(pieces)
    assert est.added == 1 and len(L.wall_map) == 1
    assert L.wall_map[0].length == pytest.approx(3.5, abs=1e-6)


# ---- the per-tick forms: scalars and batches against the reference functions -----------------
def _row(w, pose, p):
    from mazebt.world_model.wall_map import observation_row

    pc = (p[0, 0], p[0, 1], p[0, 2], p[1, 1], p[1, 2], p[2, 2])
    return observation_row(w.alpha, w.p, *w.start, *w.end, pose, pc, R[0, 0], R[0, 1], R[1, 1])


def test_observation_row_equals_observation_to_map():
    rng = np.random.default_rng(5)
    a = rng.normal(size=(3, 3)) * 0.02
    p = a @ a.T                                       # a full (correlated) pose covariance
    for pose in [(0.0, 0.0, 0.0), (2.0, 0.5, 1.2), (3.0, 5.0, -2.5), (-1.0, 4.0, 3.1)]:
        w = seen(((1.0, 2.0), (4.0, 3.0)), pose)
        mo = observation_to_map(w.alpha, w.p, w.start, w.end, np.array(pose), p, R)
        row = _row(w, pose, p)
        assert row[:2] == pytest.approx((mo.alpha, mo.r), abs=1e-12)
        assert np.allclose([[row[2], row[3]], [row[3], row[4]]], mo.cov, rtol=1e-9, atol=1e-15)
        assert np.allclose(np.reshape(row[5:], (2, 2)), mo.points, atol=1e-12)


def test_associate_many_equals_associate_one_by_one():
    # walls in both signs, parallel neighbours, collinear pieces across gaps, a wall near pi
    segs = [((0.0, 1.0), (5.0, 1.0)), ((5.0, 0.0), (0.0, 0.0)), ((0.0, 0.5), (2.0, 0.5)),
            ((3.0, 0.5), (5.0, 0.5)), ((6.0, -1.0), (6.0, 2.0)), ((-1.0, 2.0), (-1.0, -1.0))]
    m = WallMap.from_segments(CFG, segs, sigma_alpha=0.01, sigma_r=0.01)
    rng = np.random.default_rng(11)
    rows, mos = [], []
    for _ in range(200):
        pose = (rng.uniform(0.5, 4.5), rng.uniform(0.1, 0.9), rng.uniform(-math.pi, math.pi))
        seg = segs[rng.integers(len(segs))]
        t0, t1 = np.sort(rng.uniform(-0.2, 1.2, 2))
        a, b = np.array(seg[0]), np.array(seg[1])
        piece = (a + t0 * (b - a), a + t1 * (b - a))
        w = seen(piece, pose, sigma_alpha=0.05, sigma_p=0.1, rng=rng)   # some miss the gates
        pose_err = np.array(pose) + rng.normal(0.0, [0.05, 0.05, 0.03])
        p = np.diag([0.05, 0.05, 0.03]) ** 2
        rows.append(_row(w, tuple(pose_err), p))
        mos.append(observation_to_map(w.alpha, w.p, w.start, w.end, pose_err, p, R))
    index, near = m.associate_many(rows)
    expected = [m.associate(mo) for mo in mos]
    assert index == [-1 if i is None else i for i, _, _ in expected]
    assert near == [n for _, _, n in expected]
    # the mixture the test is meant to have: matches, near misses and strangers
    assert 50 < sum(i >= 0 for i in index) < 190 and not all(near)
    assert any(n and i < 0 for i, n in zip(index, near))
