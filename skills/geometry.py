"""Plane geometry, in metres: the one polygon module of the project.

- Vectorised (for fields): every function takes an (N, 2) array of points and works on all of them
  at once, with no per-point Python loops, so whole grids are evaluated in numpy.
- Exact scalar primitives on plain tuples (for map validation, physics and drawing): areas,
  containment, segment tests, convex pieces (pymunk's ``convex_decomposition``) and exact
  intersection areas (every pair of convex pieces clipped with Sutherland–Hodgman, exact for convex
  clip polygons).
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

_CHUNK = 16384  # points per block, bounds the (N, M) temporaries to a few MB


def as_points(points) -> np.ndarray:
    """Coerce to a float (N, 2) array; a single (x, y) becomes (1, 2)."""
    arr = np.asarray(points, dtype=float)
    if arr.ndim == 1:
        arr = arr.reshape(1, 2)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {arr.shape}")
    return arr


def polygon_edges(polygon: np.ndarray) -> np.ndarray:
    """(K, 2, 2) closed edge list of a (K, 2) polygon."""
    poly = np.asarray(polygon, dtype=float)
    return np.stack([poly, np.roll(poly, -1, axis=0)], axis=1)


def distance_to_segments(points, segments: np.ndarray) -> np.ndarray:
    """Minimum Euclidean distance from each point to a set of (M, 2, 2) segments."""
    pts = as_points(points)
    segs = np.asarray(segments, dtype=float).reshape(-1, 2, 2)
    if len(segs) == 0:
        return np.full(len(pts), np.inf)
    a = segs[:, 0]
    ab = segs[:, 1] - a
    denom = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12)
    out = np.empty(len(pts))
    for s in range(0, len(pts), _CHUNK):
        p = pts[s:s + _CHUNK, None, :]  # (n, 1, 2)
        ap = p - a[None]
        t = np.clip(np.einsum("nmk,mk->nm", ap, ab) / denom, 0.0, 1.0)
        d = ap - t[..., None] * ab[None]
        out[s:s + _CHUNK] = np.sqrt(np.min(np.einsum("nmk,nmk->nm", d, d), axis=1))
    return out


def inside_polygon(points, polygon: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test for every point (boundary points may go either way)."""
    pts = as_points(points)
    poly = np.asarray(polygon, dtype=float)
    x1, y1 = poly[:, 0], poly[:, 1]
    x2, y2 = np.roll(x1, -1), np.roll(y1, -1)
    out = np.zeros(len(pts), dtype=bool)
    for s in range(0, len(pts), _CHUNK):
        px = pts[s:s + _CHUNK, 0:1]
        py = pts[s:s + _CHUNK, 1:2]
        crosses = (y1 > py) != (y2 > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = x1 + (py - y1) * (x2 - x1) / (y2 - y1)
        hit = crosses & (px < xint)
        out[s:s + _CHUNK] = (np.count_nonzero(hit, axis=1) % 2) == 1
    return out


def distance_to_polygon(points, polygon: np.ndarray) -> np.ndarray:
    """Minimum distance to a filled polygon: 0 inside, distance to the boundary outside."""
    pts = as_points(points)
    d = distance_to_segments(pts, polygon_edges(polygon))
    d[inside_polygon(pts, polygon)] = 0.0
    return d


def depth_in_polygon(points, polygon: np.ndarray) -> np.ndarray:
    """Distance to the boundary for points inside the polygon, 0 outside (centrality, §7.4.1)."""
    pts = as_points(points)
    d = distance_to_segments(pts, polygon_edges(polygon))
    d[~inside_polygon(pts, polygon)] = 0.0
    return d


def polygon_centroid(polygon: np.ndarray) -> np.ndarray:
    """Area centroid of a simple polygon (vertex mean if degenerate)."""
    poly = np.asarray(polygon, dtype=float)
    x, y = poly[:, 0], poly[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = cross.sum() / 2.0
    if abs(area) < 1e-12:
        return poly.mean(axis=0)
    cx = ((x + xn) * cross).sum() / (6.0 * area)
    cy = ((y + yn) * cross).sum() / (6.0 * area)
    return np.array([cx, cy])


def principal_axes(polygon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit (major, minor) axes of a polygon from the covariance of its edge samples."""
    edges = polygon_edges(polygon)
    t = np.linspace(0.0, 1.0, 20, endpoint=False)
    samples = (edges[:, None, 0] + t[None, :, None] * (edges[:, None, 1] - edges[:, None, 0])).reshape(-1, 2)
    cov = np.cov((samples - samples.mean(axis=0)).T)
    vals, vecs = np.linalg.eigh(cov)
    major = vecs[:, int(np.argmax(vals))]
    minor = np.array([-major[1], major[0]])
    return major, minor


def wrap_angle(a):
    """Wrap radians into (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2.0 * np.pi)


# ----- entity geometry (duck-typed: .polygon/.poly, .segments, .position) ----------------------
def _geom_key(e):
    return (e.id, e.polygon, e.position, len(e.segments))


def entity_distance(e, points: np.ndarray) -> np.ndarray:
    """Minimum distance from points to an entity's geometry (0 inside polygons)."""
    if e.polygon is not None:
        return distance_to_polygon(points, e.poly)
    if e.segments:
        return distance_to_segments(points, np.asarray(e.segments, dtype=float))
    if e.position is not None:
        pts = as_points(points)
        return np.hypot(pts[:, 0] - e.position[0], pts[:, 1] - e.position[1])
    raise ValueError(f"entity {e.id!r} has no geometry")


def entity_depth(e, points: np.ndarray) -> np.ndarray:
    if e.polygon is None:
        return np.zeros(len(as_points(points)))
    return depth_in_polygon(points, e.poly)


def tangent_of(distance: np.ndarray, res: float) -> np.ndarray:
    """Unit vectors perpendicular to the gradient of a distance field (the nearest border's tangent)."""
    gy, gx = np.gradient(distance, res)
    norm = np.hypot(gx, gy)
    norm[norm < 1e-9] = 1.0
    return np.stack([-gy / norm, gx / norm], axis=-1)


# ---------------------------------------------------------------- exact scalar primitives (tuples)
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


def polygon_distance(poly: tuple[Point, ...], point: Point) -> float:
    """Minimum distance from ``point`` to a polygon (0 inside): the ``dist`` of Eq. (1)/(4)."""
    if contains_point(poly, point):
        return 0.0
    n = len(poly)
    return min(point_segment_distance(point, poly[i], poly[(i + 1) % n]) for i in range(n))
