"""EKF localiser: measurement model, filter consistency (NEES), degenerate input, config loading."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.stats import chi2

from _landmarks import seen
from mazebt.errors import UserError
from mazebt.robot.messages import Odometry
from mazebt.vision.perception import WallLine
from mazebt.world_model import localisation as loc
from mazebt.world_model.frames import compose
from mazebt.world_model.motion_model import wrap_angle
from mazebt.world_model.wall_map import WallMap

CFG = loc.load_localisation_config()
# a corridor along x: left and right walls, a far end wall and a back wall
CORRIDOR = [((-1.0, 0.5), (14.0, 0.5)), ((-1.0, -0.5), (14.0, -0.5)),
            ((14.0, -0.5), (14.0, 0.5)), ((-1.0, -0.5), (-1.0, 0.5))]


def fd_jacobian(fun, v, eps=1e-6):
    cols = []
    for e in np.eye(len(v)) * eps:
        d = fun(v + e) - fun(v - e)
        d[0] = wrap_angle(d[0])
        cols.append(d / (2 * eps))
    return np.column_stack(cols)


# ---- measurement model -----------------------------------------------------------------------
@pytest.mark.parametrize("flip", [False, True])
@pytest.mark.parametrize("alpha_w, r_w", [(0.3, 2.0), (math.pi - 0.01, 1.5), (-2.0, -0.7)])
def test_measurement_jacobians_match_finite_differences(alpha_w, r_w, flip):
    x = np.array([0.4, -0.3, 1.1])
    hx = lambda s: loc.h_line(s, alpha_w, r_w, flip).ravel()  # noqa: E731
    assert np.allclose(loc.h_jacobian(x, alpha_w, r_w, flip), fd_jacobian(hx, x), atol=1e-6)
    hw = lambda m: loc.h_line(x, m[0], m[1], flip).ravel()  # noqa: E731
    assert np.allclose(loc.h_map_jacobian(x, alpha_w, flip),
                       fd_jacobian(hw, np.array([alpha_w, r_w])), atol=1e-6)


@pytest.mark.parametrize("pose", [(0.0, 0.0, 0.0), (3.0, 0.2, 0.5), (2.0, -0.1, 3.1),
                                  (5.0, 0.0, -3.1)])
def test_h_predicts_what_the_robot_sees_from_either_side(pose):
    m = WallMap.from_segments(CFG.map, CORRIDOR)
    for wall, seg in zip(m.walls, CORRIDOR):
        z = seen(seg, pose)
        flip = loc.seen_from_behind(np.array(pose), wall.alpha, wall.r)
        h = loc.h_line(np.array(pose), wall.alpha, wall.r, flip).ravel()
        assert h[1] >= 0.0
        assert wrap_angle(h[0] - z.alpha) == pytest.approx(0.0, abs=1e-9)
        assert h[1] == pytest.approx(z.p, abs=1e-9)


def test_residual_wraps_the_angle():
    y = loc.residual(np.array([[math.pi - 0.01], [1.0]]), np.array([[-math.pi + 0.01], [0.9]]))
    assert y.ravel() == pytest.approx([-0.02, 0.1])
    y = loc.residual(np.array([-math.pi + 0.01, 1.0]), np.array([math.pi - 0.01, 1.0]))
    assert y == pytest.approx([0.02, 0.0])


# ---- consistency -----------------------------------------------------------------------------
def visible(pose):
    """The corridor walls in the laser's field (-2..2 rad) from a pose, as landmarks."""
    out = []
    for seg in CORRIDOR:
        mid = np.mean(seg, axis=0)
        bearing = wrap_angle(math.atan2(mid[1] - pose[1], mid[0] - pose[0]) - pose[2])
        if abs(bearing) < 2.0 or np.hypot(*(mid - pose[:2])) < 2.0:
            out.append(seg)
    return out


TRUE_NOISE = loc.Localiser(CFG)


def simulate(localiser, rng, steps, step_m=0.05, bias=0.0, noise=True, sig=(0.002, 0.003),
             landmarks=True):
    """A straight run along the corridor; returns (true poses, estimates)."""
    truth = np.array([0.0, 0.0, 0.0])
    odom = (0.0, 0.0, 0.0)
    localiser.step(Odometry(*odom, 0.0), [])
    poses, ests = [], []
    for k in range(steps):
        d_true = np.array([step_m, 0.0, 0.002 * math.sin(0.1 * k)])
        d_odo = d_true * np.array([1.0 + bias, 1.0, 1.0])
        if noise:  # odometry noise as the default configuration models it
            d_odo = d_odo + rng.multivariate_normal(np.zeros(3), TRUE_NOISE.increment_noise(d_true))
        truth = np.array(compose(tuple(truth), tuple(d_true)))
        odom = compose(odom, tuple(d_odo))
        obs = [seen(s, tuple(truth), *sig, rng=rng) for s in visible(truth)] if landmarks else []
        est = localiser.step(Odometry(*odom, 0.1 * (k + 1)), obs)
        poses.append(truth)
        ests.append(est)
    return np.array(poses), ests


def test_nees_of_a_straight_run_is_inside_its_chi_square_bounds():
    cfg = dataclasses.replace(CFG, measurement=dataclasses.replace(CFG.measurement,
                                                                   sigma_scale=1.0))
    rng = np.random.default_rng(7)
    runs, steps = 25, 60
    nees = np.zeros((runs, steps))
    for i in range(runs):
        L = loc.Localiser(cfg, wall_map=WallMap.from_segments(cfg.map, CORRIDOR), learn_map=False)
        truth, ests = simulate(L, rng, steps)
        for k, (t, e) in enumerate(zip(truth, ests)):
            err = np.array(e.pose) - t
            err[2] = wrap_angle(err[2])
            nees[i, k] = err @ np.linalg.solve(e.covariance, err)
    mean = nees.mean(axis=0)
    lo, hi = chi2.ppf([0.025, 0.975], 3 * runs) / runs
    inside = np.mean((mean >= lo) & (mean <= hi))
    assert inside >= 0.85, f"only {inside:.0%} of steps inside [{lo:.2f}, {hi:.2f}]"
    overall_lo, overall_hi = chi2.ppf([0.005, 0.995], 3 * runs * steps) / (runs * steps)
    assert overall_lo <= nees.mean() <= overall_hi * 1.1


def test_a_mapping_run_beats_biased_dead_reckoning():
    L = loc.Localiser()
    rng = np.random.default_rng(2)
    truth, ests = simulate(L, rng, 120, bias=0.05)
    err = [math.hypot(e.pose[0] - t[0], e.pose[1] - t[1]) for t, e in zip(truth, ests)]
    assert max(err) < 0.05                        # dead reckoning is 0.3 m off by the end
    assert len(L.wall_map) == len(CORRIDOR)       # no duplicates of the walls seen 120 times
    assert sum(e.associated for e in ests[10:]) > 3 * 110


# ---- degenerate input ------------------------------------------------------------------------
def test_no_landmarks_is_dead_reckoning_with_growing_covariance():
    L = loc.Localiser()
    truth, ests = simulate(L, np.random.default_rng(1), 80, noise=False, landmarks=False)
    assert ests[-1].pose == pytest.approx(tuple(truth[-1]), abs=1e-9)
    assert np.trace(ests[-1].covariance) > np.trace(ests[0].covariance) > 0
    assert len(L.wall_map) == 0


def test_one_landmark_bounds_only_what_it_observes():
    m = WallMap.from_segments(CFG.map, CORRIDOR[:1])       # only the left wall
    L = loc.Localiser(wall_map=m, learn_map=False)
    rng = np.random.default_rng(4)
    truth = (0.0, 0.0, 0.0)
    L.step(Odometry(0.0, 0.0, 0.0, 0.0), [])
    odom = (0.0, 0.0, 0.0)
    for k in range(100):
        truth = compose(truth, (0.05, 0.0, 0.0))
        odom = compose(odom, (0.05 * 1.05, 0.003, 0.002))   # biased along, sideways and in heading
        est = L.step(Odometry(*odom, 0.1 * k), [seen(CORRIDOR[0], truth, rng=rng)])
    sd = np.sqrt(np.diag(est.covariance))
    assert abs(est.pose[1] - truth[1]) < 0.02 and abs(est.pose[2]) < 0.01   # observed
    assert sd[0] > 5 * sd[1]                                               # along: not observed
    assert np.all(np.isfinite(est.covariance))


def test_invalid_observations_are_rejected_not_raised():
    m = WallMap.from_segments(CFG.map, CORRIDOR)
    L = loc.Localiser(wall_map=m, learn_map=True)
    good = seen(CORRIDOR[0], (0.0, 0.0, 0.0))
    bad = [dataclasses.replace(good, alpha=float("nan")), dataclasses.replace(good, p=float("inf")),
           dataclasses.replace(good, p=-0.5), dataclasses.replace(good, start=(float("nan"), 0.0)),
           dataclasses.replace(good, sigma_p=float("nan")),
           WallLine(0.0, 1.0, (1.0, 0.0), (1.0, 0.01))]     # 1 cm long: too short to use
    est = L.update(bad)
    assert est.rejected == len(bad) and est.associated == 0 and len(L.wall_map) == len(CORRIDOR)
    assert all(math.isfinite(v) for v in est.pose)
    est = L.update(bad + [good])
    assert est.associated == 1


def test_zero_sigma_landmark_uses_the_floor():
    L = loc.Localiser(wall_map=WallMap.from_segments(CFG.map, CORRIDOR), learn_map=False)
    est = L.update([dataclasses.replace(seen(CORRIDOR[0], (0.0, 0.0, 0.0)), sigma_alpha=0.0,
                                        sigma_p=0.0)])
    assert est.associated == 1 and np.all(np.linalg.eigvalsh(est.covariance) > 0)


def test_huge_odometry_jump_is_skipped_and_tracking_continues():
    L = loc.Localiser(wall_map=WallMap.from_segments(CFG.map, CORRIDOR), learn_map=False)
    L.step(Odometry(0.0, 0.0, 0.0, 0.0), [])
    est = L.step(Odometry(50.0, -20.0, 2.0, 0.1), [])            # a glitch
    assert est.odometry_skipped and est.pose == pytest.approx((0.0, 0.0, 0.0))
    est = L.step(Odometry(float("nan"), 0.0, 0.0, 0.2), [])
    assert not est.odometry_skipped or est.pose == pytest.approx((0.0, 0.0, 0.0))
    # motion continues from the glitched baseline: 5 cm ahead along its heading is 5 cm ahead
    est = L.step(Odometry(50.0 + 0.05 * math.cos(2.0), -20.0 + 0.05 * math.sin(2.0), 2.0, 0.3), [])
    assert not est.odometry_skipped
    assert est.pose == pytest.approx((0.05, 0.0, 0.0), abs=1e-9)
    est = L.step(None, [seen(s, (0.05, 0.0, 0.0)) for s in CORRIDOR])
    assert est.associated == 4 and est.pose == pytest.approx((0.05, 0.0, 0.0), abs=1e-3)


def test_lost_estimate_relocks():
    m = WallMap.from_segments(CFG.map, CORRIDOR)
    L = loc.Localiser(wall_map=m, learn_map=False, pose=(2.0, 0.08, 0.0),
                      covariance=np.diag([1e-6, 1e-6, 1e-6]))   # 8 cm off, but sure of itself
    truth = (2.0, 0.0, 0.0)
    for _ in range(30):
        est = L.update([seen(s, truth) for s in CORRIDOR])
    assert abs(est.pose[1]) < 0.01


def test_wall_seen_from_behind_corrects_the_pose():
    # the map holds y = 0.5 as seen from below; the robot is above it, 0.4 m away, believed 0.45
    m = WallMap.from_segments(CFG.map, [((-1.0, 0.5), (4.0, 0.5))])
    L = loc.Localiser(wall_map=m, learn_map=False, pose=(1.0, 0.95, 0.0),
                      covariance=np.diag([0.05, 0.05, 0.01]) ** 2)
    est = L.update([seen(((-1.0, 0.5), (4.0, 0.5)), (1.0, 0.9, 0.0))])
    assert est.associated == 1 and est.pose[1] == pytest.approx(0.9, abs=0.005)


def test_predict_velocity_matches_increment():
    a, b = loc.Localiser(), loc.Localiser()
    a.predict_velocity(np.array([0.4, 0.1, 0.3]), 0.1)
    b.predict_increment(np.array([0.04, 0.01, 0.03]))
    assert a.pose == pytest.approx(b.pose) and np.allclose(a.covariance, b.covariance)
    assert not a.predict_velocity(np.array([0.4, 0.0, 0.0]), float("nan"))


# ---- configuration ---------------------------------------------------------------------------
def test_config_file_round_trip_and_errors(tmp_path):
    text = loc.DEFAULT_PATH.read_text()
    good = tmp_path / "loc.yaml"
    good.write_text(text)
    assert loc.load_localisation_config(good) == CFG
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("gate_chi2: 9.21", "gate_chi: 9.21")
                   .replace("max_gap_m: 0.3", "max_gap_m: -1")
                   .replace("learn: true", "learn: maybe"))
    with pytest.raises(UserError) as exc:
        loc.load_localisation_config(bad)
    msg = str(exc.value)
    assert "map.gate_chi" in msg and "did you mean 'gate_chi2'" in msg
    assert "map.max_gap_m" in msg and "at least 0" in msg
    assert "map.learn" in msg and "true or false" in msg
    with pytest.raises(UserError, match="no such file"):
        loc.load_localisation_config(tmp_path / "missing.yaml")


def test_a_scan_of_invalid_readings_changes_nothing():
    from mazebt.robot.config import load_robot_config
    from mazebt.robot.messages import LaserScan
    from mazebt.vision import perceive

    spec = load_robot_config().laser
    ranges = np.full(spec.beams, np.nan)
    ranges[::3], ranges[1::3] = 0.0, np.inf
    scan = LaserScan(spec.angle_min, spec.angle_max, spec.angle_increment, spec.range_min,
                     spec.range_max, ranges, 1.0)
    L = loc.Localiser(wall_map=WallMap.from_segments(CFG.map, CORRIDOR))
    L.step(Odometry(0.0, 0.0, 0.0, 0.0), [])
    est = L.step(Odometry(0.05, 0.0, 0.0, 0.1), perceive(scan).landmarks)
    assert est.associated == est.added == 0 and len(L.wall_map) == len(CORRIDOR)
    assert est.pose == pytest.approx((0.05, 0.0, 0.0)) and np.all(np.isfinite(est.covariance))


def test_simulated_corridor_run_with_vision_landmarks_beats_drifting_odometry():
    from mazebt.robot.messages import BaseReference
    from mazebt.simulator import load_sim_config, make
    from mazebt.vision import perceive
    from mazebt.world_model.frames import relative

    sim = make("corridor_left", seed=1, config=load_sim_config(overrides={"odometry": {
        "distance_scale_error": 0.05, "heading_scale_error": 0.02,
        "heading_drift_rad_per_m": 0.02, "noise_sigma": 0.002}}))
    start = sim.pose
    L = loc.Localiser()
    sim.command(BaseReference(vx=0.4))
    for _ in range(110):                                   # 4.4 m along the corridor
        est = L.step(sim.odometry(), perceive(sim.scan()).landmarks)
        sim.run_for(0.1)
    est = L.step(sim.odometry(), perceive(sim.scan()).landmarks)
    truth, odo = relative(start, sim.pose), sim.odometry()
    assert sim.outcome is None
    # the side walls fix lateral position and heading; along the corridor nothing is in view
    # until the side corridor's far wall, so the drift before it stays (but no worse)
    assert abs(odo.y - truth[1]) > 0.1 and abs(wrap_angle(odo.a - truth[2])) > 0.08
    assert abs(est.pose[1] - truth[1]) < 0.02
    assert abs(math.degrees(wrap_angle(est.pose[2] - truth[2]))) < 0.5
    assert abs(est.pose[0] - truth[0]) <= abs(odo.x - truth[0]) + 0.02
    assert 4 <= len(L.wall_map) <= 10                      # six walls in the world, some unseen


def test_odometry_heading_crossing_pi_is_a_small_turn_not_a_jump():
    L = loc.Localiser(pose=(0.0, 0.0, math.pi - 0.01))
    L.step(Odometry(0.0, 0.0, math.pi - 0.01, 0.0), [])
    est = L.step(Odometry(0.0, 0.0, -math.pi + 0.01, 0.1), [])
    assert not est.odometry_skipped
    assert wrap_angle(est.pose[2] - (math.pi + 0.01)) == pytest.approx(0.0, abs=1e-12)
    assert -math.pi <= est.pose[2] < math.pi


# ---- the stacked update ----------------------------------------------------------------------
def _r_meas(w, cfg=CFG):
    """R of a landmark as docs/localisation.md states it (sigmas about the extent's midpoint)."""
    mc = cfg.measurement
    sa = max(w.sigma_alpha, mc.min_sigma_alpha) * mc.sigma_scale
    sp = max(w.sigma_p, mc.min_sigma_p) * mc.sigma_scale
    mid = 0.5 * (np.array(w.start) + np.array(w.end))
    s_c = -mid[0] * math.sin(w.alpha) + mid[1] * math.cos(w.alpha)
    return np.array([[sa ** 2, s_c * sa ** 2], [s_c * sa ** 2, sp ** 2 + s_c ** 2 * sa ** 2]])


def _sequential(x0, p0, pairs):
    """Reference: one filterpy EKF update per (landmark, wall), each at the running estimate."""
    from filterpy.kalman import ExtendedKalmanFilter

    ekf = ExtendedKalmanFilter(dim_x=3, dim_z=2)
    ekf.x, ekf.P = np.array(x0, dtype=float).reshape(3, 1), np.array(p0, dtype=float)
    for w, wall in pairs:
        flip = loc.seen_from_behind(ekf.x, wall.alpha, wall.r)
        hw = loc.h_map_jacobian(ekf.x, wall.alpha, flip)
        args = (wall.alpha, wall.r, flip)
        ekf.update(np.array([[wrap_angle(w.alpha)], [w.p]]), loc.h_jacobian, loc.h_line,
                   R=_r_meas(w) + hw @ wall.cov @ hw.T, args=args, hx_args=args,
                   residual=loc.residual)
    return ekf.x.ravel(), ekf.P


def test_stacked_update_equals_sequential_updates_to_first_order():
    m = WallMap.from_segments(CFG.map, CORRIDOR)
    prior = (3.0, 0.06, 0.02)                        # 6 cm and 1.1 deg off the truth
    p0 = np.diag([0.03, 0.03, 0.01]) ** 2
    truth = (3.0, 0.0, 0.0)
    obs = [seen(CORRIDOR[0], truth, rng=np.random.default_rng(3)),    # left wall: y and theta
           seen(CORRIDOR[2], truth, rng=np.random.default_rng(4))]    # far end: x and theta
    L = loc.Localiser(wall_map=m, learn_map=False, pose=prior, covariance=p0)
    est = L.update(obs)
    x_ref, p_ref = _sequential(prior, p0, [(obs[0], m[0]), (obs[1], m[2])])
    assert est.associated == 2
    # equal but for H_w (the wall's own uncertainty) taken at the prior, not at the estimate
    # after the first landmark: a second-order term, here 1e-7 m against a 6 cm correction
    assert np.array(est.pose) == pytest.approx(x_ref, abs=1e-6)
    assert np.allclose(est.covariance, p_ref, rtol=0.0, atol=1e-4 * np.abs(p_ref).max())
    # the update did real work: the estimate moved onto the truth and shrank its covariance
    assert abs(est.pose[1] - truth[1]) < 0.025 and abs(est.pose[2]) < 0.005   # 2 sigma of P
    assert np.trace(est.covariance) < 0.1 * np.trace(p0)
    # the order of the landmarks does not matter
    L2 = loc.Localiser(wall_map=m, learn_map=False, pose=prior, covariance=p0)
    est2 = L2.update(obs[::-1])
    assert est2.pose == pytest.approx(est.pose, abs=1e-12)


def test_stacked_residual_wraps_the_angle():
    # the back wall x = -1 is stored with normal 0 and seen from behind: the prediction is
    # alpha_w - theta + pi = pi - 0.002, the observation -pi + 0.001 (the unwrapped residual is
    # -2 pi + 0.003); a second landmark on the left wall is stacked with it
    m = WallMap.from_segments(CFG.map, CORRIDOR)
    prior, truth = (0.0, 0.0, 0.002), (0.0, 0.0, -0.001)
    p0 = np.diag([0.01, 0.01, 0.01]) ** 2
    obs = [seen(CORRIDOR[3], truth), seen(CORRIDOR[0], truth)]
    assert m[3].alpha == pytest.approx(0.0) and obs[0].alpha == pytest.approx(-math.pi + 0.001)
    L = loc.Localiser(wall_map=m, learn_map=False, pose=prior, covariance=p0)
    est = L.update(obs)
    assert est.associated == 2
    assert est.pose[2] == pytest.approx(truth[2], abs=3e-4)      # pulled by 0.003, not 2 pi
    x_ref, _ = _sequential(prior, p0, [(obs[0], m[3]), (obs[1], m[0])])
    assert np.array(est.pose) == pytest.approx(x_ref, abs=1e-6)


def test_symmetric_3x3_inverse_by_cofactors():
    rng = np.random.default_rng(7)
    for _ in range(50):
        a = rng.normal(size=(3, 3))
        m = a @ a.T + np.diag(rng.uniform(1e-8, 1e-2, 3))       # positive definite, badly scaled
        up = (m[0, 0], m[0, 1], m[0, 2], m[1, 1], m[1, 2], m[2, 2])
        q = loc._inv_sym3(*up)
        ref = np.linalg.inv(m)
        got = np.array([[q[0], q[1], q[2]], [q[1], q[3], q[4]], [q[2], q[4], q[5]]])
        assert np.allclose(got @ m, np.eye(3), atol=1e-6)
        assert np.allclose(got, ref, rtol=1e-6, atol=1e-9 * np.abs(ref).max())
    assert loc._inv_sym3(1.0, 0.0, 0.0, -1.0, 0.0, 1.0) is None        # indefinite
    assert loc._inv_sym3(1.0, 1.0, 0.0, 1.0, 0.0, 1.0) is None         # singular
