"""The semantic world model: a networkx graph of the maze as the robot learns it.

Nodes are decision points (junctions, dead ends, doors, the exit, the start), each with its
position in the map (odometry) frame and its openings. Openings are stored in WORLD directions
(:class:`Direction`): the robot's heading at a node is snapped to the nearest multiple of 90
degrees of the compass-aligned map frame, and perception's robot-relative
:class:`~mazebt.vision.perception.Opening` values are rotated into that frame with
:func:`to_world`. A node seen from different approach headings therefore keeps one consistent set
of openings. Each opening has a state (:class:`OpeningState`) and Trémaux-style pass counts.

Edges are corridors between two nodes (a ``networkx.MultiGraph``: two corridors may join the same
pair of nodes, and a corridor may leave and re-enter the same node), with their length, how often
they were driven, the world direction of each end ("port") and a ``blocked`` flag.

Loop detection is merging: :meth:`JunctionGraph.observe` puts an observed junction into an existing
node when it lies within the merge gate and has a compatible signature, so driving round a loop
brings the robot back to the node it left.

This module is robot software: it never imports the simulator.
"""

from __future__ import annotations

import enum
import functools
import heapq
import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import networkx as nx

from mazebt import yamlsource
from mazebt.errors import Problem, UserError
from mazebt.validate import Checker
from mazebt.vision.perception import Junction, JunctionKind, Opening

DEFAULT_PATH = Path(str(resources.files("mazebt.world_model") / "junction_graph.yaml"))

Pose = tuple[float, float, float]
EdgeKey = tuple[str, str, int]


# --------------------------------------------------------------------------------------------
# Directions


class Direction(str, enum.Enum):
    """A world direction of the compass-aligned map frame (x east, y north, angles CCW)."""

    E = "E"
    N = "N"
    W = "W"
    S = "S"

    @property
    def quarter(self) -> int:
        """Number of quarter turns CCW from east: E 0, N 1, W 2, S 3."""
        return _ORDER.index(self)

    @property
    def angle(self) -> float:
        """Heading angle [rad] in (-pi, pi]: E 0, N pi/2, W pi, S -pi/2."""
        return math.atan2(*reversed(self.unit))

    @property
    def unit(self) -> tuple[float, float]:
        """Unit vector (dx, dy)."""
        return _UNIT[self]

    def turned(self, quarters: int) -> "Direction":
        """This direction turned ``quarters`` quarter turns CCW (negative: clockwise)."""
        return _ORDER[(self.quarter + quarters) % 4]

    @property
    def opposite(self) -> "Direction":
        return self.turned(2)

    @property
    def left(self) -> "Direction":
        return self.turned(1)

    @property
    def right(self) -> "Direction":
        return self.turned(-1)

    @staticmethod
    def from_angle(angle_rad: float) -> "Direction":
        """Snap a heading to the nearest world direction: k = round(a / (pi/2)) mod 4.

        Args:
            angle_rad: heading in the map frame [rad], any value.

        Returns:
            The nearest of E, N, W, S (ties at odd multiples of 45 degrees round to even k).
        """
        return _ORDER[int(round(angle_rad / (math.pi / 2))) % 4]


_ORDER = (Direction.E, Direction.N, Direction.W, Direction.S)
_UNIT = {Direction.E: (1.0, 0.0), Direction.N: (0.0, 1.0),
         Direction.W: (-1.0, 0.0), Direction.S: (0.0, -1.0)}


def as_direction(heading: "Direction | float") -> Direction:
    """A heading given as a :class:`Direction` or an angle [rad], as a :class:`Direction`."""
    return heading if isinstance(heading, Direction) else Direction.from_angle(float(heading))


def to_world(opening: Opening, heading: Direction | float) -> Direction:
    """The world direction of a robot-relative opening: front = heading, left = heading + 90 deg.

    Args:
        opening: LEFT, RIGHT or FRONT as perception reports it.
        heading: the robot's heading (snapped to the nearest world direction).

    Returns:
        The world direction of that opening.
    """
    h = as_direction(heading)
    return {Opening.FRONT: h, Opening.LEFT: h.left, Opening.RIGHT: h.right}[opening]


def to_relative(direction: Direction, heading: Direction | float) -> Opening | None:
    """The robot-relative opening for a world direction, or None when it lies behind the robot.

    Args:
        direction: a world direction.
        heading: the robot's heading.

    Returns:
        FRONT, LEFT or RIGHT; None for the direction behind (taking it means turning around).
    """
    q = quarter_turns(heading, direction)
    return {0: Opening.FRONT, 1: Opening.LEFT, -1: Opening.RIGHT}.get(q)


def quarter_turns(heading: Direction | float, direction: Direction) -> int:
    """The turn from ``heading`` to ``direction`` in quarter turns: 0, +1 (left), -1 (right), 2."""
    q = (direction.quarter - as_direction(heading).quarter) % 4
    return {0: 0, 1: 1, 2: 2, 3: -1}[q]


# --------------------------------------------------------------------------------------------
# Node and opening records


class OpeningState(str, enum.Enum):
    """What the robot knows about one way out of a node."""

    UNEXPLORED = "unexplored"  # seen open, never driven
    EXPLORED = "explored"      # driven through: it leads into a known corridor (edge)
    DEAD_END = "dead_end"      # seen (or found) to end: nothing to gain there
    DOOR = "door"              # ends in a wall that may be a door: try it last
    BLOCKED = "blocked"        # was open, now closed by a new wall (or a door that closed)
    EXIT = "exit"              # the exit is visible through it


#: Opening states the robot can never leave through.
CLOSED = frozenset({OpeningState.DEAD_END, OpeningState.BLOCKED})


@dataclass
class OpeningRecord:
    """The world model's record of one opening of a node.

    Args:
        state: what is known about it.
        departures: how often the robot left the node through it.
        arrivals: how often the robot entered the node through it.
        edge: the corridor (u, v, key) it leads into, once driven.
    """

    state: OpeningState = OpeningState.UNEXPLORED
    departures: int = 0
    arrivals: int = 0
    edge: EdgeKey | None = None

    @property
    def marks(self) -> int:
        """Trémaux marks: passes through this end of the passage, either way."""
        return self.departures + self.arrivals


@dataclass(frozen=True)
class Observed:
    """Result of :meth:`JunctionGraph.observe`.

    Args:
        node: the node the observation went into.
        created: a new node was added (False: merged into a known one).
        gate_m: the merge gate used [m] (for a new node: the gate of the nearest known node,
            or r_obs when there was none).
    """

    node: str
    created: bool
    gate_m: float


@dataclass(frozen=True)
class Traversal:
    """Result of :meth:`JunctionGraph.traverse`.

    Args:
        edge: the corridor driven (None when the departure was stale and nothing was recorded).
        new_edge: the corridor was not known before.
        loop: a new corridor arrived at a node visited before: the robot closed a loop.
    """

    edge: EdgeKey | None
    new_edge: bool
    loop: bool


@dataclass(frozen=True)
class Route:
    """A cheapest way from the robot to a target opening.

    Args:
        cost: edge lengths plus turn costs [m].
        nodes: nodes passed, from the current node to the target node.
        target: (node, direction) of the target opening.
        first: the world direction to leave the current node by.
    """

    cost: float
    nodes: tuple[str, ...]
    target: tuple[str, Direction]
    first: Direction


# --------------------------------------------------------------------------------------------
# Configuration


@dataclass(frozen=True)
class MergeConfig:
    radius_m: float
    drift_fraction: float
    range_fraction: float
    radius_max_m: float
    signature_tolerance: int
    same_place_m: float


@dataclass(frozen=True)
class GraphConfig:
    """Parameters of the junction graph; defaults documented in ``junction_graph.yaml``."""

    merge: MergeConfig
    tick_m: float


def load_graph_config(path: str | Path | None = None) -> GraphConfig:
    """Load and validate a junction-graph configuration (the packaged default when None).

    Args:
        path: a YAML file with the layout of ``junction_graph.yaml``.

    Returns:
        The validated configuration.

    Raises:
        UserError: listing every problem with its key path and line.
    """
    return _default_config() if path is None else _load_config(Path(path))


@functools.lru_cache(maxsize=1)
def _default_config() -> GraphConfig:
    return _load_config(DEFAULT_PATH)


def _load_config(path: Path) -> GraphConfig:
    data, source = yamlsource.load(path)
    c = Checker(source)
    top = c.mapping((), data, ["merge", "draw"])
    c.raise_if_any()
    names = ["radius_m", "drift_fraction", "range_fraction", "radius_max_m",
             "signature_tolerance", "same_place_m"]
    m = c.mapping(("merge",), top["merge"], required=names) or {}
    d = c.mapping(("draw",), top["draw"], required=["tick_m"]) or {}
    c.raise_if_any()
    merge = MergeConfig(
        radius_m=c.number(("merge", "radius_m"), m["radius_m"], positive=True),
        drift_fraction=c.number(("merge", "drift_fraction"), m["drift_fraction"],
                                minimum=0.0, maximum=1.0),
        range_fraction=c.number(("merge", "range_fraction"), m["range_fraction"],
                                minimum=0.0, maximum=1.0),
        radius_max_m=c.number(("merge", "radius_max_m"), m["radius_max_m"], positive=True),
        signature_tolerance=c.integer(("merge", "signature_tolerance"),
                                      m["signature_tolerance"], minimum=0),
        same_place_m=c.number(("merge", "same_place_m"), m["same_place_m"], minimum=0.0),
    )
    tick = c.number(("draw", "tick_m"), d["tick_m"], positive=True)
    c.raise_if_any()
    if merge.radius_max_m < merge.radius_m:
        c.fail(("merge", "radius_max_m"), "must be at least merge.radius_m")
        c.raise_if_any()
    return GraphConfig(merge, tick)


# --------------------------------------------------------------------------------------------
# The graph


class JunctionGraph:
    """The maze as the robot has learnt it.

    Invariants:
        * every node has ``x``, ``y`` [m], ``kind`` (:class:`JunctionKind`), ``radius`` [m],
          ``visits`` and ``openings`` (``dict[Direction, OpeningRecord]``);
        * every edge ``(u, v, key)`` has ``length`` [m], ``traversals``, ``ends`` =
          ((u, u_dir), (v, v_dir)) with the port directions at each end (a self-loop has two
          different ports at one node), and ``blocked``;
        * an EXPLORED opening's ``edge`` names an edge whose end at that node has that port.

    Args:
        config: parameters; the packaged defaults when None.
    """

    def __init__(self, config: GraphConfig | None = None):
        self.config = config or load_graph_config()
        self.graph = nx.MultiGraph()
        self.start: str | None = None
        self._next_id = 0
        self._odometry_m = 0.0        # odometry path length seen so far
        self._fix_m = 0.0             # odometry path length at the last confident fix
        self._last_xy: tuple[float, float] | None = None

    # ---- queries ---------------------------------------------------------------------------

    def __contains__(self, node: str) -> bool:
        return node in self.graph

    def __len__(self) -> int:
        return self.graph.number_of_nodes()

    @property
    def nodes(self) -> list[str]:
        return list(self.graph.nodes)

    def position(self, node: str) -> tuple[float, float]:
        """(x, y) of a node in the map frame [m]."""
        d = self.graph.nodes[node]
        return d["x"], d["y"]

    def kind(self, node: str) -> JunctionKind:
        return self.graph.nodes[node]["kind"]

    def visits(self, node: str) -> int:
        """How often the robot arrived at (or started from) a node."""
        return self.graph.nodes[node]["visits"]

    def openings(self, node: str) -> dict[Direction, OpeningRecord]:
        """The node's openings by world direction (the live records; do not mutate)."""
        return self.graph.nodes[node]["openings"]

    def opening(self, node: str, direction: Direction) -> OpeningRecord | None:
        return self.openings(node).get(direction)

    def edge(self, key: EdgeKey) -> dict:
        """Attributes of one corridor."""
        u, v, k = key
        return self.graph.edges[u, v, k]

    def follow(self, node: str, direction: Direction) -> tuple[str, Direction] | None:
        """Where the known corridor leaving ``node`` by ``direction`` leads.

        Returns:
            (other node, port direction at the other node), or None when no corridor is known.
        """
        rec = self.opening(node, direction)
        if rec is None or rec.edge is None:
            return None
        return _other_end(self.edge(rec.edge)["ends"], node, direction)

    def passable(self, node: str, direction: Direction) -> bool:
        """The robot may leave ``node`` by ``direction`` along its known corridor: the opening is
        neither DEAD_END nor BLOCKED, the corridor is not blocked, nor is its far end."""
        rec = self.opening(node, direction)
        if rec is None or rec.edge is None or rec.state in CLOSED:
            return False
        data = self.edge(rec.edge)
        if data["blocked"]:
            return False
        # the far end may be a DEAD_END (pointless to go that way from there) but not BLOCKED
        other, port = _other_end(data["ends"], node, direction)
        orec = self.opening(other, port)
        return orec is None or orec.state is not OpeningState.BLOCKED

    def frontier(self, states: Iterable[OpeningState] = (OpeningState.UNEXPLORED,)
                 ) -> list[tuple[str, Direction]]:
        """All (node, direction) openings in the given states, in node order."""
        wanted = set(states)
        return [(n, d) for n in self.graph.nodes for d, r in self.openings(n).items()
                if r.state in wanted]

    # ---- building --------------------------------------------------------------------------

    def confident_fix(self, odometry_m: float | None = None) -> None:
        """Note that the robot's pose was just confirmed (e.g. by localisation): drift restarts.

        Args:
            odometry_m: the odometry path length now; the last one seen when None.
        """
        if odometry_m is not None:
            self._odometry_m = max(self._odometry_m, float(odometry_m))
        self._fix_m = self._odometry_m

    def observe(
        self,
        pose: Pose,
        junction: Junction,
        *,
        door_candidate: bool = False,
        back_open: bool = True,
        odometry_m: float | None = None,
    ) -> Observed:
        """Add an observed decision point, or merge it into the known node it matches.

        The node lies ``junction.distance_m`` ahead of the robot along its snapped heading h:
        ``p = (x, y) + d * u(h)``. Its signature is the set of world directions of the openings
        (``to_world(o, h)`` for each perceived opening, plus ``opposite(h)`` when
        ``back_open``: the corridor the robot is in). A door candidate adds the direction ahead
        as a DOOR opening, which the signature leaves out. With s the odometry distance since
        the more recent of the last confident fix and the node's last observation, the merge gate
        is (see ``junction_graph.yaml``)::

            r_obs   = r_0 + f_range * d          (the junction's place relative to the robot)
            r_drift = f_drift * s                (odometry drift between node and robot)
            gate    = min(r_max, sqrt(r_obs^2 + r_node^2 + r_drift^2))

        and the observation merges into the nearest node within its gate whose signature differs
        in at most ``signature_tolerance`` directions (fewest differences first); a node closer
        than ``same_place_m`` is the same place whatever the signatures say (perception may see a
        junction's openings differently from two spots; two decision points are never that close),
        and wins. A merge fuses
        positions by inverse-square radius weights, ``p = (p_n / r_n^2 + p_o / r_o^2) /
        (1 / r_n^2 + 1 / r_o^2)`` with ``r_n = sqrt(r_node^2 + r_drift^2)`` and ``r_o = r_obs``,
        sets the node radius to ``(r_n^-2 + r_o^-2)^-1/2`` (not below r_0), adds openings it had
        not seen (UNEXPLORED) and never forgets one.

        Args:
            pose: the robot's pose (x, y, a) in the map frame [m, m, rad].
            junction: perception's nearest decision point.
            door_candidate: the way ahead ends in a wall that may be a door.
            back_open: the way behind the robot is open (False only where it starts at a wall).
            odometry_m: the robot's odometry path length so far; when None it is accumulated
                from the straight distance between successive observed poses.

        Returns:
            Which node, whether it was created, and the gate used.
        """
        x, y, a = (float(v) for v in pose)
        self._advance(x, y, odometry_m)
        h = Direction.from_angle(a)
        d = max(0.0, float(junction.distance_m))
        ux, uy = h.unit
        px, py = x + d * ux, y + d * uy
        signature = {to_world(o, h) for o in junction.openings}
        if back_open:
            signature.add(h.opposite)
        door_dir = h if door_candidate and h not in signature else None

        mc = self.config.merge
        best: tuple[bool, int, float, str, float] | None = None
        nearest = (math.inf, self._obs_radius(d))  # (distance, gate) of the nearest node
        for n, nd in self.graph.nodes(data=True):
            gate = self._gate(d, nd)
            dist = math.hypot(px - nd["x"], py - nd["y"])
            nearest = min(nearest, (dist, gate))
            if dist > gate:
                continue
            mismatch = _mismatch(signature, nd["openings"], door_dir)
            same_place = dist <= mc.same_place_m  # two decision points cannot be this close
            if mismatch > mc.signature_tolerance and not same_place:
                continue
            score = (not same_place, mismatch, dist / gate, n, gate)
            if best is None or score[:3] < best[:3]:
                best = score

        if best is None:
            node = self._new_node(px, py, junction.kind, d)
            created, gate = True, nearest[1]
        else:
            node, created, gate = best[3], False, best[4]
            self._fuse(node, px, py, junction.kind, d)
        recs = self.openings(node)
        for direction in sorted(signature, key=lambda dd: dd.quarter):  # canonical order
            recs.setdefault(direction, OpeningRecord())
        if door_candidate:
            rec = recs.setdefault(h, OpeningRecord(OpeningState.DOOR))
            if rec.state is OpeningState.UNEXPLORED:
                rec.state = OpeningState.DOOR
        if junction.kind is JunctionKind.EXIT:
            self.graph.nodes[node]["kind"] = JunctionKind.EXIT
        if self.start is None:
            self.start = node
        return Observed(node, created, gate)

    def add_node(
        self,
        x: float,
        y: float,
        kind: JunctionKind = JunctionKind.JUNCTION,
        openings: dict[Direction, OpeningState] | Iterable[Direction] = (),
    ) -> str:
        """Add a node directly (no merging): for maps given in advance and hand-built tests.

        Args:
            x, y: position in the map frame [m].
            kind: what kind of place it is.
            openings: its openings, as directions (UNEXPLORED) or a direction -> state mapping.

        Returns:
            The new node's id.
        """
        node = self._new_node(float(x), float(y), kind, 0.0)
        items = openings.items() if isinstance(openings, dict) else (
            (d, OpeningState.UNEXPLORED) for d in openings)
        for d, state in items:
            self.openings(node)[Direction(d)] = OpeningRecord(OpeningState(state))
        if self.start is None:
            self.start = node
        return node

    def traverse(
        self,
        from_node: str,
        direction: Direction,
        to_node: str,
        length: float,
        arrival: Direction | None = None,
    ) -> Traversal:
        """Record that the robot drove from ``from_node`` out by ``direction`` to ``to_node``.

        Marks the opening left by and the opening arrived through (``opposite(arrival)``) as
        EXPLORED (EXIT, DEAD_END and BLOCKED openings keep their state), counts the passes, and
        adds the corridor or counts one more traversal of it. The corridor's length is the running
        mean of the drives. A port keeps the first corridor recorded through it unless that one is
        blocked. A departure through a BLOCKED opening, or through a dead-end node's DEAD_END end
        wall, is stale (nobody drives through a wall): only the arrival is counted, and the
        result's ``edge`` is None.

        Args:
            from_node: node left.
            direction: world direction it was left by.
            to_node: node arrived at.
            length: distance driven [m].
            arrival: heading when arriving (a bent corridor); ``direction`` when None.

        Returns:
            The corridor, whether it is new, and whether it closed a loop.

        Raises:
            KeyError: for an unknown node.
        """
        for n in (from_node, to_node):
            if n not in self.graph:
                raise KeyError(f"unknown node {n!r}")
        arrival = direction if arrival is None else arrival
        port = arrival.opposite
        nodes = self.graph.nodes
        if nodes[from_node]["visits"] == 0:
            nodes[from_node]["visits"] = 1  # the robot was there: it started from it
        out = self.openings(from_node).setdefault(direction, OpeningRecord())
        if out.state is OpeningState.BLOCKED or (
                out.state is OpeningState.DEAD_END
                and nodes[from_node]["kind"] is JunctionKind.DEAD_END):
            # nobody leaves through a wall (a blocked way, a dead end's end wall): a stale
            # departure (e.g. the robot turned back from a block and the caller still names the
            # way it set out by); count the arrival only
            nodes[to_node]["visits"] += 1
            return Traversal(None, False, False)
        inn = self.openings(to_node).setdefault(port, OpeningRecord())
        key: EdgeKey | None = None
        if out.edge is not None and _other_end(self.edge(out.edge)["ends"], from_node,
                                               direction) == (to_node, port):
            key = out.edge
        new_edge = key is None
        if new_edge:
            k = self.graph.add_edge(from_node, to_node, length=float(length), traversals=0,
                                    ends=((from_node, direction), (to_node, port)),
                                    blocked=False)
            key = (from_node, to_node, k)
        data = self.edge(key)
        data["traversals"] += 1
        data["length"] += (float(length) - data["length"]) / data["traversals"]
        loop = new_edge and nodes[to_node]["visits"] > 0
        nodes[to_node]["visits"] += 1
        for rec, attr in ((out, "departures"), (inn, "arrivals")):
            setattr(rec, attr, getattr(rec, attr) + 1)
            # a port leads into one corridor: the first one recorded stays unless it is blocked
            if rec.edge is None or self.edge(rec.edge)["blocked"]:
                rec.edge = key
            if rec.state not in CLOSED and rec.state is not OpeningState.EXIT:
                rec.state = OpeningState.EXPLORED
        return Traversal(key, new_edge, loop)

    def mark(self, node: str, direction: Direction, state: OpeningState) -> None:
        """Set an opening's state (creating the opening when unknown).

        BLOCKED also blocks the known corridor behind the opening and marks its far end BLOCKED,
        so no route uses it from either side.

        Args:
            node: the node.
            direction: the opening's world direction.
            state: its new state.
        """
        rec = self.openings(node).setdefault(direction, OpeningRecord())
        rec.state = state
        if state is OpeningState.BLOCKED and rec.edge is not None:
            data = self.edge(rec.edge)
            data["blocked"] = True
            other, port = _other_end(data["ends"], node, direction)
            orec = self.openings(other).setdefault(port, OpeningRecord())
            orec.state = OpeningState.BLOCKED

    def block(self, node: str, direction: Direction) -> None:
        """A new wall closes the opening (or its corridor): shorthand for marking it BLOCKED."""
        self.mark(node, direction, OpeningState.BLOCKED)

    # ---- planning --------------------------------------------------------------------------

    def route(
        self,
        node: str,
        heading: Direction | float | None,
        states: Iterable[OpeningState],
        turn_90_m: float = 0.0,
        turn_180_m: float = 0.0,
    ) -> Route | None:
        """The cheapest route to an opening in one of ``states`` (Dijkstra on robot states).

        The search runs over robot states (node, heading): at a node the robot turns to a port
        (cost 0 straight on, ``turn_90_m`` for a quarter turn, ``turn_180_m`` for turning round),
        then drives a passable corridor (cost = its length) and arrives heading
        ``opposite(far port)``. A target opening is reached once the robot has turned to it.
        Equal costs go to the state reached first, expanding a node's ports in the order right,
        front, left, back of the robot's heading there: the result does not depend on the order
        in which openings were recorded.

        Args:
            node: where the robot is.
            heading: its heading; None when any heading is free (no turn cost at the start).
            states: opening states that count as targets.
            turn_90_m, turn_180_m: turn costs as equivalent driving distance [m].

        Returns:
            The cheapest route, or None when no target is reachable.
        """
        found = self.route_first(node, heading, [states], turn_90_m, turn_180_m)
        return None if found is None else found[1]

    def route_first(
        self,
        node: str,
        heading: Direction | float | None,
        goals: Sequence[Iterable[OpeningState] | Mapping[OpeningState, float]],
        turn_90_m: float = 0.0,
        turn_180_m: float = 0.0,
        node_extra: Mapping[str, float] | None = None,
    ) -> tuple[int, Route] | None:
        """The cheapest route to the first goal that is reachable.

        A goal is a set of opening states, or a mapping from opening state to an extra cost [m]
        added when the route ends at an opening in that state (so a door candidate can compete
        with unexplored openings at a price). Goals are searched in order; each search stops at
        its cheapest target (route cost plus extra); the route's cost includes the extra.

        Args:
            node, heading, turn_90_m, turn_180_m: as for :meth:`route`.
            goals: goals, most wanted first.
            node_extra: a further extra cost (>= 0) [m] for a target at a given node.

        Returns:
            (index of the goal reached, route), or None when no goal is reachable.
        """
        goal_sets = [dict(g) if isinstance(g, Mapping) else dict.fromkeys(g, 0.0)
                     for g in goals]
        turn = {0: 0.0, 1: turn_90_m, -1: turn_90_m, 2: turn_180_m}
        present = {r.state for n in self.graph.nodes for r in self.openings(n).values()}
        for i, wanted in enumerate(goal_sets):
            if set(wanted) & present:
                found = self._search(node, heading, wanted, turn, node_extra or {})
                if found is not None:
                    return i, found
        return None

    def _search(self, node: str, heading: Direction | float | None,
                wanted: dict[OpeningState, float], turn: dict[int, float],
                node_extra: Mapping[str, float]) -> Route | None:
        """Dijkstra over robot states ("at", node, heading), ("out", node, port) and
        ("goal", node, port) (an out state in a wanted opening state plus its extra cost),
        stopping at the first goal popped (the cheapest; equal costs first-come, first-served)."""
        starts = list(Direction) if heading is None else [as_direction(heading)]
        heap: list = []
        best: dict = {}
        prev: dict = {}
        seq = 0
        for hd in starts:
            st = ("at", node, hd)
            best[st] = 0.0
            heap.append((0.0, seq, st))
            seq += 1
        done: set = set()
        while heap:
            cost, _, st = heapq.heappop(heap)
            if st in done:
                continue
            done.add(st)
            kind, n, dd = st
            if kind == "goal":
                return self._route_to(st, cost, prev, node)
            if kind == "out":
                state = self.openings(n)[dd].state
                nexts = [(("goal", n, dd), wanted[state] + node_extra.get(n, 0.0))] \
                    if state in wanted else []
                if self.passable(n, dd):
                    other, port = self.follow(n, dd)
                    nexts.append((("at", other, port.opposite),
                                  self.edge(self.openings(n)[dd].edge)["length"]))
            else:
                # right, front, left, back: the tie-break never depends on storage order
                recs = self.openings(n)
                nexts = [(("out", n, d), turn[quarter_turns(dd, d)])
                         for d in (dd.right, dd, dd.left, dd.opposite) if d in recs]
            for nst, w in nexts:
                c = cost + w
                if nst not in done and c < best.get(nst, math.inf):
                    best[nst], prev[nst] = c, st
                    heapq.heappush(heap, (c, seq, nst))
                    seq += 1
        return None

    @staticmethod
    def _route_to(target: tuple, cost: float, prev: dict, node: str) -> Route:
        chain = [target]
        while chain[-1] in prev:
            chain.append(prev[chain[-1]])
        chain.reverse()
        outs = [st for st in chain if st[0] == "out"]
        names = [st[1] for st in chain]
        nodes = tuple(n for i, n in enumerate(names) if i == 0 or names[i - 1] != n)
        return Route(cost, nodes, (target[1], target[2]), outs[0][2])

    # ---- persistence -----------------------------------------------------------------------

    def to_json(self) -> dict:
        """The graph as node-link data (JSON-ready; the layout of networkx's node-link format)."""
        nodes = []
        for n, d in self.graph.nodes(data=True):
            nodes.append({
                "id": n, "x": d["x"], "y": d["y"], "kind": d["kind"].value,
                "radius": d["radius"], "visits": d["visits"], "seen_m": d["seen_m"],
                "seen_fix_m": d["seen_fix_m"], "kind_distance": d["kind_distance"],
                "openings": {
                    k.value: {"state": r.state.value, "departures": r.departures,
                              "arrivals": r.arrivals,
                              "edge": list(r.edge) if r.edge is not None else None}
                    for k, r in d["openings"].items()
                },
            })
        edges = []
        for u, v, k, d in self.graph.edges(keys=True, data=True):
            (a, ad), (b, bd) = d["ends"]
            edges.append({"source": u, "target": v, "key": k, "length": d["length"],
                          "traversals": d["traversals"], "blocked": d["blocked"],
                          "ends": [[a, ad.value], [b, bd.value]]})
        return {
            "directed": False, "multigraph": True,
            "graph": {"format": "mazebt.junction_graph", "version": 1, "start": self.start,
                      "next_id": self._next_id, "odometry_m": self._odometry_m,
                      "fix_m": self._fix_m},
            "nodes": nodes, "edges": edges,
        }

    @classmethod
    def from_json(cls, data: dict, config: GraphConfig | None = None,
                  name: str = "<json>") -> "JunctionGraph":
        """Rebuild a graph saved by :meth:`to_json`.

        Raises:
            UserError: when the data is not a saved junction graph.
        """
        g = cls(config)
        try:
            meta = data["graph"]
            if meta.get("format") != "mazebt.junction_graph":
                raise ValueError("not a mazebt junction graph (graph.format)")
            for nd in data["nodes"]:
                recs = {Direction(k): OpeningRecord(
                    OpeningState(r["state"]), int(r["departures"]), int(r["arrivals"]),
                    tuple(r["edge"]) if r["edge"] is not None else None)
                    for k, r in nd["openings"].items()}
                g.graph.add_node(nd["id"], x=float(nd["x"]), y=float(nd["y"]),
                                 kind=JunctionKind(nd["kind"]), radius=float(nd["radius"]),
                                 visits=int(nd["visits"]), seen_m=float(nd["seen_m"]),
                                 seen_fix_m=float(nd["seen_fix_m"]),
                                 kind_distance=float(nd["kind_distance"]), openings=recs)
            for e in data["edges"]:
                (a, ad), (b, bd) = e["ends"]
                g.graph.add_edge(e["source"], e["target"], key=int(e["key"]),
                                 length=float(e["length"]), traversals=int(e["traversals"]),
                                 blocked=bool(e["blocked"]),
                                 ends=((a, Direction(ad)), (b, Direction(bd))))
            g.start = meta.get("start")
            g._next_id = int(meta["next_id"])
            g._odometry_m = float(meta["odometry_m"])
            g._fix_m = float(meta["fix_m"])
        except (KeyError, TypeError, ValueError) as exc:
            raise UserError(Problem(name, "", f"not a saved junction graph: {exc}")) from None
        return g

    def save(self, path: str | Path) -> None:
        """Write node-link JSON."""
        Path(path).write_text(json.dumps(self.to_json(), indent=1), encoding="utf-8")

    @classmethod
    def load(cls, path: str | Path, config: GraphConfig | None = None) -> "JunctionGraph":
        """Read node-link JSON written by :meth:`save`.

        Raises:
            UserError: for a missing, unreadable or malformed file.
        """
        path = Path(path)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise UserError(Problem(str(path), "", "no such file")) from None
        except (OSError, UnicodeDecodeError) as exc:
            raise UserError(Problem(str(path), "", f"cannot read: {exc}")) from None
        except json.JSONDecodeError as exc:
            raise UserError(Problem(str(path), "", f"malformed JSON: {exc.msg}",
                                    exc.lineno)) from None
        return cls.from_json(data, config, str(path))

    def to_graphml_graph(self) -> nx.MultiGraph:
        """A copy with GraphML-friendly scalar attributes (opening states as ``open_N`` etc.)."""
        out = nx.MultiGraph(start=self.start or "")
        for n, d in self.graph.nodes(data=True):
            attrs: dict[str, Any] = {"x": d["x"], "y": d["y"], "kind": d["kind"].value,
                                     "radius": d["radius"], "visits": d["visits"]}
            for direction in Direction:
                rec = d["openings"].get(direction)
                attrs[f"open_{direction.value}"] = rec.state.value if rec else ""
                attrs[f"marks_{direction.value}"] = rec.marks if rec else 0
            out.add_node(n, **attrs)
        for u, v, k, d in self.graph.edges(keys=True, data=True):
            (a, ad), (b, bd) = d["ends"]
            out.add_edge(u, v, key=k, length=d["length"], traversals=d["traversals"],
                         blocked=d["blocked"], end_a=f"{a}:{ad.value}", end_b=f"{b}:{bd.value}")
        return out

    def write_graphml(self, path: str | Path) -> None:
        """Export GraphML (for yEd, Gephi and friends)."""
        nx.write_graphml(self.to_graphml_graph(), str(path))

    # ---- picture ---------------------------------------------------------------------------

    def draw(self, ax, *, labels: bool = True) -> None:
        """Draw the graph over whatever is on ``ax`` (e.g. the trajectory picture).

        Nodes are coloured by kind (a node with a door opening gets an orange rim, the start a
        star), openings are short ticks coloured by state, corridors run out of their ports and
        carry their traversal counts (blocked ones dashed).

        Args:
            ax: a matplotlib Axes.
            labels: write node ids and traversal counts.
        """
        tick = self.config.tick_m
        for _, _, d in self.graph.edges(data=True):
            (a, ad), (b, bd) = d["ends"]
            (ax0, ay0), (bx0, by0) = self.position(a), self.position(b)
            xs = [ax0, ax0 + tick * ad.unit[0], bx0 + tick * bd.unit[0], bx0]
            ys = [ay0, ay0 + tick * ad.unit[1], by0 + tick * bd.unit[1], by0]
            style = dict(color="tab:red", ls="--") if d["blocked"] else dict(color="0.35")
            ax.plot(xs, ys, lw=1.2, zorder=2, **style)
            if labels:
                ax.text((xs[1] + xs[2]) / 2, (ys[1] + ys[2]) / 2, str(d["traversals"]),
                        fontsize=7, color="0.2", ha="center", va="center", zorder=5,
                        bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.7))
        for n, d in self.graph.nodes(data=True):
            for direction, rec in d["openings"].items():
                ux, uy = direction.unit
                ax.plot([d["x"], d["x"] + 0.8 * tick * ux], [d["y"], d["y"] + 0.8 * tick * uy],
                        color=STATE_COLOURS[rec.state], lw=3, solid_capstyle="butt", zorder=3)
            door = any(r.state is OpeningState.DOOR for r in d["openings"].values())
            ax.scatter([d["x"]], [d["y"]], s=110 if n == self.start else 45,
                       marker="*" if n == self.start else "o", c=KIND_COLOURS[d["kind"]],
                       edgecolors="tab:orange" if door else "black",
                       linewidths=2.0 if door else 0.6, zorder=4)
            if labels:
                ax.annotate(n, (d["x"], d["y"]), xytext=(4, 4), textcoords="offset points",
                            fontsize=7, zorder=6)

    # ---- internals -------------------------------------------------------------------------

    def _advance(self, x: float, y: float, odometry_m: float | None) -> None:
        if odometry_m is not None:
            self._odometry_m = max(self._odometry_m, float(odometry_m))
        elif self._last_xy is not None:
            self._odometry_m += math.hypot(x - self._last_xy[0], y - self._last_xy[1])
        self._last_xy = (x, y)

    def _obs_radius(self, d: float) -> float:
        """r_obs = r_0 + f_range * d: where a junction seen d metres ahead lies from the robot."""
        mc = self.config.merge
        return mc.radius_m + mc.range_fraction * d

    def _drift(self, nd: dict | None) -> float:
        """r_drift = f_drift * s, with s the odometry distance over which the robot's pose and a
        node's position can have drifted apart: since the node was last seen when no confident fix
        came in between; otherwise the node's own drift then plus the drift since the fix. For a
        new node (None), the drift since the last fix."""
        if nd is None:
            s = self._odometry_m - self._fix_m
        elif nd["seen_fix_m"] == self._fix_m:
            s = self._odometry_m - nd["seen_m"]
        else:
            s = (nd["seen_m"] - nd["seen_fix_m"]) + (self._odometry_m - self._fix_m)
        return self.config.merge.drift_fraction * max(0.0, s)

    def _gate(self, d: float, nd: dict) -> float:
        """gate = min(r_max, sqrt(r_obs^2 + r_node^2 + r_drift^2))."""
        return min(self.config.merge.radius_max_m,
                   math.sqrt(self._obs_radius(d) ** 2 + nd["radius"] ** 2
                             + self._drift(nd) ** 2))

    def _new_node(self, x: float, y: float, kind: JunctionKind, d: float) -> str:
        node = f"n{self._next_id}"
        self._next_id += 1
        self.graph.add_node(node, x=x, y=y, kind=kind, radius=self._obs_radius(d),
                            visits=0, openings={}, seen_m=self._odometry_m,
                            seen_fix_m=self._fix_m, kind_distance=d)
        return node

    def _fuse(self, node: str, x: float, y: float, kind: JunctionKind, d: float) -> None:
        """Inverse-variance fusion of the node (r_n = sqrt(r_node^2 + r_drift^2)) and the
        observation (r_o = r_obs)."""
        nd = self.graph.nodes[node]
        r_n = math.hypot(nd["radius"], self._drift(nd))
        r_o = self._obs_radius(d)
        w_n, w_o = r_n ** -2, r_o ** -2
        nd["x"] = (nd["x"] * w_n + x * w_o) / (w_n + w_o)
        nd["y"] = (nd["y"] * w_n + y * w_o) / (w_n + w_o)
        nd["radius"] = max(self.config.merge.radius_m, (w_n + w_o) ** -0.5)
        nd["seen_m"], nd["seen_fix_m"] = self._odometry_m, self._fix_m
        if d <= nd["kind_distance"] and nd["kind"] is not JunctionKind.EXIT:
            nd["kind"], nd["kind_distance"] = kind, d


def _other_end(ends: tuple, node: str, direction: Direction) -> tuple[str, Direction]:
    """The end of a corridor opposite to (node, direction); works for self-loops."""
    (a, ad), (b, bd) = ends
    if (a, ad) == (node, direction):
        return b, bd
    if (b, bd) == (node, direction):
        return a, ad
    raise KeyError(f"corridor {ends} does not leave {node} by {direction.value}")


def _mismatch(signature: set[Direction], recs: dict[Direction, OpeningRecord],
              door_dir: Direction | None) -> int:
    """Directions where an observation and a node disagree; door and blocked openings don't
    count (a door may look like a wall, a blocked mouth is closed now)."""
    ignore = {d for d, r in recs.items() if r.state in (OpeningState.DOOR, OpeningState.BLOCKED)}
    if door_dir is not None:
        ignore.add(door_dir)
    known = set(recs) - ignore
    return len((signature - ignore) ^ known)


KIND_COLOURS = {
    JunctionKind.JUNCTION: "tab:blue", JunctionKind.DEAD_END: "tab:red",
    JunctionKind.EXIT: "tab:green", JunctionKind.OPEN_SPACE: "tab:purple",
    JunctionKind.CORRIDOR: "0.6",
}
STATE_COLOURS = {
    OpeningState.UNEXPLORED: "gold", OpeningState.EXPLORED: "0.25",
    OpeningState.DEAD_END: "tab:red", OpeningState.DOOR: "tab:orange",
    OpeningState.BLOCKED: "magenta", OpeningState.EXIT: "tab:green",
}
