"""Task planning on the grid: A*-equivalent searches with field costs, DSR path generators,
pick-and-place (seed-spatial §4, §11, §12).

Entry point: ``plan_instruction(scene, grid, instruction, robot_pose=..., holding=None,
in_sequence=False, extra_obstacles=(), people=None, return_field=False) -> TaskPlan``;
``prepare(grid)`` warms the per-grid caches once (the planning agent's start-up).
"""
from skills.planning.instruction import plan_instruction
from skills.planning.search import SearchGraph, astar_python, graph_of, landmarks_of
from skills.planning.types import STEP_KINDS, PlanningError, Step, TaskPlan

__all__ = ["plan_instruction", "prepare", "PlanningError", "TaskPlan", "Step", "STEP_KINDS", "SearchGraph",
           "graph_of", "astar_python"]


def prepare(grid) -> None:
    """Build a grid's search caches up front (graph, landmarks, wall and surface
    fields, room distances) so the first plan is as fast as the rest; call once per grid."""
    from skills import pragmatic
    from skills.scene import WALL_ID

    graph = graph_of(grid)
    landmarks_of(graph)
    from skills.planning.costs import static_cost

    landmarks_of(graph, static_cost(grid))
    if grid.scene.has(WALL_ID):
        grid.wall_tangent()
    pragmatic.placement_surfaces(grid)
    from skills.planning.path_to import walled_distance_on

    for e in grid.scene.entities:
        if e.kind in ("room", "static"):
            grid.distance_to(e)
            grid.depth_in(e)
        if e.kind == "room":
            walled_distance_on(grid, graph, e)
