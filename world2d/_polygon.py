"""Exact planar polygon primitives for map validation and geometry (metres, plain tuples).

Intersection areas are exact: both polygons are ear-clipped into triangles and every triangle pair
is clipped with Sutherland–Hodgman (exact for convex clip polygons).
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

Point = tuple[float, float]
EPS = 1e-9
ON_TOL = 1e-6  # m, a point this close to an edge is on it


def dist(a: Sequence[float], b: Sequence[float]) -> float:
    return math.hypot(b[0] - a[0], b[1] - a[1])


def signed_area(poly: Sequence[Point]) -> float:
    s = 0.0
    n = len(poly)
    for i in range(n):
        x0, y0 = poly[i]
        x1, y1 = poly[(i + 1) % n]
        s += x0 * y1 - x1 * y0
    return s / 2


def area(poly: Sequence[Point]) -> float:
    return abs(signed_area(poly))


def centroid(poly: Sequence[Point]) -> Point:
    a = signed_area(poly)
    cx = cy = 0.0
    n = len(poly)
    for i in range(n):
        x0, y0 = poly[i]
        x1, y1 = poly[(i + 1) % n]
        c = x0 * y1 - x1 * y0
        cx += (x0 + x1) * c
        cy += (y0 + y1) * c
    return (cx / (6 * a), cy / (6 * a))


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def point_segment_distance(p: Sequence[float], a: Sequence[float], b: Sequence[float]) -> float:
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / L2))
    return math.hypot(p[0] - (ax + t * dx), p[1] - (ay + t * dy))


def segments_intersect(p1: Point, p2: Point, q1: Point, q2: Point) -> bool:
    """True if the closed segments share any point (touching counts)."""
    d1, d2 = _cross(q1, q2, p1), _cross(q1, q2, p2)
    d3, d4 = _cross(p1, p2, q1), _cross(p1, p2, q2)
    if ((d1 > EPS and d2 < -EPS) or (d1 < -EPS and d2 > EPS)) and \
       ((d3 > EPS and d4 < -EPS) or (d3 < -EPS and d4 > EPS)):
        return True
    return (point_segment_distance(p1, q1, q2) < EPS or point_segment_distance(p2, q1, q2) < EPS
            or point_segment_distance(q1, p1, p2) < EPS or point_segment_distance(q2, p1, p2) < EPS)


def normalise(points: Iterable[Sequence[float]]) -> tuple[Point, ...]:
    """Validated counter-clockwise vertex ring; a repeated closing vertex is dropped.

    Raises ValueError naming the defect: not closed (< 3 vertices), repeated vertex, zero area,
    self-intersection.
    """
    pts = [(float(p[0]), float(p[1])) for p in points]
    if len(pts) >= 2 and dist(pts[0], pts[-1]) < EPS:
        pts.pop()
    if len(pts) < 3:
        raise ValueError("is not closed: a polygon needs at least 3 distinct vertices")
    n = len(pts)
    for i in range(n):
        if dist(pts[i], pts[(i + 1) % n]) < EPS:
            raise ValueError(f"is degenerate: vertex {i + 1} repeats the next one")
    for i in range(n):
        a0, a1 = pts[i], pts[(i + 1) % n]
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue  # adjacent through the closing edge
            if segments_intersect(a0, a1, pts[j], pts[(j + 1) % n]):
                raise ValueError(f"intersects itself: edges {i + 1} and {j + 1} cross")
    if area(pts) < 1e-6:
        raise ValueError("is degenerate: it has zero area")
    for i in range(n):
        a0, a1, nxt = pts[i], pts[(i + 1) % n], pts[(i + 2) % n]
        if abs(_cross(a0, a1, nxt)) < EPS and \
                (a1[0] - a0[0]) * (nxt[0] - a1[0]) + (a1[1] - a0[1]) * (nxt[1] - a1[1]) < 0:
            raise ValueError(f"intersects itself: edge {i + 2} folds back over edge {i + 1}")
    if signed_area(pts) < 0:
        pts.reverse()
    return tuple(pts)


def on_boundary(poly: Sequence[Point], p: Sequence[float], tol: float = ON_TOL) -> bool:
    n = len(poly)
    return any(point_segment_distance(p, poly[i], poly[(i + 1) % n]) <= tol for i in range(n))


def contains_point(poly: Sequence[Point], p: Sequence[float], tol: float = ON_TOL) -> bool:
    """Inside or on the boundary (within ``tol``)."""
    if on_boundary(poly, p, tol):
        return True
    return strictly_inside(poly, p)


def strictly_inside(poly: Sequence[Point], p: Sequence[float]) -> bool:
    x, y = p
    inside = False
    n = len(poly)
    for i in range(n):
        x0, y0 = poly[i]
        x1, y1 = poly[(i + 1) % n]
        if (y0 > y) != (y1 > y):
            xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
            if xc > x:
                inside = not inside
    return inside


def segment_on_boundary(poly: Sequence[Point], a: Sequence[float], b: Sequence[float],
                        tol: float = ON_TOL) -> bool:
    """True if segment ab lies along a single edge of ``poly``."""
    n = len(poly)
    return any(point_segment_distance(a, poly[i], poly[(i + 1) % n]) <= tol
               and point_segment_distance(b, poly[i], poly[(i + 1) % n]) <= tol for i in range(n))


def convex_pieces(poly: Sequence[Point]) -> list[tuple[Point, ...]]:
    """A simple polygon as convex pieces (pymunk's ``autogeometry.convex_decomposition``, exact:
    tolerance 0), e.g. an L-shaped counter as the two pymunk ``Poly`` shapes physics needs."""
    from pymunk.autogeometry import convex_decomposition

    loop = list(poly) if signed_area(poly) > 0 else list(reversed(poly))  # pymunk wants it anticlockwise
    pieces = convex_decomposition(loop + [loop[0]], 0.0)
    return [tuple((float(v.x), float(v.y)) for v in piece[:-1]) for piece in pieces]  # (pieces come closed)


def _clip(subject: list[Point], clip: Sequence[Point]) -> list[Point]:
    """Sutherland–Hodgman: ``subject`` clipped by convex counter-clockwise ``clip``."""
    out = subject
    n = len(clip)
    for i in range(n):
        if not out:
            break
        a, b = clip[i], clip[(i + 1) % n]
        inp, out = out, []
        for j in range(len(inp)):
            p, q = inp[j - 1], inp[j]
            pin, qin = _cross(a, b, p) >= 0, _cross(a, b, q) >= 0
            if qin:
                if not pin:
                    out.append(_line_hit(p, q, a, b))
                out.append(q)
            elif pin:
                out.append(_line_hit(p, q, a, b))
    return out


def _line_hit(p: Point, q: Point, a: Point, b: Point) -> Point:
    dp, dq = _cross(a, b, p), _cross(a, b, q)
    t = dp / (dp - dq)
    return (p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]))


def overlap_area(pa: Sequence[Point], pb: Sequence[Point]) -> float:
    """Exact area of the intersection of two simple polygons."""
    if not _bbox_overlap(pa, pb):
        return 0.0
    total = 0.0
    tb = convex_pieces(pb)
    for ta in convex_pieces(pa):
        for t in tb:
            piece = _clip(list(ta), t)
            if len(piece) >= 3:
                total += area(piece)
    return total


def polygon_inside(inner: Sequence[Point], outer: Sequence[Point], tol: float = 1e-6) -> bool:
    """True if ``inner`` lies within ``outer`` (touching the boundary allowed)."""
    a = area(inner)
    return overlap_area(inner, outer) >= a - max(tol, 1e-9 * a)


def _bbox_overlap(pa: Sequence[Point], pb: Sequence[Point]) -> bool:
    ax = [p[0] for p in pa]
    ay = [p[1] for p in pa]
    bx = [p[0] for p in pb]
    by = [p[1] for p in pb]
    return min(ax) < max(bx) and min(bx) < max(ax) and min(ay) < max(by) and min(by) < max(ay)
