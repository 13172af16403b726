"""Pragmatic fields: the unvoiced constraints that accompany instructions (seed-spatial §12).

- Robot safety (§9.2): 1 beyond T = 2·robot radius from obstacles, exp(-(d-T)²/2σ²) below
  (σ = robot radius, our choice; the seed gives none).
- Person safety (§9.2): the same form on the distance to a person, T = 0.8 m (a personal-space
  radius, our choice).
- Placement (§7.6.3): weighted surfaces (Fig. 7.12a), away from surface edges, away from objects.
- Visibility (§7.4.3, Fig. 7.9): cells of the viewer's room in line of sight over the walls.
All grid functions return (H, W) arrays in [0, 1].
"""
from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from skills.grid import Grid
from skills.scene import OBJECT_RADIUS_M, Entity

PERSON_SAFETY_M = 0.8
EDGE_MARGIN_M = 0.08  # placement keeps this far inside a surface's edge
OBJECT_CLEARANCE_M = 0.10  # placement keeps this far from objects already there

# Fig. 7.12a weights each surface; these are ours (the figure's grey levels are not given).
SURFACE_WEIGHTS = {"counter": 1.0, "table": 1.0, "desk": 1.0, "shelf": 0.9, "bookcase": 0.9,
                   "nightstand": 0.9, "dresser": 0.9, "cabinet": 0.9, "sink": 0.6, "stove": 0.4,
                   "bed": 0.4, "couch": 0.4, "sofa": 0.4, "chair": 0.3, "bin": 0.5}
FLOOR_WEIGHT = 0.05  # the floor is a last resort, never preferred over a surface nearby


def point_distance(grid: Grid, window, x: float, y: float) -> np.ndarray:
    """Distance (m) from (x, y) to the centres of the cells of ``window`` (row, column slices).

    sqrt(dx² + dy²), not np.hypot: hypot's overflow-safe libm call costs ~20 ns a cell, and these
    windows (people, discs, objects) are computed on every plan. Every windowed field and its
    whole-grid reference use this one function, so they agree bit for bit.
    """
    dx = grid.xs[window] - x
    dy = grid.ys[window] - y
    return np.sqrt(dx * dx + dy * dy)


def safety(distance: np.ndarray, threshold: float, sigma: float) -> np.ndarray:
    """1 for d ≥ T, Gaussian exp(-(d-T)²/2σ²) below (the safety-field form of §9.2)."""
    d = np.asarray(distance, dtype=float)
    return np.where(d >= threshold, 1.0, np.exp(-((d - threshold) ** 2) / (2.0 * sigma ** 2)))


def robot_safety(grid: Grid, dist_obstacle: np.ndarray | None = None) -> np.ndarray:
    """Robot safety field over the grid (from the grid's obstacle distance transform)."""
    d = grid.dist_obstacle if dist_obstacle is None else dist_obstacle
    r = grid.robot_radius
    return safety(d, 2.0 * r, r)


def person_safety(grid: Grid, people_positions, threshold: float = PERSON_SAFETY_M) -> np.ndarray:
    """Product of the person-safety fields of every person (1 far from everyone)."""
    out = np.ones(grid.shape)
    span = math.ceil(threshold / grid.resolution) + 1
    for x, y in people_positions:
        i, j = grid.cell_of((x, y))
        sl = (slice(max(0, i - span), i + span + 1), slice(max(0, j - span), j + span + 1))
        d = point_distance(grid, sl, x, y)
        out[sl] *= safety(d, threshold, threshold / 2.0)  # 1 beyond the window: d ≥ threshold there
    return out


def surface_weight(e: Entity, ssr: str | None = None) -> float:
    w = SURFACE_WEIGHTS.get(e.type, 0.8 if e.surface else 0.6)
    if e.receptacle and ssr == "in":
        w = 1.0
    return w


def placement_surfaces(grid: Grid, ssr: str | None = None) -> np.ndarray:
    """Weighted-surface pragmatic field (Fig. 7.12a) × away-from-edges, floor = FLOOR_WEIGHT.

    Furniture inside other furniture (a sink in a counter) overrides its parent where they overlap.
    """
    def build():
        out = np.where(grid.occupied, 0.0, FLOOR_WEIGHT)
        statics = [e for e in grid.scene.of_kind("static") if e.surface or e.receptacle]
        statics.sort(key=lambda e: e.parent is not None)  # children paint over parents
        for e in statics:
            depth = grid.depth_in(e)
            edge = np.clip(depth / EDGE_MARGIN_M, 0.0, 1.0)
            mask = grid.inside(e)
            out[mask] = surface_weight(e, ssr) * edge[mask]
        return out
    return grid.cached(("surfaces", ssr), build)


def away_from_objects(grid: Grid, positions, clearance: float = OBJECT_CLEARANCE_M) -> np.ndarray:
    """0 on an object already placed, rising to 1 at ``clearance`` from it."""
    out = np.ones(grid.shape)
    span = int(np.ceil((clearance + OBJECT_RADIUS_M) / grid.resolution)) + 1
    for x, y in positions:
        i, j = grid.cell_of((x, y))
        sl = (slice(max(0, i - span), i + span + 1), slice(max(0, j - span), j + span + 1))
        d = point_distance(grid, sl, x, y) - OBJECT_RADIUS_M
        out[sl] *= np.clip(d / clearance, 0.0, 1.0)
    return out


def visible_from(grid: Grid, viewer, candidates: np.ndarray) -> np.ndarray:
    """Mask of candidate cells in the viewer's room and in line of sight over the walls (§18.6)."""
    scene = grid.scene
    room = grid.room_of(viewer)
    mask = candidates.copy()
    if room is not None:
        mask &= grid.inside(room)
    ii, jj = np.nonzero(mask)
    if len(ii) == 0:
        return mask
    walls = grid.cached(("wallmask",), lambda: ndimage.binary_dilation(
        grid.distance_to("wall") <= 0.05) if scene.walls else np.zeros(grid.shape, bool))
    vx, vy = float(viewer[0]), float(viewer[1])
    px, py = grid.xs[ii, jj], grid.ys[ii, jj]
    n = int(np.ceil(np.max(np.hypot(px - vx, py - vy)) / (grid.resolution * 0.5))) + 1
    t = np.linspace(0.0, 1.0, n)[None, :]
    sx = vx + t * (px[:, None] - vx)
    sy = vy + t * (py[:, None] - vy)
    sj = np.clip((sx / grid.resolution).astype(int), 0, grid.width - 1)
    si = np.clip((sy / grid.resolution).astype(int), 0, grid.height - 1)
    blocked = walls[si, sj].any(axis=1)
    mask[ii[blocked], jj[blocked]] = False
    return mask
