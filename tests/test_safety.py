"""The safety guard's kernels against plain reference versions of the same formulas.

The guard keeps its points as separate x and y columns and caches its fixed parts for speed;
these tests pin that the results are those of the formulas written out directly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mazebt.motion.config import load_motion_config
from mazebt.motion.safety import (PointMemory, _penetration, median_points, safe_reference,
                                  scan_points, sweeps_clear)
from mazebt.robot.config import load_robot_config
from mazebt.robot.messages import BaseReference


def _depth_reference(points, ref, t, hx, hy):
    """Depth of each point in the box at each time, one pose and one point at a time."""
    out = np.zeros((len(t), len(points)))
    for k, tk in enumerate(t):
        th = ref.omega * tk
        px = tk * (math.cos(th / 2) * ref.vx - math.sin(th / 2) * ref.vy)
        py = tk * (math.sin(th / 2) * ref.vx + math.cos(th / 2) * ref.vy)
        for i, (x, y) in enumerate(points):
            lx = math.cos(th) * (x - px) + math.sin(th) * (y - py)
            ly = -math.sin(th) * (x - px) + math.cos(th) * (y - py)
            out[k, i] = min(hx - abs(lx), hy - abs(ly))
    return out


def test_penetration_matches_the_formula():
    rng = np.random.default_rng(3)
    pts = rng.uniform(-0.6, 0.6, (40, 2))
    t = np.linspace(0.075, 0.45, 6)
    for ref in (BaseReference(0.4, 0.0, 0.0), BaseReference(0.3, -0.2, 0.8),
                BaseReference(0.0, 0.0, -1.2)):
        got = _penetration(pts, ref, t, 0.13, 0.23)
        np.testing.assert_allclose(got, _depth_reference(pts, ref, t, 0.13, 0.23), atol=1e-12)


def test_scan_points_follow_the_beams_and_skip_invalid_ones():
    angles = np.linspace(-2.0, 2.0, 9)
    ranges = np.array([1.0, np.nan, 2.0, 0.5, np.inf, 1.5, 3.0, 0.0, 1.0])
    valid = np.isfinite(ranges) & (ranges > 0.01)
    for _ in range(2):  # the second call reuses the cached trigonometry
        pts = scan_points(ranges, angles, valid)
        want = np.column_stack((ranges[valid] * np.cos(angles[valid]),
                                ranges[valid] * np.sin(angles[valid])))
        np.testing.assert_array_equal(pts, want)
    # another scan geometry is not served from the cache
    pts = scan_points(ranges, angles + 0.1, valid)
    np.testing.assert_allclose(pts[:, 1], ranges[valid] * np.sin(angles[valid] + 0.1))


def _memory_reference(scans, seconds, stride, radius, fov):
    """What the memory returns for the last of ``scans`` (stamp, points, pose), recomputed
    from scratch with a list of remembered scans."""
    kept = []
    out = None
    for stamp, points, (x, y, a) in scans:
        c, s = math.cos(a), math.sin(a)
        pts = points[::stride]
        pts = pts[np.hypot(pts[:, 0], pts[:, 1]) < radius]
        world = [(x + c * px - s * py, y + s * px + c * py) for px, py in pts]
        kept = [(t, w) for t, w in kept if stamp - t <= seconds]
        back = []
        for _, w in kept:
            for wx, wy in w:
                bx, by = c * (wx - x) + s * (wy - y), -s * (wx - x) + c * (wy - y)
                b = math.atan2(by, bx)
                if b < fov[0] or b > fov[1]:
                    back.append((bx, by))
        kept.append((stamp, world))
        out = np.concatenate((points, np.array(back).reshape(-1, 2)))
    return out


@pytest.mark.parametrize("fov", [(-2.0, 2.0), (-1.0, 1.2)])
def test_point_memory_returns_the_remembered_points_in_the_blind_cone(fov):
    rng = np.random.default_rng(7)
    mem = PointMemory(seconds=0.35, stride=2, radius=1.2, thin_m=0.0)
    scans = []
    pose = np.array([0.0, 0.0, 0.0])
    for k in range(8):
        pose = pose + np.array([0.03, 0.01, 0.4])   # turning on the spot, drifting a little
        pts = rng.uniform(-1.5, 1.5, (30, 2))
        scans.append((0.1 * k, pts, tuple(pose)))
        got = mem.update(0.1 * k, pts, tuple(pose), fov)
        want = _memory_reference(scans, 0.35, 2, 1.2, fov)
        np.testing.assert_allclose(got, want, atol=1e-12)
    assert len(got) > 30   # something was remembered in the blind cone


def test_safe_reference_slows_down_before_a_wall_and_passes_a_clear_way():
    rc, mc = load_robot_config(), load_motion_config()
    wall = np.column_stack((np.full(50, 0.3), np.linspace(-1.0, 1.0, 50)))  # 0.3 m ahead
    fast = BaseReference(0.8, 0.0, 0.0)
    safe, k = safe_reference(fast, wall, rc.footprint, mc.safety)
    assert 0.0 <= k < 1.0 and safe.vx < fast.vx
    # the scaled reference's sweep keeps the margin: the front edge stays short of the wall
    hx = rc.footprint.length / 2 + mc.safety.margin
    assert safe.vx * mc.safety.horizon <= 0.3 - hx + 1e-9
    # backing away from it is untouched
    assert safe_reference(BaseReference(-0.5, 0.0, 0.0), wall, rc.footprint, mc.safety) == \
        (BaseReference(-0.5, 0.0, 0.0), 1.0)


def _safe_reference_plain(ref, points, footprint, params):
    """The guard written out directly: each variant's k by its own bisection, one sweep test
    (all points, all horizon times) per trial."""
    hx = footprint.length / 2 + params.margin
    hy = footprint.width / 2 + params.margin
    t = np.linspace(params.horizon / params.steps, params.horizon, int(params.steps))
    allowed = np.maximum(np.minimum(hx - np.abs(points[:, 0]), hy - np.abs(points[:, 1])), 0.0) \
        + 1e-9

    def ok(c, k):
        return bool(np.all(_depth_reference(points, BaseReference(c.vx * k, c.vy * k,
                                                                  c.omega * k), t, hx, hy)
                           <= allowed))

    if ok(ref, 1.0):
        return ref, 1.0
    w = 0.2
    norm = ref.vx ** 2 + ref.vy ** 2 + w * w * ref.omega ** 2
    best, best_score = BaseReference(), 0.0
    variants = [ref]
    for keep in ((0, 1, 1), (1, 0, 1), (1, 1, 0), (0, 0, 1), (0, 1, 0), (1, 0, 0)):
        c = BaseReference(ref.vx * keep[0], ref.vy * keep[1], ref.omega * keep[2])
        if not c.is_zero and c != ref and c not in variants:
            variants.append(c)
    for c in variants:
        if ok(c, 1.0):
            k = 1.0
        else:
            lo, hi = 0.0, 1.0
            for _ in range(7):
                mid = (lo + hi) / 2
                lo, hi = (mid, hi) if ok(c, mid) else (lo, mid)
            k = lo
        cand = BaseReference(c.vx * k, c.vy * k, c.omega * k)
        score = (cand.vx * ref.vx + cand.vy * ref.vy + w * w * cand.omega * ref.omega) / norm
        if score > best_score + 1e-9:
            best, best_score = cand, score
    return best, best_score


@pytest.mark.parametrize("seed", range(6))
def test_safe_reference_equals_the_plain_bisection_of_every_variant(seed):
    rc, mc = load_robot_config(), load_motion_config()
    rng = np.random.default_rng(seed)
    # a corridor with a wall piece across it and some clutter, near enough to block
    xs = np.linspace(-1.0, 1.5, 60)
    pts = np.concatenate((np.column_stack((xs, np.full(60, 0.27))),
                          np.column_stack((xs, np.full(60, -0.3))),
                          np.column_stack((np.full(15, 0.35), np.linspace(-0.3, 0.0, 15))),
                          rng.uniform(-0.6, 0.6, (10, 2))))
    pts = pts[np.minimum(0.13 - np.abs(pts[:, 0]), 0.23 - np.abs(pts[:, 1])) < 0.0]  # not inside
    blocked = 0
    for _ in range(6):
        ref = BaseReference(*rng.uniform([-0.5, -0.4, -1.2], [0.5, 0.4, 1.2]))
        (got, k) = safe_reference(ref, pts, rc.footprint, mc.safety)
        (want, k_want) = _safe_reference_plain(ref, pts, rc.footprint, mc.safety)
        assert (got.vx, got.vy, got.omega, k) == \
            pytest.approx((want.vx, want.vy, want.omega, k_want), abs=1e-12)
        blocked += k < 1.0
    assert blocked >= 2   # the scene blocks most requests: the bisections are exercised


def test_no_translation_toward_the_blind_cone_behind_the_laser():
    from mazebt.motion.safety import drop_blind_translation
    from mazebt.robot.messages import BaseReference

    back = drop_blind_translation(BaseReference(-0.3, 0.05, 0.4), 1.85)
    assert (back.vx, back.vy, back.omega) == (0.0, 0.0, 0.4)     # turning is kept
    side = BaseReference(-0.05, 0.3, 0.0)                         # ~100 deg: seen, kept
    assert drop_blind_translation(side, 1.85) == side
    assert drop_blind_translation(BaseReference(0.0, 0.0, 1.0), 1.85) == BaseReference(0, 0, 1.0)


def test_a_translation_just_past_the_blind_bearing_is_projected_onto_it():
    import math

    from mazebt.motion.safety import drop_blind_translation
    from mazebt.robot.messages import BaseReference

    for sign in (1.0, -1.0):
        beta = sign * 2.2                       # 0.35 rad past the 1.85 rad limit
        ref = BaseReference(0.2 * math.cos(beta), 0.2 * math.sin(beta), 0.5)
        got = drop_blind_translation(ref, 1.85, 1.3)
        assert math.atan2(got.vy, got.vx) == pytest.approx(sign * 1.85)
        assert math.hypot(got.vx, got.vy) == pytest.approx(0.2 * math.cos(0.35))
        assert got.omega == 0.5
        # Off (0), or farther past the limit than project_rad: dropped as before.
        assert drop_blind_translation(ref, 1.85, 0.0) == BaseReference(0.0, 0.0, 0.5)
        assert drop_blind_translation(ref, 1.85, 0.3) == BaseReference(0.0, 0.0, 0.5)
    # Straight back has no side to project to: dropped.
    assert drop_blind_translation(BaseReference(-0.2, 0.0, 0.0), 1.85, 1.3) == BaseReference()
    # The shipped setting projects only requests just past the limit: nearly straight back, the
    # sign of vy is noise and the projection would jitter from side to side.
    from mazebt.motion.config import load_motion_config
    limit = load_motion_config().safety.blind_project_rad
    assert 0.3 <= limit < math.pi - 1.85
    near_back = BaseReference(-0.2, 0.01, 0.0)
    assert drop_blind_translation(near_back, 1.85, limit) == BaseReference()


def _scan_all(r: float):
    import numpy as np
    from mazebt.robot.messages import LaserScan
    return LaserScan(-2.0, 2.0, 4.0 / 999, 0.01, 10.0, np.full(1000, r), 0.0)


def test_seen_space_refuses_a_turn_through_the_never_seen_blind_cone():
    from mazebt.motion.safety import SeenSpace
    from mazebt.robot.config import load_robot_config

    fp = load_robot_config().footprint
    seen = SeenSpace()
    scan = _scan_all(5.0)
    seen.update((0.0, 0.0, 0.0), scan.ranges, scan.angles, scan.valid, fp)
    # Facing east, the laser has covered its +-2 rad fan; behind the rear corners nothing.
    assert not seen.turn_covered((0.0, 0.0, 0.0), 1.2, 0.45, fp)
    assert not seen.turn_covered((0.0, 0.0, 0.0), -1.2, 0.45, fp)


def test_seen_space_allows_the_turn_once_the_space_behind_was_covered():
    from mazebt.motion.safety import SeenSpace
    from mazebt.robot.config import load_robot_config

    fp = load_robot_config().footprint
    seen = SeenSpace()
    scan = _scan_all(5.0)
    # Seen facing west first (the space behind the east-facing pose), then facing east.
    seen.update((0.0, 0.0, math.pi), scan.ranges, scan.angles, scan.valid, fp)
    seen.update((0.0, 0.0, 0.0), scan.ranges, scan.angles, scan.valid, fp)
    assert seen.turn_covered((0.0, 0.0, 0.0), 1.2, 0.45, fp)


def test_seen_space_counts_where_the_body_stood():
    from mazebt.motion.safety import SeenSpace
    from mazebt.robot.config import load_robot_config

    fp = load_robot_config().footprint
    seen = SeenSpace()
    scan = _scan_all(5.0)
    seen.update((0.0, 0.0, 0.0), scan.ranges, scan.angles, scan.valid, fp)
    # Driven 0.3 m on, facing east: the old footprint covers most of what the rear corners
    # sweep in a small turn.
    seen.update((0.3, 0.0, 0.0), scan.ranges, scan.angles, scan.valid, fp)
    assert seen.turn_covered((0.3, 0.0, 0.0), 0.4, 0.45, fp)


def test_seen_space_trusts_only_cells_covered_since_the_given_stamp():
    from mazebt.motion.safety import SeenSpace
    from mazebt.robot.config import load_robot_config

    fp = load_robot_config().footprint
    seen = SeenSpace()
    scan = _scan_all(5.0)
    # Covered all round at stamp 0, then only the field of view again at stamp 10.
    seen.update((0.0, 0.0, math.pi), scan.ranges, scan.angles, scan.valid, fp, stamp=0.0)
    seen.update((0.0, 0.0, 0.0), scan.ranges, scan.angles, scan.valid, fp, stamp=10.0)
    assert seen.turn_covered((0.0, 0.0, 0.0), 1.2, 0.45, fp)
    assert seen.turn_covered((0.0, 0.0, 0.0), 1.2, 0.45, fp, since=0.0)
    # What the rear corners sweep was covered only at 0: stale for a turn that trusts 8 on.
    assert not seen.turn_covered((0.0, 0.0, 0.0), 1.2, 0.45, fp, since=8.0)
    assert not seen.turn_covered((0.0, 0.0, 0.0), -1.2, 0.45, fp, since=8.0)


def test_seen_space_counts_only_cells_wholly_under_the_body():
    from mazebt.motion.safety import SeenSpace
    from mazebt.robot.config import load_robot_config

    fp = load_robot_config().footprint
    hx, hy = fp.length / 2, fp.width / 2
    beams = np.full(1000, 0.005)                      # returns at 5 mm: the beams cover nothing
    angles = np.linspace(-2.0, 2.0, 1000)
    for a in (0.0, 0.3, math.pi / 4, 1.0):
        seen = SeenSpace()
        seen.update((0.013, -0.021, a), beams, angles, np.ones(1000, dtype=bool), fp)
        iy, ix = np.nonzero(np.isfinite(seen._stamp))
        assert len(ix) > 0
        c, s = math.cos(a), math.sin(a)
        for ox in (0.0, 1.0):                         # every corner of every covered cell
            for oy in (0.0, 1.0):
                dx = seen._origin[0] + (ix + ox) * seen.cell - 0.013
                dy = seen._origin[1] + (iy + oy) * seen.cell + 0.021
                assert np.all(np.abs(c * dx + s * dy) <= hx + 1e-9)
                assert np.all(np.abs(-s * dx + c * dy) <= hy + 1e-9)


def test_sweeps_clear_agrees_with_safe_reference_keeping_the_whole_request():
    rng = np.random.default_rng(11)
    fp, params = load_robot_config().footprint, load_motion_config().safety
    refs = [BaseReference(float(vx), float(vy), float(om))
            for vx, vy, om in rng.uniform([-0.2, -0.3, -1.0], [0.5, 0.3, 1.0], (30, 3))]
    refs.append(BaseReference())
    seen = set()
    for trial in range(20):
        pts = rng.uniform(-0.8, 0.8, (int(rng.integers(0, 60)), 2))
        got = sweeps_clear(refs, pts, fp, params)
        want = [safe_reference(r, pts, fp, params)[1] >= 1.0 for r in refs]
        assert got == want
        seen |= set(got)
    assert seen == {True, False}   # both verdicts were exercised


def _beams(n=1000):
    return -2.0 + 4.0 / (n - 1) * np.arange(n)


def test_median_points_shrink_range_noise_and_keep_a_step():
    a = _beams()
    rng = np.random.default_rng(5)
    # A wall 1 m ahead across the middle beams, a farther wall (2 m) beyond a step elsewhere.
    true = np.where(np.abs(a) < 0.5, 1.0 / np.cos(a), 2.0)
    noisy = true + rng.normal(0.0, 0.02, a.size)
    valid = np.ones(a.size, dtype=bool)
    raw = scan_points(noisy, a, valid)
    med = median_points(noisy, a, valid, 7)
    assert med.shape == raw.shape
    mid = np.abs(a) < 0.45
    err = lambda p: np.hypot(p[mid, 0], p[mid, 1]) - true[mid]
    assert np.std(err(med)) < 0.6 * np.std(err(raw))
    # Noise alone is never an edge: keeping edges adds nothing on a wall.
    assert len(median_points(true + 0.01 * np.sign(np.sin(37 * a)), a, valid, 7, 0.06)) == a.size
    # The step at |a| = 0.5 stays within a beam of where it was.
    r = np.hypot(med[:, 0], med[:, 1])
    jumps = np.flatnonzero(np.abs(np.diff(r)) > 0.5)
    assert len(jumps) == 2
    assert np.all(np.abs(np.abs(a[jumps]) - 0.5) < 2 * 4.0 / 999)


def test_median_points_drop_a_lone_return_and_pass_through_at_one():
    a = _beams()
    r = np.full(a.size, np.inf)
    r[500] = 0.3
    valid = np.isfinite(r)
    assert len(median_points(r, a, valid, 7)) == 0
    # ... unless nearer returns than their median are kept as edges.
    kept = median_points(r, a, valid, 7, keep_nearer=0.06)
    assert np.allclose(kept, scan_points(r, a, valid))
    assert np.array_equal(median_points(r, a, valid, 1), scan_points(r, a, valid))


def test_memory_keeps_an_old_point_near_in_the_blind_cone_only():
    fov = (-2.0, 2.0)
    near_pt, far_pt = np.array([[0.3, 0.0]]), np.array([[1.0, 0.0]])
    for keep, expect in ((0.5, 1), (0.0, 0)):
        mem = PointMemory(seconds=1.0, stride=1, radius=1.2, keep_near=keep)
        mem.update(0.0, np.vstack([near_pt, far_pt]), (0.0, 0.0, 0.0), fov)
        # Turned round and long past the memory's age: both points lie straight behind.
        got = mem.update(5.0, np.empty((0, 2)), (0.0, 0.0, math.pi), fov)
        assert len(got) == expect
        if expect:
            np.testing.assert_allclose(got[0], [-0.3, 0.0], atol=1e-12)
    # In the field of view an old point goes: the scan itself shows what is there now.
    mem = PointMemory(seconds=1.0, stride=1, radius=1.2, keep_near=0.5)
    mem.update(0.0, near_pt, (0.0, 0.0, 0.0), fov)
    mem.update(5.0, np.empty((0, 2)), (0.0, 0.0, 0.0), fov)
    assert len(mem.update(5.5, np.empty((0, 2)), (0.0, 0.0, math.pi), fov)) == 0


def test_memory_of_a_wall_driven_along_holds_one_point_per_square():
    fov = (-2.0, 2.0)
    mem = PointMemory(seconds=2.0, stride=1, radius=1.2, thin_m=0.02)
    wall_y = np.linspace(-1.0, 1.0, 400)         # a wall 0.6 m ahead, 5 mm between returns
    for k in range(50):                           # driving 1 cm a scan along it
        x = 0.01 * k
        mem.update(0.01 * k, np.column_stack((np.full(400, 0.6), wall_y - x)), (0.0, x, 0.0), fov)
    # 50 scans of 400 points, one wall 2.5 m long (the part within 1.2 m): one per 2 cm
    assert len(mem) <= 2 * (1.5 / 0.02)
    got = mem.update(1.0, np.empty((0, 2)), (0.0, 0.5, math.pi), fov)
    assert len(got) > 0 and np.allclose(got[:, 0], -0.6, atol=0.02)
    gaps = np.diff(np.sort(got[:, 1]))
    assert gaps.max() <= 2 * math.sqrt(2) * 0.02 + 1e-9   # no gap a corner could slip into


def test_old_blind_cone_points_are_thinned_to_one_per_square_the_newest():
    fov = (-2.0, 2.0)
    mem = PointMemory(seconds=1.0, stride=1, radius=1.2, keep_near=1.2, thin_m=0.02)
    # The same wall point seen in ten scans (the robot dithering), 1 mm apart, then turned round.
    for k in range(10):
        mem.update(0.01 * k, np.array([[0.5 + 0.001 * k, 0.0]]), (0.0, 0.0, 0.0), fov)
    got = mem.update(5.0, np.empty((0, 2)), (0.0, 0.0, math.pi), fov)
    assert len(got) == 1
    np.testing.assert_allclose(got[0], [-0.509, 0.0], atol=1e-9)   # the newest copy
    # A second wall square apart stays: thinning merges copies, not separate walls.
    mem = PointMemory(seconds=1.0, stride=1, radius=1.2, keep_near=1.2, thin_m=0.02)
    mem.update(0.0, np.array([[0.5, 0.0], [0.5, 0.1]]), (0.0, 0.0, 0.0), fov)
    assert len(mem.update(5.0, np.empty((0, 2)), (0.0, 0.0, math.pi), fov)) == 2


def test_seen_space_keeps_the_margin_to_space_never_covered():
    """Covered down to 4 cm beside the body's right side, and nothing beyond (a wall's side
    the beams only passed along, gen_maze_9): a turn or a backing that keeps the bare outline
    in covered cells is refused once the outline is grown by the guard's margin."""
    from mazebt.motion.safety import SeenSpace
    from mazebt.robot.messages import LaserScan

    fp = load_robot_config().footprint
    seen = SeenSpace()
    a = np.linspace(-2.0, 2.0, 1000)
    for heading in (math.pi, 0.0):
        down = np.sin(a + heading)
        r = np.where(down < -1e-3, np.minimum(5.0, -0.24 / np.minimum(down, -1e-3)), 5.0)
        scan = LaserScan(-2.0, 2.0, 4.0 / 999, 0.01, 10.0, r, 0.0)
        seen.update((0.0, 0.0, heading), scan.ranges, scan.angles, scan.valid, fp)
    east = (0.0, 0.0, 0.0)
    assert seen.turn_covered(east, 0.4, 0.45, fp, margin=0.03)      # small: stays 3 cm clear
    for omega, vx, vy in ((0.8, 0.0, 0.0), (1.2, 0.0, 0.0), (0.0, -0.1, -0.05)):
        assert seen.turn_covered(east, omega, 0.45, fp, vx=vx, vy=vy)
        assert not seen.turn_covered(east, omega, 0.45, fp, vx=vx, vy=vy, margin=0.03)
