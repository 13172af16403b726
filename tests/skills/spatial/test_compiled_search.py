"""The compiled searches (``skills.planning._astar``) agree with independent references: plain
heapq A*/Dijkstra, scipy's Dijkstra and OpenCV's connected components.

Random grids (hypothesis): free cells, per-cell costs ≥ 1 drawn from a continuous distribution (so
the optimal path is unique and every search must return the very same cells), closed cells,
per-edge extras ≥ 0, goal sets (single cells and blobs). Also: a missing or stale extension is
refused with a message saying how to rebuild, and the cost-model shortcuts (windowed safety
fields, cropped plateau transform) are exact.
"""
from __future__ import annotations

import sys

import cv2
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from skills.planning import search
from skills.planning.search import (UNREACHABLE, EdgeWeights, SearchGraph, astar_python, dijkstra_python,
                                    landmarks_of, nearest, octile_to)


class RandomGrid:
    """The parts of skills.grid.Grid a SearchGraph reads, over a random free mask."""

    def __init__(self, free: np.ndarray, resolution: float = 0.05) -> None:
        self.free = free
        self.shape = free.shape
        self.height, self.width = free.shape
        self.resolution = resolution
        self.floor = None
        self._cache: dict = {}

    def cached(self, key, build):
        if key not in self._cache:
            self._cache[key] = build()
        return self._cache[key]


@st.composite
def problems(draw):
    h, w = draw(st.integers(3, 24)), draw(st.integers(3, 24))
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    free = rng.random((h, w)) > draw(st.sampled_from([0.0, 0.15, 0.3, 0.45]))
    if free.sum() < 2:
        free[:] = True
    grid = RandomGrid(free)
    cost = 1.0 + rng.random((h, w)) * draw(st.sampled_from([0.5, 3.0, 40.0]))
    closed = ~free | (rng.random((h, w)) < draw(st.sampled_from([0.0, 0.1, 0.25])))
    cells = np.argwhere(free & ~closed)
    if len(cells) == 0:
        closed = ~free
        cells = np.argwhere(free)
    start = tuple(int(v) for v in cells[rng.integers(len(cells))])
    goals = np.zeros((h, w), bool)
    for k in rng.integers(len(cells), size=draw(st.integers(1, 4))):
        if draw(st.booleans()):  # a blob, with cells inside it (the compiled A* seeds its rim only)
            r = draw(st.integers(1, 5))
            i, j = cells[k]
            goals[max(0, i - r):i + r + 1, max(0, j - r):j + r + 1] = True
        else:
            goals[tuple(cells[k])] = True
    goals &= free
    with_extra = draw(st.booleans())
    # a per-grid cost floor for the tighter landmarks: below the costs, or (wrongly) above some
    floor_kind = draw(st.sampled_from(["none", "holds", "violated"]))
    floor = None
    if floor_kind != "none":
        floor = cost * (0.5 + 0.5 * rng.random((h, w)))
        if floor_kind == "violated":
            floor[tuple(cells[0])] = cost[tuple(cells[0])] * 1.5
    grid.floor = floor
    return grid, cost, closed, start, goals, with_extra, rng


def _weights(grid, cost, closed, with_extra, rng):
    graph = SearchGraph(grid)
    extra = rng.random(graph.edges) * 0.2 if with_extra else None
    weights = EdgeWeights(graph, cost, extra, closed, grid.floor)
    assert weights.floor_holds() == (grid.floor is not None and bool(np.all(cost >= grid.floor)))
    return graph, weights


def _scipy_dijkstra(graph, sources, weights):
    """(dist (H, W), pred over grid cells) of scipy's Dijkstra on the same graph and weights."""
    nodes = [int(graph.node_of[int(c[0]) * graph.grid.width + int(c[1])]) for c in sources]
    g = csr_matrix((np.asarray(weights, dtype=float), graph.indices, graph.indptr), shape=(graph.n, graph.n))
    if len(nodes) == 1:
        dist, pred = dijkstra(g, directed=True, indices=nodes[0], return_predecessors=True, limit=UNREACHABLE)
    else:
        dist, pred, _ = dijkstra(g, directed=True, indices=nodes, return_predecessors=True, min_only=True,
                                 limit=UNREACHABLE)
    full = np.full(graph.grid.shape[0] * graph.grid.width, np.inf)
    full[graph.cells] = dist
    pred_full = np.full(full.size, -9999, dtype=np.int64)
    ok = pred >= 0
    pred_full[graph.cells[ok]] = graph.cells[pred[ok]]
    return full.reshape(graph.grid.shape), pred_full


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(problems())
def test_nearest_compiled_equals_heapq(problem):
    grid, cost, closed, start, goals, with_extra, rng = problem
    graph, weights = _weights(grid, cost, closed, with_extra, rng)
    ours = nearest(graph, start, goals, weights)
    # plain heapq A* with a zero heuristic (exact for any goal set) on the per-edge array
    indptr, indices, wl = graph.csr_lists(weights)
    s = int(graph.node_of[start[0] * grid.width + start[1]])
    goal_nodes = {int(graph.node_of[k]) for k in np.flatnonzero(goals.ravel())}
    plain, plain_nodes = astar_python(indptr, indices, wl, [0.0] * graph.n, s, goal_nodes)
    if plain >= UNREACHABLE:
        assert ours is None
        return
    assert ours is not None
    assert ours.cost == pytest.approx(plain, rel=1e-9, abs=1e-12)
    assert ours.cells == tuple(divmod(int(graph.cells[k]), grid.width) for k in plain_nodes)  # the unique optimum
    assert ours.cells[0] == start and goals[ours.goal]
    walked = 0.0
    for u, v in zip(ours.cells, ours.cells[1:]):
        nu, nv = graph.node_of[u[0] * grid.width + u[1]], graph.node_of[v[0] * grid.width + v[1]]
        row = range(graph.indptr[nu], graph.indptr[nu + 1])
        walked += next(float(weights[e]) for e in row if graph.indices[e] == nv)
    assert walked == pytest.approx(ours.cost, rel=1e-12)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(problems(), st.integers(1, 3))
def test_dijkstra_compiled_equals_scipy(problem, n_sources):
    grid, cost, closed, start, goals, with_extra, rng = problem
    graph, weights = _weights(grid, cost, closed, with_extra, rng)
    free_cells = np.argwhere(grid.free)
    sources = [start] + [tuple(c) for c in free_cells[rng.integers(len(free_cells), size=n_sources - 1)]]
    ours = graph.solve(sources, weights)
    ref_dist, ref_pred = _scipy_dijkstra(graph, sources, weights)
    assert np.array_equal(np.isfinite(ours.dist), np.isfinite(ref_dist))
    ok = np.isfinite(ref_dist)
    assert np.allclose(ours.dist[ok], ref_dist[ok], rtol=1e-12, atol=0)
    if len(sources) == 1:
        assert np.array_equal(ours.pred, ref_pred)  # one shortest-path tree when costs are continuous
        indptr, indices, wl = graph.csr_lists(weights)
        plain = dijkstra_python(indptr, indices, wl, int(graph.node_of[start[0] * grid.width + start[1]]))
        assert len(plain) == int(ok.sum())
        flat = ours.dist.ravel()
        for node, d in plain.items():
            assert flat[graph.cells[node]] == pytest.approx(d, rel=1e-12)
    # several sources may tie for a cell (entering it costs the same from either): check the tree
    wfull = np.asarray(weights)
    for v in np.flatnonzero(np.isfinite(ours.dist.ravel())):
        u = int(ours.pred[v])
        if u < 0:
            assert ours.dist.ravel()[v] == 0.0
            continue
        nu, nv = graph.node_of[u], graph.node_of[v]
        e = next(e for e in range(graph.indptr[nu], graph.indptr[nu + 1]) if graph.indices[e] == nv)
        assert ours.dist.ravel()[v] == pytest.approx(ours.dist.ravel()[u] + wfull[e], rel=1e-12)


@settings(max_examples=60, deadline=None)
@given(problems())
def test_array_weights_and_cell_weights_agree(problem):
    """A per-edge array (tests, the walled distance) and the per-cell form give one answer."""
    grid, cost, closed, start, goals, with_extra, rng = problem
    graph, weights = _weights(grid, cost, closed, with_extra, rng)
    a, b = nearest(graph, start, goals, weights), nearest(graph, start, goals, weights.array())
    assert (a is None) == (b is None)
    if a is not None:
        assert a.cells == b.cells and a.cost == pytest.approx(b.cost, rel=1e-12)
    da, db = graph.solve([start], weights).dist, graph.solve([start], weights.array()).dist
    assert np.array_equal(np.isinf(da), np.isinf(db)) and np.allclose(da[np.isfinite(da)], db[np.isfinite(db)])


@settings(max_examples=80, deadline=None)
@given(problems())
def test_component_equals_opencv(problem):
    grid, cost, closed, start, goals, with_extra, rng = problem
    graph = SearchGraph(grid)
    mask = grid.free & ~closed
    ours = graph.component(mask, start)
    labels = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)[1]
    ref = (labels == labels[start]) if mask[start] else np.zeros(mask.shape, bool)
    assert ours.dtype == bool and np.array_equal(ours, ref)


def test_uniform_costs_tie_paths_have_the_optimal_cost():
    """With uniform costs many paths tie: the search may pick any of them, all of the optimal cost."""
    free = np.ones((30, 40), bool)
    free[5:25, 20] = False
    grid = RandomGrid(free)
    graph = SearchGraph(grid)
    weights = EdgeWeights(graph, np.ones(free.shape), None, ~free)
    goals = np.zeros(free.shape, bool)
    goals[15, 35] = True
    ours = nearest(graph, (15, 3), goals, weights)
    node_cells = [divmod(int(c), grid.width) for c in graph.cells]
    t = int(graph.node_of[15 * grid.width + 35])
    indptr, indices, wl = graph.csr_lists(weights)
    plain, _ = astar_python(indptr, indices, wl, octile_to(node_cells, t, grid.resolution),
                            int(graph.node_of[15 * grid.width + 3]), {t})
    assert ours.cost == pytest.approx(plain, rel=1e-9)
    assert ours.cells[0] == (15, 3) and ours.goal == (15, 35)


def test_extension_of_another_version_is_refused(monkeypatch):
    """A stale build (another ABI) would read today's buffers wrongly: refused, saying how to rebuild."""
    import types

    stale = types.ModuleType("skills.planning._astar")
    stale.ABI = search.EXTENSION_ABI - 1
    monkeypatch.setitem(sys.modules, "skills.planning._astar", stale)
    with pytest.raises(ImportError, match="pip install -e"):
        search.load_extension()


def test_the_built_extension_is_this_version():
    assert search._astar.ABI == search.EXTENSION_ABI


def test_a_missing_extension_is_refused_saying_how_to_build_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "skills.planning._astar", None)  # import raises ImportError
    with pytest.raises(ImportError, match="not built.*pip install -e"):
        search.load_extension()


def test_plan_weights_have_the_static_safety_floor(small_scene, small_grid):
    """Every plan's cell costs are ≥ the per-grid static cost, so the tighter landmarks apply."""
    from bus_schemas.dialogue import Constraint
    from skills.planning.costs import build_costs, static_cost
    from skills.planning.search import graph_of

    graph = graph_of(small_grid)
    avoid = Constraint(polarity="avoid", reference=("T",))
    for constraints, people, discs in (((), None, ()), ((avoid,), {"u": (6.5, 2.0)}, [(5.0, 3.0, 0.3)])):
        model = build_costs(small_scene, small_grid, graph, constraints, robot_pose=small_scene.robot_pose,
                            people=people, extra_obstacles=discs)
        w = model.weights(graph)
        assert w.floor is static_cost(small_grid) and w.floor_holds()
    bad = EdgeWeights(graph, np.full(small_grid.shape, 0.5), None, None, static_cost(small_grid))
    assert not bad.floor_holds()  # a cost below the floor: the unweighted landmarks are used


def test_bad_buffers_raise_typed_errors():
    ext = search._astar
    graph = SearchGraph(RandomGrid(np.ones((4, 4), bool)))
    cost = np.ones(16)
    goals = np.array([15], dtype=np.int64)
    with pytest.raises(TypeError, match="cost must hold float64"):
        ext.nearest(4, graph.nbr, None, graph.step, None, cost.astype(np.float32), None, goals, 0, None, None, None, 1.0)
    with pytest.raises(ValueError, match="start cell is outside"):
        ext.nearest(4, graph.nbr, None, graph.step, None, cost, None, goals, 99, None, None, None, 1.0)
    with pytest.raises(ValueError, match="one value per grid cell"):
        ext.nearest(4, graph.nbr, None, graph.step, None, np.ones(15), None, goals, 0, None, None, None, 1.0)
    with pytest.raises(ValueError, match="edge weights need edge_of"):
        ext.nearest(4, graph.nbr, None, graph.step, None, None, np.ones(graph.edges), goals, 0, None, None, None, 1.0)
    with pytest.raises(ValueError, match="source cell"):
        ext.dijkstra(4, graph.nbr, None, graph.step, None, cost, None, np.array([-1]), np.empty(16),
                     np.empty(16, dtype=np.int64))


def test_active_landmarks_are_the_strongest_for_the_query():
    rng = np.random.default_rng(7)
    grid = RandomGrid(rng.random((30, 30)) > 0.3)
    graph = SearchGraph(grid)
    lm = landmarks_of(graph)
    goals = np.arange(0, graph.n, 97)
    act = lm.active(5, goals, count=4)
    assert len(act) == 4 and len(set(act.tolist())) == 4 and np.all(np.diff(act) > 0)
    score = np.abs(lm.dist[:, goals] - lm.dist[:, 5:6]).mean(axis=1)
    assert score[act].min() >= np.delete(score, act).max()
    # What the C search reads: node-major (one cell's distances side by side), the same values.
    assert lm.by_node.flags.c_contiguous and lm.by_node.dtype == np.float64
    assert np.array_equal(lm.by_node, lm.dist.T)


# ----- exact shortcuts in the cost model and goal selection ------------------------------------

def _reference_costs(scene, grid, positions, extra_obstacles):
    """build_costs' general formulas on the whole grid (what the windowed fast path must equal)."""
    from skills import pragmatic
    from skills.planning.costs import LAMBDA_PERSON, LAMBDA_SAFETY
    from skills.scene import PERSON_RADIUS_M

    discs = [tuple(map(float, d)) for d in extra_obstacles] + [(x, y, PERSON_RADIUS_M) for x, y in positions.values()]
    d = np.full(grid.shape, np.inf)
    for x, y, r in discs:
        span = int(np.ceil((r + 1.0) / grid.resolution)) + 1
        i, j = grid.cell_of((x, y))
        sl = (slice(max(0, i - span), i + span + 1), slice(max(0, j - span), j + span + 1))
        d[sl] = np.minimum(d[sl], pragmatic.point_distance(grid, sl, x, y) - r)
    d = np.maximum(d, 0.0)
    dist_obs = np.minimum(grid.dist_obstacle, d)
    blocked = ~grid.free | (d <= grid.robot_radius)
    robot_safe = pragmatic.robot_safety(grid, dist_obs)
    pen = LAMBDA_SAFETY * (1.0 - robot_safe)
    goal = robot_safe
    if positions:
        person_safe = pragmatic.person_safety(grid, positions.values())
        pen = pen + LAMBDA_PERSON * (1.0 - person_safe)
        goal = robot_safe * person_safe
    return 1.0 + pen, blocked, dist_obs, goal


@settings(max_examples=30, deadline=None)
@given(people=st.lists(st.tuples(st.floats(-1.0, 13.0), st.floats(-1.0, 10.0)), max_size=3),
       discs=st.lists(st.tuples(st.floats(-1.0, 13.0), st.floats(-1.0, 10.0), st.floats(0.05, 0.8)), max_size=2))
def test_windowed_safety_costs_equal_the_whole_grid_formula(small_scene, small_grid, people, discs):
    from skills.planning.costs import build_costs
    from skills.planning.search import graph_of

    positions = {f"p{k}": p for k, p in enumerate(people)}
    model = build_costs(small_scene, small_grid, graph_of(small_grid), (), robot_pose=small_scene.robot_pose,
                        people=positions, extra_obstacles=discs)
    cost, blocked, dist_obs, goal = _reference_costs(small_scene, small_grid, positions, discs)
    assert np.array_equal(model.cell_cost, cost)  # bit for bit
    assert np.array_equal(model.blocked, blocked)
    assert np.array_equal(model.dist_obstacle, dist_obs)
    assert np.array_equal(model.goal_pragmatic, goal)
    assert np.array_equal(model.free, ~blocked)
    # The floor the builder vouches for is the one a whole-grid check finds.
    weights = model.weights(graph_of(small_grid))
    assert model.floor_holds is not None
    assert model.floor_holds == bool(np.all(model.cell_cost >= weights.floor))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), h=st.integers(1, 40), w=st.integers(1, 40),
       density=st.sampled_from([0.3, 0.6, 0.9, 1.0]))
def test_cropped_plateau_transform_equals_the_whole_grid(seed, h, w, density):
    from skills.planning.context import _argmax, _most_central

    rng = np.random.default_rng(seed)
    plateau = rng.random((h, w)) < density
    if not plateau.any():
        plateau[h // 2, w // 2] = True
    full = cv2.distanceTransform(np.pad(plateau, 1).astype(np.uint8), cv2.DIST_L2,
                                 cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]
    assert _most_central(plateau) == _argmax(full, plateau)


def test_most_central_memo_answers_by_content():
    """A remembered plateau answers again; a changed plateau of the same shape is computed afresh."""
    from skills.planning.context import _argmax, _most_central

    def reference(plateau):
        full = cv2.distanceTransform(np.pad(plateau, 1).astype(np.uint8), cv2.DIST_L2,
                                     cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]
        return _argmax(full, plateau)

    a = np.zeros((30, 40), bool)
    a[5:20, 5:30] = True
    b = a.copy()
    b[5:20, 5:12] = False  # same shape, the centre moves right
    for plateau in (a, b, a, b):
        assert _most_central(plateau) == reference(plateau)
    assert _most_central(a) != _most_central(b)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), density=st.sampled_from([0.0, 0.01, 0.5, 1.0]))
def test_masked_max_at_is_the_masked_maximum_and_its_first_cell(seed, density):
    from skills.planning.context import _masked_max_at

    rng = np.random.default_rng(seed)
    values = np.round(rng.random((17, 23)), 1)  # (ties on purpose)
    mask = rng.random(values.shape) < density
    best, at = _masked_max_at(values, mask)
    assert best == float(np.max(values[mask], initial=0.0))
    if mask.any() and best > 0:
        assert mask.flat[at] and values.flat[at] == best
        assert at == int(np.flatnonzero(mask.ravel() & (values.ravel() == best))[0])


def test_points_of_gives_grid_cell_centres_and_length(small_grid):
    """The compiled cell-centre conversion equals Grid.point_of, and the length is the polyline's."""
    import math

    from skills.planning import context

    cells = [(0, 0), (0, 1), (1, 2), (2, 2), (small_grid.height - 1, small_grid.width - 1)]
    path, length = context._points_of(small_grid, cells)
    assert path == tuple(small_grid.point_of(c) for c in cells)
    assert length == pytest.approx(sum(math.dist(a, b) for a, b in zip(path, path[1:])), rel=1e-12)
    assert context._points_of(small_grid, [(3, 4)])[1] == 0.0
