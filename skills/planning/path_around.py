"""Path generation for ``around`` (seed-spatial §4.4, Algorithm 7.1, Fig. 7.9).

The search runs in a band of free space around x (cells within ``BAND_M`` of x's closest free
distance). From the robot it records the signed circumcentric value of every cell along its
search tree (Algorithm 7.1 without the absolute value). Where the wavefronts from the two sides
meet, neighbouring cells differ by about 360°: those are the meet points, and their existence is
360° connectivity.
- around₂ (full circle) with connectivity: to the nearest meet point, then a second search from
  there to the nearest meet point on the opposite side continuing the same way round.
- around₁, or around₂ without connectivity: to the nearest point whose circumcentric value reaches
  180° (else the maximum), i.e. the maximum of the post-condition.
- Visibility (P7): with the user, the robot and x in one room, the band keeps only cells in that
  room and in the user's line of sight ("Stay inside the room").
- around₃₄ (rotational): the robot turns in place by 180° / 360°.
"""
from __future__ import annotations

import math

import numpy as np

from skills import pragmatic
from skills.fields import reference_entity
from skills.geometry import _geom_key
from skills.planning.context import PlanContext, _argmax, _argmin
from skills.planning.path_to import goal_leg, pragmatic_goal
from skills.planning.search import load_extension
from skills.planning.types import PlanningError

BAND_M = 0.9  # how far beyond the closest free ring around x the path may swing out
MEET_DIFF = math.radians(270.0)  # neighbouring cells this far apart in signed angle are meet points


_ext = load_extension()


def meet_points(acc: np.ndarray) -> np.ndarray:
    """Cells (positive side) whose neighbour's signed angle differs by ≥ 270° (wavefronts meet).

    Unreached cells are NaN, and a comparison with NaN is false, so only pairs of reached cells
    can meet and only reached cells are marked.
    """
    meet = np.zeros(acc.shape, bool)
    if acc.ndim == 2 and acc.size:
        _ext.meet_points(acc.shape[1], np.ascontiguousarray(acc, dtype=float), MEET_DIFF, 1, meet)
    return meet


def around_band(ctx: PlanContext, x, visibility: bool | None = None):
    """(band, visibility used, box): the free band around x, with the visibility constraint when the
    user shares the robot's room, and row/column slices of a box holding it (None: not known)."""
    d = ctx.grid.distance_to(x)
    found = _band_in_box(ctx, x, d)
    if found is None:
        ring = ctx.free & (d > 0)
        if not np.any(ring):
            raise PlanningError(f"There is no room to go around the {x.name}.")
        dmin = float(np.min(d[ring]))
        band = ring & (d <= dmin + BAND_M)
        box = None
    else:
        band, box = found
    speaker = ctx.scene.speaker()
    user = ctx.people.get(speaker.id) if speaker is not None else None
    robot_room = ctx.grid.room_of(ctx.position)
    ref_room = x.id if x.kind == "room" else (x.room or ctx.grid.room_of(x.centroid))
    same_room = (user is not None and robot_room is not None and ctx.grid.room_of(user) == robot_room
                 and ref_room == robot_room)
    use_vis = same_room if visibility is None else (visibility and user is not None)
    if use_vis:
        band = pragmatic.visible_from(ctx.grid, user, band)  # (a subset: the box still holds it)
    return band, bool(use_vis), box


def _band_in_box(ctx: PlanContext, x, d: np.ndarray):
    """(band, box): the band from the walls-and-furniture band of x (cached per grid), or None.

    The plan's free space lies inside the grid's, so its closest free distance to x is at least
    the grid's, and equal when one of the grid's closest cells is still free; then the band is the
    grid's band within the plan's free space, inside the box of the grid's band. Otherwise (people
    block all of x's closest ring) None: the caller computes it on the whole grid.
    """
    def build():
        ring = ctx.grid.free & (d > 0)
        if not np.any(ring):
            return None
        dmin = float(np.min(d[ring]))
        static_band = ring & (d <= dmin + BAND_M)
        rows = np.flatnonzero(static_band.any(axis=1))
        cols = np.flatnonzero(static_band.any(axis=0))
        box = (slice(int(rows[0]), int(rows[-1]) + 1), slice(int(cols[0]), int(cols[-1]) + 1))
        closest = np.flatnonzero((ring & (d == dmin)).ravel())  # all inside the box
        in_box = static_band[box].copy()
        in_box.setflags(write=False)
        return closest, box, in_box
    static = ctx.grid.cached(("around_band_static", _geom_key(x)), build)
    if static is None:
        return None
    closest, box, in_box = static
    if not ctx.free.ravel()[closest].any():
        return None
    band = np.zeros(d.shape, bool)
    band[box] = ctx.free[box] & in_box
    return band, box


def plan_around(ctx: PlanContext, reference_ids, *, ssr=None, variant: str | None = None,
                visibility: bool | None = None):
    """around with pragmatics: around₂ when 360° connectivity exists, else around₁ (Table 8.4)."""
    x = reference_entity(ctx.scene, reference_ids[0], ctx.robot_pose)
    if variant in ("around_3", "around_4") or x.id == "robot":
        angle = math.pi if variant != "around_4" else 2 * math.pi
        x0, y0 = ctx.position
        from skills.planning.types import Step
        ctx.steps.append(Step("turn", goal=(x0, y0, float(math.remainder(ctx.heading + angle, 2 * math.pi))),
                              turn=angle, variant=variant or "around_3"))
        ctx.variants.append(variant or "around_3")
        return
    band, vis, band_box = around_band(ctx, x, visibility)
    ctx.goal_field = band  # (made float by the planner when asked for)
    if not band[ctx.cell]:
        goal_leg(ctx, band * pragmatic_goal(ctx), what=f"next to the {x.name}", variant="to", policy="sequence")
    key = ("around", x.id, vis)
    theta = _angles_about(ctx, x)
    # Every reached cell lies in the band or is the source: work in a box holding them (any such
    # box gives the same answers: row-major order within it is the grid's).
    box = _box_of(band, ctx.cell) if band_box is None else _box_with(band_box, ctx.cell)
    i0, j0 = box[0].start, box[1].start
    result, dist, acc = _band_search(ctx, x, band, key, theta, box)
    meets = meet_points(acc)
    want_full = variant in (None, "around_2")
    if want_full and np.any(meets):
        m1 = _argmin(dist, meets)
        ctx.drive(result, (i0 + m1[0], j0 + m1[1]), "around_2")
        second, dist2, acc2 = _band_search(ctx, x, band, key, theta, box)
        # Meet points lie on the positive side, where m1 was reached from: the same way round.
        meets2 = meet_points(acc2)
        if not np.any(meets2):
            raise PlanningError(f"I couldn't find a way all the way around the {x.name}.")
        m2 = _argmin(dist2, meets2)
        ctx.drive(second, (i0 + m2[0], j0 + m2[1]), "around_2")
        ctx.variants.append("around_2")
        return
    mag = np.abs(np.nan_to_num(acc, nan=0.0))
    reach = np.isfinite(acc) & band[box]
    half = reach & (mag >= math.pi - 1e-6)
    goal = _argmin(dist, half) if np.any(half) else _argmax(mag, reach)
    ctx.drive(result, (i0 + goal[0], j0 + goal[1]), "around_1")
    ctx.variants.append("around_1")


def _band_search(ctx: PlanContext, x, band, key, theta, box):
    """Dijkstra from the robot inside the band: (result, dist over the box, signed angle over the box).

    The search itself runs over the box (its arrays a tenth of the grid's) and sums the angles
    (each cell's parent's sum plus wrap(θ_cell − θ_parent)) as it settles cells.
    """
    result = ctx.search(restrict=band, key=key, theta=theta, box=box)
    return result, result.dist, result.acc


def _angles_about(ctx: PlanContext, x) -> np.ndarray | None:
    """The grid's angles about x's centroid for the compiled search to sum (cached per grid and x's
    geometry, which fixes the centroid)."""
    def build():
        c = x.centroid
        return np.arctan2(ctx.grid.ys - c[1], ctx.grid.xs - c[0])
    return ctx.grid.cached(("around_angles", _geom_key(x), x.segments), build)


def _box_of(mask: np.ndarray, cell) -> tuple[slice, slice]:
    """Row/column slices of the bounding box of ``mask``'s cells and ``cell``."""
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    i, j = int(cell[0]), int(cell[1])
    i0, i1 = (min(i, int(rows[0])), max(i, int(rows[-1]))) if len(rows) else (i, i)
    j0, j1 = (min(j, int(cols[0])), max(j, int(cols[-1]))) if len(cols) else (j, j)
    return slice(i0, i1 + 1), slice(j0, j1 + 1)


def _box_with(box, cell) -> tuple[slice, slice]:
    """``box`` grown to hold ``cell``."""
    i, j = int(cell[0]), int(cell[1])
    return (slice(min(box[0].start, i), max(box[0].stop, i + 1)), slice(min(box[1].start, j), max(box[1].stop, j + 1)))
