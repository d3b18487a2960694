"""Motion skills as actions: each writes ``command`` every tick it runs.

They are mutually exclusive by construction (one RUNNING leaf writes the command per tick) and
report RUNNING until done, SUCCESS when done and FAILURE when they must give up. A preempted skill
leaves a zero command behind so nothing keeps driving on a stale reference.
"""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from mazebt.bt import keys
from mazebt.bt.leaf import Leaf, Param
from mazebt.bt.registry import register
from mazebt.motion.corridor import follow_corridor, front_distance
from mazebt.motion.safety import (PointMemory, SeenSpace, drop_blind_translation, median_points,
                                  safe_reference, scan_points, sweeps_clear)
from mazebt.motion.turn import TurnTracker, turn_path
from mazebt.robot.messages import STOP, BaseReference
from mazebt.vision.perception import JunctionKind, Opening
from mazebt.world_model.frames import LocalFrame
from mazebt.world_model.motion_model import wrap_angle


def _points(scan, perception=None):
    """The scan's valid returns (robot frame): vision's, when it has computed them already."""
    if perception is not None and perception.points is not None:
        return perception.points
    return scan_points(scan.ranges, scan.angles, scan.valid) if scan is not None else None


class _MotionSkill(Leaf):
    """Shared plumbing: configurations from the blackboard and a zero command on preemption."""

    READS = (keys.PERCEPTION, keys.ODOMETRY, keys.SCAN, keys.ROBOT_CONFIG, keys.MOTION_CONFIG,
             keys.TIME)
    WRITES = (keys.COMMAND,)

    @property
    def robot(self):
        return self.get("robot_config")

    @property
    def motion(self):
        return self.get("motion_config")

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:  # preempted by a higher priority
            self.set("command", STOP)


@register
class FollowCorridor(_MotionSkill):
    """Drive along the corridor, centred (v_y = K_y e_y) and aligned (omega = K_z e_z).

    SUCCESS once a decision point is within ``until_distance`` (when ``until_decision`` is set);
    FAILURE when the way ahead stays blocked for ``blocked_timeout`` seconds.
    """

    TYPE = "follow_corridor"
    PARAMS = (
        Param("speed", float, None, "cruising speed [m/s] (default: motion.yaml corridor.speed)",
              minimum=0.0),
        Param("until_decision", bool, False, "succeed when a decision point is near"),
        Param("until_distance", float, 0.6, "distance to the decision point that ends it [m]",
              minimum=0.0),
        Param("blocked_timeout", float, 3.0, "seconds blocked ahead before giving up", minimum=0.0),
    )

    def initialise(self) -> None:
        self._blocked_since: float | None = None

    def update(self) -> Status:
        perception, scan = self.get("perception"), self.get("scan")
        robot, motion = self.robot, self.motion
        if perception is None or scan is None or robot is None or motion is None:
            self.set("command", STOP)
            self.feedback_message = "waiting for the first scan"
            return Status.RUNNING
        j = perception.junction
        if self.p.until_decision and j.kind is not JunctionKind.CORRIDOR \
                and j.distance_m <= self.p.until_distance:
            self.feedback_message = f"{j.kind.value} reached"
            return Status.SUCCESS
        front = front_distance(_points(scan, perception), robot.footprint.width / 2 + 0.02)
        cmd = follow_corridor(perception.misalignment_rad, perception.centre_error_m, front,
                              motion.corridor, robot.gains.get("k_y", 1.0),
                              robot.gains.get("k_z", 1.0), robot.limits, self.p.speed)
        self.set("command", cmd)
        now = self.get("time", 0.0)
        if front <= motion.corridor.stop_distance + 0.02:
            self._blocked_since = now if self._blocked_since is None else self._blocked_since
            if now - self._blocked_since >= self.p.blocked_timeout:
                self.feedback_message = "blocked ahead"
                return Status.FAILURE
        else:
            self._blocked_since = None
        self.feedback_message = f"front {front:.2f} m"
        return Status.RUNNING


@register
class ApproachWall(_MotionSkill):
    """Drive slowly toward the wall ahead (a door) and SUCCESS once it is ``distance`` away."""

    TYPE = "approach_wall"
    PARAMS = (
        Param("distance", float, 0.4, "free distance ahead of the footprint to stop at [m]",
              minimum=0.0),
        Param("speed", float, 0.25, "approach speed [m/s]", minimum=0.0),
    )

    def update(self) -> Status:
        perception, scan, robot, motion = (self.get("perception"), self.get("scan"), self.robot,
                                           self.motion)
        if perception is None or scan is None or robot is None or motion is None:
            self.set("command", STOP)
            return Status.RUNNING
        front = front_distance(_points(scan, perception), robot.footprint.width / 2)
        gap = front - robot.footprint.length / 2
        if gap <= self.p.distance:
            self.set("command", STOP)
            return Status.SUCCESS
        v = min(self.p.speed, max(0.05, gap - self.p.distance))
        cmd = follow_corridor(perception.misalignment_rad, perception.centre_error_m, math.inf,
                              motion.corridor, robot.gains.get("k_y", 1.0),
                              robot.gains.get("k_z", 1.0), robot.limits, v)
        self.set("command", cmd)
        self.feedback_message = f"{gap:.2f} m to the wall"
        return Status.RUNNING


@register
class TakeTurn(_MotionSkill):
    """Turn into an opening of the junction ahead along a path in an ad-hoc frame.

    The frame is placed at the odometry pose when the turn starts, rotated by the compass's
    misalignment so it is aligned with the corridor; the path comes from the junction's corner
    dimensions. FAILURE when the junction has no such opening or the turn makes no progress.
    """

    TYPE = "take_turn"
    READS = _MotionSkill.READS + (keys.CHOSEN_OPENING,)
    PARAMS = (
        Param("opening", str, "chosen", "left, right, front, or chosen (read chosen_opening)",
              choices=("left", "right", "front", "chosen")),
        Param("stall_timeout", float, 4.0, "seconds without progress before giving up",
              minimum=0.0),
    )

    def initialise(self) -> None:
        self._tracker: TurnTracker | None = None
        self._error = ""
        perception, odom = self.get("perception"), self.get("odometry")
        robot, motion = self.robot, self.motion
        name = self.p.opening
        opening = self.get("chosen_opening") if name == "chosen" else Opening(name)
        if perception is None or odom is None or robot is None or motion is None or opening is None:
            self._error = "nothing to turn into (no perception, odometry or chosen opening)"
            return
        opening = Opening(opening)
        j = perception.junction
        corner = j.corner(opening)
        if opening is Opening.FRONT:
            side, ahead, lateral = 0, j.distance_m + (corner.width / 2 if corner else 0.3), 0.0
        elif corner is None:
            self._error = f"the junction has no {opening.value} opening"
            return
        else:
            side = 1 if opening is Opening.LEFT else -1
            ahead, lateral = (corner.entry_near + corner.entry_far) / 2, corner.lateral
        e_z = perception.misalignment_rad or 0.0
        # The frame sits on the corridor's centre line (e_y to the left), aligned with the world.
        # Going straight on, the centre line at a junction is ill-defined (the corridor widens):
        # keep the robot's line; turning, a small shift keeps the pivot central.
        e_y = 0.0 if side == 0 else max(-0.1, min(0.1, perception.centre_error_m or 0.0))
        c, s = math.cos(odom.a + e_z), math.sin(odom.a + e_z)
        frame = LocalFrame((odom.x - s * e_y, odom.y + c * e_y, wrap_angle(odom.a + e_z)))
        fp = robot.footprint
        near = corner.entry_near if corner is not None and side != 0 else None
        path = turn_path(ahead, side, lateral - side * e_y, motion.turn, inside_corner=near,
                         clearance=motion.turn.corner_margin, half_length=fp.length / 2,
                         half_width=fp.width / 2)
        self._tracker = TurnTracker(path, frame, motion.turn, robot.gains.get("k_turn", 1.0),
                                    robot.gains.get("k_z", 1.0))
        self._best = (0, self.get("time", 0.0))
        self.feedback_message = f"turning {opening.value}: {path.length:.2f} m"

    def update(self) -> Status:
        if self._tracker is None:
            self.set("command", STOP)
            self.feedback_message = self._error
            return Status.FAILURE
        odom = self.get("odometry")
        cmd, done = self._tracker.command((odom.x, odom.y, odom.a), self.robot.limits)
        self.set("command", cmd)
        if done:
            return Status.SUCCESS
        now = self.get("time", 0.0)
        if self._tracker.progress > self._best[0]:
            self._best = (self._tracker.progress, now)
        elif now - self._best[1] > self.p.stall_timeout:
            self.set("command", STOP)
            self.feedback_message = "no progress along the turn"
            return Status.FAILURE
        return Status.RUNNING


@register
class TurnAround(_MotionSkill):
    """Rotate on the spot by 180 degrees (on odometry), aligned to the world by the compass."""

    TYPE = "turn_around"
    PARAMS = (Param("angle", float, 180.0, "rotation [deg], positive counter-clockwise"),)

    def initialise(self) -> None:
        odom, perception = self.get("odometry"), self.get("perception")
        self._target = None
        if odom is not None:
            e_z = perception.misalignment_rad if perception and perception.misalignment_rad else 0.0
            self._target = wrap_angle(odom.a + e_z + math.radians(self.p.angle))

    def update(self) -> Status:
        odom, robot, motion = self.get("odometry"), self.robot, self.motion
        if self._target is None or robot is None or motion is None:
            self.set("command", STOP)
            return Status.FAILURE
        err = wrap_angle(self._target - odom.a)
        if abs(err) < motion.turn_around.tolerance:
            self.set("command", STOP)
            return Status.SUCCESS
        k = robot.gains.get("k_z", 1.0)
        omega = max(-robot.limits.omega_max, min(robot.limits.omega_max, k * err))
        if abs(omega) < 0.3:  # keep a minimum rate so it ends in bounded time
            omega = math.copysign(0.3, err)
        # Turning the 0.2 x 0.4 m body needs its half-diagonal clear all round: edge away from
        # walls closer than that (a repulsion from the laser points) while turning.
        vx, vy = _away_from_walls(_points(self.get("scan"), self.get("perception")),
                                  robot.footprint, motion.turn_around.clearance)
        self.set("command", BaseReference(vx, vy, omega))
        self.feedback_message = f"{math.degrees(err):.0f} deg to go"
        return Status.RUNNING


def _away_from_walls(pts, footprint, clearance: float, gain: float = 1.5) -> tuple[float, float]:
    """A small velocity pushing the robot centre away from points nearer than the half-diagonal
    plus ``clearance`` (sum of the shortfalls along each point's direction, times ``gain``)."""
    if pts is None:
        return 0.0, 0.0
    need = math.hypot(footprint.length / 2, footprint.width / 2) + clearance
    d = np.hypot(pts[:, 0], pts[:, 1])
    close = (d < need) & (d > 1e-6)
    if not close.any():
        return 0.0, 0.0
    w = (need - d[close]) / d[close]
    vx, vy = -gain * float(np.mean(pts[close, 0] * w)), -gain * float(np.mean(pts[close, 1] * w))
    speed = math.hypot(vx, vy)
    cap = 0.15
    return (vx * cap / speed, vy * cap / speed) if speed > cap else (vx, vy)


@register
class Stop(_MotionSkill):
    """Command zero and wait until odometry shows the base standing still."""

    TYPE = "stop"
    PARAMS = (Param("still_speed", float, 0.005, "speed counted as standing still [m/s]",
                    minimum=0.0),)

    def initialise(self) -> None:
        self._last = None

    def update(self) -> Status:
        self.set("command", STOP)
        odom = self.get("odometry")
        if odom is None:
            return Status.RUNNING
        last, self._last = self._last, odom
        if last is None or odom.stamp <= last.stamp:
            return Status.RUNNING
        dt = odom.stamp - last.stamp
        speed = math.hypot(odom.x - last.x, odom.y - last.y) / dt
        turn = abs(wrap_angle(odom.a - last.a)) / dt
        if speed <= self.p.still_speed and turn <= self.p.still_speed * 5:
            return Status.SUCCESS
        return Status.RUNNING


@register
class LeaveExit(_MotionSkill):
    """Drive straight on out of the maze (the run ends when the robot is inside the exit)."""

    TYPE = "leave_exit"
    PARAMS = (Param("speed", float, 0.5, "speed [m/s]", minimum=0.0),)

    def update(self) -> Status:
        perception = self.get("perception")
        e_z = perception.misalignment_rad if perception and perception.misalignment_rad else 0.0
        k = self.robot.gains.get("k_z", 1.0) if self.robot else 1.0
        self.set("command", BaseReference(self.p.speed, 0.0, k * e_z))
        return Status.RUNNING


@register
class HeadForWayOut(_MotionSkill):
    """Drive toward the gap the laser sees out of the maze through, facing it.

    RUNNING while the gap is seen (the run ends in the exit). Once the mouth is nearer than
    ``commit_distance`` the skill commits: it keeps driving straight through along the line it
    was on for ``commit_m`` of odometry, even when the gap is no longer framed (in the mouth the
    laser sees no frame), so the robot leaves the maze straight instead of turning off outside.
    FAILURE when the gap is lost before that.
    """

    TYPE = "head_for_way_out"
    PARAMS = (Param("speed", float, 0.45, "speed toward the gap [m/s]", minimum=0.0),
              Param("commit_distance", float, 0.6, "mouth nearer than this: drive on straight "
                    "through [m]", minimum=0.0),
              Param("commit_m", float, 1.5, "how far to drive on straight through [m]",
                    minimum=0.0))

    def initialise(self) -> None:
        self._commit: tuple[float, float, float] | None = None   # odometry x, y, heading

    def update(self) -> Status:
        perception, robot, odom = self.get("perception"), self.robot, self.get("odometry")
        if robot is None:
            self.set("command", STOP)
            return Status.FAILURE
        k = robot.gains.get("k_z", 1.0)
        w = None if perception is None else perception.way_out
        if w is not None and w.distance_m < self.p.commit_distance and odom is not None and \
                self._commit is None:
            self._commit = (odom.x, odom.y, odom.a + w.bearing_rad)
        if self._commit is not None and odom is not None:
            x0, y0, heading = self._commit
            if math.hypot(odom.x - x0, odom.y - y0) >= self.p.commit_m:
                self._commit = None
            else:
                err = wrap_angle(heading - odom.a)
                omega = max(-robot.limits.omega_max, min(robot.limits.omega_max, k * err))
                v = self.p.speed
                self.set("command", BaseReference(v * math.cos(err), v * math.sin(err), omega))
                self.feedback_message = "through the gap"
                return Status.RUNNING
        if w is None:
            self.set("command", STOP)
            self.feedback_message = "no way out in sight"
            return Status.FAILURE
        # Translate straight at the mouth (holonomic), turn to face it, slower while far off.
        v = self.p.speed * max(0.3, math.cos(w.bearing_rad))
        omega = max(-robot.limits.omega_max, min(robot.limits.omega_max, k * w.bearing_rad))
        self.set("command", BaseReference(v * math.cos(w.bearing_rad), v * math.sin(w.bearing_rad),
                                          omega))
        self.feedback_message = f"gap {w.width_m:.2f} m wide, {w.distance_m:.2f} m away"
        return Status.RUNNING


TURN_M_PER_RAD = 0.2  # a radian turned ages remembered points like this much driving [m]
TRACK_STEP_M = 0.05   # the guard's track of odometry positions keeps one this far apart [m]


@register
class SafetyGuard(Leaf):
    """Scale the skill's command so the footprint's predicted sweep never touches a wall.

    Always RUNNING: it sits beside the task in a parallel and runs every tick, whatever the
    skills ask. Writes what the supervisor sends.
    """

    TYPE = "safety_guard"
    READS = (keys.COMMAND, keys.SCAN, keys.ODOMETRY, keys.ROBOT_CONFIG, keys.MOTION_CONFIG)
    WRITES = (keys.COMMAND_SAFE, keys.GUARD_POINTS)
    PARAMS = (Param("memory_m", float, 1.0, "how much motion points seen before are kept for, "
                    "so the blind cone behind the laser is covered: metres driven plus "
                    f"{TURN_M_PER_RAD} m per radian turned [m]", minimum=0.0),
              Param("covered_turns", bool, False, "refuse turns that swing the footprint "
                    "through space the laser has never covered (the blind cone behind it)"),
              Param("covered_memory_m", float, 16.0, "with covered_turns: space covered this long "
                    "ago on the memory's clock (metres driven plus "
                    f"{TURN_M_PER_RAD} m per radian) no longer counts as covered once the robot "
                    "has been farther than covered_stay_m from where it is now since: the "
                    "odometry frame drifts, and cells covered 180 s before let a turn into a wall "
                    "at 5 % drift [m]", minimum=0.0),
              Param("covered_stay_m", float, 0.5, "... while the robot stays within this of its "
                    "odometry position, what it covered there keeps counting whatever its age "
                    "(expiring by age alone, robots held in a place turned nowhere: 7 timeouts in "
                    "208 runs at 5 % drift) [m]", minimum=0.0),
              Param("memory_s", float, None, "if set, points also age with time: standing still "
                    "they are forgotten after this many seconds (a point's age is metres of "
                    "motion plus seconds x memory_m / memory_s) [s]", minimum=0.0),
              Param("keep_near_m", float, 1.2, "a remembered point this close in the blind cone "
                    "is kept whatever its age: a robot that moved 0.53 m away and back had "
                    "forgotten a wall's tip behind it (0 keeps nothing past its age) [m]", minimum=0.0))

    def __init__(self, name: str | None = None, remap: dict | None = None, **params) -> None:
        super().__init__(name, remap, **params)
        # The memory's clock is the motion so far, not time: odometry drift grows with motion,
        # and a robot held still (by this guard) must not forget the wall behind it.
        self._memory = PointMemory(self.p.memory_m, min_step=0.01, keep_near=self.p.keep_near_m)
        self._seen = SeenSpace() if self.p.covered_turns else None
        self._motion = 0.0
        self._last_odom = None
        # Odometry positions every TRACK_STEP_M of motion, with the clock then (covered_stay_m):
        # rows (clock, x, y), the first _track_n of a buffer doubled when full (rebuilt from a
        # list at every step, it cost O(length) a tick late in long runs).
        self._track = np.empty((256, 3))
        self._track_n = 0

    def update(self) -> Status:
        cmd, scan, odom = self.get("command", STOP), self.get("scan"), self.get("odometry")
        robot, motion = self.get("robot_config"), self.get("motion_config")
        if scan is None or robot is None or motion is None:
            self.set("command_safe", STOP)
            return Status.RUNNING
        # From the scan itself, not vision's record: the last line of defence depends on nothing
        # else.
        points = median_points(scan.ranges, scan.angles, scan.valid,
                               int(motion.safety.median_beams), motion.safety.median_keep_m)
        omega_now = None
        clock = self._motion
        if odom is not None:
            if self._last_odom is not None:
                last = self._last_odom
                self._motion += math.hypot(odom.x - last.x, odom.y - last.y) + \
                    TURN_M_PER_RAD * abs(wrap_angle(odom.a - last.a))
                if odom.stamp > last.stamp:
                    omega_now = wrap_angle(odom.a - last.a) / (odom.stamp - last.stamp)
            self._last_odom = odom
            clock = self._motion
            if self.p.memory_s:
                clock += scan.stamp * self.p.memory_m / self.p.memory_s
            points = self._memory.update(clock, points, (odom.x, odom.y, odom.a),
                                         (scan.angle_min, scan.angle_max))
        asked = cmd
        cmd = drop_blind_translation(cmd, motion.safety.blind_bearing,
                                     motion.safety.blind_project_rad)
        if self._seen is not None and odom is not None:
            pose = (odom.x, odom.y, odom.a)
            self._seen.update(pose, scan.ranges, scan.angles, scan.valid, robot.footprint, clock)
            h, fp = motion.safety.horizon, robot.footprint
            since = min(clock - self.p.covered_memory_m, self._left_at(odom, clock))

            def margin(c: BaseReference) -> float:
                # Backing keeps the guard's margin inside covered space: beside a wall the
                # laser never saw, beams passing along it cover the cells up to it, and the
                # rear crept to 7.5 mm of it (gen_maze_9, seed 0; on another trajectory into it).
                # Turns alone keep the bare outline: with the margin there too, 9 of 200
                # generated runs (2 % drift) were lost, 8 to the time limit (session 8).
                return motion.safety.margin if c.vx < 0 else 0.0

            back = self._covered_backing(asked, cmd, motion.safety.blind_covered_speed)
            if back is not None and self._seen.turn_covered(pose, back.omega, h, fp, vx=back.vx,
                                                            vy=back.vy, since=since,
                                                            margin=margin(back)):
                # Toward the blind cone, but only through space the laser or the body has
                # covered (where the robot came from), slowly; the sweep below still checks
                # it against the remembered points.
                cmd = back
            if not self._seen.turn_covered(pose, cmd.omega, h, fp, vx=cmd.vx, vy=cmd.vy,
                                           since=since, margin=margin(cmd)):
                # Drop what carries the outline into never-covered space: the turn, and any
                # backing (the rear edge moves into the blind cone), keeping the rest. A turn
                # that sweeps too far is first tried slower (halved covered_turn_halvings
                # times): a slower one sweeps less over the horizon, and full-rate turns were
                # refused both ways for minutes in a room the robot had turned in before.
                slower = [BaseReference(cmd.vx, cmd.vy, cmd.omega * 0.5 ** (i + 1))
                          for i in range(int(motion.safety.covered_turn_halvings))
                          if cmd.omega != 0.0]
                for cand in (*slower, BaseReference(cmd.vx, cmd.vy, 0.0),
                             BaseReference(max(cmd.vx, 0.0), cmd.vy, cmd.omega),
                             BaseReference(max(cmd.vx, 0.0), cmd.vy, 0.0)):
                    if self._seen.turn_covered(pose, cand.omega, h, fp, vx=cand.vx, vy=cand.vy,
                                               since=since, margin=margin(cand)):
                        cmd = cand
                        break
                else:
                    cmd = BaseReference(max(cmd.vx, 0.0), cmd.vy, 0.0)
        safe, k = safe_reference(cmd, points, robot.footprint, motion.safety)
        gap = motion.safety.turn_rate_gap
        if omega_now is not None and abs(omega_now - safe.omega) > gap and (safe.vx or safe.vy):
            # The base reaches a new turn rate only at its angular acceleration limit: a turn
            # reversed at speed keeps swinging the old way for a while (gen_maze_3 drove a front
            # corner into a wall's tip so). The translation must also be safe with the turn as
            # it is now.
            scales = (1.0, 0.5, 0.25)
            ok = sweeps_clear([BaseReference(f * safe.vx, f * safe.vy, omega_now) for f in scales],
                              points, robot.footprint, motion.safety)
            f = next((f for f, clear in zip(scales, ok) if clear), 0.0)
            if f < 1.0:
                safe = BaseReference(f * safe.vx, f * safe.vy, safe.omega)
                k = min(k, f)
        self.set("command_safe", safe)
        self.set("guard_points", points)
        self.feedback_message = "clear" if k >= 1.0 else f"scaled to {k:.2f}"
        return Status.RUNNING

    def _left_at(self, odom, clock: float) -> float:
        """The clock when the robot was last farther than ``covered_stay_m`` from its present
        odometry position (-inf: never); coverage from after then was seen from near here."""
        n = self._track_n
        if n == 0 or math.hypot(odom.x - self._track[n - 1, 1],
                                odom.y - self._track[n - 1, 2]) >= TRACK_STEP_M:
            if n == len(self._track):
                self._track = np.concatenate((self._track, np.empty_like(self._track)))
            self._track[n] = (clock, odom.x, odom.y)
            n = self._track_n = n + 1
        tr = self._track[:n]
        far = np.flatnonzero(np.hypot(tr[:, 1] - odom.x, tr[:, 2] - odom.y) > self.p.covered_stay_m)
        return float(tr[far[-1], 0]) if far.size else -math.inf

    @staticmethod
    def _covered_backing(asked: BaseReference, sent: BaseReference, speed: float
                         ) -> BaseReference | None:
        """The asked translation toward the blind cone at most ``speed`` fast, when the blind
        rule cut it (None otherwise, or with ``speed`` 0)."""
        v = math.hypot(asked.vx, asked.vy)
        if speed <= 0.0 or v == 0.0 or (sent.vx, sent.vy) == (asked.vx, asked.vy):
            return None
        f = min(1.0, speed / v)
        return BaseReference(asked.vx * f, asked.vy * f, asked.omega)

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            self.set("command_safe", STOP)
