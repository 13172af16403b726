"""Path generation for ``to`` and its relatives (seed-spatial §4.2, §3.2, Table of skills.dsr.library).

Every generator has the signature ``(ctx, reference_ids, *, ssr=None)`` and appends drive steps to
the plan context. The goal field is the post-condition's semantic field × robot safety × person
safety (Fig. 9.2b: "Come to me" = at(user) × person safety × robot safety). Constraints that name a
place ("enter my room") refine the goal field when they overlap it enough, else the path passes
through them first (an intermediate condition).
"""
from __future__ import annotations

import numpy as np

from skills import pragmatic
from skills.fields import field as make_field, normalise_ssr, reference_entity
from skills.planning.context import PlanContext
from skills.planning.costs import region_mask
from skills.planning.types import PlanningError

REFINE_SHARE = 0.5  # a place constraint refines the goal if it keeps half the goal's best value


def phrase(ctx: PlanContext, ssr: str, refs) -> str:
    sp = ctx.scene.speaker()
    names = ["you" if sp is not None and r == sp.id else reference_entity(ctx.scene, r, ctx.robot_pose).name
             for r in refs]  # the robot speaks: the user is "you", never "me"
    target = " and ".join(f"the {n}" if n not in ("me", "you") else n for n in names)
    word = {"at": "to", "near": "near", "away_from": "away from", "in": "into", "on": "onto", "out": "out of",
            "between": "between", "left_of": "left of", "right_of": "right of",
            "in_front_of": "in front of", "behind": "behind"}.get(ssr, ssr)
    return f"{word} {target}"


def pragmatic_goal(ctx: PlanContext) -> np.ndarray:
    """Robot safety × person safety (§9.2), computed once per plan with the costs."""
    if ctx.costs.goal_pragmatic is not None:
        return ctx.costs.goal_pragmatic
    g = pragmatic.robot_safety(ctx.grid, ctx.costs.dist_obstacle)
    if ctx.people:
        g = g * pragmatic.person_safety(ctx.grid, ctx.people.values())
    return g


def goal_leg(ctx: PlanContext, values: np.ndarray, *, what: str, variant: str, policy: str = "max",
             depth=None, face=None, restrict=None):
    """Choose the goal cells from ``values`` and drive to the nearest of them."""
    return ctx.go(values, what=what, variant=variant, policy=policy, depth=depth, face=face, restrict=restrict)


def _face_point(ctx: PlanContext, refs, ssr: str):
    """Face the reference at the end of a leg to furniture or people (rooms: keep the heading)."""
    x = reference_entity(ctx.scene, refs[0], ctx.robot_pose)
    if x.kind == "room" or ssr in ("in", "away_from", "out", "between"):
        return None
    return tuple(x.centroid)


def apply_place_constraints(ctx: PlanContext, values: np.ndarray) -> np.ndarray:
    """Refine the goal with place constraints that overlap it; drive through the others first."""
    free = ctx.free
    for c, f in ctx.costs.goal_constraints:
        cv = f.on_grid(ctx.grid)
        region = region_mask(ctx.scene, ctx.grid, c)
        if region is not None:  # holds only inside its region: no say over a goal outside it
            cv = np.where(region, cv, 1.0)
        if c.ssr and normalise_ssr(c.ssr) == "in" and c.reference:
            # "Enter my room": at least one robot width inside, not on the threshold (P2).
            cv = cv * (ctx.grid.depth_in(reference_entity(ctx.scene, c.reference[0])) >= ctx.scene.robot_width)
        refined = values * cv
        best = float(np.max(values[free], initial=0.0))
        if float(np.max(refined[free], initial=0.0)) >= REFINE_SHARE * best > 0:
            values = refined
        else:
            what = "through there" if not c.reference else phrase(ctx, normalise_ssr(c.ssr or "in"), c.reference)
            goal_leg(ctx, cv * pragmatic_goal(ctx), what=what, variant="via", policy="sequence")
    return values


def walled_distance(ctx: PlanContext, x) -> np.ndarray | None:
    return walled_distance_on(ctx.grid, ctx.graph, x)


def walled_distance_on(grid, graph, x) -> np.ndarray | None:
    """Distance to x measured through free space from x's own room (cached per grid).

    Inside the room it is the straight-line distance of Eq. (4); outside, the straight-line distance
    of the nearest in-room approach plus the path length from there. None when x has no room.
    """
    room = x.id if x.kind == "room" else x.room
    if room is None or not grid.scene.has(room) or x.id == "robot":
        return None

    def build():
        d = grid.distance_to(x)
        region = grid.inside(room) & grid.free
        if not np.any(region):
            return d
        dmin = float(np.min(d[region]))
        src = np.argwhere(region & (d <= dmin + 0.15))
        res = graph.solve([tuple(c) for c in src], graph.length)
        return np.where(grid.inside(room), d, dmin + res.dist)
    return grid.cached(("walled_distance", x.id, x.position, room), build)


def semantic_goal(ctx: PlanContext, rel: str, reference_ids) -> np.ndarray:
    """The post-condition field on the grid; at/near measure distance around walls (ours, see below).

    Eq. (4) takes the straight-line distance, which in a home lets the far side of a wall count as
    "at the kitchen" (0.9 a hand's breadth behind it). For planning goals we therefore measure at/near
    through free space from the reference's room; grounding and classification keep Eq. (4).
    """
    f = make_field(ctx.scene, rel, reference_ids, robot_pose=ctx.robot_pose)
    if rel in ("at", "near") and len(reference_ids) == 1:
        x = reference_entity(ctx.scene, reference_ids[0], ctx.robot_pose)
        d = walled_distance(ctx, x)
        if d is not None:
            key = ("walled_field", x.id, x.position, f.sigma)
            return ctx.grid.cached(key, lambda: np.exp(-(d ** 2) / (2.0 * f.sigma ** 2)))
    return f.on_grid(ctx.grid)


def plan_to(ctx: PlanContext, reference_ids, *, ssr: str | None = None, variant: str = "to",
            final: bool = True):
    rel = normalise_ssr(ssr or "at")
    values = semantic_goal(ctx, rel, reference_ids) * pragmatic_goal(ctx)
    if final:
        values = apply_place_constraints(ctx, values)
    ctx.goal_field = values
    x = reference_entity(ctx.scene, reference_ids[0], ctx.robot_pose)
    depth = ctx.grid.depth_in(x) if (x.kind == "room" and rel in ("at", "in")) else None
    policy = "nearest_95" if rel == "away_from" else "max"
    step = goal_leg(ctx, values, what=phrase(ctx, rel, reference_ids), variant=variant, policy=policy,
                    depth=depth, face=_face_point(ctx, reference_ids, rel))
    ctx.variants.append(variant)
    return step


def plan_from(ctx: PlanContext, reference_ids, *, ssr=None):
    """from(x) = {pre: at(x)}: reach x first if needed, then leave it by about a metre."""
    x = reference_entity(ctx.scene, reference_ids[0], ctx.robot_pose)
    at = make_field(ctx.scene, "at", reference_ids)
    if float(at(np.array([ctx.position]))[0]) < 0.8:
        ctx.in_sequence, saved = True, ctx.in_sequence
        goal_leg(ctx, at.on_grid(ctx.grid) * pragmatic_goal(ctx), what=phrase(ctx, "at", reference_ids),
                 variant="to", depth=ctx.grid.depth_in(x) if x.polygon is not None else None)
        ctx.in_sequence = saved
    away = make_field(ctx.scene, "away_from", reference_ids, sigma=ctx.scene.robot_width)
    values = away.on_grid(ctx.grid) * pragmatic_goal(ctx)
    ctx.goal_field = values
    goal_leg(ctx, values, what=phrase(ctx, "away_from", reference_ids), variant="from", policy="nearest_95")
    ctx.variants.append("from")


def plan_via(ctx: PlanContext, reference_ids, *, ssr=None):
    """via(x) = {int: at(x)}: the nearest point well inside x's at-field (expedient to)."""
    saved, ctx.in_sequence = ctx.in_sequence, True
    plan_to(ctx, reference_ids, ssr="at", variant="via")
    ctx.in_sequence = saved


def plan_toward(ctx: PlanContext, reference_ids, *, ssr=None):
    """toward(x): head for x and stop once the distance to it has halved (no arrival needed)."""
    x = reference_entity(ctx.scene, reference_ids[0], ctx.robot_pose)
    d = ctx.grid.distance_to(x)
    d0 = float(d[ctx.cell])
    if d0 <= ctx.scene.robot_width:
        raise PlanningError(f"I'm already at the {x.name}.")
    limit = max(d0 / 2.0, ctx.scene.robot_width)
    values = np.where(d <= limit, 1.0, np.exp(-((d - limit) ** 2) / (2 * ctx.scene.robot_width ** 2)))
    values = values * pragmatic_goal(ctx)
    ctx.goal_field = values
    ctx.go(values, what=f"toward the {x.name}", variant="toward", policy="nearest_95")
    ctx.variants.append("toward")


def plan_past(ctx: PlanContext, reference_ids, *, ssr=None):
    """past(x): come near x (intermediate), then end two robot widths beyond it, seen from the start."""
    x = reference_entity(ctx.scene, reference_ids[0], ctx.robot_pose)
    start = np.asarray(ctx.position)
    c = x.centroid
    near = make_field(ctx.scene, "near", reference_ids).on_grid(ctx.grid) * pragmatic_goal(ctx)
    saved, ctx.in_sequence = ctx.in_sequence, True
    goal_leg(ctx, near, what=f"past the {x.name}", variant="past")
    ctx.in_sequence = saved
    u = c - start
    u = u / (float(np.hypot(*u)) or 1.0)
    ahead = ((ctx.grid.xs - c[0]) * u[0] + (ctx.grid.ys - c[1]) * u[1]) / (2.0 * ctx.scene.robot_width)
    beyond = np.clip(ahead, 0.0, 1.0)  # on the far side of x from where the robot started
    wide = make_field(ctx.scene, "near", reference_ids, sigma=2 * 2.5 * ctx.scene.robot_width).on_grid(ctx.grid)
    values = beyond * wide * pragmatic_goal(ctx)
    ctx.goal_field = values
    goal_leg(ctx, values, what=f"past the {x.name}", variant="past", policy="nearest_95")
    ctx.variants.append("past")
