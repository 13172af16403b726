"""The planner's view of a home: rooms, furniture, objects, people and walls as frozen data.

``skills`` must not import ``world2d`` (DESIGN.md layering), so :meth:`Scene.from_layout` reads a
decoded map duck-typed, by attribute access only. Walls are the room-polygon edges minus the door
openings (DESIGN.md map format: "openings in the walls that rooms imply").
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np

from skills.geometry import inside_polygon, polygon_centroid

Kind = Literal["room", "static", "mobile", "person"]
KINDS: tuple[str, ...] = ("room", "static", "mobile", "person")
WALL_ID = "wall"  # pseudo-reference for "the wall" (every wall segment)
DOOR_TYPE = "door"  # doorways are static references ("go through the doorway"), never obstacles
DOOR_DEPTH_M = 0.5  # a doorway's region reaches this far across its wall line

DEFAULT_ROBOT_RADIUS_M = 0.20  # half the 0.40 m-wide Pioneer footprint (world2d.robot)
PERSON_RADIUS_M = 0.22  # body footprint used as an obstacle
OBJECT_RADIUS_M = 0.04  # footprint of a small mobile object


class SceneError(ValueError):
    """A scene is malformed or an id is unknown; the message names the entry."""


@dataclass(frozen=True)
class Entity:
    """One groundable thing: a room, a static object (furniture), a mobile object or a person."""

    id: str
    names: tuple[str, ...]
    kind: Kind
    polygon: tuple[tuple[float, float], ...] | None = None  # m, world frame (rooms, furniture)
    position: tuple[float, float] | None = None  # m, world frame (objects, people)
    room: str | None = None  # id of the room it is in
    type: str = ""
    gender: str | None = None  # people: "male" | "female"
    surface: bool = False  # objects can be placed on it
    receptacle: bool = False  # objects can be placed in it
    parent: str | None = None  # furniture inside other furniture (a sink in a counter run)
    on: str | None = None  # mobile objects: what they rest on
    in_: str | None = None  # mobile objects: what they are in
    color: str | None = None
    heading: float | None = None  # rad, intrinsic front direction when known
    handle: float | None = None  # rad, direction of a handle (orientation-based grasp, Fig. 7.11b)
    segments: tuple[tuple[tuple[float, float], tuple[float, float]], ...] = ()  # walls only
    seated_on: str | None = None  # people: the seat furniture they sit or lie on

    @property
    def poly(self) -> np.ndarray | None:
        return None if self.polygon is None else np.asarray(self.polygon, dtype=float)

    @property
    def centroid(self) -> np.ndarray:
        """A representative point: the polygon centroid, else the position."""
        if self.polygon is not None:
            return polygon_centroid(np.asarray(self.polygon, dtype=float))
        if self.position is not None:
            return np.asarray(self.position, dtype=float)
        if self.segments:
            return np.asarray(self.segments, dtype=float).reshape(-1, 2).mean(axis=0)
        raise SceneError(f"entity {self.id!r} has no geometry")

    @property
    def name(self) -> str:
        return self.names[0] if self.names else self.id


@dataclass(frozen=True)
class Door:
    id: str
    rooms: tuple[str, ...]
    segment: tuple[tuple[float, float], tuple[float, float]]  # m, world frame
    closed: bool = False


@dataclass(frozen=True)
class Scene:
    """A home as plain data; look entities up with :meth:`get`."""

    name: str
    size: tuple[float, float]  # m (width x, height y)
    resolution: float  # m per planning cell
    entities: tuple[Entity, ...]
    doors: tuple[Door, ...] = ()
    walls: tuple[tuple[tuple[float, float], tuple[float, float]], ...] = ()  # wall segments, m
    robot_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y (m), heading (rad)
    robot_radius: float = DEFAULT_ROBOT_RADIUS_M
    _index: dict = field(default_factory=dict, compare=False, repr=False, hash=False)

    def __post_init__(self) -> None:
        index: dict[str, Entity] = {}
        for e in self.entities:
            if e.id in index:
                raise SceneError(f"duplicate entity id {e.id!r}")
            if e.kind not in KINDS:
                raise SceneError(f"entity {e.id!r} has unknown kind {e.kind!r}")
            index[e.id] = e
        if self.walls and WALL_ID not in index:
            index[WALL_ID] = Entity(WALL_ID, ("wall", "walls"), "static", type="wall", segments=self.walls)
        object.__setattr__(self, "_index", index)

    def static_key(self) -> tuple:
        """What a planning grid depends on: extent, rooms, furniture, doors, walls (not objects/people)."""
        fixed = tuple(e for e in self.entities if e.kind in ("room", "static"))
        return (self.size, self.resolution, self.robot_radius, fixed, self.doors, self.walls)

    @property
    def robot_width(self) -> float:
        return 2.0 * self.robot_radius

    def get(self, entity_id: str) -> Entity:
        try:
            return self._index[entity_id]
        except KeyError:
            raise SceneError(f"unknown id {entity_id!r} in scene {self.name!r}") from None

    def has(self, entity_id: str) -> bool:
        return entity_id in self._index

    def of_kind(self, kind: str) -> tuple[Entity, ...]:
        return tuple(e for e in self.entities if e.kind == kind)

    @property
    def rooms(self) -> tuple[Entity, ...]:
        return self.of_kind("room")

    @property
    def people(self) -> tuple[Entity, ...]:
        return self.of_kind("person")

    def speaker(self) -> Entity | None:
        """The user who gives instructions: the person called "me", else id "user", else the first."""
        people = self.people
        for p in people:
            if "me" in p.names:
                return p
        for p in people:
            if p.id == "user":
                return p
        return people[0] if people else None

    def room_at(self, point) -> str | None:
        """Id of the room containing a point, or None."""
        pt = np.asarray(point, dtype=float).reshape(1, 2)
        for r in self.rooms:
            if inside_polygon(pt, r.poly)[0]:
                return r.id
        return None

    def with_positions(self, moves: dict[str, tuple[float, float]]) -> "Scene":
        """A copy with some objects/people moved (re-deriving their room)."""
        ents = []
        for e in self.entities:
            if e.id in moves:
                pos = (float(moves[e.id][0]), float(moves[e.id][1]))
                e = replace(e, position=pos, room=self.room_at(pos))
            ents.append(e)
        return replace(self, entities=tuple(ents), _index={})

    @classmethod
    def from_layout(cls, layout: Any, *, robot_radius: float | None = None) -> "Scene":
        """Build a scene from a decoded map (``world2d.layout.HomeLayout``), duck-typed."""
        return _from_layout(cls, layout, robot_radius)


def _pts(value) -> tuple[tuple[float, float], ...]:
    return tuple((float(p[0]), float(p[1])) for p in value)


def _polygon_of(item) -> tuple[tuple[float, float], ...] | None:
    poly = getattr(item, "polygon", None)
    if poly:
        return _pts(poly)
    box = getattr(item, "box", None)
    if box:
        x0, y0, x1, y1 = (float(v) for v in box)
        return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))
    return None


def _from_layout(cls, layout, robot_radius):
    m = getattr(layout, "map", None)
    name = str(getattr(m, "name", "map")) if m is not None else "map"
    size = tuple(float(v) for v in getattr(m, "size", (10.0, 10.0)))
    res = float(getattr(m, "resolution", 0.05))
    rooms = [Entity(str(r.id), tuple(r.names), "room", polygon=_pts(r.polygon), type="room")
             for r in getattr(layout, "rooms", ())]
    tmp = cls(name, size, res, tuple(rooms))
    ents: list[Entity] = list(rooms)
    for f in getattr(layout, "furniture", ()):
        poly = _polygon_of(f)
        if poly is None:
            raise SceneError(f"furniture {f.id!r} has no polygon or box")
        ents.append(Entity(str(f.id), tuple(f.names), "static", polygon=poly,
                           room=tmp.room_at(polygon_centroid(np.asarray(poly))),
                           type=str(getattr(f, "type", "") or ""),
                           surface=bool(getattr(f, "surface", False)),
                           receptacle=bool(getattr(f, "receptacle", False)),
                           parent=getattr(f, "parent", None),
                           heading=_opt_float(getattr(f, "heading", None))))
    for o in getattr(layout, "objects", ()):
        pos = (float(o.position[0]), float(o.position[1]))
        ents.append(Entity(str(o.id), tuple(o.names), "mobile", position=pos, room=tmp.room_at(pos),
                           type=str(getattr(o, "type", "") or ""), color=getattr(o, "color", None),
                           on=getattr(o, "on", None), in_=getattr(o, "in_", None),
                           handle=_opt_float(getattr(o, "handle", None))))
    for p in getattr(layout, "people", ()):
        pos = (float(p.position[0]), float(p.position[1]))
        ents.append(Entity(str(p.id), tuple(p.names), "person", position=pos, room=tmp.room_at(pos),
                           type="person", gender=getattr(p, "gender", None),
                           heading=_opt_float(getattr(p, "heading", None)),
                           seated_on=getattr(p, "seated_on", None)))
    doors = tuple(Door(str(d.id), tuple(d.rooms), tuple(_pts(d.segment)), bool(getattr(d, "closed", False)))
                  for d in getattr(layout, "doors", ()))
    names = {r.id: r.name for r in rooms}
    ents += [door_entity(d, names) for d in doors if not d.closed]
    walls = _walls_from_rooms(rooms, doors, getattr(layout, "walls", None))
    robot = getattr(layout, "robot", None)
    pose = tuple(float(v) for v in getattr(robot, "pose", (0.0, 0.0, 0.0))) if robot is not None else (0.0, 0.0, 0.0)
    radius = robot_radius or float(getattr(robot, "radius", 0.0) or 0.0) or DEFAULT_ROBOT_RADIUS_M
    return cls(name, size, res, tuple(ents), doors, walls, pose, radius)


def _opt_float(v):
    return None if v is None else float(v)


def door_entity(door: Door, room_names: dict[str, str] | None = None) -> Entity:
    """A doorway as a groundable region: the opening, ``DOOR_DEPTH_M`` deep across the wall."""
    (ax, ay), (bx, by) = door.segment
    length = float(np.hypot(bx - ax, by - ay)) or 1.0
    nx, ny = -(by - ay) / length * DOOR_DEPTH_M / 2, (bx - ax) / length * DOOR_DEPTH_M / 2
    poly = ((ax - nx, ay - ny), (bx - nx, by - ny), (bx + nx, by + ny), (ax + nx, ay + ny))
    room_names = room_names or {}
    names = ("door", "doorway", "door way") + tuple(f"{room_names.get(r, r)} door" for r in door.rooms)
    return Entity(door.id, names, "static", polygon=poly, type=DOOR_TYPE)


def walls_from_rooms(rooms, doors) -> tuple:
    """Wall segments implied by room polygons, with the (open) door openings cut out."""
    return _walls_from_rooms(rooms, doors, None)


def _walls_from_rooms(rooms, doors, explicit):
    if explicit:
        return tuple(tuple(_pts(w)) for w in explicit)
    segs: list[tuple[np.ndarray, np.ndarray]] = []
    for r in rooms:
        poly = np.asarray(r.polygon, dtype=float)
        for a, b in zip(poly, np.roll(poly, -1, axis=0)):
            segs.append((a, b))
    openings = [np.asarray(d.segment, dtype=float) for d in doors if not d.closed]
    out: list[tuple[tuple[float, float], tuple[float, float]]] = []
    seen: set = set()
    for a, b in segs:
        for piece in _cut(a, b, openings):
            key = tuple(sorted((tuple(np.round(piece[0], 4)), tuple(np.round(piece[1], 4)))))
            if key in seen or np.hypot(*(piece[1] - piece[0])) < 1e-6:
                continue
            seen.add(key)
            out.append(((float(piece[0][0]), float(piece[0][1])), (float(piece[1][0]), float(piece[1][1]))))
    return tuple(out)


def _cut(a: np.ndarray, b: np.ndarray, openings: list[np.ndarray], tol: float = 0.03):
    """Split segment ab by removing the parts covered by collinear door openings."""
    ab = b - a
    length = float(np.hypot(*ab))
    if length < 1e-9:
        return []
    u = ab / length
    nrm = np.array([-u[1], u[0]])
    removed: list[tuple[float, float]] = []
    for o in openings:
        if abs(np.dot(o[0] - a, nrm)) > tol or abs(np.dot(o[1] - a, nrm)) > tol:
            continue
        t0, t1 = sorted((float(np.dot(o[0] - a, u)), float(np.dot(o[1] - a, u))))
        t0, t1 = max(t0, 0.0), min(t1, length)
        if t1 > t0:
            removed.append((t0, t1))
    removed.sort()
    pieces, t = [], 0.0
    for t0, t1 in removed:
        if t0 > t:
            pieces.append((a + u * t, a + u * t0))
        t = max(t, t1)
    if t < length:
        pieces.append((a + u * t, b))
    return pieces
