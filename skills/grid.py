"""The planning grid: occupancy from walls and furniture, configuration space, cached distances.

Built once per scene and resolution. Cell (i, j) has its centre at x = (j + 0.5)·res,
y = (i + 0.5)·res (rows go north). Walls are rasterised ``WALL_THICKNESS_M`` thick; cells outside
every room are occupied. The configuration space keeps cells farther than the robot radius from
any obstacle (seed-spatial §18.2, §18.5). Per-entity distance grids are computed on first use with
exact vectorised geometry and cached.
"""
from __future__ import annotations

import math

import cv2
import numpy as np
from scipy import ndimage

from skills import geometry as geo
from skills.geometry import _geom_key, entity_depth, entity_distance, tangent_of
from skills.scene import DOOR_TYPE, WALL_ID, Entity, Scene, SceneError

WALL_THICKNESS_M = 0.10


def _clipped_floor(v: float, n: int) -> int:
    """``int(clip(floor(v), 0, n - 1))`` in plain floats (a planner computes a few per plan; numpy's
    scalar calls cost microseconds each). ±inf clip to the ends; NaN raises as before."""
    if v != v:
        raise ValueError("cannot convert float NaN to integer")
    if v >= n:
        return n - 1
    return max(math.floor(v), 0) if v > -math.inf else 0


class Grid:
    """Occupancy, free configuration space and cached distance transforms for one scene."""

    def __init__(self, scene: Scene, resolution: float | None = None) -> None:
        res = float(resolution or scene.resolution)
        if res <= 0:
            raise SceneError(f"grid resolution must be positive, got {res}")
        self.scene = scene
        self.static_key = scene.static_key()
        self.resolution = res
        self.robot_radius = scene.robot_radius
        self.width = max(1, int(round(scene.size[0] / res)))
        self.height = max(1, int(round(scene.size[1] / res)))
        self.shape = (self.height, self.width)
        xs = (np.arange(self.width) + 0.5) * res
        ys = (np.arange(self.height) + 0.5) * res
        gx, gy = np.meshgrid(xs, ys)
        self.xs, self.ys = gx, gy
        self.points = np.stack([gx.ravel(), gy.ravel()], axis=1)  # (H*W, 2) cell centres
        self._cache: dict = {}
        self.room_ids: tuple[str, ...] = tuple(r.id for r in scene.rooms)
        self.room_label = self._rasterise_rooms()
        self.occupied = self._occupancy()
        self.dist_obstacle = ndimage.distance_transform_edt(~self.occupied) * res  # m
        self.free = self.dist_obstacle > self.robot_radius  # configuration space
        self._components = cv2.connectedComponents(self.free.astype(np.uint8), connectivity=8)[1]

    # ----- coordinates -------------------------------------------------------------------------
    def cell_of(self, point) -> tuple[int, int]:
        """(row, col) of the cell containing a point, clipped to the grid."""
        x, y = float(point[0]), float(point[1])
        return _clipped_floor(y / self.resolution, self.height), _clipped_floor(x / self.resolution, self.width)

    def point_of(self, cell) -> tuple[float, float]:
        i, j = int(cell[0]), int(cell[1])
        return ((j + 0.5) * self.resolution, (i + 0.5) * self.resolution)

    def nearest_free(self, point, free: np.ndarray | None = None) -> tuple[int, int]:
        """The free cell nearest to a point (the point's own cell when it is free)."""
        free = self.free if free is None else free
        i, j = self.cell_of(point)
        if free[i, j]:
            return i, j
        ii, jj = np.nonzero(free)
        if len(ii) == 0:
            raise SceneError("the grid has no free space")
        p = np.asarray(point, dtype=float)
        k = int(np.argmin((self.xs[ii, jj] - p[0]) ** 2 + (self.ys[ii, jj] - p[1]) ** 2))
        return int(ii[k]), int(jj[k])

    def room_of(self, point) -> str | None:
        """Id of the room whose cells contain a point (grid lookup; None outside every room)."""
        k = int(self.room_label[self.cell_of(point)])
        return self.room_ids[k] if k >= 0 else None

    def component_of(self, cell) -> np.ndarray:
        """Mask of free cells connected to a cell (empty if the cell is not free)."""
        lab = self._components[cell[0], cell[1]]
        return (self._components == lab) & self.free if lab else np.zeros(self.shape, bool)

    # ----- per-entity caches -------------------------------------------------------------------
    def distance_to(self, entity: Entity | str) -> np.ndarray:
        """(H, W) minimum distance (m) from each cell centre to an entity; 0 inside it."""
        e = self._entity(entity)
        key = ("dist", _geom_key(e))
        if key not in self._cache:
            self._cache[key] = entity_distance(e, self.points).reshape(self.shape)
        return self._cache[key]

    def inside(self, entity: Entity | str) -> np.ndarray:
        """(H, W) bool: cell centre inside the entity's polygon (rooms, furniture)."""
        e = self._entity(entity)
        key = ("in", _geom_key(e))
        if key not in self._cache:
            if e.polygon is None:
                mask = np.zeros(self.shape, bool)
            elif e.kind == "room" and e.id in self.room_ids:
                mask = self.room_label == self.room_ids.index(e.id)
            else:
                mask = np.zeros(self.shape, bool)
                sl = self._bbox(e)
                if sl is not None:
                    pts = np.stack([self.xs[sl].ravel(), self.ys[sl].ravel()], axis=1)
                    mask[sl] = geo.inside_polygon(pts, e.poly).reshape(self.xs[sl].shape)
            self._cache[key] = mask
        return self._cache[key]

    def depth_in(self, entity: Entity | str) -> np.ndarray:
        """(H, W) distance (m) to the entity's boundary for cells inside it, 0 outside."""
        e = self._entity(entity)
        key = ("depth", _geom_key(e))
        if key not in self._cache:
            depth = np.zeros(self.shape)
            sl = self._bbox(e) if e.polygon is not None else None
            if sl is not None:
                pts = np.stack([self.xs[sl].ravel(), self.ys[sl].ravel()], axis=1)
                depth[sl] = entity_depth(e, pts).reshape(self.xs[sl].shape)
            self._cache[key] = depth
        return self._cache[key]

    def _bbox(self, e: Entity):
        """Row/column slices of the cells whose centres may lie inside the entity's polygon."""
        poly = e.poly
        j0 = max(0, int(np.floor(poly[:, 0].min() / self.resolution)))
        j1 = min(self.width, int(np.ceil(poly[:, 0].max() / self.resolution)) + 1)
        i0 = max(0, int(np.floor(poly[:, 1].min() / self.resolution)))
        i1 = min(self.height, int(np.ceil(poly[:, 1].max() / self.resolution)) + 1)
        if j1 <= j0 or i1 <= i0:
            return None
        return (slice(i0, i1), slice(j0, j1))

    def wall_tangent(self) -> np.ndarray:
        """(H, W, 2) unit tangent of the nearest wall (for ``along``), from the distance gradient."""
        key = ("tangent", WALL_ID)
        if key not in self._cache:
            self._cache[key] = tangent_of(self.distance_to(WALL_ID), self.resolution)
        return self._cache[key]

    def tangent(self, entity: Entity | str) -> np.ndarray:
        e = self._entity(entity)
        key = ("tangent", _geom_key(e))
        if key not in self._cache:
            self._cache[key] = tangent_of(_outside_distance(self, e), self.resolution)
        return self._cache[key]

    def cached(self, key, build):
        """Memoise an arbitrary derived array on this grid."""
        if key not in self._cache:
            self._cache[key] = build()
        return self._cache[key]

    def _entity(self, entity: Entity | str) -> Entity:
        return self.scene.get(entity) if isinstance(entity, str) else entity

    # ----- construction ------------------------------------------------------------------------
    def _rasterise_rooms(self) -> np.ndarray:
        label = np.full(self.shape, -1, dtype=np.int32)
        for k, r in enumerate(self.scene.rooms):
            mask = geo.inside_polygon(self.points, r.poly).reshape(self.shape)
            label[mask & (label < 0)] = k
        return label

    def _occupancy(self) -> np.ndarray:
        occ = np.zeros(self.shape, bool)
        if self.room_ids:
            occ |= self.room_label < 0
        if self.scene.walls:
            occ |= self.distance_to(WALL_ID) <= WALL_THICKNESS_M / 2.0
        for d in self.scene.doors:
            if d.closed:
                occ |= geo.distance_to_segments(self.points, np.asarray([d.segment])).reshape(self.shape) \
                    <= WALL_THICKNESS_M / 2.0
        for e in self.scene.of_kind("static"):
            if e.polygon is not None and e.type != DOOR_TYPE:
                occ |= self.inside(e) | (self.distance_to(e) <= self.resolution * 0.5)
        occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
        return occ


def _outside_distance(grid: Grid, e: Entity) -> np.ndarray:
    return grid.distance_to(e) - grid.depth_in(e)
