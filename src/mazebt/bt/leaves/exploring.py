"""Frontier exploration: plan on the occupancy grid, follow the path, hand doors to the tree.

``explore`` is the time-minimising solver's skill (:mod:`mazebt.solving.frontier`): it replans
every ``replan_s`` and drives the path. It is RUNNING while there is somewhere to go, SUCCESS
once it stands at a door candidate facing the door (the tree's door subtree takes over, then
``door_tried`` records what happened), FAILURE when no frontier and no door is left for
``give_up_s`` (the maze has no way out the robot can find).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy import ndimage

from py_trees.common import Status

from mazebt.bt import keys
from mazebt.bt.leaf import REQUIRED, Leaf, Param
from mazebt.bt.leaves.stillness import Stillness
from mazebt.bt.registry import register
from mazebt.motion.path import follow_path
from mazebt.motion.safety import sweeps_clear
from mazebt.robot.messages import STOP, BaseReference
from mazebt.solving.frontier import DoorSite, Plan, load_frontier_config, plan
from mazebt.vision.perception import JunctionKind
from mazebt.world_model.junction_graph import Direction, OpeningState
from mazebt.world_model.occupancy import FREE, UNKNOWN


_CROSS = ndimage.generate_binary_structure(2, 1)     # 4-neighbours


def door_sites(graph, exclude=frozenset(), state=OpeningState.DOOR) -> tuple[DoorSite, ...]:
    """The graph's door candidates not tried yet (dead-end nodes with a DOOR opening), but the
    nodes in ``exclude``; with ``state=EXPLORED`` the candidates that opened (``door_tried``)."""
    if graph is None:
        return ()
    out = []
    for node in graph.nodes:
        if graph.kind(node) is not JunctionKind.DEAD_END or node in exclude:
            continue
        for d, rec in graph.openings(node).items():
            if rec.state is state:
                out.append(DoorSite(node, graph.position(node), d.angle))
    return tuple(out)


@register
class Explore(Leaf):
    """Drive to the cheapest frontier of the occupancy grid, or to a door candidate."""

    TYPE = "explore"
    READS = (keys.OCCUPANCY, keys.POSE, keys.GRAPH, keys.TIME, keys.ROBOT_CONFIG,
             keys.MOTION_CONFIG, keys.PERCEPTION, keys.GUARD_POINTS, keys.WEAK_DOORS)
    WRITES = (keys.COMMAND, keys.TARGET)
    PARAMS = (
        Param("replan_s", float, 1.0, "seconds between plans (also replans when a path ends)",
              minimum=0.0),
        Param("door_cost_m", float, None, "extra cost of a door candidate against frontiers [m] "
              "(default: frontier.yaml)", minimum=0.0),
        Param("give_up_s", float, 6.0, "nothing left to explore for this long: FAILURE [s] (a "
              "door that just opened takes a few seconds to clear in the grid)", minimum=0.0),
        Param("face_tolerance", float, 0.08, "heading error that counts as facing a door [rad]",
              minimum=0.0),
        Param("face_blocked", float, 0.7, "where the safety guard stops the turn, this heading "
              "error still counts as facing the door [rad]", minimum=0.0),
        Param("face_rate", float, 0.5, "the turn to face a door candidate at its stand point "
              "is no slower than this [rad/s] (proportional to the heading error above it; at "
              "10 Hz a tick turns 0.05 rad, within face_tolerance's band)", minimum=0.0),
        Param("door_reach_m", float, 0.5, "held this close to a door candidate's stand point "
              "(within the course's 1.3 m of the door) the robot asks from where it is [m]",
              minimum=0.0),
        Param("door_hold_s", float, 1.0, "... once held still this long [s]", minimum=0.0),
        Param("door_held_view", float, math.pi, "... with the door candidate's facing at most "
              "this far off the heading [rad]. pi: whatever the heading (the request opens any "
              "door within 1.3 m and the wait sees one slide anywhere in view; at pi/2 the robot "
              "in gen_maze_38 stood at a 0.5 m pocket's mouth, unable to turn to face a "
              "candidate, 0.7 m from the real door, until the time limit)", minimum=0.0),
        Param("door_ask_m", float, 0.0, "this little of the path to a door candidate's stand "
              "point left (0.4 m before its end wall), with the door within door_view of the "
              "heading, the robot stops and asks from there (the course's door opens for a "
              "robot wholly within 1.3 m of it); 0: go all the way. 0.45 saved time but cost "
              "3 exits of 100 (the robot stopped in narrow places it then could not leave) [m]",
              minimum=0.0),
        Param("door_view", float, 1.0, "... the door's direction at most this far off the "
              "heading [rad] (the laser sees 2 rad either side: the wait sees it open)",
              minimum=0.0),
        Param("unturned_s", float, 3.0, "after a turn on the spot is held for half a second, "
              "drive on this long without facing the way [s]", minimum=0.0),
        Param("unturned_speed", float, 0.2, "speed while not facing the way [m/s]", minimum=0.0),
        Param("stuck_s", float, 4.0, "no progress for this long (the safety guard holding the "
              "base): give up that goal for a while and plan another [s]", minimum=0.0),
        Param("escape_s", float, 1.0, "when stuck, edge away from the nearest walls this long "
              "first [s]", minimum=0.0),
        Param("escape_speed", float, 0.1, "speed of that step [m/s]", minimum=0.0),
        Param("escape_radius", float, 0.45, "returns nearer than this push the step (none: "
              "it goes straight ahead) [m]",
              minimum=0.0),
        Param("look_radius_m", float, 0.6, "with nothing left but goals given up, or held "
              "short of a frontier this near (gen_maze_73: given up 0.2 m short at narrow bends, "
              "to and fro for 350 s), the unknown cells next to free ones this near are looked "
              "at [m]", minimum=0.0),
        Param("look_off", float, 1.5, "... when they lie more than this off the heading (toward "
              "the blind cone, where the laser cannot have seen them), the robot turns to face "
              "them before taking the goals back (gen_maze_70 stood 200 s on a frontier whose "
              "unknown lay behind it) [rad]", minimum=0.0),
        Param("look_cornered_s", float, 2.0, "... once cornered so this long, the goals taken "
              "back in between (not at once: at the start the blind cone is unknown for a "
              "moment anyway) [s]", minimum=0.0),
        Param("look_s", float, 3.0, "... turning at most this long, once in look_every_s [s]",
              minimum=0.0),
        Param("look_every_s", float, 10.0, "see look_s [s]", minimum=0.0),
        Param("look_held_s", float, 0.5, "the look's turn counts as held by the guard after "
              "this long without turning [s]", minimum=0.0),
        Param("look_step_s", float, 1.0, "the look's turn held (its sweep reaches the unknown "
              "itself: gen_maze_90, seed 1, 5 % drift, stood 300 s so in a corridor's bend), "
              "step away from the unknown this long first, once [s]", minimum=0.0),
        Param("look_step_speed", float, 0.15, "... at this speed [m/s]", minimum=0.0),
        Param("avoid_s", float, 30.0, "how long a goal given up stays out of the plans [s]",
              minimum=0.0),
        Param("avoid_out_s", float, 3.0, "... a frontier seen out through the exit (the way out: "
              "held facing away from it in the exit's mouth, gen_maze_53 gave it up for 30 s "
              "and drove 29 m round the maze) [s]", minimum=0.0),
        Param("one_door", bool, True, "the maze has one door: once a candidate opened, the "
              "others are tried only when nothing else is left (at be6784d 40 of 185 tries in "
              "100 runs came after the door had opened)"),
    )

    def __init__(self, name: str | None = None, remap: dict | None = None, **params) -> None:
        super().__init__(name, remap, **params)
        cfg = load_frontier_config()
        if self.p.door_cost_m is not None:
            cfg = dataclasses.replace(cfg, door_cost_m=self.p.door_cost_m)
        self._config = cfg
        # Kept across re-entries (initialise does not reset them): goals given up stay given
        # up, and "nothing left" stays failed rather than restart its grace period.
        self._avoid: list[tuple[float, tuple[float, float]]] = []   # (until, goal)
        self._empty_since: float | None = None

    def initialise(self) -> None:
        self._plan: Plan | None = None
        self._planned_at = -math.inf
        self._progress = Stillness(0.05, 0.1)
        self._last_heading: float | None = None
        self._turn_stalled = 0
        self._turn_heading: float | None = None
        self._spot_stalled = 0
        self._unturned_until = -math.inf
        self._escape_until = -math.inf
        self._held = Stillness(0.02, 0.05)
        self._look: _Look | None = None                   # a look at the unknown behind
        self._look_after = -math.inf                      # no new look before this time
        self._cornered_since: float | None = None         # first left only goals given up

    def update(self) -> Status:
        grid, pose = self.get("occupancy"), self.get("pose")
        robot, motion = self.get("robot_config"), self.get("motion_config")
        now = self.get("time", 0.0)
        if grid is None or pose is None or robot is None or motion is None:
            self.set("command", STOP)
            self.feedback_message = "waiting for the map"
            return Status.RUNNING
        stuck = self._stuck(now, pose)
        held = self._held.update(now, pose) or 0.0
        ended = self._plan is not None and math.dist(pose[:2], self._plan.path[-1]) < \
            motion.path.goal_tolerance and self._plan.target.kind == "frontier"
        if ended:
            # Standing on the frontier and it is still there: whatever is unknown next to it
            # cannot be seen from here (inside a wall's smear, say). Do not aim at it again soon.
            self._avoid.append((now + self._avoid_for(self._plan.target), self._plan.target.xy))
        if stuck and self._plan is not None:
            self._avoid.append((now + self._avoid_for(self._plan.target), self._plan.target.xy))
            bearing = self._unseen_bearing(grid, pose) if now >= self._look_after and \
                self._plan.target.kind == "frontier" and \
                math.dist(pose[:2], self._plan.path[-1]) < self.p.look_radius_m else None
            if bearing is not None:
                # Held short of a frontier whose unknown side lies behind (a narrow bend):
                # look at it before giving it up.
                self._start_look(now, pose, bearing)
            else:
                self._escape_until = now + self.p.escape_s
            self.logger.debug(f"stuck: giving up {self._plan.target.xy} for "
                              f"{self._avoid_for(self._plan.target)} s")
        if now < self._escape_until:
            escape = self._escape(self.get("perception"))
            if escape is not None:
                self.set("command", escape)
                self.feedback_message = "stuck: edging away from the walls"
                return Status.RUNNING
        if self._plan is None or ended or stuck or now - self._planned_at >= self.p.replan_s:
            previous = self._plan.target if self._plan is not None and not stuck else None
            self._avoid = [(t, q) for t, q in self._avoid if t > now]
            weak = self.get("weak_doors", frozenset()) or frozenset()
            graph = self.get("graph")
            # Doors that opened: what lies beyond them comes first.
            opened = door_sites(graph, state=OpeningState.EXPLORED)

            def replan(doors, avoid=()):
                return plan(grid, pose[:2], pose[2], doors, self._config, previous, avoid,
                            opened)

            untried = door_sites(graph, exclude=weak)
            doors = () if opened and self.p.one_door else untried
            avoid = tuple(q for _, q in self._avoid)
            self._plan = replan(doors, avoid)
            if self._plan is None and avoid and opened and self.p.one_door:
                # Held off the goals left beyond the door (one in the blind cone of a robot
                # that cannot turn where it stands: gen_maze_48 and 73 stood there to the time
                # limit): the other candidates move it meanwhile.
                self._plan = replan(untried, avoid)
            if self._plan is None and (weak or (opened and self.p.one_door)):
                # Nothing else left: the dead ends whose side walls were hardly seen (a door
                # at the end of a long corridor seen only from its far end), and, once a door
                # opened, the other candidates; before the goals given up (gen_maze_11 stood
                # 200 s beside a frontier it could not reach, a weak candidate waiting).
                self._plan = replan(door_sites(graph), avoid)
            cornered = self._plan is None and bool(self._avoid)
            if self._avoid and not cornered:
                self._cornered_since = None       # a way on past the goals given up
            elif cornered and self._cornered_since is None:
                self._cornered_since = now
            bearing = None
            if cornered and now >= self._look_after and \
                    now - self._cornered_since >= self.p.look_cornered_s:
                bearing = self._unseen_bearing(grid, pose)
            if bearing is not None:
                # Cornered, with unknown space beside it that the laser cannot have seen (the
                # blind cone): look at it before taking the goals back.
                self._start_look(now, pose, bearing)
            elif cornered:
                # Every goal left is one the robot got stuck on: try them again.
                self._avoid = []
                self._plan = replan(doors)
                if self._plan is None and (weak or (opened and self.p.one_door)):
                    self._plan = replan(door_sites(graph))
            self._planned_at = now
            self.set("target", None if self._plan is None else self._plan.target)
        if self._look is not None:
            cmd = self._look.command(now, pose, held, self.p, robot, motion.safety.blind_bearing)
            if cmd is not None:
                self.set("command", cmd)
                self.feedback_message = self._look.message
                return Status.RUNNING
            self._look = None
            self._planned_at = -math.inf      # plan again now: a way on may show
        if self._plan is None:
            self.set("command", STOP)
            self._empty_since = now if self._empty_since is None else self._empty_since
            if now - self._empty_since >= self.p.give_up_s:
                self.feedback_message = "no frontier and no door left"
                return Status.FAILURE
            self.feedback_message = "nothing to explore in sight"
            return Status.RUNNING
        self._empty_since = None
        target = self._plan.target
        lim, k = robot.limits, robot.gains.get("k_z", 1.0)
        fp = robot.footprint
        cmd, left = follow_path(pose, self._plan.path, motion.path, lim.v_max, lim.omega_max, k,
                                self._plan.clearance, (fp.length / 2, fp.width / 2))
        if now < self._unturned_until and ((cmd.vx == 0.0 and cmd.vy == 0.0) or cmd.vx < 0.0):
            # The turn toward the way on is held (too narrow to turn): drive on without facing
            # it, slowly, on what the guard remembers of the blind cone. Only while the way on
            # lies more than 90 degrees off: within that the plain command drives at speed
            # (the spell's 0.2 m/s with the carrot ahead was 1.9 % of the suite's time).
            params = dataclasses.replace(motion.path, turn_first=math.pi,
                                         speed=min(motion.path.speed, self.p.unturned_speed))
            cmd, left = follow_path(pose, self._plan.path, params, lim.v_max, lim.omega_max, k,
                                    self._plan.clearance, (fp.length / 2, fp.width / 2))
        self._watch_turn(now, pose, cmd)
        if target.kind == "door":
            # The door's facing off the heading: how it is seen, asked from and turned to.
            err = math.remainder(target.door.facing_rad - pose[2], math.tau)
            if left < self.p.door_ask_m and abs(err) <= self.p.door_view:
                self.set("command", STOP)
                self.feedback_message = f"in reach of door candidate {target.door.node}"
                return Status.SUCCESS
            if left < self.p.door_reach_m and held >= self.p.door_hold_s and \
                    abs(err) <= self.p.door_held_view:
                # The guard keeps the body from the stand point (a narrow dead end): near
                # enough to ask (the door within door_held_view of the heading).
                self.set("command", STOP)
                self.feedback_message = f"near door candidate {target.door.node}, held"
                return Status.SUCCESS
        if target.kind == "door" and left < motion.path.goal_tolerance:
            turning = self._last_heading is None or \
                abs(math.remainder(pose[2] - self._last_heading, math.tau)) > 0.01
            self._turn_stalled = 0 if turning else self._turn_stalled + 1
            self._last_heading = pose[2]
            if abs(err) <= self.p.face_tolerance or (
                    abs(err) <= self.p.face_blocked and self._turn_stalled >= 5):
                self.set("command", STOP)
                self.feedback_message = f"at door candidate {target.door.node}"
                return Status.SUCCESS
            # Proportional, but no slower than face_rate: the last few tenths of a radian took
            # a second at k_z err (2.3 % of the suite's time was these turns).
            rate = max(self.p.face_rate, k * abs(err))
            cmd = BaseReference(0.0, 0.0, math.copysign(min(lim.omega_max, rate), err))
        self.set("command", cmd)
        self.feedback_message = f"to {target.kind} ({target.xy[0]:.1f}, {target.xy[1]:.1f}), " \
                                f"{self._plan.length_m:.1f} m"
        return Status.RUNNING

    def _start_look(self, now: float, pose, bearing: float) -> None:
        self._look = _Look(now, pose, bearing, self.p.look_s)
        self._look_after = now + self.p.look_every_s

    def _unseen_bearing(self, grid, pose) -> float | None:
        """The map bearing of the unknown cells next to free ones within ``look_radius_m`` of
        the robot, when it lies more than ``look_off`` off the heading; else None."""
        r = self.p.look_radius_m
        iy0, ix0 = grid.cell_of(pose[0] - r, pose[1] - r)
        iy1, ix1 = grid.cell_of(pose[0] + r, pose[1] + r)
        iy0, ix0 = max(iy0, 0), max(ix0, 0)
        iy1, ix1 = min(iy1 + 1, grid.n), min(ix1 + 1, grid.n)
        if iy1 <= iy0 or ix1 <= ix0:
            return None
        cls = grid.classes((iy0, iy1, ix0, ix1))
        # Not the unknown inside and behind walls: only where free space runs into unknown.
        edge = (cls == UNKNOWN) & ndimage.binary_dilation(cls == FREE, structure=_CROSS)
        iy, ix = np.nonzero(edge)
        x, y = grid.centre_of(iy + iy0, ix + ix0)
        dx, dy = x - pose[0], y - pose[1]
        near = dx * dx + dy * dy <= r * r
        if not near.any():
            return None
        bearing = math.atan2(float(dy[near].mean()), float(dx[near].mean()))
        if abs(math.remainder(bearing - pose[2], math.tau)) <= self.p.look_off:
            return None
        return bearing

    def _avoid_for(self, target) -> float:
        """How long a goal given up stays out of the plans: briefly for the way out."""
        return self.p.avoid_out_s if target.outside else self.p.avoid_s

    def _escape(self, perception) -> BaseReference | None:
        """A slow move the safety guard lets through whole, to get the body out of a spot where
        it cannot follow the path: of slow translations in 15 directions the laser sees (when
        none is clear, and the guard lets the base back through covered space, 7 directions
        toward the blind cone), each with and without a turn either way, checked against the
        points the guard checked last tick, the one most along the push away from the near
        returns (their inverse-square weighted mean direction); with nothing near, the one most
        straight ahead. None when no move is clear."""
        pts = self.get("guard_points")
        if pts is None and perception is not None:
            pts = perception.points
        robot, motion = self.get("robot_config"), self.get("motion_config")
        if pts is None or len(pts) == 0 or robot is None or motion is None:
            return None
        d2 = np.einsum("ij,ij->i", pts, pts)
        near = d2 < self.p.escape_radius ** 2
        if near.any():
            push = -(pts[near] / d2[near, None] ** 1.5).sum(axis=0)
            n = float(np.hypot(*push))
            push = push / n if n > 1e-9 else np.zeros(2)
        else:
            # Nothing near, and yet held: the turn toward the way on swings the rear through
            # ground never covered (the robot came sideways; gen_maze_16 stood so 30 s in open
            # space until the idle rule ended the run). A step ahead, where the laser sees, puts
            # the rear over ground the body has covered.
            push = np.array([1.0, 0.0])
        v = self.p.escape_speed
        limit = motion.safety.blind_bearing
        best = self._best_move(np.linspace(-limit, limit, 15), v, push, pts, robot, motion)
        if best is None and motion.safety.blind_covered_speed > 0.0:
            # Nothing clear the laser sees: back out, which the guard lets through only where
            # the robot came from (covered space).
            back = np.linspace(limit, 2.0 * math.pi - limit, 9)[1:-1]
            best = self._best_move(back, min(v, motion.safety.blind_covered_speed), push, pts,
                                   robot, motion)
        return best

    @staticmethod
    def _best_move(angles, v, push, pts, robot, motion) -> BaseReference | None:
        """Of translations at ``v`` toward ``angles``, each with and without a turn either
        way, the clear one most along ``push``; None when none is clear."""
        cands, scores = [], []
        for ang in angles:
            ux, uy = math.cos(ang), math.sin(ang)
            for om in (0.0, 0.4, -0.4):
                cands.append(BaseReference(v * ux, v * uy, om))
                scores.append(ux * push[0] + uy * push[1] - 0.1 * abs(om))
        best, best_score = None, -math.inf
        for cand, score, clear in zip(cands, scores,
                                      sweeps_clear(cands, pts, robot.footprint, motion.safety)):
            if clear and score > best_score:
                best, best_score = cand, score
        return best

    def _watch_turn(self, now: float, pose, cmd: BaseReference) -> None:
        """A turn on the spot that makes no headway for ``turn_stall`` ticks starts the
        ``unturned_s`` spell of driving without facing the way."""
        spot_turn = abs(cmd.vx) < 1e-6 and abs(cmd.vy) < 1e-6 and abs(cmd.omega) > 0.1
        last = self._turn_heading
        self._turn_heading = pose[2]
        if not spot_turn or last is None or abs(math.remainder(pose[2] - last, math.tau)) > 0.01:
            self._spot_stalled = 0
            return
        self._spot_stalled += 1
        if self._spot_stalled >= 5:
            self._unturned_until = now + self.p.unturned_s
            self._spot_stalled = 0

    def _stuck(self, now: float, pose) -> bool:
        """True once the base has made no progress (5 cm or 0.1 rad) for ``stuck_s``."""
        still = self._progress.update(now, pose)
        if still is not None and still >= self.p.stuck_s:
            self._progress.restart(now, pose)
            return True
        return False

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            self.set("command", STOP)


class _Look:
    """One look at the unknown behind the robot (``Explore``'s ``look_*``): turn to face it;
    if the guard holds the turn (its sweep reaches that unknown), step away from it once,
    toward what the laser sees, and turn again."""

    def __init__(self, now: float, pose, bearing: float, duration_s: float) -> None:
        self.until, self.bearing = now + duration_s, bearing
        # The way round is chosen once: near pi the shorter way flips as it turns.
        self.way = math.copysign(1.0, math.remainder(bearing - pose[2], math.tau))
        self.turn_from, self.step_until, self.stepped = now, -math.inf, False
        self.message = ""

    def command(self, now: float, pose, held: float, p, robot, blind_bearing: float,
                ) -> BaseReference | None:
        """This tick's command; None once the look is over (facing it, out of time, or held
        again after its step)."""
        err = math.remainder(self.bearing - pose[2], math.tau)
        if abs(err) > math.pi / 2 and math.copysign(1.0, err) != self.way:
            err += self.way * math.tau                   # keep turning the way it began
        away = math.remainder(self.bearing + math.pi - pose[2], math.tau)   # robot frame
        if now >= self.until or abs(err) <= 3 * p.face_tolerance:
            return None
        stepping = now < self.step_until
        held_turn = not stepping and held >= p.look_held_s and \
            now >= self.turn_from + p.look_held_s
        if held_turn and not self.stepped and abs(away) < blind_bearing - 0.3:
            self.stepped, stepping, held_turn = True, True, False
            self.step_until = now + p.look_step_s
            self.turn_from = self.step_until
            self.until += p.look_step_s + p.look_held_s
        if stepping:
            self.message = "stepping away from the unknown behind to turn"
            v = p.look_step_speed
            return BaseReference(v * math.cos(away), v * math.sin(away), 0.0)
        if held_turn:
            return None
        self.message = "looking at the unknown behind"
        rate = max(p.face_rate, robot.gains.get("k_z", 1.0) * abs(err))
        return BaseReference(0.0, 0.0, self.way * min(robot.limits.omega_max, rate))


@register
class DoorTried(Leaf):
    """Record in the graph what the door candidate just tried did; SUCCESS."""

    TYPE = "door_tried"
    READS = (keys.TARGET, keys.GRAPH)
    PARAMS = (Param("opened", bool, REQUIRED, "whether the door opened"),)

    def update(self) -> Status:
        target, graph = self.get("target"), self.get("graph")
        if target is None or target.door is None or graph is None:
            self.feedback_message = "no door candidate was targeted"
            return Status.FAILURE
        node = target.door.node
        direction = Direction.from_angle(target.door.facing_rad)
        rec = graph.opening(node, direction)
        if not self.p.opened and rec is not None and rec.state is OpeningState.EXPLORED:
            # The world model saw it open already (asked in passing): the wait had nothing left
            # to see.
            self.feedback_message = f"{node}: explored (seen opening before the wait)"
            return Status.SUCCESS
        state = OpeningState.EXPLORED if self.p.opened else OpeningState.DEAD_END
        graph.mark(node, direction, state)
        self.feedback_message = f"{node}: {state.value}"
        return Status.SUCCESS
