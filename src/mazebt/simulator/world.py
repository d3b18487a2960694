"""World files: walls, doors, exit and dynamic events of a maze (``sim/worlds/*.yaml``).

The schema is a public contract (other tools write these files)::

    name: maze_2015
    robot: {start: [x, y, theta]}            # metres, radians
    walls:                                    # each a segment, or {id: w7, segment: ...}
      - [[x1, y1], [x2, y2]]
    doors:                                    # optional
      - {id: door1, segment: [[x1, y1], [x2, y2]]}
    exit: [[x, y], [x, y], [x, y], [x, y]]    # polygon; success when the whole footprint is inside,
                                              # or wholly across its edge on the walls' outline
    events:                                   # optional dynamic changes
      - {at: 40.0, add_walls: [...], remove_walls: [w7], close_doors: [door1], open_doors: []}
      - {when_robot_in: [[x, y], ...], add_walls: [...]}

Extra keys are allowed everywhere and ignored. :func:`load_world` validates everything and raises
one :class:`~mazebt.errors.UserError` listing every problem with its key path and line.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import shapely
from shapely.geometry import LineString, Polygon

from mazebt import yamlsource
from mazebt.robot.config import Footprint, load_robot_config
from mazebt.errors import closest
from mazebt.validate import Checker

Point = tuple[float, float]
Segment = tuple[Point, Point]


@dataclass(frozen=True)
class Wall:
    id: str | None
    segment: Segment


@dataclass(frozen=True)
class Door:
    id: str
    segment: Segment


@dataclass(frozen=True)
class Event:
    """A change to the world, fired once: at a time, or when the robot first enters a region."""

    at: float | None = None
    when_robot_in: tuple[Point, ...] | None = None
    add_walls: tuple[Wall, ...] = ()
    remove_walls: tuple[str, ...] = ()
    close_doors: tuple[str, ...] = ()
    open_doors: tuple[str, ...] = ()


@dataclass(frozen=True)
class World:
    name: str
    start: tuple[float, float, float]
    walls: tuple[Wall, ...]
    exit: tuple[Point, ...]
    doors: tuple[Door, ...] = ()
    events: tuple[Event, ...] = ()
    extra: dict = field(default_factory=dict, compare=False)

    @property
    def exit_polygon(self) -> Polygon:
        return Polygon(self.exit)

    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) over walls, doors, exit and start."""
        xs = [self.start[0]] + [p[0] for p in self.exit]
        ys = [self.start[1]] + [p[1] for p in self.exit]
        for seg in [w.segment for w in self.walls] + [d.segment for d in self.doors]:
            xs += [seg[0][0], seg[1][0]]
            ys += [seg[0][1], seg[1][1]]
        return min(xs), min(ys), max(xs), max(ys)

    def to_dict(self) -> dict:
        """The world as plain data in the file schema (round-trips through :func:`parse_world`)."""

        def seg(s: Segment) -> list:
            return [[float(s[0][0]), float(s[0][1])], [float(s[1][0]), float(s[1][1])]]

        def wall(w: Wall) -> Any:
            return {"id": w.id, "segment": seg(w.segment)} if w.id else seg(w.segment)

        out: dict[str, Any] = dict(self.extra)
        out.update(
            name=self.name,
            robot={"start": [float(v) for v in self.start]},
            walls=[wall(w) for w in self.walls],
        )
        if self.doors:
            out["doors"] = [{"id": d.id, "segment": seg(d.segment)} for d in self.doors]
        out["exit"] = [[float(x), float(y)] for x, y in self.exit]
        if self.events:
            evs = []
            for e in self.events:
                d: dict[str, Any] = {}
                if e.at is not None:
                    d["at"] = e.at
                if e.when_robot_in is not None:
                    d["when_robot_in"] = [list(p) for p in e.when_robot_in]
                for key in ("add_walls", "remove_walls", "close_doors", "open_doors"):
                    val = getattr(e, key)
                    if val:
                        d[key] = [wall(w) for w in val] if key == "add_walls" else list(val)
                evs.append(d)
            out["events"] = evs
        return out


def load_world(path: str | Path, footprint: Footprint | None = None) -> World:
    """Read and validate a world file.

    Args:
        path: the YAML file.
        footprint: used to check that the start pose is clear of walls (default footprint if None).

    Raises:
        UserError: every problem found, each with file, key path and line.
    """
    data, source = yamlsource.load(path)
    return parse_world(data, source, footprint, default_name=Path(path).stem)


def parse_world(
    data: Any,
    source: yamlsource.Source | None = None,
    footprint: Footprint | None = None,
    default_name: str = "world",
) -> World:
    """Validate already-parsed world data (see :func:`load_world`)."""
    source = source or yamlsource.Source("<world>")
    c = Checker(source)
    top = c.mapping((), data, ["robot", "walls", "exit"], allow_extra=True)
    c.raise_if_any()

    name = top.get("name", default_name)
    if not isinstance(name, str) or not name:
        c.fail(("name",), f"expected a non-empty string, got {name!r}")
        name = default_name

    start = (0.0, 0.0, 0.0)
    robot = c.mapping(("robot",), top["robot"], ["start"], allow_extra=True)
    if robot is not None and "start" in robot:
        seq = c.sequence(("robot", "start"), robot["start"], 3)
        if seq is not None:
            vals = [c.number(("robot", "start", i), v) for i, v in enumerate(seq)]
            if None not in vals:
                start = tuple(vals)  # type: ignore[assignment]

    ids: dict[str, str] = {}  # id -> "wall"/"door"

    def segment(path, value) -> Segment | None:
        seq = c.sequence(path, value, 2)
        if seq is None:
            return None
        a, b = c.point(path + (0,), seq[0]), c.point(path + (1,), seq[1])
        if a is None or b is None:
            return None
        if (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 < 1e-12:
            c.fail(path, "zero-length segment: its two end points are the same")
            return None
        return (a, b)

    def walls_list(path, value) -> list[Wall]:
        out: list[Wall] = []
        seq = c.sequence(path, value)
        for i, item in enumerate(seq or []):
            p = path + (i,)
            if isinstance(item, dict):
                m = c.mapping(p, item, ["segment"], ["id"], allow_extra=True)
                if m is None or "segment" not in m:
                    continue
                wid = None
                if "id" in m:
                    wid = c.string(p + ("id",), m["id"])
                    if wid is not None:
                        if wid in ids:
                            c.fail(p + ("id",), f"duplicate id '{wid}'; ids must be unique")
                        ids[wid] = "wall"
                s = segment(p + ("segment",), m["segment"])
                if s is not None:
                    out.append(Wall(wid, s))
            else:
                s = segment(p, item)
                if s is not None:
                    out.append(Wall(None, s))
        return out

    walls = walls_list(("walls",), top["walls"])

    doors: list[Door] = []
    # An optional list key left empty (``doors:``) reads as null: treat it as an empty list.
    for i, item in enumerate(c.sequence(("doors",), _list_or_empty(top, "doors")) or []):
        p = ("doors", i)
        m = c.mapping(p, item, ["id", "segment"], allow_extra=True)
        if m is None or "id" not in m or "segment" not in m:
            continue
        did = c.string(p + ("id",), m["id"])
        s = segment(p + ("segment",), m["segment"])
        if did is not None and did in ids:
            c.fail(p + ("id",), f"duplicate id '{did}'; ids must be unique")
        if did is not None and s is not None:
            ids[did] = "door"
            doors.append(Door(did, s))

    def polygon(path, value) -> tuple[Point, ...] | None:
        seq = c.sequence(path, value)
        if seq is None:
            return None
        pts = [c.point(path + (i,), v) for i, v in enumerate(seq)]
        if None in pts:
            return None
        if len(pts) < 3:
            c.fail(path, f"a polygon needs at least 3 points, got {len(pts)}")
            return None
        poly = Polygon(pts)
        if not poly.is_valid or poly.area <= 1e-9:
            reason = shapely.is_valid_reason(poly) if not poly.is_valid else "zero area"
            c.fail(path, f"not a valid polygon ({reason}); list its corners in order")
            return None
        return tuple(pts)  # type: ignore[arg-type]

    exit_poly = polygon(("exit",), top["exit"])

    events: list[Event] = []
    for i, item in enumerate(c.sequence(("events",), _list_or_empty(top, "events")) or []):
        p = ("events", i)
        keys = ["at", "when_robot_in", "add_walls", "remove_walls", "close_doors", "open_doors"]
        m = c.mapping(p, item, optional=keys, allow_extra=True)
        if m is None:
            continue
        if ("at" in m) == ("when_robot_in" in m):
            c.fail(p, "an event needs exactly one trigger: 'at' (seconds) or 'when_robot_in' (polygon)")
        at = c.number(p + ("at",), m["at"], minimum=0.0) if "at" in m else None
        region = polygon(p + ("when_robot_in",), m["when_robot_in"]) if "when_robot_in" in m else None
        added = walls_list(p + ("add_walls",), m.get("add_walls", []))
        refs = {}
        for key, kind in (("remove_walls", "wall"), ("close_doors", "door"), ("open_doors", "door")):
            names = []
            for j, ref in enumerate(c.sequence(p + (key,), m.get(key, [])) or []):
                r = c.string(p + (key, j), ref)
                if r is None:
                    continue
                if ids.get(r) != kind:
                    known = [k for k, v in ids.items() if v == kind]
                    c.fail(p + (key, j), f"unknown {kind} id '{r}'{closest(r, known)}"
                           + ("" if known else f" (no {kind} has an id)"))
                names.append(r)
            refs[key] = tuple(names)
        events.append(Event(at, region, tuple(added), refs["remove_walls"],
                            refs["close_doors"], refs["open_doors"]))

    c.raise_if_any()
    world = World(str(name), start, tuple(walls), exit_poly or (), tuple(doors), tuple(events),
                  {k: v for k, v in top.items()
                   if k not in ("name", "robot", "walls", "doors", "exit", "events")})

    # The start pose must leave the footprint clear of every wall and door.
    from mazebt.simulator.geometry import footprint_polygon

    body = footprint_polygon(footprint or load_robot_config().footprint, start)
    for i, w in enumerate(world.walls):
        if body.intersects(LineString(w.segment)):
            name = f"'{w.id}'" if w.id else f"walls[{i}]"
            c.fail(("robot", "start"), f"the robot's footprint at the start pose {list(start)} "
                   f"touches wall {name} {_fmt_seg(w.segment)}; move the start or the wall")
            break
    for d in world.doors:
        if body.intersects(LineString(d.segment)):
            c.fail(("robot", "start"), f"the robot's footprint at the start pose {list(start)} "
                   f"touches door '{d.id}' {_fmt_seg(d.segment)}; move the start or the door")
    c.raise_if_any()
    return world


def _list_or_empty(top: dict, key: str) -> Any:
    value = top.get(key)
    return [] if value is None else value


def _fmt_seg(seg: Segment) -> str:
    (x1, y1), (x2, y2) = seg
    return f"[[{x1:g}, {y1:g}], [{x2:g}, {y2:g}]]"
