"""Motion-skill leaves on a blackboard fixture: RUNNING, SUCCESS, FAILURE and preemption."""

import math

import pytest

from py_trees.common import Status

from leafkit import Board, corner, perception, scan_corridor, tick
from mazebt.bt.leaves.choice import ChooseOpening
from mazebt.bt.leaves.motion import (
    FollowCorridor, LeaveExit, SafetyGuard, Stop, TakeTurn, TurnAround,
)
from mazebt.robot.messages import STOP, BaseReference, LaserScan, Odometry
from mazebt.vision.perception import JunctionKind, Opening


def test_follow_corridor_runs_centred_and_aligned():
    b = Board()
    b.put(perception=perception(e_z=0.1, e_y=0.05))
    leaf = FollowCorridor()
    assert tick(leaf) == Status.RUNNING
    cmd = b.command
    assert cmd.vx > 0.3
    assert cmd.vy > 0 and cmd.omega > 0  # steer toward the centre and the world axis


def test_follow_corridor_slows_before_a_wall_and_fails_when_blocked():
    b = Board()
    b.put(scan=scan_corridor(1.0, front=0.6))
    leaf = FollowCorridor(blocked_timeout=1.0)
    assert tick(leaf) == Status.RUNNING
    assert 0 < b.command.vx < 0.5
    b.put(scan=scan_corridor(1.0, front=0.3))
    assert tick(leaf) == Status.RUNNING
    assert b.command.vx == 0.0
    b.put(time=1.5)
    assert tick(leaf) == Status.FAILURE


def test_follow_corridor_succeeds_at_a_decision_point_when_asked():
    b = Board()
    b.put(perception=perception(JunctionKind.JUNCTION, ["left"], distance=0.4))
    assert tick(FollowCorridor(until_decision=True)) == Status.SUCCESS
    assert tick(FollowCorridor()) == Status.RUNNING


def test_preempted_skill_leaves_a_stop_behind():
    b = Board()
    leaf = FollowCorridor()
    tick(leaf)
    assert b.command != STOP
    leaf.stop(Status.INVALID)
    assert b.command == STOP


def _drive(b, leaf, ticks, dt=0.1):
    """Integrate the leaf's commands as a perfect base would, feeding odometry back."""
    x = y = a = 0.0
    for i in range(ticks):
        status = tick(leaf)
        if status != Status.RUNNING:
            return status, (x, y, a)
        c = b.command
        x += dt * (c.vx * math.cos(a) - c.vy * math.sin(a))
        y += dt * (c.vx * math.sin(a) + c.vy * math.cos(a))
        a += dt * c.omega
        b.put(odometry=Odometry(x, y, a, (i + 1) * dt), time=(i + 1) * dt)
    return leaf.status, (x, y, a)


def test_take_turn_left_ends_in_the_side_corridor_facing_it():
    b = Board()
    b.put(perception=perception(JunctionKind.JUNCTION, ["left", "front"], distance=0.8,
                                corners=[(Opening.LEFT, corner(0.8, 1.6, 0.5))]),
          chosen_opening=Opening.LEFT)
    status, (x, y, a) = _drive(b, TakeTurn(), 200)
    assert status == Status.SUCCESS
    # Handed over to corridor following on the side corridor's centre line, facing it, before
    # the mouth (0.5 m to the left).
    assert abs(x - 1.2) < 0.08 and 0.2 < y < 0.5
    assert abs(a - math.pi / 2) < 0.1


def test_take_turn_right_by_parameter():
    b = Board()
    b.put(perception=perception(JunctionKind.JUNCTION, ["right"], distance=0.5,
                                corners=[(Opening.RIGHT, corner(0.5, 1.3, 0.5))]))
    status, (x, y, a) = _drive(b, TakeTurn(opening="right"), 200)
    assert status == Status.SUCCESS
    assert abs(x - 0.9) < 0.08 and -0.5 < y < -0.2 and abs(a + math.pi / 2) < 0.1


def test_take_turn_fails_without_that_opening():
    b = Board()
    b.put(perception=perception(JunctionKind.JUNCTION, ["left"], distance=0.5,
                                corners=[(Opening.LEFT, corner())]))
    assert tick(TakeTurn(opening="right")) == Status.FAILURE
    assert b.command == STOP


def test_take_turn_fails_when_it_makes_no_progress():
    b = Board()
    b.put(perception=perception(JunctionKind.JUNCTION, ["left"], distance=0.5,
                                corners=[(Opening.LEFT, corner())]))
    leaf = TakeTurn(opening="left", stall_timeout=1.0)
    assert tick(leaf) == Status.RUNNING
    for t in (0.5, 1.0, 1.6):  # odometry never moves: a blocked base
        b.put(time=t)
        status = tick(leaf)
    assert status == Status.FAILURE


def test_turn_around_rotates_half_a_turn():
    b = Board()
    status, (_, _, a) = _drive(b, TurnAround(), 100)
    assert status == Status.SUCCESS
    assert abs(abs(a) - math.pi) < 0.06


def test_stop_waits_for_standstill():
    b = Board()
    leaf = Stop()
    b.put(odometry=Odometry(0, 0, 0, 0.0))
    assert tick(leaf) == Status.RUNNING
    assert b.command == STOP
    b.put(odometry=Odometry(0.03, 0, 0, 0.1))  # still rolling
    assert tick(leaf) == Status.RUNNING
    b.put(odometry=Odometry(0.03, 0, 0, 0.2))
    assert tick(leaf) == Status.SUCCESS


def test_leave_exit_keeps_driving():
    b = Board()
    b.put(perception=perception(JunctionKind.EXIT))
    assert tick(LeaveExit(), 3) == Status.RUNNING
    assert b.command.vx == 0.5


def test_safety_guard_scales_a_command_toward_a_wall():
    b = Board()
    m, horizon = b.motion_config.safety.margin, b.motion_config.safety.horizon
    b.put(scan=scan_corridor(1.0, front=0.3), command=BaseReference(0.5, 0.0, 0.0))
    guard = SafetyGuard()
    assert tick(guard) == Status.RUNNING
    # The sweep over the horizon may use only the free space in front of the grown box.
    free = 0.3 - 0.1 - m
    assert 0.5 * free / horizon < b.command_safe.vx <= free / horizon + 1e-3
    b.put(scan=scan_corridor(1.0, front=0.1 + m + 0.005))
    tick(guard)
    assert b.command_safe.vx < 0.02
    b.put(scan=scan_corridor(1.0), command=BaseReference(0.5, 0.0, 0.0))
    tick(guard)
    assert b.command_safe == BaseReference(0.5, 0.0, 0.0)
    # Sideways in a 0.5 m corridor: the wall is 0.05 m beside the body.
    b.put(scan=scan_corridor(0.5), command=BaseReference(0.0, 0.5, 0.0))
    tick(guard)
    assert b.command_safe.vy <= (0.05 - m) / horizon + 1e-3
    guard.stop(Status.INVALID)
    assert b.command_safe == STOP


def test_choose_opening_follows_preference():
    b = Board()
    b.put(perception=perception(JunctionKind.JUNCTION, ["left", "right"], distance=0.3))
    assert tick(ChooseOpening(preference=["right", "left"])) == Status.SUCCESS
    assert b.chosen_opening is Opening.RIGHT
    b.put(perception=perception(JunctionKind.JUNCTION, ["front"], distance=0.3))
    assert tick(ChooseOpening(preference=["right", "left"])) == Status.FAILURE


def _without_blind_rule(b) -> None:
    """Let the guard pass translations toward the blind cone, so the memory alone must stop them."""
    import dataclasses

    cfg = b.motion_config
    b.put(motion_config=dataclasses.replace(
        cfg, safety=dataclasses.replace(cfg.safety, blind_bearing=math.pi)))


def test_safety_guard_refuses_to_back_into_the_blind_cone():
    b = Board()
    b.put(scan=scan_corridor(2.0), command=BaseReference(-0.4, 0.0, 0.3))
    tick(SafetyGuard())
    assert (b.command_safe.vx, b.command_safe.vy) == (0.0, 0.0) and b.command_safe.omega > 0


def test_safety_guard_projects_a_translation_just_past_the_blind_bearing():
    # Open all round: a request at 2.2 rad (the limit is 1.85) is sent along the limit.
    b = Board()
    b.put(scan=scan_corridor(2.0), command=BaseReference(0.2 * math.cos(2.2), 0.2 * math.sin(2.2),
                                                         0.0))
    tick(SafetyGuard())
    safe = b.command_safe
    assert math.atan2(safe.vy, safe.vx) == pytest.approx(b.motion_config.safety.blind_bearing)
    assert math.hypot(safe.vx, safe.vy) == pytest.approx(0.2 * math.cos(2.2 - 1.85), rel=1e-6)


def test_safety_guard_remembers_a_wall_in_the_blind_cone_behind():
    """A wall seen, then left behind the laser's 4 rad field, still stops backing into it."""
    import numpy as np

    from leafkit import scan_from_points

    b = Board()
    _without_blind_rule(b)
    guard = SafetyGuard()
    # Facing the wall: it stands 0.14 m behind where the robot's rear will be after turning round.
    wall = scan_from_points(lambda a: np.where(np.abs(a) < 1.2, 0.24 / np.maximum(np.cos(a), 1e-3),
                                               np.inf))
    b.put(scan=wall, odometry=Odometry(0.0, 0.0, 0.0, 0.0), command=BaseReference(0, 0, 0))
    tick(guard)
    # Turned round (pi): the wall is now straight behind, outside the field of view.
    empty = scan_from_points(lambda a: np.full_like(a, np.inf))
    b.put(scan=LaserScan(-2.0, 2.0, 4.0 / 999, 0.01, 10.0, empty.ranges, 0.5),
          odometry=Odometry(0.0, 0.0, math.pi, 0.5), command=BaseReference(-0.5, 0.0, 0.0))
    tick(guard)
    assert b.command_safe.vx > -0.25  # backing into the remembered wall is cut
    fresh = SafetyGuard(name="no_memory", memory_m=0.0)
    tick(fresh)
    assert b.command_safe.vx == -0.5  # without memory the wall is invisible


def test_safety_guard_never_lets_one_point_go_deeper():
    """Close to one wall, a turn that swings another corner toward a second wall is refused."""
    import numpy as np

    from leafkit import scan_from_points

    b = Board()
    # Walls 0.22 m to the left and 0.12 m ahead: both already inside the grown box.
    def fn(a):
        s, c = np.sin(a), np.cos(a)
        with np.errstate(divide="ignore"):
            left = np.where(s > 1e-6, 0.22 / s, np.inf)
            front = np.where(c > 1e-6, 0.12 / c, np.inf)
        return np.minimum(left, front)

    b.put(scan=scan_from_points(fn), command=BaseReference(0.0, 0.0, 1.2))
    tick(SafetyGuard(memory_m=0.0))
    assert abs(b.command_safe.omega) < 0.2


def test_safety_guard_refuses_a_turn_vouched_for_only_by_stale_coverage():
    """gen_maze_99 at 5 % drift: cells covered long before (another place, as odometry drifts)
    let a spot turn swing the rear corner into a wall's side behind the body that no laser
    point had ever shown."""
    import numpy as np

    from leafkit import scan_from_points

    def at(stamp, ranges):
        return LaserScan(-2.0, 2.0, 4.0 / 999, 0.01, 10.0, ranges, stamp)

    open_all = scan_from_points(lambda a: np.full_like(a, np.inf)).ranges
    # A wall 0.03 m behind the rear face, parallel to it, from the right rear corner's line on
    # to the left: the laser sees it only from y = 0.28 m on (bearing 2 rad).
    with np.errstate(divide="ignore"):
        behind = scan_from_points(lambda a: np.where(np.cos(a) < -1e-6,
                                                     -0.13 / np.minimum(np.cos(a), -1e-6),
                                                     np.inf)).ranges
    turn = BaseReference(0.0, 0.0, 1.2)

    def guard_after_a_long_drive(**params):
        b = Board()
        guard = SafetyGuard(memory_m=2.0, covered_turns=True, **params)
        # At the start, in open space: looking west then east covers all round the origin.
        for k, a in enumerate((math.pi, 0.0)):
            b.put(scan=at(k, open_all), odometry=Odometry(0.0, 0.0, a, float(k)),
                  command=BaseReference())
            tick(guard)
        # 20 m of driving (odometry) later, back at the origin's odometry coordinates.
        b.put(scan=at(2.0, open_all), odometry=Odometry(10.0, 0.0, 0.0, 2.0))
        tick(guard)
        b.put(scan=at(3.0, behind), odometry=Odometry(0.0, 0.0, 0.0, 3.0), command=turn)
        tick(guard)
        return b.command_safe

    th = 1.2 * 0.45                                   # the guard's horizon: the rear corner
    assert -0.1 * math.cos(th) - 0.2 * math.sin(th) < -0.13   # ends up behind the wall's line
    # The sweep against the points alone passes the turn: the part of the wall it hits was
    # never seen; trusting coverage from 20 m of motion before, the old check passed it too.
    assert guard_after_a_long_drive(covered_memory_m=1e9).omega == pytest.approx(1.2)
    assert guard_after_a_long_drive().omega == 0.0


def test_safety_guard_keeps_coverage_while_the_robot_stays_near():
    """Held in one place, a robot edging to and fro runs up its motion clock; what it covered
    there still counts, or it could never turn again (timeouts at 5 % drift)."""
    import numpy as np

    from leafkit import scan_from_points

    open_all = scan_from_points(lambda a: np.full_like(a, np.inf)).ranges

    def guard_after_dithering(**params):
        b = Board()
        guard = SafetyGuard(memory_m=2.0, covered_turns=True, **params)
        for k, a in enumerate((math.pi, 0.0)):
            b.put(scan=LaserScan(-2.0, 2.0, 4.0 / 999, 0.01, 10.0, open_all, float(k)),
                  odometry=Odometry(0.0, 0.0, a, float(k)), command=BaseReference())
            tick(guard)
        for k in range(100):                          # 20 m of 0.2 m steps, facing east
            t = 2.0 + k
            b.put(scan=LaserScan(-2.0, 2.0, 4.0 / 999, 0.01, 10.0, open_all, t),
                  odometry=Odometry(0.2 * (k % 2), 0.0, 0.0, t))
            tick(guard)
        b.put(odometry=Odometry(0.0, 0.0, 0.0, 110.0), command=BaseReference(0.0, 0.0, 1.2))
        tick(guard)
        return b.command_safe

    assert guard_after_dithering().omega == pytest.approx(1.2)
    assert guard_after_dithering(covered_stay_m=0.0).omega == 0.0


def test_approach_wall_creeps_up_and_stops_at_the_distance():
    from mazebt.bt.leaves.motion import ApproachWall

    b = Board()
    leaf = ApproachWall(distance=0.35, speed=0.25)
    b.put(scan=scan_corridor(1.0, front=1.0))
    assert tick(leaf) == Status.RUNNING
    assert 0.0 < b.command.vx <= 0.25
    b.put(scan=scan_corridor(1.0, front=0.1 + 0.34))  # front face 0.34 m from the wall
    assert tick(leaf) == Status.SUCCESS
    assert b.command == STOP


def test_approach_wall_preempted_leaves_a_stop():
    from mazebt.bt.leaves.motion import ApproachWall

    b = Board()
    leaf = ApproachWall()
    b.put(scan=scan_corridor(1.0, front=2.0))
    tick(leaf)
    assert b.command.vx > 0
    leaf.stop(Status.INVALID)
    assert b.command == STOP


def test_turn_around_fails_without_odometry_and_stops_when_preempted():
    b = Board()
    b.put(odometry=None)
    assert tick(TurnAround()) == Status.FAILURE
    b.put(odometry=Odometry(0.0, 0.0, 0.0, 0.0))
    leaf = TurnAround()
    assert tick(leaf) == Status.RUNNING
    assert b.command.omega != 0.0
    leaf.stop(Status.INVALID)
    assert b.command == STOP


def test_turn_around_edges_away_from_a_close_wall():
    """0.2 m from a wall on the left the body cannot turn: the command also moves it right."""
    b = Board()
    b.put(scan=scan_corridor(1.0, offset=0.3))  # left wall 0.2 m from the centre
    tick(TurnAround())
    assert b.command.vy < 0.0


def test_head_for_way_out_drives_at_the_gap_and_fails_when_it_is_lost():
    import dataclasses

    from mazebt.bt.leaves.motion import HeadForWayOut
    from mazebt.vision.perception import WayOut

    b = Board()
    leaf = HeadForWayOut(speed=0.4)
    b.put(perception=dataclasses.replace(perception(), way_out=WayOut(0.5, 2.0, 1.0)))
    assert tick(leaf) == Status.RUNNING
    c = b.command
    assert math.atan2(c.vy, c.vx) == pytest.approx(0.5) and c.omega > 0
    b.put(perception=perception())
    assert tick(leaf) == Status.FAILURE
    assert b.command == STOP


def test_safety_guard_memory_lasts_while_the_robot_stands_and_fades_with_motion():
    """Held still, the robot must not forget the wall behind it however long it waits; after
    driving more than ``memory_m`` the old points are dropped (odometry drift grows with motion)."""
    import numpy as np

    from leafkit import scan_from_points

    b = Board()
    _without_blind_rule(b)
    guard = SafetyGuard(memory_m=1.0)
    wall = scan_from_points(lambda a: np.where(np.abs(a) < 1.2, 0.24 / np.maximum(np.cos(a), 1e-3),
                                               np.inf))
    b.put(scan=wall, odometry=Odometry(0.0, 0.0, 0.0, 0.0), command=BaseReference(0, 0, 0))
    tick(guard)
    empty = scan_from_points(lambda a: np.full_like(a, np.inf)).ranges
    for k in range(1, 200):                      # 20 s turned round, standing
        b.put(scan=LaserScan(-2.0, 2.0, 4.0 / 999, 0.01, 10.0, empty, 0.1 * k),
              odometry=Odometry(0.0, 0.0, math.pi, 0.1 * k), command=BaseReference(-0.5, 0.0, 0.0))
        tick(guard)
    assert b.command_safe.vx > -0.25
    # Driven 1.5 m on (the wall left far behind), then back where it stood: forgotten.
    for k, x in enumerate((0.5, 1.0, 1.5, 1.0, 0.5, 0.0)):
        b.put(scan=LaserScan(-2.0, 2.0, 4.0 / 999, 0.01, 10.0, empty, 20.0 + 0.1 * k),
              odometry=Odometry(-x, 0.0, math.pi, 20.0 + 0.1 * k), command=BaseReference(-0.5, 0, 0))
        tick(guard)
    assert b.command_safe.vx == -0.5


def test_safety_guard_memory_stays_bounded_while_the_robot_stands():
    import numpy as np

    from leafkit import scan_from_points

    b = Board()
    guard = SafetyGuard(memory_m=1.0)
    wall = scan_from_points(lambda a: np.where(np.abs(a) < 1.2, 0.5 / np.maximum(np.cos(a), 1e-3),
                                               np.inf)).ranges
    for k in range(300):                          # 30 s standing still
        b.put(scan=LaserScan(-2.0, 2.0, 4.0 / 999, 0.01, 10.0, wall, 0.1 * k),
              odometry=Odometry(0.0, 0.0, 0.0, 0.1 * k), command=BaseReference(0, 0, 0))
        tick(guard)
    assert len(guard._memory) <= 300              # one scan's points, not 300 scans' worth


def test_head_for_way_out_commits_to_driving_through_the_mouth():
    import dataclasses

    from mazebt.bt.leaves.motion import HeadForWayOut
    from mazebt.vision.perception import WayOut

    b = Board()
    leaf = HeadForWayOut(speed=0.4, commit_distance=0.6, commit_m=1.0)
    b.put(perception=dataclasses.replace(perception(), way_out=WayOut(0.1, 0.5, 0.8)),
          odometry=Odometry(0.0, 0.0, 0.0, 0.0))
    assert tick(leaf) == Status.RUNNING
    # In the mouth the gap is no longer framed: the skill drives on along the committed line.
    b.put(perception=perception(), odometry=Odometry(0.5, 0.05, 0.1, 1.0))
    assert tick(leaf) == Status.RUNNING and b.command.vx > 0.3
    assert abs(b.command.omega) < 0.05
    b.put(odometry=Odometry(1.1, 0.1, 0.1, 2.0))          # driven commit_m: done, gap gone
    assert tick(leaf) == Status.FAILURE


def test_safety_guard_with_covered_turns_drops_an_uncovered_turn_and_backing():
    # At the start nothing behind the laser was ever covered: a turn on the spot swings the
    # rear corners there, backing moves the rear edge there; driving on forward is fine.
    b = Board()
    b.put(scan=scan_corridor(2.0), command=BaseReference(0.0, 0.0, 1.0))
    tick(SafetyGuard(covered_turns=True))
    assert b.command_safe.omega == 0.0
    b.put(command=BaseReference(-0.05, 0.3, 0.0))   # 99 deg: seen, but it backs a little
    tick(SafetyGuard(name="covered2", covered_turns=True))
    assert b.command_safe.vx == 0.0 and b.command_safe.vy > 0.2
    b.put(command=BaseReference(0.3, 0.0, 0.0))
    tick(SafetyGuard(name="covered3", covered_turns=True))
    assert b.command_safe.vx == 0.3
    b.put(command=BaseReference(0.0, 0.0, 1.0))
    tick(SafetyGuard(name="plain"))
    assert b.command_safe.omega == 1.0


def test_safety_guard_with_covered_turns_tries_a_refused_turn_slower_first():
    # Scans at headings 0 and 0.3 have covered what a turn back at 0.6 rad/s sweeps over the
    # guard's horizon, not what one at 1.2 sweeps: the turn is sent at half its rate.
    import numpy as np

    from leafkit import scan_from_points

    b = Board()
    open_all = scan_from_points(lambda a: np.full_like(a, 5.0))
    guard = SafetyGuard(covered_turns=True)
    b.put(scan=open_all, odometry=Odometry(0.0, 0.0, 0.0, 0.0), command=BaseReference())
    tick(guard)
    b.put(odometry=Odometry(0.0, 0.0, 0.3, 0.1), command=BaseReference(0.0, 0.0, -1.2))
    tick(guard)
    assert b.command_safe.omega == pytest.approx(-0.6)
    # With no halvings the turn is dropped whole, as before.
    import dataclasses
    cfg = b.motion_config
    b.put(motion_config=dataclasses.replace(
        cfg, safety=dataclasses.replace(cfg.safety, covered_turn_halvings=0)))
    tick(guard)
    assert b.command_safe.omega == 0.0


def test_safety_guard_backs_slowly_only_through_covered_space():
    import numpy as np

    from leafkit import scan_from_points

    open_all = scan_from_points(lambda a: np.full_like(a, 5.0))
    back = BaseReference(-0.3, 0.0, 0.0)
    # At the start nothing behind the body was ever covered: backing is refused.
    b = Board()
    b.put(scan=open_all, odometry=Odometry(0.0, 0.0, 0.0, 0.0), command=back)
    tick(SafetyGuard(covered_turns=True))
    assert (b.command_safe.vx, b.command_safe.vy) == (0.0, 0.0)
    # Having driven 0.4 m forward, the body's old place is covered: it backs, slowly.
    guard = SafetyGuard(name="drove", covered_turns=True)
    for k in range(5):
        b.put(odometry=Odometry(0.1 * k, 0.0, 0.0, 0.1 * k), command=BaseReference(0.5, 0, 0))
        tick(guard)
    b.put(command=back)
    tick(guard)
    limit = b.motion_config.safety.blind_covered_speed
    assert b.command_safe.vx == pytest.approx(-limit) and b.command_safe.vy == 0.0
    # Without covered_turns (nothing to check the blind cone against) it never backs.
    tick(SafetyGuard(name="plain_back"))
    assert b.command_safe.vx == 0.0


def test_safety_guard_backs_only_with_its_margin_inside_covered_space():
    """Having driven a little forward from its start, the body's old place is covered and
    nothing behind it (a wall there the laser never saw): the slow backing is let through only
    while the rear face, grown by the guard's margin, stays in covered cells. 11 cm on, the bare
    outline would stay inside and the grown one not; 20 cm on, both do."""
    import dataclasses

    import numpy as np

    from leafkit import scan_from_points

    open_all = scan_from_points(lambda a: np.full_like(a, 5.0))

    def backing(driven_m, margin=None):
        b = Board()
        if margin is not None:
            cfg = b.motion_config
            b.put(motion_config=dataclasses.replace(
                cfg, safety=dataclasses.replace(cfg.safety, margin=margin)))
        guard = SafetyGuard(name=f"g{driven_m}{margin}", covered_turns=True)
        b.put(scan=open_all, odometry=Odometry(0.0, 0.0, 0.0, 0.0),
              command=BaseReference(0.5, 0.0, 0.0))
        tick(guard)
        b.put(odometry=Odometry(driven_m, 0.0, 0.0, 0.1), command=BaseReference(-0.3, 0.0, 0.0))
        tick(guard)
        return b.command_safe.vx

    slow = -Board().motion_config.safety.blind_covered_speed
    assert backing(0.11) == 0.0
    assert backing(0.11, margin=0.0) == pytest.approx(slow)
    assert backing(0.20) == pytest.approx(slow)


def test_safety_guard_lets_a_centred_body_drive_down_a_noisy_narrow_corridor():
    """0.4 m wide in a 0.5 m corridor with sigma 0.02 m range noise: raw returns fall inside
    the margin now and then and would freeze the robot; the guard's median does not."""
    import dataclasses

    import numpy as np

    rng = np.random.default_rng(2)
    clean = scan_corridor(0.5)
    noise = rng.normal(0.0, 0.02, clean.ranges.size)
    noisy = dataclasses.replace(clean, ranges=clean.ranges + noise)
    b = Board()
    b.put(scan=noisy, command=BaseReference(0.4, 0.0, 0.0))
    tick(SafetyGuard(memory_m=0.0))
    assert b.command_safe.vx > 0.3
    raw = b.motion_config
    b.put(motion_config=dataclasses.replace(raw, safety=dataclasses.replace(raw.safety,
                                                                            median_beams=1)))
    tick(SafetyGuard(name="raw", memory_m=0.0))
    assert b.command_safe.vx < 0.1          # the same scan, raw: held


def test_safety_guard_holds_the_translation_while_a_reversed_turn_still_swings_the_old_way():
    """Turning left at 1.2 rad/s, the task asks for full speed and a right turn: the base keeps
    turning left for a moment, which swings the front-left corner into the wall tip there."""
    import numpy as np

    from leafkit import scan_from_points

    tip = np.array([0.25, 0.21])
    bearing = math.atan2(tip[1], tip[0])

    def fn(a):
        return np.where(np.abs(a - bearing) < 0.004, float(np.hypot(*tip)), np.inf)

    def run(omega_now):
        b = Board()
        guard = SafetyGuard(name=f"g{omega_now}", memory_m=0.0)
        b.put(scan=scan_from_points(fn), odometry=Odometry(0.0, 0.0, 0.0, 0.0),
              command=BaseReference(0.0, 0.0, 0.0))
        tick(guard)
        b.put(odometry=Odometry(0.0, 0.0, 0.1 * omega_now, 0.1),
              command=BaseReference(0.5, 0.0, -1.2))
        tick(guard)
        return b.command_safe

    steady = run(-1.2)                  # already turning right: the corner clears the tip
    reversed_ = run(1.2)
    assert steady.vx > 0.45
    assert reversed_.vx <= 0.5 * steady.vx + 1e-9 and reversed_.omega == pytest.approx(steady.omega)
