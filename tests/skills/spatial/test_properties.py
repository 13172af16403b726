"""Property tests: generated paths satisfy their own DSR and never enter an obstacle."""
from __future__ import annotations

import functools
import math

import numpy as np
from hypothesis import example, given, settings, strategies as st

from bus_schemas.dialogue import Instruction
from skills.dsr import make_dsr
from skills.fields.circumcentric import circumcentric
from skills.grid import Grid
from skills.planning import plan_instruction
from skills.scene import Scene

THRESHOLD = 0.5

CASES = [
    ("to", ("kitchen",), "at"), ("to", ("F-dtable",), "near"), ("to", ("bedroom",), "in"),
    ("to", ("F-tv",), "away_from"), ("to", ("F-couch",), "in_front_of"), ("through", ("hallway",), None),
    ("around", ("F-dtable",), None), ("around", ("F-bed",), None), ("via", ("hallway",), None),
    ("along", (), None),
]


@functools.lru_cache(maxsize=1)
def _world():
    """Home scene, grid and safe start cells (module-level so hypothesis never reprs them)."""
    from world2d.layout import load_map

    scene = Scene.from_layout(load_map("home"))
    grid = Grid(scene)
    reach = grid.component_of(grid.cell_of(scene.robot_pose))
    safe = reach & (grid.dist_obstacle > 2 * grid.robot_radius)
    return scene, grid, np.argwhere(safe)


def _score(scene, grid, dsr, refs, ssr, plan) -> float:
    if dsr == "around":
        loop = [q for s in plan.steps if s.variant in ("around_1", "around_2") for q in s.path]
        ideal = 360.0 if "around_2" in plan.variants else 180.0
        return circumcentric(scene.get(refs[0]).centroid, np.asarray(loop), ideal)
    if dsr == "through":
        inner = [s for s in plan.steps if s.variant == "through_2"]
        if plan.steps[0].variant == "into":
            return make_dsr(scene, "through_2", refs, grid=grid).score(inner[0].path)
        return make_dsr(scene, "out_of", refs).score(plan.path)  # started inside: straight out
    if dsr == "along":
        return make_dsr(scene, "along", ["wall"]).score(plan.steps[-1].path)
    return make_dsr(scene, dsr, refs, ssr=ssr).score(plan.path)


@settings(max_examples=60, deadline=None)
# Regression (CI, random seed): the nearest stretch of the bedroom's wall band was a 0.15 m pocket
# between two pieces of furniture; walking "along" inside it only crossed the wall (score 0).
@example(k=232813, case=("along", (), None), heading=0.0)
@given(k=st.integers(min_value=0, max_value=10 ** 9), case=st.sampled_from(CASES),
       heading=st.floats(-math.pi, math.pi))
def test_generated_paths_satisfy_their_dsr_and_stay_free(k, case, heading):
    home_scene, home_grid, start_cells = _world()
    dsr, refs, ssr = case
    cell = start_cells[k % len(start_cells)]
    x, y = home_grid.point_of(cell)
    ins = Instruction(command="robot_movement", dsr=dsr, ssr=ssr, reference=refs)
    plan = plan_instruction(home_scene, home_grid, ins, robot_pose=(x, y, heading))
    path = plan.path
    assert path, "a movement plan has a path"
    for s in plan.drives():
        cells = [home_grid.cell_of(q) for q in s.path]
        assert all(home_grid.free[c] for c in cells), "path enters an obstacle"
        if len(s.path) > 1:
            steps = np.hypot(*np.diff(np.asarray(s.path), axis=0).T)
            assert steps.max() <= home_grid.resolution * math.sqrt(2) + 1e-9
    assert _score(home_scene, home_grid, dsr, refs, ssr, plan) > THRESHOLD, (case, plan.variants)
