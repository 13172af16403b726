"""The A* cost function: path length plus weighted field penalties (seed-spatial §4.1, §12, §18.5).

Edge weight into cell q moving along v: |pq| · (1 + Σ_k λ_k · pen_k(q)) + |pq| · λ_a · (1 - along(q, v)).
- prefer F → pen = 1 - F ("stay close to the bed", "keep away from the kitchen");
- avoid F → pen = F, with a large λ ("don't go through the kitchen", "avoid the TV");
- along (a vector field) is direction-dependent, one value per edge ("walk along the wall");
- pragmatic: robot safety (§9.2) and person safety (§9.2) in every plan.
Constraints that name a place to reach ("enter my room", "travel between the couch and the coffee
table") are not costs: the planner refines the goal with them or passes through them (via).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field as dc_field
from typing import Sequence

import numpy as np

from bus_schemas.dialogue import Constraint
from skills import pragmatic
from skills.fields import FieldError, field as make_field, normalise_ssr, reference_entity
from skills.fields.along import Along
from skills.grid import Grid
from skills.planning.search import EdgeWeights, SearchGraph
from skills.scene import PERSON_RADIUS_M, WALL_ID, Scene

LAMBDA_SAFETY = 2.0
LAMBDA_PERSON = 2.0
LAMBDA_PREFER = 4.0
LAMBDA_AVOID = 40.0
LAMBDA_ALONG = 4.0
LAMBDA_KEEP_CLEAR = 8.0
KEEP_CLEAR_SIGMA_M = 0.5
ACHIEVE_SSRS = frozenset({"in", "on", "at", "between"})


@dataclass
class CostModel:
    """Cell costs (≥ 1), optional per-edge extras, and cells closed for this plan.

    ``dist_obstacle`` (the obstacle distance with the plan's discs and people) is built on first
    use when given as a zero-argument callable (plans without user constraints never read it).
    """

    cell_cost: np.ndarray
    blocked: np.ndarray
    _dist_obstacle: object  # np.ndarray, or a callable building it
    extra: np.ndarray | None = None
    goal_constraints: list = dc_field(default_factory=list)  # (Constraint, Field) to reach
    goal_pragmatic: np.ndarray | None = None  # robot safety × person safety, for goal fields
    floor_holds: bool | None = None  # cell_cost ≥ static_cost everywhere, when known by construction
    discs: tuple = ()  # (x, y, radius) obstacles of this plan the map does not have (laser, floor objects)

    @property
    def dist_obstacle(self) -> np.ndarray:
        if callable(self._dist_obstacle):
            self._dist_obstacle = self._dist_obstacle()
        return self._dist_obstacle

    def weights(self, graph: SearchGraph, restrict: np.ndarray | None = None) -> EdgeWeights:
        """Edge weights; ``restrict`` (H, W bool) keeps the search inside a region."""
        blocked = self.blocked if restrict is None else (self.blocked | ~restrict)
        return graph.weights(self.cell_cost, self.extra, blocked, floor=static_cost(graph.grid),
                             floor_holds=self.floor_holds)

    @property
    def free(self) -> np.ndarray:
        """~blocked (computed once per blocked array; read-only)."""
        cached = self.__dict__.get("_free")
        if cached is None or cached[0] is not self.blocked:
            free = ~self.blocked
            free.setflags(write=False)
            cached = self.__dict__["_free"] = (self.blocked, free)
        return cached[1]


DISC_WINDOW_M = 1.0  # obstacle distances beyond this from a disc's rim do not change any cost


def _disc_distance(grid: Grid, discs, box=None) -> np.ndarray:
    """Distance to the nearest disc rim, exact within ``DISC_WINDOW_M`` of it (inf beyond); over the
    cells of ``box`` (row, column slices holding every window, see :func:`_window_box`) when given."""
    box = box or (slice(0, grid.height), slice(0, grid.width))
    i0, j0 = box[0].start, box[1].start
    d = np.full((box[0].stop - i0, box[1].stop - j0), np.inf)
    for x, y, r in discs:
        span = math.ceil((r + DISC_WINDOW_M) / grid.resolution) + 1
        i, j = grid.cell_of((x, y))
        sl = (slice(max(0, i - span), i + span + 1), slice(max(0, j - span), j + span + 1))
        sub = (slice(sl[0].start - i0, sl[0].stop - i0), slice(sl[1].start - j0, sl[1].stop - j0))
        d[sub] = np.minimum(d[sub], pragmatic.point_distance(grid, sl, x, y) - r)
    return np.maximum(d, 0.0)


def people_positions(scene: Scene, people) -> dict[str, tuple[float, float]]:
    """Current positions of people: ``people`` (mapping id→(x, y) or sequence of (x, y)) else the scene's."""
    if people is None:
        return {p.id: tuple(p.position) for p in scene.people if p.position is not None}
    if isinstance(people, dict):
        return {str(k): (float(v[0]), float(v[1])) for k, v in people.items()}
    return {f"person{k}": (float(p[0]), float(p[1])) for k, p in enumerate(people)}


def constraint_field(scene: Scene, c: Constraint, robot_pose):
    """The field a constraint talks about: its SSR field, else in(x) for regions, near(x) otherwise."""
    refs = tuple(c.reference) or ((WALL_ID,) if scene.has(WALL_ID) else ())
    if not refs:
        raise FieldError("I don't know what that constraint refers to.")
    if c.dsr == "along":
        x = reference_entity(scene, refs[0], robot_pose)
        return Along(x, 2.0 * scene.robot_width)
    if c.ssr:
        return make_field(scene, c.ssr, refs, robot_pose=robot_pose)
    x = reference_entity(scene, refs[0], robot_pose)
    return make_field(scene, "in" if x.polygon is not None else "near", refs, robot_pose=robot_pose)


def _keep_clear(scene: Scene, grid: Grid, refs) -> np.ndarray:
    """exp(-d²/2σ_k²) of the distance to the nearest reference: the near-range part of "stay away
    from the stove". away_from's own field (σ = 2.5 robot widths) is nearly flat within a metre of
    the stove, so on its own it trades a 0.3 m-closer pass for a few centimetres of path; a person
    told to keep away keeps about a metre (σ_k = 0.5 m: the penalty falls to 14 % at 1 m)."""
    d = None
    for r in refs:
        dr = grid.distance_to(reference_entity(scene, r))
        d = dr if d is None else np.minimum(d, dr)
    return np.exp(-(d ** 2) / (2.0 * KEEP_CLEAR_SIGMA_M ** 2))


def region_mask(scene: Scene, grid: Grid, c: Constraint) -> np.ndarray | None:
    """Cells where a constraint holds: inside any of its ``within`` regions; None = everywhere.

    "Stay away from the stove while in the kitchen" costs nothing on the hallway or in the living
    room; unknown region ids are an error the user hears.
    """
    within = tuple(getattr(c, "within", ()) or ())
    if not within:
        return None
    mask = np.zeros(grid.shape, bool)
    for rid in within:
        if not scene.has(rid):
            raise FieldError(f"I don't know the place \"{rid}\" that constraint holds in.")
        e = scene.get(rid)
        if e.polygon is None:
            raise FieldError(f"The {e.name} is not a place a constraint can hold in.")
        mask |= grid.inside(e)
    return mask


def is_goal_constraint(c: Constraint) -> bool:
    """Constraints that name a place the path must reach (handled as goal refinement or via)."""
    if c.polarity != "prefer" or c.dsr == "along":
        return False
    if c.dsr in ("through", "via", "into") and not c.ssr:
        return True
    return c.ssr is not None and normalise_ssr(c.ssr) in ACHIEVE_SSRS and c.dsr in (None, "to", "through", "via")


def build_costs(scene: Scene, grid: Grid, graph: SearchGraph, constraints: Sequence[Constraint], *,
                robot_pose, people=None, extra_obstacles=(), figure_person: str | None = None) -> CostModel:
    """Assemble the plan's cost model (pragmatic safety fields + user constraints + obstacles)."""
    discs = [(float(x), float(y), float(r)) for x, y, r in extra_obstacles]
    positions = people_positions(scene, people)
    discs += [(x, y, PERSON_RADIUS_M) for pid, (x, y) in positions.items()]
    box = _window_box(grid, discs, positions)  # beyond it no disc or person changes anything
    blocked = ~grid.free
    if discs:
        disc_d = _disc_distance(grid, discs, box)
        dist_box = np.minimum(grid.dist_obstacle[box], disc_d)
        blocked[box] |= disc_d <= grid.robot_radius

        def whole_dist_obs() -> np.ndarray:
            d = grid.dist_obstacle.copy()
            d[box] = dist_box
            return d
    else:
        dist_box = None if box is None else grid.dist_obstacle[box]
        whole_dist_obs = None
    if not constraints:
        cell_cost, goal_pragmatic = _safety_costs(grid, dist_box, box, positions)
        # Beyond the box the cost is the static one itself, so the floor needs checking in it only.
        floor_holds = box is None or bool(np.all(cell_cost[box] >= static_cost(grid)[box]))
        return CostModel(cell_cost, blocked, whole_dist_obs or grid.dist_obstacle, goal_pragmatic=goal_pragmatic,
                         floor_holds=floor_holds, discs=tuple(extra_obstacles))
    dist_obs = whole_dist_obs() if whole_dist_obs is not None else grid.dist_obstacle
    robot_safe = pragmatic.robot_safety(grid, dist_obs)
    pen = LAMBDA_SAFETY * (1.0 - robot_safe)
    goal_pragmatic = robot_safe
    if positions:
        person_safe = pragmatic.person_safety(grid, positions.values())
        pen = pen + LAMBDA_PERSON * (1.0 - person_safe)
        goal_pragmatic = robot_safe * person_safe
    model = CostModel(np.ones(grid.shape), blocked, dist_obs, goal_pragmatic=goal_pragmatic,
                      discs=tuple(extra_obstacles))
    extra = None
    for c in constraints:
        f = constraint_field(scene, c, robot_pose)
        w = float(c.weight)
        if is_goal_constraint(c):
            model.goal_constraints.append((c, f))
            continue
        if isinstance(f, Along) and c.polarity == "prefer":
            extra = _along_extra(grid, graph, f, LAMBDA_ALONG * w) + (0 if extra is None else extra)
            continue
        values = f.on_grid(grid)
        term = LAMBDA_AVOID * w * values if c.polarity == "avoid" else LAMBDA_PREFER * w * (1.0 - values)
        if c.polarity == "prefer" and c.ssr and normalise_ssr(c.ssr) == "away_from" and c.reference:
            term = term + LAMBDA_KEEP_CLEAR * w * _keep_clear(scene, grid, c.reference)
        region = region_mask(scene, grid, c)
        pen = pen + (term if region is None else np.where(region, term, 0.0))
    model.cell_cost = 1.0 + pen
    model.extra = extra
    return model


def _static_safety(grid: Grid) -> tuple[np.ndarray, np.ndarray]:
    """Robot safety of the walls and furniture alone and its cell cost 1 + λ_s·(1 - safety) (per grid)."""
    def build():
        robot_safe = pragmatic.robot_safety(grid)
        cost = 1.0 + LAMBDA_SAFETY * (1.0 - robot_safe)
        robot_safe.setflags(write=False)  # shared by every plan on this grid
        cost.setflags(write=False)
        return robot_safe, cost
    return grid.cached(("static_safety",), build)


def static_cost(grid: Grid) -> np.ndarray:
    """(H, W) cell cost of robot safety around walls and furniture alone, read-only and per grid:
    no plan's cell cost is below it (people, discs and constraints only add), so the A* may use
    landmarks over it (``search.landmarks_of(graph, static_cost(grid))``, warmed by ``prepare``)."""
    return _static_safety(grid)[1]


def _safety_costs(grid: Grid, dist_box: np.ndarray | None, box, positions) -> tuple[np.ndarray, np.ndarray]:
    """Cell cost and goal pragmatics of a plan without user constraints, as :func:`build_costs`
    computes them in general, but only recomputed inside ``box`` (around the discs and people;
    ``dist_box`` the obstacle distance there): beyond it the obstacle distance is the grid's and
    person safety is exactly 1, so every value there equals the per-grid static one, bit for bit."""
    static_safe, static_cost = _static_safety(grid)
    if box is None:
        return static_cost, static_safe
    robot_safe = pragmatic.robot_safety(grid, dist_box)
    pen = LAMBDA_SAFETY * (1.0 - robot_safe)
    goal = robot_safe
    if positions:
        person_safe = _person_safety_in(grid, positions.values(), box)
        pen = pen + LAMBDA_PERSON * (1.0 - person_safe)
        goal = robot_safe * person_safe
    cell_cost, goal_pragmatic = static_cost.copy(), static_safe.copy()
    cell_cost[box] = 1.0 + pen
    goal_pragmatic[box] = goal
    return cell_cost, goal_pragmatic


def _person_safety_in(grid: Grid, positions, box) -> np.ndarray:
    """``pragmatic.person_safety`` over the cells of ``box`` only (same windows, same products)."""
    threshold = pragmatic.PERSON_SAFETY_M
    i0, j0 = box[0].start, box[1].start
    out = np.ones((box[0].stop - i0, box[1].stop - j0))
    span = math.ceil(threshold / grid.resolution) + 1
    for x, y in positions:
        i, j = grid.cell_of((x, y))
        sl = (slice(max(0, i - span), i + span + 1), slice(max(0, j - span), j + span + 1))
        d = pragmatic.point_distance(grid, sl, x, y)
        sub = (slice(sl[0].start - i0, sl[0].stop - i0), slice(sl[1].start - j0, sl[1].stop - j0))
        out[sub] *= pragmatic.safety(d, threshold, threshold / 2.0)
    return out


def _window_box(grid: Grid, discs, positions):
    """Row/column slices covering every cell whose obstacle distance or person safety a disc or a
    person changes (the windows of :func:`_disc_distance` and ``pragmatic.person_safety``)."""
    spans = [((x, y), math.ceil((r + DISC_WINDOW_M) / grid.resolution) + 1) for x, y, r in discs]
    person_span = math.ceil(pragmatic.PERSON_SAFETY_M / grid.resolution) + 1
    spans += [(p, person_span) for p in positions.values()]
    if not spans:
        return None
    i0, i1, j0, j1 = grid.height, 0, grid.width, 0
    for p, span in spans:
        i, j = grid.cell_of(p)
        i0, i1 = min(i0, max(0, i - span)), max(i1, i + span + 1)
        j0, j1 = min(j0, max(0, j - span)), max(j1, j + span + 1)
    return (slice(i0, min(i1, grid.height)), slice(j0, min(j1, grid.width)))


def _along_extra(grid: Grid, graph: SearchGraph, f: Along, lam: float) -> np.ndarray:
    """Per-edge penalty λ·|pq|·(1 - near(q)·|cos∠(v, t(q))|) for the along vector field."""
    near = f.on_grid(grid).ravel()
    tangent = f.tangent_grid(grid).reshape(-1, 2)
    t = tangent[graph.dst_cell]
    v = graph.edge_vectors()
    par = np.abs(v[:, 0] * t[:, 0] + v[:, 1] * t[:, 1])
    return lam * graph.length * (1.0 - near[graph.dst_cell] * par)
