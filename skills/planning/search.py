"""Shortest paths on the grid (seed-spatial §4.1, §18.5): compiled A* and Dijkstra.

The 8-connected graph over the free configuration space is built once per grid (flat numpy edge
arrays in CSR order, free cells only, plus a per-cell edge map for the compiled searches). A plan's
weights are :class:`EdgeWeights`: w(u → v) = length · cell_cost(v) + extra(u → v), edges into
closed cells weighing ``BLOCKED``. They are held per cell; the per-edge array is built only when
something asks for it (the benchmark's baseline, tests).

- :func:`nearest` — A* to the nearest cell of a goal set, run backwards from every goal cell to the
  start so the heuristic targets one cell: max(octile, ALT) where ALT is the landmark bound
  max_k |d_k(v) - d_k(start)| (:mod:`skills.planning.landmarks`; tight in a home, where walls make
  straight-line bounds weak). Costs are never below the move length, so unweighted landmark
  distances bound every plan's weights; when the weights carry a per-grid cost floor that holds
  (the robot-safety cost of walls and furniture, which people, obstacles and constraints only
  raise) the compiled search uses landmark distances over that floor, a tighter exact bound.
- :meth:`SearchGraph.solve` — full single-/multi-source Dijkstra with predecessors, for the
  searches that need every distance (around's wavefronts, through₃'s farthest point).
- :meth:`SearchGraph.component` — the free cells connected to a cell within a mask.

All three run in the C extension ``skills.planning._astar``, a required part of the package
(``pip install`` compiles it and fails without a C compiler): one backend, measured ≥ 10× plain
heapq A* on whole plans (``hearth bench plan``), where scipy's Dijkstra on reduced costs was not.
Importing the planner without a matching build raises ImportError saying how to rebuild.

:func:`astar_python` / :func:`dijkstra_python` (in :mod:`skills.planning.baseline`) are the
plain pure-Python heapq searches the benchmark compares against on the same graph and weights.
"""
from __future__ import annotations

import importlib
import math
from dataclasses import dataclass

import numpy as np

from skills.grid import Grid
from skills.planning.baseline import astar_python, dijkstra_python, octile_to
from skills.planning.landmarks import ACTIVE_LANDMARKS, Landmarks, landmarks_of

__all__ = ["ACTIVE_LANDMARKS", "BLOCKED", "UNREACHABLE", "BoxSearchResult", "EdgeWeights", "Landmarks", "Leg", "SearchGraph", "SearchResult",
           "astar_python", "dijkstra_python", "graph_of", "landmarks_of", "nearest", "octile_to"]

BLOCKED = 1e9  # weight of an edge into a cell closed for this plan
UNREACHABLE = BLOCKED / 2
HEURISTIC_SCALE = 1.0 - 1e-9  # keeps the float bound strictly below the true distance

_OFFSETS = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))


EXTENSION_ABI = 3  # what this Python side expects of _astar.c (its ABI constant); bump both together


def load_extension():
    """The compiled searches (``skills.planning._astar``); ImportError when the module was not
    built, or was built from another version of ``_astar.c`` (a checkout updated without
    ``pip install -e .``: its buffers' layouts may differ, so it must not be used)."""
    rebuild = "rebuild it with `pip install -e .` (or `python setup.py build_ext --inplace`)"
    try:
        ext = importlib.import_module("skills.planning._astar")
    except ImportError as exc:
        raise ImportError(f"the planner's compiled searches (skills.planning._astar) are not built: {rebuild}") from exc
    if getattr(ext, "ABI", None) != EXTENSION_ABI:
        raise ImportError(f"skills.planning._astar was built from another version (ABI {getattr(ext, 'ABI', None)}, "
                          f"expected {EXTENSION_ABI}): {rebuild}")
    return ext


_astar = load_extension()


class SearchGraph:
    """Edge structure of a grid's free space (cached on the grid via :func:`graph_of`).

    Nodes are the free cells only (compressed indices); results are scattered back to the grid.
    """

    def __init__(self, grid: Grid) -> None:
        self.grid = grid
        h, w = grid.shape
        flat_free = grid.free.ravel()
        self.cells = np.flatnonzero(flat_free)  # node -> flat cell index
        self.node_of = -np.ones(h * w, dtype=np.int64)  # flat cell index -> node (or -1)
        self.node_of[self.cells] = np.arange(len(self.cells))
        ys, xs = np.divmod(self.cells, w)
        src_all, dst_all, len_all, dir_all = [], [], [], []
        for k, (dy, dx) in enumerate(_OFFSETS):
            y2, x2 = ys + dy, xs + dx
            ok = (y2 >= 0) & (y2 < h) & (x2 >= 0) & (x2 < w)
            ok[ok] &= grid.free[y2[ok], x2[ok]]
            src_all.append(self.node_of[ys[ok] * w + xs[ok]])
            dst_all.append(self.node_of[y2[ok] * w + x2[ok]])
            len_all.append(np.full(int(ok.sum()), math.hypot(dx, dy) * grid.resolution))
            dir_all.append(np.full(int(ok.sum()), k, dtype=np.int8))
        src = np.concatenate(src_all)
        dst = np.concatenate(dst_all)
        order = np.lexsort((dst, src))
        self.n = len(self.cells)
        self.src = src[order]
        self.dst = dst[order]
        self.dst_cell = self.cells[self.dst]  # flat grid index of each edge's target
        self.length = np.concatenate(len_all)[order]  # m
        self.direction = np.concatenate(dir_all)[order]
        self.indptr = np.searchsorted(self.src, np.arange(self.n + 1)).astype(np.int32)
        self.indices = self.dst.astype(np.int32)
        unit = np.array([(dx, dy) for dy, dx in _OFFSETS], dtype=float)
        self.unit_dirs = unit / np.hypot(unit[:, 0], unit[:, 1])[:, None]  # (8, 2) x, y
        self.step = np.array([math.hypot(dx, dy) * grid.resolution for dy, dx in _OFFSETS])  # = length per k
        # For the compiled searches: nbr[cell] bit k = an edge leaves the cell in direction k, and
        # edge_of[cell * 8 + k] = its index in CSR order (-1 where there is none).
        src_cell = self.cells[self.src]
        self.nbr = np.zeros(h * w, dtype=np.uint8)
        for k in range(8):
            self.nbr[src_cell[self.direction == k]] |= np.uint8(1 << k)
        self.edge_of = np.full(h * w * 8, -1, dtype=np.int32)
        self.edge_of[src_cell * 8 + self.direction] = np.arange(len(self.src), dtype=np.int32)

    @property
    def edges(self) -> int:
        return len(self.src)

    def edge_vectors(self) -> np.ndarray:
        """(E, 2) unit move direction of every edge (x, y)."""
        return self.unit_dirs[self.direction]

    def weights(self, cell_cost: np.ndarray, extra: np.ndarray | None = None,
                blocked: np.ndarray | None = None, floor: np.ndarray | None = None,
                floor_holds: bool | None = None) -> "EdgeWeights":
        """A plan's weights: length × cost of the entered cell (+ per-edge extra); blocked cells closed.

        ``floor``: a per-grid (H, W) cell cost believed ≤ ``cell_cost`` everywhere (checked before
        use, unless ``floor_holds`` says the caller has checked), whose landmarks then give the A* a
        tighter bound.
        """
        return EdgeWeights(self, cell_cost, extra, blocked, floor, floor_holds)

    def edge_weights(self, cell_cost: np.ndarray, extra: np.ndarray | None = None,
                     blocked: np.ndarray | None = None) -> np.ndarray:
        """The same weights as a per-edge array in CSR order."""
        cc = np.asarray(cell_cost, dtype=float).ravel()
        w = self.length * cc[self.dst_cell]
        if extra is not None:
            w = w + extra
        if blocked is not None:
            w[np.asarray(blocked).ravel()[self.dst_cell]] = BLOCKED
        return w

    def solve(self, sources, weights, theta: np.ndarray | None = None, box=None):
        """Single- (or multi-) source Dijkstra from (row, col) cells; closed cells are never entered.

        ``weights``: :class:`EdgeWeights` or a per-edge array in CSR order. ``theta`` ((H, W)
        angles): the result's ``acc`` then holds around's signed sum of wrapped angle differences
        along the search tree. ``box`` (row, column slices) holding the sources and every cell
        the search can reach (everything bordering it closed, else ValueError): the search runs
        over the box alone and returns a :class:`BoxSearchResult` (arrays over the box).
        """
        width = self.grid.width
        cells = [int(c[0]) * width + int(c[1]) for c in sources]
        nodes = [int(self.node_of[k]) for k in cells]
        if not nodes or any(k < 0 for k in nodes):
            raise ValueError("a search source is not in free space")
        cost, closed, edge_w = _c_weights(weights)
        whole = box is None
        if whole:
            box = (slice(0, self.grid.shape[0]), slice(0, width))
        i0, j0 = box[0].start, box[1].start
        bh, bw = box[0].stop - i0, box[1].stop - j0
        dist = np.empty(bh * bw)
        pred = np.empty(bh * bw, dtype=np.int64)
        th = None if theta is None else np.ascontiguousarray(theta[box], dtype=float).ravel()
        acc = None if theta is None else np.empty(bh * bw)
        _astar.dijkstra(width, self.nbr, self.edge_of, self.step, closed, cost, edge_w,
                        np.asarray(cells, dtype=np.int64), dist, pred, th, acc, i0, j0, bh, bw)
        acc = None if acc is None else acc.reshape(bh, bw)
        if whole:  # (over the whole grid, box-local indices are the grid's)
            return SearchResult(dist.reshape(bh, bw), pred, width, acc)
        return BoxSearchResult(box, dist.reshape(bh, bw), pred, acc)

    def component(self, mask: np.ndarray, cell) -> np.ndarray:
        """(H, W) bool: the cells of ``mask`` 8-connected to ``cell`` within it (empty if not in mask)."""
        mask = np.ascontiguousarray(mask, dtype=bool)
        i, j = int(cell[0]), int(cell[1])
        if not mask[i, j]:
            return np.zeros(mask.shape, bool)
        out = np.empty(mask.shape, dtype=bool)
        _astar.component(self.grid.width, mask.ravel(), i * self.grid.width + j, out.ravel())
        return out

    def csr_lists(self, weights) -> tuple[list[int], list[int], list[float]]:
        """The graph as plain Python lists (for the pure-Python baseline)."""
        return self.indptr.tolist(), self.indices.tolist(), _array(weights).tolist()


class EdgeWeights:
    """One plan's edge weights, held per cell: w(u → v) = length · cell_cost(v) + extra(u → v),
    ``BLOCKED`` into closed cells. Reads like the per-edge array (``np.asarray``, ``[e]``, ``len``),
    which :meth:`array` builds on first use; ``+ per_edge_extra`` gives new weights. Read-only.
    ``floor`` (optional): a cell cost that :meth:`floor_holds` checks is ≤ ``cell_cost`` (with
    extras ≥ 0), so that landmark distances over it bound this plan's costs from below.
    """

    __array_ufunc__ = None  # ndarray + EdgeWeights defers to __radd__

    def __init__(self, graph: SearchGraph, cell_cost: np.ndarray, extra: np.ndarray | None = None,
                 closed: np.ndarray | None = None, floor: np.ndarray | None = None,
                 floor_holds: bool | None = None) -> None:
        self.graph = graph
        self.cell_cost = np.ascontiguousarray(cell_cost, dtype=float).ravel()
        if self.cell_cost.size != graph.grid.shape[0] * graph.grid.width:
            raise ValueError(f"cell_cost has {self.cell_cost.size} values for a {graph.grid.shape} grid")
        self.extra = None if extra is None else np.ascontiguousarray(extra, dtype=float)
        if self.extra is not None and self.extra.shape != (graph.edges,):
            raise ValueError(f"extra must hold one value per edge ({graph.edges}), got {self.extra.shape}")
        self.closed = None if closed is None else np.ascontiguousarray(closed, dtype=bool).ravel()
        self.floor = floor
        self._floor_holds = None if floor is None or floor_holds is None else bool(floor_holds)
        self._array: np.ndarray | None = None

    def floor_holds(self) -> bool:
        """True when ``floor`` is given, cell_cost ≥ floor in every cell and every extra is ≥ 0
        (checked on first use unless the builder of the costs knew it)."""
        if self._floor_holds is None:
            f = self.floor
            self._floor_holds = bool(
                f is not None and np.size(f) == self.cell_cost.size
                and np.all(self.cell_cost >= np.asarray(f, dtype=float).ravel())
                and (self.extra is None or np.all(self.extra >= 0.0)))
        return self._floor_holds

    def array(self) -> np.ndarray:
        """(E,) weights in CSR order (cached)."""
        if self._array is None:
            self._array = self.graph.edge_weights(self.cell_cost, self.extra, self.closed)
        return self._array

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        a = self.array()
        return a.astype(dtype) if dtype is not None and dtype != a.dtype else (a.copy() if copy else a)

    def __len__(self) -> int:
        return self.graph.edges

    @property
    def shape(self) -> tuple[int]:
        return (self.graph.edges,)

    def __getitem__(self, key):
        return self.array()[key]

    def __add__(self, other) -> "EdgeWeights":
        extra = np.asarray(other, dtype=float)
        extra = np.broadcast_to(extra, self.shape) if extra.ndim == 0 else extra
        if self.extra is not None:
            extra = self.extra + extra
        return EdgeWeights(self.graph, self.cell_cost, extra, self.closed, self.floor)  # (extras: re-check)

    __radd__ = __add__


def _array(weights) -> np.ndarray:
    return weights.array() if isinstance(weights, EdgeWeights) else np.asarray(weights, dtype=float)


def _c_weights(weights):
    """(cost, closed, edge_w) buffers of the compiled searches."""
    if isinstance(weights, EdgeWeights):
        return weights.cell_cost, weights.closed, weights.extra
    return None, None, np.ascontiguousarray(weights, dtype=float)


@dataclass(frozen=True)
class SearchResult:
    dist: np.ndarray  # (H, W) path cost from the source(s), inf where unreachable
    pred: np.ndarray  # (H*W,) predecessor index, -9999 at sources/unreached
    width: int
    acc: np.ndarray | None = None  # (H, W) around's angle sums along the tree, when asked for

    @property
    def reachable(self) -> np.ndarray:
        return np.isfinite(self.dist)

    def path_to(self, cell) -> list[tuple[int, int]]:
        """Cells from the source to ``cell`` (inclusive)."""
        k = int(cell[0]) * self.width + int(cell[1])
        if not np.isfinite(self.dist.ravel()[k]):
            raise ValueError(f"cell {tuple(cell)} is unreachable")
        return _astar.path_to(self.width, np.ascontiguousarray(self.pred, dtype=np.int64), k)


@dataclass(frozen=True)
class BoxSearchResult:
    """A search over a box of the grid that held every cell it reached: its arrays over the box."""

    box: tuple[slice, slice]
    dist: np.ndarray  # (bh, bw) path cost from the source(s), inf where unreachable
    pred: np.ndarray  # (bh*bw,) box-local predecessor index, -9999 at sources/unreached
    acc: np.ndarray | None = None  # (bh, bw) around's angle sums along the tree, when asked for

    def path_to(self, cell) -> list[tuple[int, int]]:
        """Cells (grid rows and columns) from the source to ``cell`` (inclusive)."""
        i0, j0 = self.box[0].start, self.box[1].start
        bh, bw = self.dist.shape
        i, j = int(cell[0]) - i0, int(cell[1]) - j0
        if not (0 <= i < bh and 0 <= j < bw) or not np.isfinite(self.dist[i, j]):
            raise ValueError(f"cell {tuple(cell)} is unreachable")
        return _astar.path_to(bw, self.pred, i * bw + j, i0, j0)


@dataclass(frozen=True)
class Leg:
    """A shortest path to the nearest goal cell."""

    goal: tuple[int, int]
    cost: float
    cells: tuple[tuple[int, int], ...]


def nearest(graph: SearchGraph, start, goal_mask: np.ndarray, weights) -> Leg | None:
    """A* from ``start`` to the nearest cell of ``goal_mask`` (H, W bool); None if unreachable.

    Run backwards: from every goal cell, towards the single start cell, whose heuristic is tight.
    The search settles the start exactly when forward A* would, and the path read back from it is
    the forward shortest path to the nearest goal. ``weights``: :class:`EdgeWeights` or a per-edge
    array (CSR order) never below the move lengths.
    """
    w = graph.grid.width
    s_cell = int(start[0]) * w + int(start[1])
    s = int(graph.node_of[s_cell])
    if s < 0:
        raise ValueError("the search start is not in free space")
    flat_goals = np.asarray(goal_mask, dtype=bool).ravel()
    goal_cells = np.flatnonzero(flat_goals)
    goal_nodes = graph.node_of[goal_cells]
    keep = goal_nodes >= 0
    if not keep.all():
        goal_cells, goal_nodes = goal_cells[keep], goal_nodes[keep]
    if len(goal_nodes) == 0:
        return None
    if flat_goals[s_cell]:  # (the start is free: it is among the goal nodes)
        cell = divmod(s_cell, w)
        return Leg(cell, 0.0, (cell,))
    cost, closed, edge_w = _c_weights(weights)
    tight = isinstance(weights, EdgeWeights) and weights.floor_holds()
    lm = landmarks_of(graph, weights.floor) if tight else landmarks_of(graph)
    found = _astar.nearest(w, graph.nbr, graph.edge_of, graph.step, closed, cost, edge_w, goal_cells, s_cell,
                           lm.by_node, lm.active(s, goal_nodes), graph.node_of, HEURISTIC_SCALE)
    if found is None or found[0] >= UNREACHABLE:
        return None
    cells = tuple(found[1])
    return Leg(cells[-1], float(found[0]), cells)


def graph_of(grid: Grid) -> SearchGraph:
    return grid.cached(("search_graph",), lambda: SearchGraph(grid))
