"""Shared state of one plan: the grid, its search graph, the cost model and the robot's progress.

Also the goal-selection pragmatics of §7.4.1 (seed-spatial §4.2, rules P1 and P2):
- the argmax of the goal field over reachable free space, and when several cells score 1 the one
  farthest from the plateau's edges (most central);
- in an instruction sequence the nearest cell ≥ 80 % of the maximum, or one robot width inside
  the reference (for rooms we use the entry distance alone: 80 % of at() lies outside the walls);
- saturating fields (``away_from``) have no unique maximum: the nearest cell ≥ 95 % of it (ours).
"""
from __future__ import annotations

import math
import threading
from collections import OrderedDict
from dataclasses import dataclass, field as dc_field

import numpy as np
import cv2

from skills.grid import Grid
from skills.planning.costs import CostModel
from skills.planning.search import EdgeWeights, SearchGraph, SearchResult, load_extension, nearest
from skills.planning.types import PlanningError, Step
from skills.scene import Scene

_ext = load_extension()

EMPTY_FIELD = 1e-6  # a goal field whose maximum over free space is below this is empty
SEQUENCE_FRACTION = 0.8  # §7.4.1: "80 % of the maximum weight value"
UNREACHABLE_FRACTION = 0.8  # best reachable below this share of the best anywhere = can't get there


@dataclass
class PlanContext:
    scene: Scene
    grid: Grid
    graph: SearchGraph
    costs: CostModel
    robot_pose: tuple[float, float, float]
    in_sequence: bool = False
    cell: tuple[int, int] = (0, 0)
    heading: float = 0.0
    steps: list[Step] = dc_field(default_factory=list)
    variants: list[str] = dc_field(default_factory=list)
    goal_field: np.ndarray | None = None
    people: dict = dc_field(default_factory=dict)  # id -> (x, y) of people now
    drive_length: float = 0.0  # m, every drive so far
    _weights: dict = dc_field(default_factory=dict)

    def __post_init__(self) -> None:
        self.heading = float(self.robot_pose[2])
        try:
            self.cell = self.grid.nearest_free(self.robot_pose[:2], self.costs.free)
        except Exception as exc:
            raise PlanningError("I have no room to move here.") from exc

    @property
    def free(self) -> np.ndarray:
        return self.costs.free

    @property
    def position(self) -> tuple[float, float]:
        return self.grid.point_of(self.cell)

    def weights(self, restrict: np.ndarray | None = None, key=None) -> EdgeWeights:
        wkey = None if restrict is None else (key if key is not None else id(restrict))
        if wkey not in self._weights:
            self._weights[wkey] = self.costs.weights(self.graph, restrict)
        return self._weights[wkey]

    def search(self, start=None, restrict: np.ndarray | None = None, key=None, theta=None, box=None):
        """Full Dijkstra from ``start`` (default: the robot's cell), optionally inside a region
        (``theta``: also sum these angles along the tree; ``box``: a box holding the region and the
        start, to search over it only; see ``SearchGraph.solve``)."""
        start = self.cell if start is None else start
        return self.graph.solve([start], self.weights(restrict, key), theta=theta, box=box)

    def reach(self, restrict: np.ndarray | None = None, key=None) -> np.ndarray:
        """Free cells connected to the robot's cell (inside ``restrict`` when given)."""
        rkey = ("reach", None if restrict is None else (key if key is not None else id(restrict)), self.cell)
        if rkey not in self._weights:
            mask = self.free if restrict is None else (self.free & restrict)
            self._weights[rkey] = self.graph.component(mask, self.cell)
        return self._weights[rkey]

    def drive(self, result: SearchResult, goal, variant: str, *, face=None) -> Step:
        """Append a drive along a full search's tree to ``goal`` and move the robot there."""
        return self._append_drive(result.path_to(goal), variant, face)

    def go_to_mask(self, mask: np.ndarray, variant: str, *, what: str = "there", restrict=None, key=None,
                   face=None, face_at=None) -> Step:
        """A* to the nearest cell of ``mask`` and drive there (``face_at(cell)`` gives a point to face)."""
        step = self.try_go_to_mask(mask, variant, restrict=restrict, key=key, face=face, face_at=face_at)
        if step is None:
            raise PlanningError(self.no_way(what, mask))
        return step

    def no_way(self, what: str, goal_mask: np.ndarray) -> str:
        """"I can't get there from here", with what is in the way when the planner can tell."""
        from skills.planning.blocked import why_no_way  # (blocked imports this module's users)

        why = why_no_way(self, goal_mask & self.free)
        return f"I can't get {what} from here; {why}." if why else f"I can't get {what} from here."

    def try_go_to_mask(self, mask: np.ndarray, variant: str, *, restrict=None, key=None, face=None,
                       face_at=None) -> Step | None:
        leg = nearest(self.graph, self.cell, mask & self.reach(restrict, key), self.weights(restrict, key))
        if leg is None:
            return None
        if face_at is not None:
            face = face_at(leg.goal)
        return self._append_drive(list(leg.cells), variant, face)

    def go(self, values: np.ndarray, *, what: str, variant: str, policy: str = "max", depth=None,
           face=None, restrict=None, key=None) -> Step:
        """Choose the goal from a goal field (pragmatics below) and drive there."""
        mask = self.goal_mask(values, self.reach(restrict, key), what=what, policy=policy, depth=depth)
        return self.go_to_mask(mask, variant, what=what, restrict=restrict, key=key, face=face)

    def _append_drive(self, cells, variant: str, face) -> Step:
        path, length = _points_of(self.grid, cells)  # the cells' centres, = grid.point_of of each
        if face is not None:
            heading = math.atan2(face[1] - path[-1][1], face[0] - path[-1][0])
        elif len(path) >= 2:
            heading = math.atan2(path[-1][1] - path[-2][1], path[-1][0] - path[-2][0])
        else:
            heading = self.heading
        step = Step("drive", path=path, goal=(path[-1][0], path[-1][1], float(heading)), variant=variant)
        self.steps.append(step)
        self.drive_length += length
        self.cell = (int(cells[-1][0]), int(cells[-1][1]))
        self.heading = float(heading)
        return step

    def turn_to(self, heading: float) -> Step:
        d = float(math.remainder(heading - self.heading, 2 * math.pi))
        x, y = self.position
        step = Step("turn", goal=(x, y, float(heading)), turn=d)
        self.steps.append(step)
        self.heading = float(heading)
        return step

    # ----- goal selection ----------------------------------------------------------------------
    def goal_mask(self, values: np.ndarray, reach: np.ndarray, *, what: str, policy: str = "max",
                  depth: np.ndarray | None = None) -> np.ndarray:
        """The goal cells of a leg (the nearest by path cost is taken); see the module docstring."""
        free = self.free
        best_all, at = _masked_max_at(values, free)  # fields are >= 0
        if best_all < EMPTY_FIELD:  # (also when nothing is free)
            raise PlanningError(f"There is nowhere {what}.")
        valid = free & reach
        # The first cell holding the best free value is usually reachable; then so is the best.
        best = best_all if valid.flat[at] else _masked_max_at(values, valid)[0]
        if best < EMPTY_FIELD or best < UNREACHABLE_FRACTION * best_all:
            raise PlanningError(self.no_way(what, free & (values >= UNREACHABLE_FRACTION * best_all)))
        if (self.in_sequence and policy != "exact") or policy == "sequence":
            if depth is not None:
                # A region (a room): the minimum entry distance, so the robot is in it and not at
                # its doorstep (80 % of at() is reached 0.67 σ outside the walls).
                deep = valid & (depth >= self.scene.robot_width)
                if np.any(deep):
                    return deep
            return valid & (values >= SEQUENCE_FRACTION * best)
        if policy == "nearest_95":
            return valid & (values >= 0.95 * best)
        plateau = valid & (values >= best - 1e-9)
        if best >= 1.0 - 1e-9 and np.count_nonzero(plateau) > 1:
            out = np.zeros(plateau.shape, bool)
            out[_most_central(plateau)] = True
            return out
        return valid & (values >= (1.0 - 1e-3) * best)


def _masked_max_at(values: np.ndarray, mask: np.ndarray) -> tuple[float, int]:
    """``max(values[mask], initial=0)`` and the flat index of its first cell, in one pass.

    ``values`` is a field (finite, >= 0), so ``values * mask`` is the value on the mask and 0 off
    it, and its maximum is the masked one, the same float.
    """
    prod = np.multiply(values, mask)
    k = int(np.argmax(prod))
    return max(float(prod.flat[k]), 0.0), k


def _points_of(grid: Grid, cells) -> tuple[tuple[tuple[float, float], ...], float]:
    """The centres of a path's cells (as ``grid.point_of`` computes them) and the path's length."""
    return _ext.points_of(cells, grid.resolution)


MOST_CENTRAL_MEMO = 64  # plateaus remembered per grid (a room's plateau recurs until people enter it)


def _most_central(plateau: np.ndarray) -> tuple[int, int]:
    """The plateau cell farthest from its edges (the first in row order on ties).

    The exact distance transform runs on the plateau's bounding box with a one-cell ring of zeros:
    every cell's nearest non-plateau cell lies in that box or on its ring, so the distances are
    those of the whole grid (with the grid's border counting as an edge). The answer is a pure
    function of the plateau, remembered by its content: the plateau of "go to the kitchen" is the
    same plan after plan while nobody stands in the kitchen.
    """
    key = (plateau.shape, np.packbits(plateau).tobytes())
    memo = _MOST_CENTRAL
    with _MEMO_LOCK:  # (plans may run in threads)
        if key in memo:
            memo.move_to_end(key)
            return memo[key]
    rows = np.flatnonzero(plateau.any(axis=1))
    cols = np.flatnonzero(plateau.any(axis=0))
    i0, j0 = int(rows[0]), int(cols[0])
    box = plateau[i0:int(rows[-1]) + 1, j0:int(cols[-1]) + 1]
    ring = np.zeros((box.shape[0] + 2, box.shape[1] + 2), dtype=np.uint8)
    ring[1:-1, 1:-1] = box
    central = cv2.distanceTransform(ring, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]
    i, j = _argmax(central, box)
    out = (i0 + i, j0 + j)
    with _MEMO_LOCK:
        memo[key] = out
        if len(memo) > MOST_CENTRAL_MEMO:
            memo.popitem(last=False)
    return out


_MOST_CENTRAL: OrderedDict = OrderedDict()  # keyed by shape and content: valid on any grid
_MEMO_LOCK = threading.Lock()


def _argmin(values: np.ndarray, mask: np.ndarray) -> tuple[int, int]:
    if not np.any(mask):
        raise PlanningError("I couldn't find a place to stop.")
    v = np.where(mask, values, np.inf)
    k = int(np.argmin(v))
    return divmod(k, values.shape[1])


def _argmax(values: np.ndarray, mask: np.ndarray) -> tuple[int, int]:
    v = np.where(mask, values, -np.inf)
    k = int(np.argmax(v))
    return divmod(k, values.shape[1])
