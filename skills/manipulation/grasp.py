"""Grasp fields: how likely a grasp succeeds with the base at each point (seed-spatial §11.1, §18.10).

Proximity-based (Fig. 7.11a, "a general-purpose proximity field based on the robot's grasp radius"):
g(p) = 1 for d ≤ r_g, exp(-(d - r_g)²/2σ_g²) out to the reach, 0 beyond, with d the distance from
the base centre to the object and r_g the preferred stand-off. Orientation-based for objects with a
handle (Fig. 7.11b): × max(0, cos(φ(p) - φ_handle)), φ(p) the bearing of p from the object. The
robot drives to the best reachable base position in free space (§7.6.1).

Reach. The seed's fields rest on the arm's reach distance; ours is ``ARM_REACH_M`` = 1.00 m from the
base's centre of rotation: the Pioneer 2-DX's nose lies 0.26 m ahead of it (``world2d.robot``
footprint) and an assistive arm of the Kinova JACO class (0.90 m maximum reach from its shoulder)
mounted there, its shoulder about 0.35 m below a 0.75 m table top, reaches √(0.90² − 0.35²) ≈ 0.83 m
horizontally, of which we count 0.74 m (the gripper comes down onto the object, not at full
stretch). The world's gripper checks the same 1.00 m (``agents.world.WorldAgentConfig.reach_m``);
plans keep ``REACH_MARGIN_M`` in hand for the path follower's goal tolerance, so ``REACH_M`` (what
plans use) is 0.90 m: the middle of a 1.1 m-square table is within reach from each free side, the
middle of a 1.6 m-wide bed is not.

An arm does not reach through things: ``arm_clear`` keeps base cells whose straight line to the
object crosses no wall and no furniture other than the object's own support.
"""
from __future__ import annotations

import numpy as np

from skills.grid import Grid
from skills.scene import Entity

ARM_REACH_M = 1.00  # base centre to the farthest point the gripper reaches (see the module docstring)
REACH_MARGIN_M = 0.10  # the path follower's goal tolerance (0.05 m) and as much again for the final turn
REACH_M = ARM_REACH_M - REACH_MARGIN_M  # what plans use
GRASP_STANDOFF_M = 0.45  # preferred base-to-object distance
GRASP_SIGMA_M = 0.20  # fall-off beyond the stand-off: g(REACH_M) ≈ 0.04
ARM_SAMPLES = 24  # points tested along each base-to-object line


def _window(grid: Grid, point, reach: float):
    i, j = grid.cell_of(point)
    span = int(np.ceil(reach / grid.resolution)) + 1
    return (slice(max(0, i - span), i + span + 1), slice(max(0, j - span), j + span + 1))


def grasp_field(grid: Grid, obj: Entity, free: np.ndarray | None = None, reach: float = REACH_M) -> np.ndarray:
    """(H, W) grasp potential of every base position; 0 outside free space or reach."""
    if obj.position is None:
        raise ValueError(f"{obj.id} has no position to grasp")
    ox, oy = obj.position
    free = grid.free if free is None else free
    out = np.zeros(grid.shape)
    sl = _window(grid, (ox, oy), reach)
    xs, ys = grid.xs[sl], grid.ys[sl]
    d = np.sqrt((xs - ox) ** 2 + (ys - oy) ** 2)
    g = np.where(d <= GRASP_STANDOFF_M, 1.0, np.exp(-((d - GRASP_STANDOFF_M) ** 2) / (2.0 * GRASP_SIGMA_M ** 2)))
    g = np.where(d <= reach, g, 0.0)
    if obj.handle is not None:
        phi = np.arctan2(ys - oy, xs - ox)
        g = g * np.maximum(0.0, np.cos(phi - obj.handle))
    out[sl] = np.where(free[sl], g, 0.0)
    return out


def arm_clear(grid: Grid, point, allowed: np.ndarray, reach: float = REACH_M,
              candidates: np.ndarray | None = None) -> np.ndarray:
    """(H, W) bool: the straight line from the cell centre to ``point`` crosses no occupied cell
    except those in ``allowed`` (the support the object rests on); False beyond the window (and
    off ``candidates``, when given: only those cells are tested)."""
    sl = _window(grid, point, reach)
    px, py = float(point[0]), float(point[1])
    ii, jj = np.nonzero(np.ones(grid.xs[sl].shape, bool) if candidates is None else candidates[sl])
    out = np.zeros(grid.shape, bool)
    if len(ii) == 0:
        return out
    ii, jj = ii + sl[0].start, jj + sl[1].start
    xs, ys = grid.xs[ii, jj][:, None], grid.ys[ii, jj][:, None]
    t = np.linspace(0.0, 1.0, ARM_SAMPLES)[None, :]
    res = grid.resolution
    ci = np.clip(((ys + t * (py - ys)) / res).astype(np.int64), 0, grid.height - 1)
    cj = np.clip(((xs + t * (px - xs)) / res).astype(np.int64), 0, grid.width - 1)
    blocked = grid.occupied[ci, cj] & ~allowed[ci, cj]
    out[ii, jj] = ~blocked.any(axis=-1)
    return out


def wall_cells(grid: Grid) -> np.ndarray:
    """(H, W) bool: wall and outside-every-room cells (no arm passes them; furniture edges it may)."""
    from skills.grid import WALL_THICKNESS_M
    from skills.scene import WALL_ID

    def build():
        out = grid.room_label < 0
        if grid.scene.has(WALL_ID):
            out = out | (grid.distance_to(WALL_ID) <= WALL_THICKNESS_M / 2.0)
        return out
    return grid.cached(("wall_cells",), build)


def wall_clear_from(grid: Grid, base, reach: float = REACH_M) -> np.ndarray:
    """(H, W) bool: the straight line from ``base`` to the cell centre crosses no wall (within reach)."""
    sl = _window(grid, base, reach)
    bx, by = float(base[0]), float(base[1])
    xs, ys = grid.xs[sl][..., None], grid.ys[sl][..., None]
    t = np.linspace(0.0, 1.0, ARM_SAMPLES)[None, None, :]
    sx, sy = bx + t * (xs - bx), by + t * (ys - by)
    ci = np.clip((sy / grid.resolution).astype(np.int64), 0, grid.height - 1)
    cj = np.clip((sx / grid.resolution).astype(np.int64), 0, grid.width - 1)
    out = np.zeros(grid.shape, bool)
    out[sl] = ~wall_cells(grid)[ci, cj].any(axis=-1)
    return out
