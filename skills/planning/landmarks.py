"""Landmark (ALT) lower bounds for the planner's A* (seed-spatial §18.5), cached per grid.

K farthest-point landmarks and every free cell's distance to each, over the grid's free-space graph:
|d_k(v) - d_k(t)| ≤ d(v, t) by the triangle inequality, tight in a home where walls make
straight-line bounds weak. Used by :func:`skills.planning.search.nearest` (both backends).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

if TYPE_CHECKING:
    from skills.planning.search import SearchGraph

ACTIVE_LANDMARKS = 8  # landmarks the compiled A* reads per query (of the 16 cached per grid)


class Landmarks:
    """Distances from K farthest-point landmarks (the ALT heuristic), cached per grid.

    Unweighted (move lengths) by default: a bound for any weights never below the move length.
    With a ``floor`` cell cost, over the symmetric weights length · min(floor(u), floor(v)): a bound
    in both directions for any plan whose cell costs are ≥ the floor (tighter in a home, where the
    robot-safety cost near walls and doorways is what makes paths dear).
    """

    def __init__(self, graph: SearchGraph, k: int = 16, floor: np.ndarray | None = None) -> None:
        self.floor = floor
        w = graph.length
        if floor is not None:
            f = np.asarray(floor, dtype=float).ravel()
            w = graph.length * np.minimum(f[graph.cells[graph.src]], f[graph.dst_cell])
        g = csr_matrix((w, graph.indices, graph.indptr), shape=(graph.n, graph.n))
        rows = []
        first = int(np.argmin(graph.cells))
        d0 = dijkstra(g, directed=True, indices=first)
        nearest = np.where(np.isfinite(d0), d0, -1.0)
        for _ in range(k):
            lm = int(np.argmax(nearest))
            d = dijkstra(g, directed=True, indices=lm)
            rows.append(d)
            nearest = np.minimum(nearest, np.where(np.isfinite(d), d, -1.0))
        self.dist = np.vstack(rows)  # (K, n), inf across components
        self._finite = np.isfinite(self.dist)
        self.dist = np.where(self._finite, self.dist, 0.0)
        self.dist32 = self.dist.astype(np.float32)
        self.by_node = np.ascontiguousarray(self.dist.T)  # (n, K): what the compiled A* reads

    def active(self, node: int, goal_nodes: np.ndarray, count: int = ACTIVE_LANDMARKS) -> np.ndarray:
        """The ``count`` landmarks whose bound between ``node`` and the goals is largest on average
        (ALT's active landmarks: any subset keeps the bound admissible and consistent)."""
        goals = goal_nodes[:: max(1, len(goal_nodes) // 64)]
        score = np.abs(self.dist[:, goals] - self.dist[:, node:node + 1]).mean(axis=1)
        return np.sort(np.argsort(-score, kind="stable")[:count]).astype(np.int64)

def landmarks_of(graph: SearchGraph, floor: np.ndarray | None = None) -> Landmarks:
    """The grid's landmarks (unweighted, or over a per-grid ``floor`` cell cost; cached)."""
    if floor is None:
        return graph.grid.cached(("landmarks",), lambda: Landmarks(graph))
    lm = graph.grid.cached(("landmarks_floor", id(floor)), lambda: Landmarks(graph, floor=floor))
    return lm if lm.floor is floor else Landmarks(graph, floor=floor)  # (an id reused: not cached)
