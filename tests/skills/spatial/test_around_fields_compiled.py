"""The compiled around fields (accumulated angle summed by the Dijkstra along its tree, meet points)
equal numpy references bit for bit on random band searches over the shipped maps (Algorithm 7.1)."""
from __future__ import annotations

import numpy as np
import pytest

from skills.grid import Grid
from skills.planning import path_around as pa
from skills.planning.search import SearchResult, graph_of
from skills.scene import Scene
from world2d.layout import load_map

TWO_PI = 2.0 * np.pi


def _accumulated_angle_in_numpy(result: SearchResult, box, xs: np.ndarray, ys: np.ndarray, centre) -> np.ndarray:
    """Around's angle sums in numpy (the reference): the same additions as the compiled search,
    one tree level at a time, so the same floats."""
    i0, j0 = box[0].start, box[1].start
    sub = result.dist[box]
    bh, bw = sub.shape
    w = result.width
    out = np.full(bh * bw, np.nan)
    reached_box = np.flatnonzero(np.isfinite(sub.ravel()))
    if len(reached_box) == 0:
        return out.reshape(bh, bw)
    ri, rj = np.divmod(reached_box, bw)
    reached = (ri + i0) * w + (rj + j0)
    local = np.full(bh * bw, -1, dtype=np.int64)
    local[reached_box] = np.arange(len(reached_box))
    pred = result.pred[reached]
    has = pred >= 0
    q = np.where(has, pred, reached)  # no predecessor: the cell itself (any in-box index will do)
    qi, qj = np.divmod(q, w)
    p = np.where(has, local[(qi - i0) * bw + (qj - j0)], -1)
    theta = np.arctan2(ys.ravel()[reached] - centre[1], xs.ravel()[reached] - centre[0])
    out[reached_box] = _sum_along_tree(p, theta)
    return out.reshape(bh, bw)


def _sum_along_tree(p: np.ndarray, th: np.ndarray) -> np.ndarray:
    """acc[v] = acc[parent] + wrap(θ_v − θ_parent) from the roots (``p`` < 0) down, level by level."""
    root = p < 0
    parent = np.where(root, 0, p)
    step = _wrap_difference(th - th[parent])
    acc = np.where(root, 0.0, np.nan)
    done = root.copy()
    while not done.all():
        ready = ~done & done[parent]
        if not ready.any():
            raise ValueError("the predecessors do not form a tree")
        acc[ready] = acc[parent[ready]] + step[ready]
        done |= ready
    return acc


def _wrap_difference(a: np.ndarray) -> np.ndarray:
    """``geometry.wrap_angle`` for differences of two angles in [-π, π] (so π - a ∈ [-π, 3π]),
    without ``np.mod``: there ``mod(x, 2π)`` is x, x + 2π (x < 0) or the exact x - 2π (x ≥ 2π,
    Sterbenz), the very floats ``np.mod`` returns (a zero's sign aside, which π - m erases)."""
    x = np.pi - a
    return np.pi - np.where(x < 0.0, x + TWO_PI, np.where(x >= TWO_PI, x - TWO_PI, x))


def _meet_points_numpy(acc: np.ndarray) -> np.ndarray:
    """Meet points in numpy (the reference)."""
    meet = np.zeros(acc.shape, bool)
    pos = acc > 0
    h, w = acc.shape
    with np.errstate(invalid="ignore"):
        for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
            y0, y1 = max(0, -dy), h - max(0, dy)
            x0, x1 = max(0, -dx), w - max(0, dx)
            hit = np.abs(acc[y0:y1, x0:x1] - acc[y0 + dy:y1 + dy, x0 + dx:x1 + dx]) >= pa.MEET_DIFF
            meet[y0:y1, x0:x1] |= hit & pos[y0:y1, x0:x1]
            meet[y0 + dy:y1 + dy, x0 + dx:x1 + dx] |= hit & pos[y0 + dy:y1 + dy, x0 + dx:x1 + dx]
    return meet


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    return np.array_equal(nan_a, nan_b) and np.array_equal(a[~nan_a].view(np.int64), b[~nan_b].view(np.int64))


@pytest.mark.parametrize("map_name", ["home", "apartment", "lab"])
def test_compiled_angle_and_meet_points_equal_numpy(map_name):
    scene = Scene.from_layout(load_map(map_name))
    grid = Grid(scene, 0.05)
    graph = graph_of(grid)
    rng = np.random.default_rng(7)
    free = np.argwhere(grid.free)
    ii, jj = np.indices(grid.shape)
    for _ in range(15):
        c, src = free[rng.integers(len(free))], free[rng.integers(len(free))]
        rad = rng.integers(10, 60)
        band = ((ii - c[0]) ** 2 + (jj - c[1]) ** 2 <= rad * rad) & grid.free
        band[tuple(src)] = True
        cost = np.ones(grid.shape) + rng.random(grid.shape) * (rng.random() < 0.5)
        centre = (float(grid.xs[tuple(c)]) + rng.normal() * 0.3, float(grid.ys[tuple(c)]))
        theta = np.arctan2(grid.ys - centre[1], grid.xs - centre[0])
        weights = graph.weights(cost, blocked=~band)
        res = graph.solve([tuple(src)], weights, theta=theta)
        plain = graph.solve([tuple(src)], weights)
        assert res.acc is not None and plain.acc is None
        assert np.array_equal(res.dist, plain.dist) and np.array_equal(res.pred, plain.pred)
        box = pa._box_of(band, src)
        compiled = np.ascontiguousarray(res.acc[box])
        reference = _accumulated_angle_in_numpy(plain, box, grid.xs, grid.ys, centre)
        assert _same(compiled, reference)
        assert np.all(np.isnan(res.acc[~np.isfinite(res.dist)]))  # unreached: NaN, also beyond the box
        # The same search over the box alone: the same numbers, the same tree, the same paths.
        boxed = graph.solve([tuple(src)], weights, theta=theta, box=box)
        assert np.array_equal(boxed.dist, res.dist[box]) and _same(boxed.acc, compiled)
        i0, j0 = box[0].start, box[1].start
        bh, bw = boxed.dist.shape
        full_pred = res.pred.reshape(grid.shape)[box].ravel()
        local = np.where(boxed.pred >= 0, boxed.pred, -1)
        as_grid = np.where(local >= 0, (local // bw + i0) * grid.width + local % bw + j0, full_pred)
        assert np.array_equal(as_grid, full_pred)
        far = np.unravel_index(int(np.argmax(np.where(np.isfinite(boxed.dist), boxed.dist, -1))), boxed.dist.shape)
        cell = (i0 + int(far[0]), j0 + int(far[1]))
        assert boxed.path_to(cell) == res.path_to(cell)
        assert np.array_equal(pa.meet_points(compiled), _meet_points_numpy(reference))
        negative = np.empty(compiled.shape, bool)  # the compiled meet points' other side
        pa._ext.meet_points(compiled.shape[1], np.ascontiguousarray(compiled), pa.MEET_DIFF, -1, negative)
        assert np.array_equal(negative, _meet_points_numpy(-reference))


def test_angle_sums_follow_the_tree_from_the_root():
    """A hand-built tree: each value is the parent's plus the wrapped step (crossing ±π unwraps)."""
    p = np.array([-1, 0, 1, 2, 0])
    th = np.array([3.0, -3.0, -2.5, 2.9, 2.0])
    acc = _sum_along_tree(p, th)
    two_pi = 2 * np.pi
    step = lambda a, b: (b - a + np.pi) % two_pi - np.pi  # noqa: E731
    expected = [0.0, step(3.0, -3.0)]
    expected.append(expected[1] + step(-3.0, -2.5))
    expected.append(expected[2] + step(-2.5, 2.9))
    expected.append(step(3.0, 2.0))
    assert np.allclose(acc, expected, atol=1e-12)
    with pytest.raises(ValueError):
        _sum_along_tree(np.array([1, 0]), np.zeros(2))  # a cycle, no root


def test_a_box_search_refuses_a_box_it_could_leave():
    """The box must hold every cell the search can reach: an open cell on its border raises."""
    scene = Scene.from_layout(load_map("home"))
    grid = Grid(scene, 0.05)
    graph = graph_of(grid)
    free = np.argwhere(grid.free)
    src, elsewhere = tuple(free[len(free) // 2]), tuple(free[0])
    weights = graph.weights(np.ones(grid.shape), blocked=~grid.free)  # the whole free space is open
    box = (slice(src[0] - 3, src[0] + 4), slice(src[1] - 3, src[1] + 4))
    with pytest.raises(ValueError, match="leave the box"):
        graph.solve([src], weights, box=box)
    with pytest.raises(ValueError, match="outside the grid or the box"):
        graph.solve([elsewhere], weights, box=box)
