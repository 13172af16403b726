"""Pick, place, put down and hand over as plan legs (seed-spatial §11, §7.6).

Pick: drive to the maximum of the grasp field in reachable free space, facing the object.
Place: the placement procedure of :mod:`skills.manipulation.placement` from the robot's cell.
Put down: the best placement within reach of where the robot stands (no driving).
Hand over: to(person) with person safety, then a handover step.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from skills.fields import FieldError, field as make_field
from skills.fields.base import Constant
from skills.manipulation.grasp import wall_clear_from
from skills.manipulation import REACH_M, furniture_at, grasp_field, placement_field, placement_targets
from skills.planning.context import EMPTY_FIELD, UNREACHABLE_FRACTION, PlanContext
from skills.planning.path_to import phrase, plan_to
from skills.planning.person_spot import go_to_seated, is_seated
from skills.planning.reach import BASE_MARGIN_M, grasp_bases, why_unreachable
from skills.planning.types import PlanningError, Step
from skills.pragmatic import placement_surfaces


def _object(ctx: PlanContext, object_id: str):
    try:
        obj = ctx.scene.get(object_id)
    except Exception:
        raise PlanningError(f"I don't know the object \"{object_id}\".") from None
    if obj.kind != "mobile":
        raise PlanningError(f"I can't pick up the {obj.name}; it doesn't move.")
    return obj


def plan_pick(ctx: PlanContext, object_id: str) -> None:
    """Drive to the nearest base position from which the arm reaches the object (any free side of
    its support, ``skills.planning.reach``), face it, pick it up."""
    obj = _object(ctx, object_id)
    found = grasp_bases(ctx, obj)
    if found is None:
        raise PlanningError(why_unreachable(ctx, obj))
    ctx.go_to_mask(found[1], "grasp", what=f"to the {obj.name}", face=obj.position)
    x, y = ctx.position
    ctx.steps.append(Step("pick", goal=(x, y, ctx.heading), object_id=obj.id))
    ctx.variants.append("pick")


def _others(ctx: PlanContext, object_id: str):
    return [e.position for e in ctx.scene.of_kind("mobile") if e.id != object_id and e.position is not None]


def plan_place(ctx: PlanContext, object_id: str, ssr: str | None, reference_ids) -> None:
    obj = _object(ctx, object_id)
    rel = ssr or "at"
    if rel in ("at", "near") and ctx.scene.has(reference_ids[0]) and ctx.scene.get(reference_ids[0]).kind == "room":
        # "Take the cup to the kitchen": at(room) reaches through the walls a few centimetres,
        # which would let the bathroom counter next door qualify; an object taken to a room goes in it.
        rel = "in"
    try:
        semantic = make_field(ctx.scene, rel, reference_ids, robot_pose=ctx.robot_pose)
    except FieldError as exc:
        raise PlanningError(exc.reason) from exc
    reachable_free = ctx.reach()
    values = placement_field(ctx.grid, semantic, rel, reachable_free, _others(ctx, object_id))
    values = _constrained_placement(ctx, values)
    anywhere = semantic.on_grid(ctx.grid) * placement_surfaces(ctx.grid, rel)
    what = f"to put the {obj.name} {phrase(ctx, rel, reference_ids)}"
    if float(anywhere.max(initial=0.0)) < EMPTY_FIELD:
        raise PlanningError(f"There is nowhere {what}.")
    if float(values.max(initial=0.0)) < UNREACHABLE_FRACTION * float(anywhere.max()):
        raise PlanningError(f"I can't reach anywhere {what}.")
    ctx.goal_field = values
    # a base that keeps a margin from the furniture first (the bumper stays clear), else any
    roomy = reachable_free & (ctx.costs.dist_obstacle > ctx.grid.robot_radius + BASE_MARGIN_M)
    bases, (pi, pj) = placement_targets(ctx.grid, values, roomy)
    if not np.any(bases):
        bases, (pi, pj) = placement_targets(ctx.grid, values, reachable_free)
    if not np.any(bases):
        raise PlanningError(f"I can't reach anywhere {what}.")

    def place_point(cell):
        return ctx.grid.point_of((int(pi[cell]), int(pj[cell])))
    ctx.go_to_mask(bases, "place", what=what, face_at=place_point)
    _place_step(ctx, obj.id, place_point(ctx.cell))


def _constrained_placement(ctx: PlanContext, values: np.ndarray) -> np.ndarray:
    """Shape the placement field by the instruction's place constraints (seed §8.6 run 2: "put the
    Tylenol between the couch and the tv" adds that field to the placement, not just to the path).

    A constraint that leaves no placement worth the name (below ``EMPTY_FIELD``) is ignored here and
    still acts on the path, so "… but stay in the kitchen" never makes a placement impossible.
    """
    for c, f in ctx.costs.goal_constraints:
        refined = values * f.on_grid(ctx.grid)
        if float(refined.max(initial=0.0)) >= EMPTY_FIELD:
            values = refined / float(refined.max())
    return values


def _place_step(ctx: PlanContext, object_id: str, point) -> None:
    x, y = ctx.position
    ctx.steps.append(Step("place", goal=(x, y, ctx.heading), object_id=object_id,
                          place_point=(float(point[0]), float(point[1])),
                          target_furniture=furniture_at(ctx.scene, point, ctx.grid)))
    ctx.variants.append("place")


def plan_put_down(ctx: PlanContext, object_id: str) -> None:
    """Set the object down at the best point within reach of where the robot stands."""
    x, y = ctx.position
    d = np.hypot(ctx.grid.xs - x, ctx.grid.ys - y)
    in_reach = (d <= REACH_M) & (d >= ctx.scene.robot_radius + 0.1)
    values = placement_field(ctx.grid, Constant(1.0), None, np.zeros(ctx.grid.shape, bool) | _cell_mask(ctx),
                             _others(ctx, object_id))
    values = np.where(in_reach & wall_clear_from(ctx.grid, (x, y)), values, 0.0)  # not through a wall
    if float(values.max(initial=0.0)) < EMPTY_FIELD:
        raise PlanningError("There is nowhere in reach to put it down.")
    best = float(values.max())
    front = np.cos(np.arctan2(ctx.grid.ys - y, ctx.grid.xs - x) - ctx.heading)
    cand = values >= 0.9 * best
    i, j = divmod(int(np.argmax(np.where(cand, front, -np.inf))), ctx.grid.width)
    ctx.goal_field = values
    point = ctx.grid.point_of((i, j))
    heading = math.atan2(point[1] - y, point[0] - x)
    if abs(math.remainder(heading - ctx.heading, 2 * math.pi)) > 0.2:
        ctx.turn_to(heading)
    _place_step(ctx, object_id, point)


def plan_put_back(ctx: PlanContext, object_id: str, point) -> None:
    """Return the object to the exact spot it was taken from: drive to a base from which the arm
    reaches that point (any free side of its support), face it, place it there."""
    obj = _object(ctx, object_id)
    spot = replace(obj, position=(float(point[0]), float(point[1])))
    found = grasp_bases(ctx, spot)
    if found is None:
        raise PlanningError(why_unreachable(ctx, spot).replace(f"reach the {obj.name}",
                                                                f"reach the spot I took the {obj.name} from", 1))
    ctx.go_to_mask(found[1], "put_back", what=f"back to where the {obj.name} was", face=spot.position)
    ctx.variants.append("put_back")
    _place_step(ctx, obj.id, spot.position)


def _cell_mask(ctx: PlanContext) -> np.ndarray:
    m = np.zeros(ctx.grid.shape, bool)
    m[ctx.cell] = True
    return m


def plan_handover(ctx: PlanContext, object_id: str, person_id: str) -> None:
    person = ctx.scene.get(person_id) if ctx.scene.has(person_id) else None
    if person is None or person.kind != "person":
        raise PlanningError(f"I don't know who \"{person_id}\" is.")
    if is_seated(ctx, person_id):
        go_to_seated(ctx, person_id)
    else:
        plan_to(ctx, [person_id], ssr="at", variant="to")
    x, y = ctx.position
    ctx.steps.append(Step("handover", goal=(x, y, ctx.heading), object_id=object_id, person_id=person.id))
    ctx.variants.append("handover")
