"""Home layouts: load and validate the TOML map format of DESIGN.md ("Map format").

The knowledge base is "loaded from a file along with additional world details" (seed-spatial §1);
this module decodes that file into frozen ``HomeLayout`` values that physics, grounding and planning
all read. Coordinates are metres, x east, y north (see ``world2d.frames``).

Keys beyond the DESIGN.md example (all optional):
- ``[[doors]] closed = true`` — the door is shut: a wall for physics and planning (default false).
- ``[[furniture]] parent = "F-kcounter"`` — the furniture it sits inside (a sink in a counter);
  detected from geometry when omitted. ``color = "brown"`` — a colour word for language.
- ``[[objects]] in = "F-ksink"`` — the receptacle it lies in (the dual of ``on``); both are
  detected from geometry when omitted.
- ``[[people]] heading = 1.57`` (rad, default 0) and ``route = [[x, y], ...]`` — waypoints the
  person walks in a loop (default: stands still). ``seated_on = "F-armchair"`` — the seat the person
  sits or lies on (furniture of a seat type, ``SEAT_TYPES``: chair, armchair, couch, sofa, bed,
  wheelchair, ...); detected from geometry when the position lies inside a seat. A seated person
  walks no route.
- ``[map] resolution`` defaults to 0.05 m.

Rules (a violation raises ``MapError`` naming the entry, e.g. ``furniture "F-bed": ...``): unknown
keys, ids duplicated anywhere in the file (or the reserved id "robot"), polygons with fewer than three
vertices (not closed), zero area, repeated vertices or self-intersections, rooms outside the map or
overlapping each other, a door segment not lying on a wall its two rooms share, furniture not inside
one room or overlapping other furniture without nesting, a declared ``parent`` that does not contain
it, objects/people/robot outside every room, a person inside furniture that is not a seat or whose
centre is within ``WALL_CLEARANCE_M`` of a wall (inside it), a ``seated_on`` that is not a seat or
does not contain the person, ``on``/``in``/door-room references to unknown ids or to
furniture that is not a surface/receptacle, an object standing inside furniture that is neither.
"""
from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Literal, Union

import msgspec

from skills import geometry as pg

MAPS_DIR = Path(__file__).parent / "maps"

Point = tuple[float, float]
Polygon = tuple[Point, ...]


SEAT_TYPES = frozenset({"chair", "armchair", "couch", "sofa", "bed", "wheelchair", "stool", "bench",
                        "recliner", "loveseat", "sofa_bed", "rocking_chair", "office_chair"})
WALL_CLEARANCE_M = 0.15  # a person's centre nearer a wall than this puts the body inside it


def is_seat(furniture_type: str) -> bool:
    """Furniture of this type can hold a seated or lying person."""
    return furniture_type.lower().replace(" ", "_").replace("-", "_") in SEAT_TYPES


class MapError(ValueError):
    """A map file breaks a rule; the message names the entry and the rule."""


# ---------------------------------------------------------------- public frozen types

class MapInfo(msgspec.Struct, frozen=True):
    name: str
    size: tuple[float, float]  # m, extent in x and y from the origin
    resolution: float = 0.05  # m, planning grid cell


class Room(msgspec.Struct, frozen=True):
    id: str
    names: tuple[str, ...]
    polygon: Polygon  # m, counter-clockwise, not repeating the first vertex


class Door(msgspec.Struct, frozen=True):
    id: str
    rooms: tuple[str, str]
    segment: tuple[Point, Point]  # m, the opening on the shared wall
    closed: bool = False

    @property
    def width(self) -> float:
        (ax, ay), (bx, by) = self.segment
        return ((bx - ax) ** 2 + (by - ay) ** 2) ** 0.5

    @property
    def midpoint(self) -> Point:
        (ax, ay), (bx, by) = self.segment
        return ((ax + bx) / 2, (ay + by) / 2)


class Furniture(msgspec.Struct, frozen=True):
    id: str
    names: tuple[str, ...]
    type: str
    polygon: Polygon  # m, counter-clockwise
    surface: bool = False  # objects can be placed on it
    receptacle: bool = False  # objects can be placed in it
    parent: str | None = None  # furniture it sits inside (sink in a counter)
    color: str | None = None
    room: str = ""  # the room it stands in (derived)


class MobileObject(msgspec.Struct, frozen=True):
    id: str
    names: tuple[str, ...]
    type: str
    color: str | None
    position: Point  # m
    on: str | None = None  # surface furniture id it rests on
    in_: str | None = None  # receptacle furniture id it lies in
    room: str = ""  # derived


class Person(msgspec.Struct, frozen=True):
    id: str
    names: tuple[str, ...]
    gender: str  # "male" | "female"
    position: Point  # m
    heading: float = 0.0  # rad, CCW from +x
    route: tuple[Point, ...] = ()  # m, waypoints walked in a loop; empty = stands still
    room: str = ""  # derived
    seated_on: str | None = None  # seat furniture id she sits or lies on; None = standing


class RobotStart(msgspec.Struct, frozen=True):
    pose: tuple[float, float, float]  # m, m, rad


Entity = Union[Room, Door, Furniture, MobileObject, Person]


class HomeLayout(msgspec.Struct, frozen=True):
    map: MapInfo
    rooms: tuple[Room, ...]
    doors: tuple[Door, ...]
    furniture: tuple[Furniture, ...]
    objects: tuple[MobileObject, ...]
    people: tuple[Person, ...]
    robot: RobotStart

    def entity(self, id: str) -> Entity:
        """The room, door, furniture, object or person with this id (KeyError if none)."""
        for group in (self.rooms, self.doors, self.furniture, self.objects, self.people):
            for e in group:
                if e.id == id:
                    return e
        raise KeyError(id)

    def all_ids(self) -> tuple[str, ...]:
        return tuple(e.id for g in (self.rooms, self.doors, self.furniture, self.objects, self.people)
                     for e in g)

    def room(self, id: str) -> Room:
        e = self.entity(id)
        if not isinstance(e, Room):
            raise KeyError(f"{id} is not a room")
        return e

    def furniture_by_id(self, id: str) -> Furniture:
        e = self.entity(id)
        if not isinstance(e, Furniture):
            raise KeyError(f"{id} is not furniture")
        return e


# ---------------------------------------------------------------- file-format structs

_Pt = tuple[float, float]


class _Spec(msgspec.Struct, forbid_unknown_fields=True):
    pass


class _MapSpec(_Spec):
    name: str
    size: tuple[float, float]
    resolution: float = 0.05


class _RoomSpec(_Spec):
    id: str
    names: list[str]
    polygon: list[_Pt]


class _DoorSpec(_Spec):
    id: str
    rooms: tuple[str, str]
    segment: tuple[_Pt, _Pt]
    closed: bool = False


class _FurnitureSpec(_Spec):
    id: str
    names: list[str]
    type: str
    box: tuple[float, float, float, float] | None = None
    polygon: list[_Pt] | None = None
    surface: bool = False
    receptacle: bool = False
    parent: str | None = None
    color: str | None = None


class _ObjectSpec(_Spec):
    id: str
    names: list[str]
    type: str
    position: _Pt
    color: str | None = None
    on: str | None = None
    in_: str | None = msgspec.field(default=None, name="in")


class _PersonSpec(_Spec):
    id: str
    names: list[str]
    gender: Literal["male", "female"]
    position: _Pt
    heading: float = 0.0
    route: list[_Pt] = []
    seated_on: str | None = None


class _RobotSpec(_Spec):
    pose: tuple[float, float, float]


_SECTIONS = {"rooms": ("room", _RoomSpec), "doors": ("door", _DoorSpec),
             "furniture": ("furniture", _FurnitureSpec), "objects": ("object", _ObjectSpec),
             "people": ("person", _PersonSpec)}
_TOP_KEYS = {"map", "robot", *_SECTIONS}


# ---------------------------------------------------------------- loading

def load_map(path_or_name: str | Path) -> HomeLayout:
    """Load a map file, or a shipped map by bare name ("home" → ``world2d/maps/home.toml``)."""
    text, source = read_map_text(path_or_name)
    return parse_map(text, source=source)


def read_map_text(path_or_name: str | Path) -> tuple[str, str]:
    """(TOML text, where it came from) of a map file or a shipped map's bare name, unparsed."""
    p = Path(path_or_name)
    if not p.suffix and not p.exists() and "/" not in str(path_or_name):
        p = MAPS_DIR / f"{path_or_name}.toml"
    try:
        return p.read_text(encoding="utf-8"), str(p)
    except OSError as exc:
        raise MapError(f"{p}: cannot read map file ({exc.strerror or exc})") from None


def parse_map(text: str, source: str = "<string>") -> HomeLayout:
    """Decode and validate map TOML text; raises ``MapError`` naming the broken entry and rule."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise MapError(f"{source}: not valid TOML ({exc})") from None
    unknown = sorted(set(raw) - _TOP_KEYS)
    if unknown:
        raise MapError(f"{source}: unknown top-level key {unknown[0]!r} (allowed: {sorted(_TOP_KEYS)})")
    for key in ("map", "robot"):
        if not isinstance(raw.get(key), dict):
            raise MapError(f"{source}: missing [{key}] table")
    info = _convert(raw["map"], _MapSpec, f"{source}: [map]")
    robot = _convert(raw["robot"], _RobotSpec, f"{source}: [robot]")
    specs: dict[str, list] = {}
    for section, (label, cls) in _SECTIONS.items():
        entries = raw.get(section, [])
        if not isinstance(entries, list):
            raise MapError(f"{source}: {section} must be an array of tables ([[{section}]])")
        specs[section] = [
            _convert(e, cls, f"{source}: {label} {_entry_name(e, i)}") for i, e in enumerate(entries)]
    try:
        return _build(info, robot, specs)
    except MapError as exc:
        raise MapError(f"{source}: {exc}") from None


def _entry_name(entry: object, index: int) -> str:
    if isinstance(entry, dict) and isinstance(entry.get("id"), str):
        return f'"{entry["id"]}"'
    return f"#{index + 1}"


def _convert(entry: object, cls: type, where: str):
    try:
        return msgspec.convert(entry, cls)
    except msgspec.ValidationError as exc:
        raise MapError(f"{where}: {exc}") from None


# ---------------------------------------------------------------- validation

def _polygon(points, where: str) -> Polygon:
    try:
        return pg.normalise(points)
    except ValueError as exc:
        raise MapError(f"{where}: polygon {exc}") from None


def _build(info: _MapSpec, robot: _RobotSpec, specs: dict[str, list]) -> HomeLayout:
    if info.size[0] <= 0 or info.size[1] <= 0 or info.resolution <= 0:
        raise MapError("[map]: size and resolution must be positive")
    seen: dict[str, str] = {}
    for section, (label, _) in _SECTIONS.items():
        for s in specs[section]:
            if not s.id:
                raise MapError(f"{label} with an empty id")
            if s.id == "robot":
                raise MapError(f'{label} "robot": the id "robot" is reserved for the robot')
            if s.id in seen:
                raise MapError(f'{label} "{s.id}": duplicate id (already used by a {seen[s.id]})')
            seen[s.id] = label
            if hasattr(s, "names") and not s.names:
                raise MapError(f'{label} "{s.id}": names must not be empty')
    w, h = info.size
    rooms = []
    for s in specs["rooms"]:
        where = f'room "{s.id}"'
        poly = _polygon(s.polygon, where)
        if any(x < -1e-9 or y < -1e-9 or x > w + 1e-9 or y > h + 1e-9 for x, y in poly):
            raise MapError(f"{where}: polygon extends outside the map (0..{w} x 0..{h})")
        rooms.append(Room(s.id, tuple(s.names), poly))
    if not rooms:
        raise MapError("a map needs at least one room")
    for i, a in enumerate(rooms):
        for b in rooms[i + 1:]:
            if pg.overlap_area(a.polygon, b.polygon) > 1e-3:
                raise MapError(f'room "{b.id}": overlaps room "{a.id}"')
    room_ids = {r.id: r for r in rooms}

    def room_of(point: Point, where: str) -> str:
        for r in rooms:
            if pg.strictly_inside(r.polygon, point) and not pg.on_boundary(r.polygon, point):
                return r.id
        for r in rooms:
            if pg.on_boundary(r.polygon, point):
                return r.id
        raise MapError(f"{where}: position {tuple(point)} is outside every room")

    doors = []
    for s in specs["doors"]:
        where = f'door "{s.id}"'
        for rid in s.rooms:
            if rid not in room_ids:
                raise MapError(f'{where}: rooms names unknown room "{rid}"')
        if s.rooms[0] == s.rooms[1]:
            raise MapError(f"{where}: must join two different rooms")
        a, b = s.segment
        if pg.dist(a, b) < 1e-6:
            raise MapError(f"{where}: segment has zero length")
        for rid in s.rooms:
            if not pg.segment_on_boundary(room_ids[rid].polygon, a, b):
                raise MapError(f'{where}: segment does not lie on a wall shared by rooms '
                               f'"{s.rooms[0]}" and "{s.rooms[1]}" (not on the wall of "{rid}")')
        doors.append(Door(s.id, tuple(s.rooms), (tuple(a), tuple(b)), s.closed))

    furniture = _build_furniture(specs["furniture"], rooms)
    fmap = {f.id: f for f in furniture}
    objects = []
    for s in specs["objects"]:
        where = f'object "{s.id}"'
        room = room_of(s.position, where)
        on, in_ = _resting_place(s, fmap, furniture, where)
        objects.append(MobileObject(s.id, tuple(s.names), s.type, s.color, tuple(s.position), on, in_, room))
    people = []
    walls = None
    for s in specs["people"]:
        where = f'person "{s.id}"'
        room = room_of(s.position, where)
        for k, p in enumerate(s.route):
            room_of(p, f"{where} route point {k + 1}")
        seat = _seat_of(s, fmap, furniture, where)
        if seat is None:
            from world2d.geometry import wall_segments  # geometry imports this module

            walls = walls if walls is not None else wall_segments(_partial_layout(info, rooms, doors))
            for a, b in walls:
                if pg.point_segment_distance(tuple(s.position), a, b) < WALL_CLEARANCE_M:
                    raise MapError(f"{where}: stands inside the wall from ({a[0]:g}, {a[1]:g}) to "
                                   f"({b[0]:g}, {b[1]:g})")
        people.append(Person(s.id, tuple(s.names), s.gender, tuple(s.position), s.heading,
                             tuple(tuple(p) for p in s.route), room, seat))
    rx, ry, _ = robot.pose
    room_of((rx, ry), "[robot]")
    for f in furniture:
        if pg.contains_point(f.polygon, (rx, ry)):
            raise MapError(f'[robot]: start pose is inside furniture "{f.id}"')
    layout = HomeLayout(MapInfo(info.name, tuple(info.size), info.resolution), tuple(rooms), tuple(doors),
                        tuple(furniture), tuple(objects), tuple(people), RobotStart(tuple(robot.pose)))
    _check_routes(layout)
    return layout


def _partial_layout(info, rooms, doors) -> "HomeLayout":
    """The rooms and doors alone, enough for ``wall_segments`` while the rest is being checked."""
    return HomeLayout(MapInfo(info.name, tuple(info.size), info.resolution), tuple(rooms), tuple(doors),
                      (), (), (), RobotStart((0.0, 0.0, 0.0)))


def _seat_of(s: _PersonSpec, fmap: dict[str, Furniture], furniture: list[Furniture],
             where: str) -> str | None:
    """The declared or detected seat of a person; a person inside other furniture is an error."""
    pos = tuple(s.position)
    if s.seated_on is not None:
        f = fmap.get(s.seated_on)
        if f is None:
            raise MapError(f'{where}: seated_on names unknown furniture "{s.seated_on}"')
        if not is_seat(f.type):
            raise MapError(f'{where}: seated_on "{f.id}" is a {f.type}, not a seat '
                           f"({', '.join(sorted(SEAT_TYPES))})")
        if not pg.contains_point(f.polygon, pos):
            raise MapError(f'{where}: position {pos} is not on its seat "{f.id}"')
        seat = f.id
    else:
        holding = [f for f in furniture if pg.contains_point(f.polygon, pos)]
        seats = [f for f in holding if is_seat(f.type)]
        if holding and not seats:
            inner = min(holding, key=lambda f: pg.area(f.polygon))
            raise MapError(f'{where}: stands inside furniture "{inner.id}" (a {inner.type}, not a seat; '
                           f'give seated_on for a seat)')
        seat = min(seats, key=lambda f: pg.area(f.polygon)).id if seats else None
    if seat is not None and s.route:
        raise MapError(f'{where}: sits on "{seat}" and cannot also walk a route')
    return seat


def _check_routes(layout: HomeLayout) -> None:
    """Each leg of a person's looped route must cross no wall (open doors only) and no furniture."""
    from world2d.geometry import wall_segments  # geometry imports this module

    walls = None
    for p in layout.people:
        if not p.route:
            continue
        walls = walls if walls is not None else wall_segments(layout)
        loop = (p.position,) + p.route + (p.position,)
        for k, (a, b) in enumerate(zip(loop, loop[1:])):
            where = f'person "{p.id}" route leg {k + 1}'
            for w0, w1 in walls:
                if pg.segments_intersect(a, b, w0, w1):
                    raise MapError(f"{where}: crosses a wall near ({w0[0]}, {w0[1]})-({w1[0]}, {w1[1]})")
            for f in layout.furniture:
                n = len(f.polygon)
                if pg.strictly_inside(f.polygon, a) or any(
                        pg.segments_intersect(a, b, f.polygon[i], f.polygon[(i + 1) % n]) for i in range(n)):
                    raise MapError(f'{where}: walks through furniture "{f.id}"')


def _build_furniture(specs: list, rooms: list[Room]) -> list[Furniture]:
    polys: dict[str, Polygon] = {}
    for s in specs:
        where = f'furniture "{s.id}"'
        if (s.box is None) == (s.polygon is None):
            raise MapError(f"{where}: give exactly one of box or polygon")
        if s.box is not None:
            x0, y0, x1, y1 = s.box
            if x1 <= x0 or y1 <= y0:
                raise MapError(f"{where}: box needs xmin < xmax and ymin < ymax")
            pts = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        else:
            pts = s.polygon
        polys[s.id] = _polygon(pts, where)
    ids = [s.id for s in specs]
    out = []
    for s in specs:
        where = f'furniture "{s.id}"'
        poly = polys[s.id]
        room = next((r.id for r in rooms if pg.polygon_inside(poly, r.polygon)), None)
        if room is None:
            raise MapError(f"{where}: is not inside any single room")
        containers = [o for o in ids if o != s.id and pg.polygon_inside(poly, polys[o])]
        for o in containers:
            if pg.polygon_inside(polys[o], poly):
                raise MapError(f'{where}: occupies the same area as furniture "{o}"')
        for o in ids:
            if o == s.id or o in containers or pg.polygon_inside(polys[o], poly):
                continue
            if pg.overlap_area(poly, polys[o]) > 1e-3:
                raise MapError(f'{where}: overlaps furniture "{o}" without one containing the other')
        if s.parent is not None:
            if s.parent not in polys:
                raise MapError(f'{where}: parent names unknown furniture "{s.parent}"')
            if s.parent not in containers:
                raise MapError(f'{where}: parent "{s.parent}" does not contain it')
            parent = s.parent
        else:
            parent = min(containers, key=lambda o: pg.area(polys[o]), default=None)
        out.append(Furniture(s.id, tuple(s.names), s.type, poly, s.surface, s.receptacle, parent,
                             s.color, room))
    return out


def _resting_place(s: _ObjectSpec, fmap: dict[str, Furniture], furniture: list[Furniture],
                   where: str) -> tuple[str | None, str | None]:
    """Declared or detected ``on``/``in`` furniture of an object (the innermost containing piece)."""
    for key, ref, flag in (("on", s.on, "surface"), ("in", s.in_, "receptacle")):
        if ref is None:
            continue
        f = fmap.get(ref)
        if f is None:
            raise MapError(f'{where}: {key} names unknown furniture "{ref}"')
        if not getattr(f, flag):
            raise MapError(f'{where}: {key} "{ref}" is not a {flag}')
        if not pg.contains_point(f.polygon, s.position):
            raise MapError(f'{where}: position {tuple(s.position)} is not within its {key} "{ref}"')
    if s.on is not None and s.in_ is not None:
        raise MapError(f"{where}: give at most one of on and in")
    if s.on is not None or s.in_ is not None:
        return s.on, s.in_
    holding = [f for f in furniture if pg.contains_point(f.polygon, s.position)]
    if not holding:
        return None, None
    inner = min(holding, key=lambda f: pg.area(f.polygon))
    if inner.receptacle and not inner.surface:
        return None, inner.id
    if inner.surface:
        return inner.id, None
    if inner.receptacle:
        return None, inner.id
    raise MapError(f'{where}: stands inside furniture "{inner.id}", which is neither a surface '
                   f"nor a receptacle")
