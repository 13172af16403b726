"""Plain pure-Python heapq searches: the baseline ``hearth bench plan`` measures the planner against
(``hearth bench plan``), and the reference the search tests compare with. Graphs are CSR lists (``indptr``,
``indices``, per-edge ``weights``) as :meth:`skills.planning.search.SearchGraph.csr_lists` gives them.
"""
from __future__ import annotations

import heapq
import math

UNREACHABLE = 5e8  # = skills.planning.search.UNREACHABLE: an edge this heavy is closed


def octile_to(node_cells: list[tuple[int, int]], goal: int, resolution: float) -> list[float]:
    """Octile distance (m) from every node to one goal node: the classic grid A* heuristic."""
    gy, gx = node_cells[goal]
    k = math.sqrt(2.0) - 1.0
    out = []
    for y, x in node_cells:
        dx, dy = abs(x - gx), abs(y - gy)
        out.append(resolution * (max(dx, dy) + k * min(dx, dy)))
    return out


def astar_python(indptr: list[int], indices: list[int], weights: list[float], h: list[float],
                 start: int, goals: set[int]) -> tuple[float, list[int]]:
    """Plain pure-Python heapq A* to the nearest of ``goals`` (the benchmark's baseline).

    ``h`` must be a consistent lower bound on the cost to the goal set (octile distance to a single
    goal, or the Euclidean distance to the set); edge weights are never below the move length.
    """
    best = {start: 0.0}
    parent = {start: -1}
    heap = [(h[start], 0.0, start)]
    closed = set()
    while heap:
        _, g, u = heapq.heappop(heap)
        if u in closed:
            continue
        if u in goals:
            path = [u]
            while parent[path[-1]] >= 0:
                path.append(parent[path[-1]])
            return g, path[::-1]
        closed.add(u)
        for e in range(indptr[u], indptr[u + 1]):
            v = indices[e]
            ng = g + weights[e]
            if ng < best.get(v, math.inf) and ng < UNREACHABLE:
                best[v] = ng
                parent[v] = u
                heapq.heappush(heap, (ng + h[v], ng, v))
    return math.inf, []


def dijkstra_python(indptr: list[int], indices: list[int], weights: list[float], start: int) -> dict[int, float]:
    """Plain pure-Python heapq Dijkstra over everything reachable (the baseline of full searches)."""
    dist = {start: 0.0}
    heap = [(0.0, start)]
    done = set()
    while heap:
        g, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        for e in range(indptr[u], indptr[u + 1]):
            v = indices[e]
            ng = g + weights[e]
            if ng < dist.get(v, math.inf) and ng < UNREACHABLE:
                dist[v] = ng
                heapq.heappush(heap, (ng, v))
    return dist
