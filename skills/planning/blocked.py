"""Why there is no way: the thing on the floor, the person, or the narrow passage in between.

When no goal cell is reachable, the plan fails before the robot moves; the user should hear what is
in the way. The way the map alone would allow (walls and furniture, ignoring what lies on the floor
and who stands where) is searched; the obstacles of this plan that close it are named. When the map
alone allows no way either, the passages are too narrow for the robot's footprint (0.8 m doors are
wide enough for the 0.58 m-wide turning circle; a chair pulled out into a gap may not be).
"""
from __future__ import annotations

import math

import numpy as np

from skills.geometry import distance_to_polygon
from skills.planning.costs import static_cost
from skills.planning.search import nearest
from skills.scene import PERSON_RADIUS_M

MAX_WAYS = 4  # ways through the map searched for what closes them


def why_no_way(ctx, goal_mask: np.ndarray) -> str:
    """A clause ("the bag on the floor in the hallway is in the way") or "" when nothing is known."""
    grid = ctx.grid
    static_free = grid.free
    start = ctx.cell
    if not static_free[start]:
        return ""
    target = goal_mask & grid.component_of(start)
    if not np.any(target):
        return _static_block(ctx, goal_mask)
    # Search the map's way, name what closes it, close that too and search again: every way the
    # map allows is closed by something, and each of those things is named once.
    names: list[str] = []
    shut = ~static_free
    for _ in range(MAX_WAYS):
        leg = nearest(ctx.graph, start, target & ~shut, ctx.graph.weights(static_cost(grid), None, shut))
        if leg is None:
            break
        closed = [c for c in leg.cells if not ctx.free[c]]
        if not closed:
            break
        for cell in closed:
            name = _obstacle_at(ctx, grid.point_of(cell))
            if name and name not in names:
                names.append(name)
        shut = shut | (_near(grid, closed) & ~ctx.free)
    if not names:
        return ""
    verb = "is" if len(names) == 1 else "are"
    return f"{' and '.join(names)} {verb} in the way"


def _static_block(ctx, goal_mask: np.ndarray) -> str:
    """The map itself allows no way: a door too narrow or closed, furniture in a doorway, or no
    passage wide enough in general."""
    grid, scene = ctx.grid, ctx.scene
    here = grid.room_of(ctx.position)
    labels = np.unique(grid.room_label[goal_mask])
    targets = {grid.room_ids[k] for k in labels if k >= 0} - {here}
    need = 2.0 * grid.robot_radius + 0.05
    for d in scene.doors:
        into = [r for r in d.rooms if r in targets]
        if not into:
            continue
        room = scene.get(into[0]).name if scene.has(into[0]) else into[0]
        a, b = np.asarray(d.segment[0], float), np.asarray(d.segment[1], float)
        if d.closed:
            return f"the door to the {room} is closed"
        width = float(np.hypot(*(b - a)))
        if width < need:
            return f"the door to the {room} is only {width:.2f} m wide (I need {need:.2f} m)"
        mid = (a + b) / 2.0
        pieces = [e for e in scene.of_kind("static") if e.polygon is not None and e.type != "door"
                  and float(distance_to_polygon(mid[None, :], e.poly)[0]) <= grid.robot_radius + 0.1]
        if pieces:
            return f"the {pieces[0].name} blocks the door to the {room}"
    return f"no passage there is wide enough for me (I need {need:.2f} m)"


def _near(grid, cells, radius: float = 0.6) -> np.ndarray:
    """Cells within ``radius`` of any of ``cells`` (the closed stretch of one obstacle)."""
    out = np.zeros(grid.shape, bool)
    k = int(np.ceil(radius / grid.resolution))
    for i, j in cells:
        out[max(0, i - k):i + k + 1, max(0, j - k):j + k + 1] = True
    return out


def _obstacle_at(ctx, point) -> str | None:
    """The nearest plan obstacle (floor object, laser-seen thing, person) to a closed cell."""
    scene, grid = ctx.scene, ctx.grid
    best: tuple[float, str] | None = None
    for x, y, r in ctx.costs.discs:
        d = math.dist((x, y), point) - r
        objs = [m for m in scene.of_kind("mobile") if m.position is not None and math.dist(m.position, (x, y)) <= 0.3]
        room = grid.room_of((x, y))
        where = f" in the {scene.get(room).name}" if room and scene.has(room) else ""
        name = f"the {objs[0].name} on the floor{where}" if objs else f"something{where}"
        if best is None or d < best[0]:
            best = (d, name)
    for pid, (x, y) in ctx.people.items():
        d = math.dist((x, y), point) - PERSON_RADIUS_M
        sp = scene.speaker()
        name = "you" if sp is not None and sp.id == pid else (scene.get(pid).name if scene.has(pid) else pid)
        if best is None or d < best[0]:
            best = (d, name)
    return None if best is None or best[0] > grid.robot_radius + 0.1 else best[1]
