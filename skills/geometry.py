"""Vectorised plane geometry for fields: distances to polygons, segments and discs (metres).

Every function takes an (N, 2) array of points and works on all of them at once; no per-point
Python loops (whole-grid evaluation is vectorised).
"""
from __future__ import annotations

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
