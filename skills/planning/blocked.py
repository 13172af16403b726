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
        width = 2.0 * grid.robot_radius
        return f"no passage there is wide enough for me (I need {width + 0.05:.2f} m)"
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
