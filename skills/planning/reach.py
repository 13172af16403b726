"""Where the base can stand to reach an object, and, when nowhere, why not (seed-spatial §7.6.1).

A base position qualifies when it is reachable free space, within the arm's reach of the object
(``skills.manipulation.grasp``) and the arm's straight line to the object crosses nothing but the
object's support. Positions that keep ``BASE_MARGIN_M`` more than the robot's radius from every
obstacle come first (the path follower's goal tolerance, so the bumper does not touch the couch);
positions right at the edge of free space are the fall-back.

When no side works, :func:`why_unreachable` names the object, every side of its support that was
tried, and what blocked each: a wall, a piece of furniture, a person, something on the floor, the
distance beyond the arm's reach, or no way to get there.
"""
from __future__ import annotations

import math

import numpy as np

from skills.geometry import distance_to_polygon, distance_to_segments
from skills.manipulation.grasp import ARM_REACH_M, REACH_M, arm_clear, grasp_field
from skills.planning.context import EMPTY_FIELD, PlanContext
from skills.scene import PERSON_RADIUS_M, Entity

BASE_MARGIN_M = 0.05  # clearance beyond the robot radius preferred for a manipulation base
SIDE_NAMES = ("east", "north", "west", "south")


def support_of(ctx: PlanContext, obj: Entity) -> Entity | None:
    """The furniture under the object where it is now (its ``on``/``in`` may predate a move):
    ``placement.furniture_at`` read from a per-grid raster of its answers."""
    grid = ctx.grid

    def build():
        pieces = [e for e in grid.scene.of_kind("static") if e.polygon is not None and e.type != "door"]
        pieces.sort(key=lambda e: (e.parent is None, not e.receptacle))  # furniture_at's preference
        label = np.full(grid.shape, -1, dtype=np.int32)
        for k in range(len(pieces) - 1, -1, -1):  # the preferred piece is written last
            label[grid.inside(pieces[k])] = k
        return label, tuple(e.id for e in pieces)
    label, ids = grid.cached(("support_raster",), build)
    k = int(label[grid.cell_of(obj.position)])
    return ctx.scene.get(ids[k]) if k >= 0 and ctx.scene.has(ids[k]) else None


def allowed_mask(ctx: PlanContext, obj: Entity) -> np.ndarray:
    """Occupied cells the arm may pass over to the object: its support (with parent and children),
    or, on the floor, the object's own neighbourhood."""
    grid = ctx.grid
    support = support_of(ctx, obj)
    if support is None:
        return np.sqrt((grid.xs - obj.position[0]) ** 2 + (grid.ys - obj.position[1]) ** 2) <= 0.1
    ids = {support.id, support.parent} | {e.id for e in ctx.scene.of_kind("static") if e.parent == support.id}

    def build():
        mask = np.zeros(grid.shape, bool)
        for fid in ids:
            if fid and ctx.scene.has(fid):
                e = ctx.scene.get(fid)
                mask |= grid.inside(e) | (grid.distance_to(e) <= grid.resolution)
        return mask
    return grid.cached(("arm_allowed", tuple(sorted(i for i in ids if i))), build)  # furniture is static


def grasp_bases(ctx: PlanContext, obj: Entity) -> tuple[np.ndarray, np.ndarray] | None:
    """(grasp values, base cells worth driving to), or None when no base position reaches it."""
    g = grasp_field(ctx.grid, obj, ctx.free)
    reach = ctx.reach()
    g = g * arm_clear(ctx.grid, obj.position, allowed_mask(ctx, obj), candidates=(g > 0) & reach)
    roomy = ctx.costs.dist_obstacle > ctx.grid.robot_radius + BASE_MARGIN_M
    for ok in (reach & roomy, reach):
        best = float(np.max(g, where=ok, initial=0.0))
        if best >= EMPTY_FIELD:
            return g, ok & (g >= 0.5 * best)
    return None


# ----- explaining a failure -----------------------------------------------------------------------

def _side_name(normal) -> str:
    k = int(round(math.atan2(normal[1], normal[0]) / (math.pi / 2))) % 4
    return SIDE_NAMES[k]


def _blockers(ctx: PlanContext, points: np.ndarray, obj: Entity, support: Entity | None,
              movable_only: bool = False) -> list[str]:
    """What keeps the base from standing at each point (names in order of first appearance);
    ``movable_only``: people and things on the floor alone (the map's own layout allows it)."""
    scene, r = ctx.scene, ctx.grid.robot_radius
    things: list[tuple[str, np.ndarray]] = []
    if movable_only:
        pass
    elif scene.walls:
        things.append(("the wall", distance_to_segments(points, np.asarray(scene.walls, dtype=float))))
    for e in () if movable_only else scene.of_kind("static"):
        if e.polygon is None or e.type == "door" or (support is not None and e.id in (support.id, support.parent)):
            continue
        if support is not None and e.parent == support.id:
            continue
        things.append((f"the {e.name}", distance_to_polygon(points, e.poly)))
    for pid, (x, y) in ctx.people.items():
        name = scene.get(pid).name if scene.has(pid) else pid
        who = "you" if scene.speaker() is not None and scene.speaker().id == pid else name
        things.append((who, np.hypot(points[:, 0] - x, points[:, 1] - y) - PERSON_RADIUS_M))
    for x, y, rad in ctx.costs.discs:
        near = [m for m in scene.of_kind("mobile") if m.id != obj.id and m.position is not None
                and math.dist(m.position, (x, y)) <= 0.3]
        name = f"the {near[0].name} on the floor" if near else "something in the way"
        things.append((name, np.hypot(points[:, 0] - x, points[:, 1] - y) - rad))
    out: list[str] = []
    for k in range(len(points)):
        best = min(things, key=lambda t: t[1][k], default=None)
        if best is not None and best[1][k] <= r + BASE_MARGIN_M and best[0] not in out:
            out.append(best[0])
    return out


def _side_report(ctx: PlanContext, obj: Entity, support: Entity | None, region: np.ndarray,
                 probe: np.ndarray) -> str:
    """One clause: why the base cannot reach the object from the cells of ``region``."""
    grid = ctx.grid
    pos = np.asarray(obj.position)
    d = np.sqrt((grid.xs - pos[0]) ** 2 + (grid.ys - pos[1]) ** 2)
    standable = region & ctx.free
    reachable = standable & ctx.reach()
    if np.any(reachable):
        near = reachable & (d <= REACH_M)
        if not np.any(near) and np.any(region & grid.free & (d <= REACH_M)):
            what = _blockers(ctx, probe, obj, support, movable_only=True)
            if what:  # the map leaves room within reach; someone or something stands there now
                return f"{' and '.join(what)} {'is' if len(what) == 1 else 'are'} in the way"
        if np.any(near):
            clear = arm_clear(grid, obj.position, allowed_mask(ctx, obj))
            if not np.any(near & clear):
                what = _blockers(ctx, probe, obj, support)
                return f"the arm's way is blocked{' by ' + ' and '.join(what) if what else ''}"
        return f"it is {float(d[reachable].min()):.2f} m away"
    if np.any(standable):
        return "I can't get there"
    what = _blockers(ctx, probe, obj, support)
    return f"it is blocked by {' and '.join(what)}" if what else "there is no room to stand"


def why_unreachable(ctx: PlanContext, obj: Entity) -> str:
    """A sentence naming the object, the sides tried and what blocked each."""
    grid, r = ctx.grid, ctx.grid.robot_radius
    support = support_of(ctx, obj)
    span = ARM_REACH_M + 0.3
    clauses: list[tuple[str, str]] = []  # (side, reason)
    if support is not None and len(support.polygon) >= 3:
        poly = support.poly
        ccw = (np.sum(poly[:, 0] * np.roll(poly[:, 1], -1) - np.roll(poly[:, 0], -1) * poly[:, 1]) > 0)
        for k in range(len(poly)):
            a, b = poly[k], poly[(k + 1) % len(poly)]
            e = b - a
            length = float(np.hypot(*e))
            if length < 1e-6:
                continue
            u = e / length
            n = np.array([u[1], -u[0]]) if ccw else np.array([-u[1], u[0]])
            rel_x, rel_y = grid.xs - a[0], grid.ys - a[1]
            out = rel_x * n[0] + rel_y * n[1]
            along = rel_x * u[0] + rel_y * u[1]
            region = (out > 0) & (out <= span) & (along >= 0) & (along <= length)
            ts = np.linspace(0.1, 0.9, 9)[:, None]
            probe = a + ts * e + n * (r + 0.5 * BASE_MARGIN_M)
            clauses.append((_side_name(n), _side_report(ctx, obj, support, region, probe)))
        where = f" in the {support.name}" if support.receptacle and not support.surface else f" on the {support.name}"
    else:
        pos = np.asarray(obj.position)
        d = np.sqrt((grid.xs - pos[0]) ** 2 + (grid.ys - pos[1]) ** 2)
        ang = np.linspace(0, 2 * math.pi, 16, endpoint=False)
        probe = pos + np.stack([np.cos(ang), np.sin(ang)], 1) * (r + 0.2)
        reason = _side_report(ctx, obj, None, d <= span, probe)
        return (f"I can't reach the {obj.name} on the floor: from every side {reason}"
                f" (I can reach {REACH_M:.2f} m from my centre).")
    merged: dict[str, list[str]] = {}  # sides that failed for the same reason go together
    for side, reason in clauses:
        merged.setdefault(reason, []).append(side)
    parts = []
    for reason, sides in merged.items():
        names = sides[0] if len(sides) == 1 else ", ".join(sides[:-1]) + " and " + sides[-1]
        parts.append(f"from the {names} side{'s' if len(sides) > 1 else ''} {reason}")
    return (f"I can't reach the {obj.name}{where}: " + "; ".join(parts)
            + f" (I can reach {REACH_M:.2f} m from my centre).")
