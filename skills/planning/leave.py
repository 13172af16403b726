"""Leaving a room: "leave the kitchen", "go out of the study", "exit the bedroom".

The out-field of a room (seed-spatial §3) is 1 everywhere outside it, so its maximum can lie
across the house. A person who is asked to leave a room steps out through the nearest exit and
stops there, so the goal is the nearest cell (by path cost) in another room that lies
``CLEAR_OF_DOOR_M`` beyond the room's walls (the whole base is through the doorway), preferring,
within ``LOCAL_BAND_M`` of path beyond that nearest cell, cells that keep clear of walls and
furniture. Outside the room already, nothing needs doing.
"""
from __future__ import annotations

import numpy as np

from skills import pragmatic
from skills.planning.context import PlanContext
from skills.planning.types import PlanningError

CLEAR_OF_DOOR_M = 0.25  # beyond the robot's radius: the base centre this far past the wall line
SAFE_FRACTION = 0.6  # prefer cells at least this safe (robot safety) among those just outside


LOCAL_BAND_M = 1.0  # path cost beyond the nearest way out within which a safer stop is preferred


def plan_leave(ctx: PlanContext, room_id: str) -> None:
    room = ctx.scene.get(room_id)
    if ctx.grid.room_of(ctx.position) != room_id:
        ctx.variants.append("already_out")
        return
    grid = ctx.grid
    outside = (grid.room_label >= 0) & ~grid.inside(room)
    out = ctx.free & ctx.reach() & outside & (grid.distance_to(room) >= grid.robot_radius + CLEAR_OF_DOOR_M)
    if not np.any(out):
        raise PlanningError(f"I can't find a way out of the {room.name}.")
    dist = ctx.search().dist
    nearest = float(np.min(dist[out]))
    local = out & (dist <= nearest + LOCAL_BAND_M)
    safe = pragmatic.robot_safety(grid, ctx.costs.dist_obstacle)
    goal = local & (safe >= SAFE_FRACTION * float(np.max(safe[local])))
    ctx.goal_field = goal.astype(float)
    ctx.go_to_mask(goal, "out", what=f"out of the {room.name}")
    ctx.variants.append("out")
