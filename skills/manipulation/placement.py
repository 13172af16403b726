"""Placement planning with semantic × pragmatic fields (seed-spatial §11.2–11.3, Fig. 7.12).

1. placement(p) = semantic(p) × weighted surfaces (floor last) × away from surface edges × away
   from objects already there, over the workspace (points within reach of a reachable base cell);
2. suitable points: ≥ 90 % of the maximum;
3. brushfire from the suitable points out to the reach distance gives the base target cells;
4. the nearest base target by path cost (A*) wins; the object goes to its associated suitable point.
"""
from __future__ import annotations


import cv2
import numpy as np

from skills import pragmatic
from skills.fields import Field
from skills.grid import Grid
from skills.manipulation.grasp import REACH_M
from skills.scene import OBJECT_RADIUS_M, Scene

SUITABLE_FRACTION = 0.9  # §7.6.2: "all points with weight values ≥ 90 % of maximum"


def workspace(grid: Grid, reachable_free: np.ndarray, reach: float = REACH_M, box=None) -> np.ndarray:
    """Points the end effector reaches from some reachable base cell (over the cells of ``box``,
    row/column slices, when given).

    On a box the exact distance transform runs on the box widened by the reach: a base cell
    within reach of a box cell lies in it. OpenCV's float distances there may differ from the
    whole grid's by an ulp; the test ``d · res ≤ reach`` is the same unless a distance falls
    within 1e-4 of the reach without being whole (whole distances come out exact) — then the whole
    grid's transform decides.
    """
    if box is None:
        d = cv2.distanceTransform((~reachable_free).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        return d * grid.resolution <= reach
    h, w = reachable_free.shape
    m = int(np.ceil(reach / grid.resolution)) + 2
    i0, i1 = max(0, box[0].start - m), min(h, box[0].stop + m)
    j0, j1 = max(0, box[1].start - m), min(w, box[1].stop + m)
    d = cv2.distanceTransform((~reachable_free[i0:i1, j0:j1]).astype(np.uint8), cv2.DIST_L2,
                              cv2.DIST_MASK_PRECISE)
    d = d[box[0].start - i0:box[0].stop - i0, box[1].start - j0:box[1].stop - j0]
    near = np.abs(d - reach / grid.resolution) < 1e-4
    if np.any(near & (d != np.round(d))):
        return workspace(grid, reachable_free, reach)[box]
    return d * grid.resolution <= reach


def placement_field(grid: Grid, semantic: Field, ssr: str | None, reachable_free: np.ndarray,
                    other_objects) -> np.ndarray:
    """placement(p) over the workspace, 0 elsewhere (step 1 of the module docstring).

    Only the bounding box of semantic × surfaces > 0 can score, so the workspace and the
    away-from-objects factor are computed there alone (same products cell by cell).
    """
    values = semantic.on_grid(grid) * pragmatic.placement_surfaces(grid, ssr)
    rows = np.flatnonzero((values > 0).any(axis=1))
    if len(rows) == 0:  # nothing scores anywhere: the plain whole-grid product
        if other_objects:
            values = values * pragmatic.away_from_objects(grid, other_objects)
        return np.where(workspace(grid, reachable_free), values, 0.0)
    cols = np.flatnonzero((values > 0).any(axis=0))
    box = (slice(int(rows[0]), int(rows[-1]) + 1), slice(int(cols[0]), int(cols[-1]) + 1))
    v = values[box]
    if other_objects:
        v = v * _away_from_objects_in(grid, other_objects, box)
    out = np.zeros(values.shape)
    out[box] = np.where(workspace(grid, reachable_free, box=box), v, 0.0)
    return out


def _away_from_objects_in(grid: Grid, positions, box, clearance: float = pragmatic.OBJECT_CLEARANCE_M):
    """``pragmatic.away_from_objects`` over the cells of ``box`` only (same windows, same products)."""
    i0, j0 = box[0].start, box[1].start
    out = np.ones((box[0].stop - i0, box[1].stop - j0))
    span = int(np.ceil((clearance + OBJECT_RADIUS_M) / grid.resolution)) + 1
    for x, y in positions:
        i, j = grid.cell_of((x, y))
        r0, r1 = max(box[0].start, i - span), min(box[0].stop, i + span + 1)
        c0, c1 = max(box[1].start, j - span), min(box[1].stop, j + span + 1)
        if r0 >= r1 or c0 >= c1:
            continue
        sl = (slice(r0, r1), slice(c0, c1))
        d = pragmatic.point_distance(grid, sl, x, y) - OBJECT_RADIUS_M
        out[r0 - i0:r1 - i0, c0 - j0:c1 - j0] *= np.clip(d / clearance, 0.0, 1.0)
    return out


def furniture_at(scene: Scene, point, grid: Grid | None = None) -> str | None:
    """The innermost surface/receptacle furniture under a point (a sink before its counter)."""
    if grid is not None:
        cell = grid.cell_of(point)
        hits = [e for e in scene.of_kind("static") if e.polygon is not None and e.type != "door"
                and grid.inside(e)[cell]]
    else:
        from skills.geometry import inside_polygon

        pt = np.asarray(point, dtype=float).reshape(1, 2)
        hits = [e for e in scene.of_kind("static")
                if e.polygon is not None and e.type != "door" and inside_polygon(pt, e.poly)[0]]
    if not hits:
        return None
    hits.sort(key=lambda e: (e.parent is None, not e.receptacle))
    return hits[0].id


def placement_targets(grid: Grid, values: np.ndarray, base_ok: np.ndarray, reach: float = REACH_M):
    """Suitable points (≥ 90 % of the maximum), brushfire out to the reach distance.

    Returns the mask of base target cells and, for every cell within reach of a suitable point
    (every base target among them), the (row, col) index arrays of its nearest suitable point (the
    placement point associated with that base position); -1 farther away.

    The brushfire (OpenCV's 5×5 chamfer distance with labels) runs on the suitable points'
    bounding box widened by more than the reach: every suitable point lies in it, and no cell
    outside it is within reach (a chamfer distance is ≥ 0.98 of the Euclidean one), so distances
    and labels are those of the whole grid.
    """
    best = float(values.max(initial=0.0))
    suitable = values >= SUITABLE_FRACTION * best
    margin = int(np.ceil(reach / grid.resolution / 0.9)) + 1
    rows = np.flatnonzero(suitable.any(axis=1))
    cols = np.flatnonzero(suitable.any(axis=0))
    h, w = suitable.shape
    if len(rows) == 0:
        return np.zeros(suitable.shape, bool), (np.full(suitable.shape, -1), np.full(suitable.shape, -1))
    i0, i1 = max(0, int(rows[0]) - margin), min(h, int(rows[-1]) + margin + 1)
    j0, j1 = max(0, int(cols[0]) - margin), min(w, int(cols[-1]) + margin + 1)
    win = (slice(i0, i1), slice(j0, j1))
    sub = suitable[win]
    d, labels = cv2.distanceTransformWithLabels((~sub).astype(np.uint8), cv2.DIST_L2,
                                                cv2.DIST_MASK_PRECISE, labelType=cv2.DIST_LABEL_PIXEL)
    si, sj = np.nonzero(sub)
    lut_i = np.zeros(int(labels.max()) + 1, dtype=np.int64)
    lut_j = np.zeros_like(lut_i)
    lut_i[labels[si, sj]], lut_j[labels[si, sj]] = si + i0, sj + j0
    wi, wj = lut_i[labels], lut_j[labels]
    # The arm does not reach through walls: a base must stand in the room of its placement point.
    same_room = grid.room_label[win] == grid.room_label[wi, wj]
    bases = np.zeros(suitable.shape, bool)
    bases[win] = base_ok[win] & same_room & (d * grid.resolution <= reach)
    ii, jj = np.full(suitable.shape, -1, dtype=np.int64), np.full(suitable.shape, -1, dtype=np.int64)
    ii[win], jj[win] = wi, wj
    return bases, (ii, jj)
