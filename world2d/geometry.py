"""Home geometry derived from a ``HomeLayout``: rooms at points, walls with door gaps, adjacency.

Used by physics (walls), grounding (which room an object is in) and planning (entrance boundaries
for *through*/*to* conditions, seed-spatial §3.1, §4.3). Pure: plain tuples in, plain tuples out;
the polygon primitives themselves live in ``skills.geometry``.
"""
from __future__ import annotations

import math
from collections import defaultdict

from skills import geometry as pg
from world2d.layout import Door, HomeLayout, Point

Segment = tuple[Point, Point]

_ANGLE_TOL = 1e-6
_OFFSET_TOL = 1e-6


def room_at(layout: HomeLayout, point: Point) -> str | None:
    """Id of the room containing ``point`` (interior first, then boundary), else None."""
    for r in layout.rooms:
        if pg.strictly_inside(r.polygon, point) and not pg.on_boundary(r.polygon, point):
            return r.id
    for r in layout.rooms:
        if pg.on_boundary(r.polygon, point):
            return r.id
    return None


def furniture_at(layout: HomeLayout, point: Point) -> str | None:
    """Id of the innermost furniture whose footprint contains ``point`` (a sink before its counter)."""
    hits = [f for f in layout.furniture if pg.contains_point(f.polygon, point)]
    if not hits:
        return None
    return min(hits, key=lambda f: pg.area(f.polygon)).id


def wall_segments(layout: HomeLayout, *, closed_doors_as_walls: bool = True) -> list[Segment]:
    """Every room boundary as wall segments, walls shared by two rooms listed once, door gaps cut.

    Collinear edges are merged per supporting line into 1D intervals, unioned, and the open door
    openings on that line subtracted. Closed doors stay walls unless ``closed_doors_as_walls`` is
    False.
    """
    lines: dict[tuple[int, int], list] = defaultdict(list)
    for room in layout.rooms:
        poly = room.polygon
        for i in range(len(poly)):
            a, b = poly[i], poly[(i + 1) % len(poly)]
            key, origin, d = _line_key(a, b)
            lines[key].append((origin, d, _proj(a, origin, d), _proj(b, origin, d)))
    gaps: dict[tuple[int, int], list[tuple[float, float]]] = defaultdict(list)
    for door in layout.doors:
        if door.closed and closed_doors_as_walls:
            continue
        a, b = door.segment
        key, _, _ = _line_key(a, b)
        gaps[key].append((a, b))
    out: list[Segment] = []
    for key, edges in lines.items():
        origin, d = edges[0][0], edges[0][1]
        intervals = _union([(min(s, t), max(s, t)) for _, _, s, t in edges])
        holes = [tuple(sorted((_proj(a, origin, d), _proj(b, origin, d)))) for a, b in gaps.get(key, [])]
        for lo, hi in _subtract(intervals, holes):
            if hi - lo > 1e-6:
                out.append((_at(origin, d, lo), _at(origin, d, hi)))
    return out


def room_adjacency(layout: HomeLayout, *, include_closed: bool = False) -> dict[str, set[str]]:
    """Rooms reachable from each room through one door (closed doors excluded by default)."""
    adj: dict[str, set[str]] = {r.id: set() for r in layout.rooms}
    for door in layout.doors:
        if door.closed and not include_closed:
            continue
        a, b = door.rooms
        adj[a].add(b)
        adj[b].add(a)
    return adj


def entrances(layout: HomeLayout, room_id: str, *, include_closed: bool = False) -> list[Door]:
    """The doors on a room's boundary: its entrance boundaries (seed-spatial §3.1 conditions)."""
    layout.room(room_id)  # KeyError for an unknown room
    return [d for d in layout.doors if room_id in d.rooms and (include_closed or not d.closed)]


# ---------------------------------------------------------------- 1D helpers on supporting lines

def _line_key(a: Point, b: Point) -> tuple[tuple[int, int], Point, Point]:
    """Canonical (angle, offset) key of the line through a and b, an origin and unit direction."""
    ang = math.atan2(b[1] - a[1], b[0] - a[0]) % math.pi
    if ang > math.pi - _ANGLE_TOL:
        ang = 0.0
    d = (math.cos(ang), math.sin(ang))
    n = (-d[1], d[0])
    off = a[0] * n[0] + a[1] * n[1]
    key = (round(ang / _ANGLE_TOL), round(off / _OFFSET_TOL))
    origin = (off * n[0], off * n[1])
    return key, origin, d


def _proj(p: Point, origin: Point, d: Point) -> float:
    return (p[0] - origin[0]) * d[0] + (p[1] - origin[1]) * d[1]


def _at(origin: Point, d: Point, t: float) -> Point:
    return (round(origin[0] + t * d[0], 9) + 0.0, round(origin[1] + t * d[1], 9) + 0.0)


def _union(intervals: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[list[float]] = []
    for lo, hi in sorted(intervals):
        if out and lo <= out[-1][1] + 1e-9:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return [(lo, hi) for lo, hi in out]


def _subtract(intervals: list[tuple[float, float]], holes: list) -> list[tuple[float, float]]:
    result = intervals
    for hlo, hhi in holes:
        nxt = []
        for lo, hi in result:
            if hhi <= lo or hlo >= hi:
                nxt.append((lo, hi))
                continue
            if hlo > lo:
                nxt.append((lo, hlo))
            if hhi < hi:
                nxt.append((hhi, hi))
        result = nxt
    return result
