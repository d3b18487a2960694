"""The simulated Pico: a holonomic base, a 1000-beam laser, drifting odometry, doors and events.

Lockstep in simulated time and deterministic for a seed::

    sim = Simulator(load_world("sim/worlds/corridor_left.yaml"), seed=1)
    sim.command(BaseReference(vx=0.5))
    for _ in range(30):
        sim.step()
    print(sim.outcome, sim.pose, sim.scan().ranges.min())

:class:`SimRobot` wraps a simulator as a :class:`~mazebt.robot.protocol.Robot` for robot software.
Ground truth (``pose``, walls, doors) is only read by the run harness, never by robot software.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from mazebt.robot.config import RobotConfig, load_robot_config
from mazebt.robot.messages import BaseReference, LaserScan, Odometry
from mazebt.simulator.config import SimConfig, load_sim_config
from mazebt.simulator.geometry import (
    footprint_corners,
    point_segment_distance,
    raycast,
    rectangle_clearance,
)
from mazebt.simulator.world import World

OUTCOMES = ("exit", "collision", "idle", "timeout")
CLEARANCE_HORIZON = 1.0  # clearances beyond this [m] are not resolved exactly
SWEEP_RESOLUTION = 0.005  # [m] largest footprint motion between collision checks near a wall
EVENT_TIME_TOL = 1e-9  # [s] an event due at t fires at the step that reaches t


def wrap(a: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@dataclass
class DoorState:
    """A door's sliding state: ``opened`` is the fraction of its length slid away."""

    segment: tuple
    opened: float = 0.0
    target: float = 0.0

    @property
    def status(self) -> str:
        if self.opened >= 1.0 and self.target >= 1.0:
            return "open"
        if self.opened <= 0.0 and self.target <= 0.0:
            return "closed"
        return "opening" if self.target > self.opened else "closing"

    def current(self) -> tuple | None:
        """The part of the door still in the way, or None when fully open."""
        if self.opened >= 1.0:
            return None
        (x1, y1), (x2, y2) = self.segment
        f = self.opened
        return (x1 + f * (x2 - x1), y1 + f * (y2 - y1), x2, y2)


def finish_line(world: World) -> tuple[int, float, float] | None:
    """The exit's finish line when it lies on a side of the walls' bounding box, as
    ``(axis, sign, value)``: a point ``q`` is across it when ``sign * (q[axis] - value) > 0``.
    Beyond that side there is no wall at all, so a body wholly across it is out of the maze.
    None when the exit's mouth is elsewhere (then only the exit polygon counts)."""
    pts = [p for w in world.walls for p in w.segment] + [p for d in world.doors for p in d.segment]
    if not pts:
        return None
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    ex, ey = [p[0] for p in world.exit], [p[1] for p in world.exit]
    tol = 1e-6
    for axis, sign, value, coords in ((0, 1.0, max(xs), ex), (0, -1.0, min(xs), ex),
                                      (1, 1.0, max(ys), ey), (1, -1.0, min(ys), ey)):
        on = [abs(q - value) < tol for q in coords]
        beyond = all(o or sign * (q - value) > 0 for o, q in zip(on, coords))
        if sum(on) >= 2 and beyond:
            return axis, sign, value
    return None


class Simulator:
    """One attempt in one world.

    Args:
        world: the maze.
        robot: limits, footprint and laser geometry.
        config: noise, drift and the course's rules.
        seed: seeds every random draw, so a run is repeatable.
    """

    def __init__(self, world: World, robot: RobotConfig | None = None,
                 config: SimConfig | None = None, seed: int = 0):
        self.world = world
        self.robot = robot or load_robot_config()
        self.config = config or load_sim_config()
        self.seed = seed
        # Separate streams: the odometry noise of a drive does not depend on how often it scans.
        laser_seed, odom_seed = np.random.SeedSequence(seed).spawn(2)
        self.rng = np.random.default_rng(laser_seed)  # the laser's noise and dropouts
        self.odom_rng = np.random.default_rng(odom_seed)
        self.dt = 1.0 / self.config.physics_rate_hz
        self.steps = 0
        self.time = 0.0  # always steps * dt, so long runs do not accumulate rounding
        x0, y0, th0 = (float(v) for v in world.start)
        self.pose = (x0, y0, wrap(th0))  # headings are always in [-pi, pi)
        self.velocity = (0.0, 0.0, 0.0)  # actual body-frame (vx, vy, omega)
        self.reference = BaseReference()
        self.odom = (0.0, 0.0, 0.0)
        self.outcome: str | None = None
        self.distance = 0.0
        self.collisions = 0
        self.door_requests = 0
        self.doors_opened = 0
        self.min_clearance = math.inf
        self.fired_events: list[int] = []
        self._still_since = 0.0
        self._walls: dict[object, tuple] = {}
        for i, w in enumerate(world.walls):
            self._walls[w.id if w.id else ("_", i)] = _flat(w.segment)
        self.doors = {d.id: DoorState(d.segment) for d in world.doors}
        self._segs: np.ndarray | None = None
        self._exit = Polygon(world.exit)
        shapely.prepare(self._exit)
        self._pending = list(range(len(world.events)))
        self._regions = {i: _prepared(ev.when_robot_in) for i, ev in enumerate(world.events)
                         if ev.when_robot_in is not None}
        self._scan_cache: tuple[float, LaserScan] | None = None
        # The exit's bounding box: a footprint corner outside it cannot be inside the exit.
        self._exit_box = self._exit.bounds
        self._finish = finish_line(world)
        fp = self.robot.footprint
        self._corner_radius = math.hypot(fp.length / 2, fp.width / 2)
        # Clearance: the exact value at the current pose (None until needed) and the last exact
        # value with its pose, which bounds the clearance from below nearby (see _lower_bound).
        self._clear_now: float | None = None
        self._anchor: tuple[tuple[float, float, float], float] | None = None
        self._fire_events()  # events due at t = 0 (or a start inside a region) shape the start
        self.min_clearance = self.clearance  # the start counts: a run may begin near a wall

    # ---- world state -------------------------------------------------------------------------
    @property
    def clearance(self) -> float:
        """Distance [m] from the footprint at the current pose to the nearest obstacle (capped at
        ``CLEARANCE_HORIZON``; 0 when touching), computed when first asked for at a pose."""
        if self._clear_now is None:
            self._clear_now = self._clearance(self.pose)
            self._anchor = (self.pose, self._clear_now)
        return self._clear_now

    def _lower_bound(self, pose) -> float:
        """A lower bound of the clearance at ``pose`` from the last exact one (-inf: none).

        The footprint moved rigidly from the anchor pose: by ``d`` in translation and
        ``dtheta`` about its centre, so none of its points moved more than
        ``D = d + |dtheta| r_corner`` (a chord ``2 r sin(dtheta / 2) <= r |dtheta|``), and a
        distance changes by at most the motion: ``c(pose) >= c_anchor - D``. Obstacles that
        changed since (doors, events) drop the anchor.
        """
        if self._anchor is None:
            return -math.inf
        (x0, y0, t0), c0 = self._anchor
        x, y, t = pose
        return c0 - (math.hypot(x - x0, y - y0) + abs(wrap(t - t0)) * self._corner_radius)

    def _clearance_at_most(self, value: float) -> bool:
        """``clearance <= value`` at the current pose, computed exactly only when the lower
        bound cannot decide it (1e-9 m covers the rounding of both)."""
        if self._clear_now is None and self._lower_bound(self.pose) > value + 1e-9:
            return False
        return self.clearance <= value

    def _obstacles_changed(self) -> None:
        self._segs = None
        self._clear_now = None
        self._anchor = None

    def segments(self) -> np.ndarray:
        """All obstacles now: walls plus the closed or moving part of every door, ``(N, 4)``."""
        if self._segs is None:
            rows = list(self._walls.values())
            rows += [s for d in self.doors.values() if (s := d.current()) is not None]
            self._segs = np.array(rows, dtype=float).reshape(-1, 4)
            self._laser_segs = with_end_caps(self._segs, self.config.laser.wall_thickness_m)
            # Read-only: they are rebuilt, never changed in place (the ray cast keeps their extent).
            self._segs.setflags(write=False)
            self._laser_segs.setflags(write=False)
        return self._segs

    def laser_segments(self) -> np.ndarray:
        """What the laser sees: the obstacles plus a short cap across each end.

        A wall in the file has no thickness, so a beam running exactly along it (a wall end seen
        head-on) would pass; real walls are a few centimetres thick, and the caps make a wall's
        end visible from every side.
        """
        self.segments()
        return self._laser_segs

    def door_status(self) -> dict[str, str]:
        return {k: d.status for k, d in self.doors.items()}

    # ---- commands ----------------------------------------------------------------------------
    def command(self, ref: BaseReference) -> None:
        """Set the base reference, clipped to the limits; it holds until the next one."""
        lim = self.robot.limits
        vx, vy, om = float(ref.vx), float(ref.vy), float(ref.omega)
        if not all(math.isfinite(v) for v in (vx, vy, om)):
            vx = vy = om = 0.0
        speed = math.hypot(vx, vy)
        if speed > lim.v_max:
            vx, vy = vx * lim.v_max / speed, vy * lim.v_max / speed
        om = max(-lim.omega_max, min(lim.omega_max, om))
        self.reference = BaseReference(vx, vy, om)

    def request_door(self) -> bool:
        """The course's door request; True when it started opening a door."""
        self.door_requests += 1
        if self.outcome is not None or not self.reference.is_zero:
            return False
        reach = self.config.rules.door_request_range_m
        fp = self.robot.footprint
        corners = footprint_corners(fp.length / 2, fp.width / 2, self.pose)
        for d in self.doors.values():
            if d.status != "closed":
                continue
            if all(point_segment_distance(cx, cy, d.segment) <= reach for cx, cy in corners):
                d.target = 1.0
                self.doors_opened += 1
                return True
        return False

    # ---- stepping ----------------------------------------------------------------------------
    def step(self) -> str | None:
        """Advance one physics period; returns the outcome once the attempt has ended."""
        if self.outcome is not None:
            return self.outcome
        dt = self.dt
        # (A moving door changes the obstacles: _move_doors drops the stale clearance.)
        self._move_doors(dt)
        self._accelerate(dt)
        vx, vy, om = self.velocity
        before = self.pose
        # No point of the footprint moves further than |v| dt + |omega| dt r_corner in one step.
        reach = math.hypot(vx, vy) * dt + abs(om) * dt * math.hypot(
            self.robot.footprint.length / 2, self.robot.footprint.width / 2)
        n_sub = 1
        if self._clearance_at_most(reach + 1e-3):  # close to a wall: check the sweep finely
            n_sub = max(1, math.ceil(reach / SWEEP_RESOLUTION))
        pose = before
        for k in range(n_sub):
            pose = _integrate(pose, vx, vy, om, dt / n_sub)
            if n_sub > 1 and self._clearance(pose) <= 0.0:
                break
        self.pose = pose
        self._clear_now = None
        self.steps += 1
        self.time = self.steps * dt
        true_step = math.hypot(pose[0] - before[0], pose[1] - before[1])
        self.distance += true_step
        self._update_odometry(before, pose, true_step)
        self._fire_events()
        # After the events, so a wall that appears on the robot or just ahead of it counts now.
        # The exact clearance is needed for the run's minimum only when it may be a new minimum
        # (the lower bound says when it cannot); _judge asks for it near a wall.
        if self._lower_bound(pose) <= self.min_clearance + 1e-9:
            self.min_clearance = min(self.min_clearance, self.clearance)
        self._judge(vx, vy, om)
        return self.outcome

    def run_for(self, seconds: float) -> str | None:
        """Step until ``seconds`` of simulated time have passed or the attempt ends."""
        end = self.time + seconds - 1e-9
        while self.time < end and self.outcome is None:
            self.step()
        return self.outcome

    def _accelerate(self, dt: float) -> None:
        lim = self.robot.limits
        vx, vy, om = self.velocity
        r = self.reference
        dvx, dvy = r.vx - vx, r.vy - vy
        dv = math.hypot(dvx, dvy)
        if dv > lim.a_max * dt:
            dvx, dvy = dvx * lim.a_max * dt / dv, dvy * lim.a_max * dt / dv
        dom = max(-lim.alpha_max * dt, min(lim.alpha_max * dt, r.omega - om))
        self.velocity = (vx + dvx, vy + dvy, om + dom)

    def _move_doors(self, dt: float) -> bool:
        """Slide every moving door by ``door_speed * dt`` along its length; True if any moved."""
        moved = False
        for d in self.doors.values():
            if d.opened != d.target:
                (x1, y1), (x2, y2) = d.segment
                rate = self.config.rules.door_speed_mps / math.hypot(x2 - x1, y2 - y1)
                step = rate * dt
                d.opened = min(d.target, d.opened + step) if d.target > d.opened \
                    else max(d.target, d.opened - step)
                self._obstacles_changed()
                moved = True
        return moved

    def _update_odometry(self, before, after, true_step: float) -> None:
        od = self.config.odometry
        dth = wrap(after[2] - before[2])
        # The body-frame displacement, as the wheels measure it, with scale and heading errors.
        c, s = math.cos(before[2] + dth / 2), math.sin(before[2] + dth / 2)
        dx, dy = after[0] - before[0], after[1] - before[1]
        bx, by = c * dx + s * dy, -s * dx + c * dy
        scale = 1.0 + od.distance_scale_error
        if od.noise_sigma > 0.0 and true_step > 0.0:
            scale += od.noise_sigma * self.odom_rng.standard_normal() / math.sqrt(true_step)
        bx, by = bx * scale, by * scale
        oth = dth * (1.0 + od.heading_scale_error) + od.heading_drift_rad_per_m * true_step
        x, y, a = self.odom
        ca, sa = math.cos(a + oth / 2), math.sin(a + oth / 2)
        self.odom = (x + ca * bx - sa * by, y + sa * bx + ca * by, wrap(a + oth))

    def _clearance(self, pose) -> float:
        fp = self.robot.footprint
        return rectangle_clearance(self.segments(), pose, fp.length / 2, fp.width / 2,
                                   CLEARANCE_HORIZON)

    def _fire_events(self) -> None:
        if not self._pending:
            return
        x, y = self.pose[0], self.pose[1]
        for i in list(self._pending):
            ev = self.world.events[i]
            due = (ev.at is not None and self.time >= ev.at - EVENT_TIME_TOL) or (
                i in self._regions and bool(shapely.contains_xy(self._regions[i], x, y)))
            if not due:
                continue
            self._pending.remove(i)
            self.fired_events.append(i)
            for w in ev.add_walls:
                self._walls[w.id if w.id else ("_e", i, len(self._walls))] = _flat(w.segment)
            for wid in ev.remove_walls:
                self._walls.pop(wid, None)
            for did in ev.close_doors:
                self.doors[did].target = 0.0
            for did in ev.open_doors:
                self.doors[did].target = 1.0
            self._obstacles_changed()

    def _judge(self, vx: float, vy: float, om: float) -> None:
        rules = self.config.rules
        if self._clearance_at_most(0.0):
            self.collisions += 1
            self.outcome = "collision"
            return
        if self._in_exit_box():
            fp = self.robot.footprint
            corners = footprint_corners(fp.length / 2, fp.width / 2, self.pose)
            if shapely.contains_xy(self._exit, corners[:, 0], corners[:, 1]).all() and \
                    self._exit.contains(Polygon(corners)):
                self.outcome = "exit"
                return
        if self._finish is not None and self._across_finish():
            self.outcome = "exit"
            return
        if math.hypot(vx, vy) > rules.idle_speed or abs(om) > rules.idle_speed:
            self._still_since = self.time
        elif self.time - self._still_since >= rules.idle_limit_s:
            self.outcome = "idle"
            return
        if self.time >= rules.time_limit_s - 1e-9:
            self.outcome = "timeout"

    def _in_exit_box(self) -> bool:
        """All footprint corners inside the exit's bounding box (needed to be inside the exit;
        plain floats, as this runs every physics step)."""
        x0, y0, x1, y1 = self._exit_box
        fp = self.robot.footprint
        x, y, th = self.pose
        c, s = math.cos(th), math.sin(th)
        hx, hy = fp.length / 2, fp.width / 2
        for lx, ly in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)):
            cx, cy = x + c * lx - s * ly, y + s * lx + c * ly
            if not (x0 <= cx <= x1 and y0 <= cy <= y1):
                return False
        return True

    def _across_finish(self) -> bool:
        """All footprint corners beyond the finish line (the course rule: the whole robot
        across it). A body leaving the mouth diagonally at a corner of the outline never fits
        inside the exit rectangle, yet it has finished."""
        axis, sign, value = self._finish
        fp = self.robot.footprint
        x, y, th = self.pose
        c, s = math.cos(th), math.sin(th)
        hx, hy = fp.length / 2, fp.width / 2
        for lx, ly in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)):
            q = (x + c * lx - s * ly, y + s * lx + c * ly)[axis]
            if sign * (q - value) <= 0.0:
                return False
        return True

    # ---- sensing -----------------------------------------------------------------------------
    def scan(self) -> LaserScan:
        """A laser scan from the true pose, with noise and dropouts (cached per instant)."""
        if self._scan_cache is not None and self._scan_cache[0] == self.time:
            return self._scan_cache[1]
        spec = self.robot.laser
        inc = spec.angle_increment
        x, y, th = self.pose
        r = raycast(self.laser_segments(), x, y, th + spec.angle_min, inc, spec.beams,
                    spec.range_max)
        noise = self.config.laser
        if noise.noise_sigma > 0.0:
            r = r + self.rng.normal(0.0, noise.noise_sigma, spec.beams)
        r = np.maximum(r, spec.range_min)
        if noise.dropout_rate > 0.0:
            drop = self.rng.random(spec.beams) < noise.dropout_rate
            r[drop] = np.where(self.rng.random(int(drop.sum())) < 0.5, 0.0, np.inf)
        scan = LaserScan(spec.angle_min, spec.angle_max, inc, spec.range_min, spec.range_max,
                         r, self.time)
        self._scan_cache = (self.time, scan)
        return scan

    def odometry(self) -> Odometry:
        return Odometry(*self.odom, stamp=self.time)


def _prepared(points) -> Polygon:
    poly = Polygon(points)
    shapely.prepare(poly)
    return poly


def with_end_caps(segs: np.ndarray, thickness: float) -> np.ndarray:
    """``segs`` plus a segment of length ``thickness`` across every free end point.

    An end shared with another segment (a corner, a T) needs no cap: the other wall closes it.
    """
    if len(segs) == 0 or thickness <= 0.0:
        return segs
    ends = np.vstack((segs[:, 0:2], segs[:, 2:4]))
    keys = np.round(ends / 1e-6).astype(np.int64)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    free = counts[inverse.reshape(-1)] == 1
    if not free.any():
        return segs
    d = np.vstack((segs[:, 2:4] - segs[:, 0:2],) * 2)[free]
    n = np.column_stack((-d[:, 1], d[:, 0])) / np.hypot(d[:, 0], d[:, 1])[:, None] * thickness / 2
    p = ends[free]
    return np.vstack((segs, np.hstack((p - n, p + n))))


def _flat(seg) -> tuple:
    (x1, y1), (x2, y2) = seg
    return (float(x1), float(y1), float(x2), float(y2))


def _integrate(pose, vx: float, vy: float, om: float, dt: float):
    """Exact motion for constant body-frame velocity over ``dt``."""
    x, y, th = pose
    if abs(om) < 1e-9:
        c, s = math.cos(th), math.sin(th)
        return (x + dt * (c * vx - s * vy), y + dt * (s * vx + c * vy), th)
    th1 = th + om * dt
    s0, c0, s1, c1 = math.sin(th), math.cos(th), math.sin(th1), math.cos(th1)
    dx = (vx * (s1 - s0) + vy * (c1 - c0)) / om
    dy = (-vx * (c1 - c0) + vy * (s1 - s0)) / om
    return (x + dx, y + dy, wrap(th1))


class SimRobot:
    """A :class:`Simulator` seen through the robot protocol (what robot software may use)."""

    def __init__(self, sim: Simulator):
        self._sim = sim

    def ok(self) -> bool:
        return self._sim.outcome is None

    def read_laser(self) -> LaserScan:
        return self._sim.scan()

    def read_odometry(self) -> Odometry:
        return self._sim.odometry()

    def send_base_reference(self, reference: BaseReference) -> None:
        self._sim.command(reference)

    def send_open_door_request(self) -> None:
        self._sim.request_door()

    def wait(self, period: float) -> None:
        self._sim.run_for(period)

    def now(self) -> float:
        return self._sim.time
