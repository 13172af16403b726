"""Where to stand to talk to or hand something to a person, seated or standing.

A standing person is approached with the at-field × robot safety × person safety of Fig. 9.2b
("Come to me"). A seated or lying person cannot come forward and her seat is no place for the
robot, so the goal is the reachable free cell that is within hand-over reach of her, keeps clear of
the furniture, and lies in front of her (her heading) when her front is free: the hand-over spot.
``HANDOVER_REACH_M`` is the robot's arm (``ARM_REACH_M``, 1.00 m) plus about 0.35 m a seated older
adult reaches out from her body centre without leaning (a 0.6 m arm, elbow bent); ``agents.world``
checks the same figure. Spots that keep clear of the furniture by a margin come first, even a
little farther away: squeezing between a couch and its coffee table ends against the bumper.
"""
from __future__ import annotations

import math

import numpy as np

from skills import pragmatic
from skills.planning.context import EMPTY_FIELD, PlanContext
from skills.planning.types import PlanningError

HANDOVER_REACH_M = 1.35  # robot base centre to the person's centre
HANDOVER_PLAN_M = HANDOVER_REACH_M - 0.05  # what plans aim within (the follower's goal tolerance)
PREFERRED_DISTANCE_M = 0.75  # base centre to a seated person's centre when there is room
BASE_MARGIN_M = 0.05


def is_seated(ctx: PlanContext, person_id: str) -> bool:
    return ctx.scene.has(person_id) and ctx.scene.get(person_id).seated_on is not None


def go_to_seated(ctx: PlanContext, person_id: str, *, variant: str = "to") -> None:
    """Drive to the hand-over spot of a seated person and face her (module docstring)."""
    p = ctx.scene.get(person_id)
    x, y = ctx.people.get(person_id, p.position)
    grid = ctx.grid
    d = np.sqrt((grid.xs - x) ** 2 + (grid.ys - y) ** 2)
    reach = ctx.reach()
    near = reach & (d <= HANDOVER_PLAN_M)
    if not np.any(near):
        seat = ctx.scene.get(p.seated_on).name if ctx.scene.has(p.seated_on) else "seat"
        who = "you" if _is_speaker(ctx, person_id) else p.name
        raise PlanningError(f"I can't get close enough to {who} on the {seat}; "
                            f"nowhere I can stand is within {HANDOVER_REACH_M:.2f} m.")
    heading = p.heading if p.heading is not None else 0.0
    bearing = np.arctan2(grid.ys - y, grid.xs - x)
    front = 0.55 + 0.45 * np.cos(bearing - heading)
    closeness = np.exp(-((d - PREFERRED_DISTANCE_M) ** 2) / (2 * 0.25 ** 2))
    values = closeness * front * pragmatic.robot_safety(grid, ctx.costs.dist_obstacle)
    roomy = near & (ctx.costs.dist_obstacle > grid.robot_radius + BASE_MARGIN_M)
    cells = roomy if np.any(roomy) else near
    best = float(np.max(values[cells], initial=0.0))
    if best < EMPTY_FIELD:
        cells_mask = cells
    else:
        cells_mask = cells & (values >= 0.9 * best)
    ctx.goal_field = np.where(near, values, 0.0)
    ctx.go_to_mask(cells_mask, variant, what=f"to {p.name}", face=(x, y))
    ctx.variants.append(variant)


def _is_speaker(ctx: PlanContext, person_id: str) -> bool:
    sp = ctx.scene.speaker()
    return sp is not None and sp.id == person_id


def facing(ctx: PlanContext, point) -> float:
    return math.atan2(point[1] - ctx.position[1], point[0] - ctx.position[0])
