"""Grasp fields: how likely a grasp succeeds with the base at each point (seed-spatial §11.1, §18.10).

Proximity-based (Fig. 7.11a, "a general-purpose proximity field based on the robot's grasp radius"):
g(p) = 1 for d ≤ r_g, exp(-(d - r_g)²/2σ_g²) out to the reach, 0 beyond, with d the distance from
the base centre to the object and r_g the preferred stand-off. Orientation-based for objects with a
handle (Fig. 7.11b): × max(0, cos(φ(p) - φ_handle)), φ(p) the bearing of p from the object. The
robot drives to the best reachable base position in free space (§7.6.1).

Reach. The seed's fields rest on the arm's reach distance; ours is ``ARM_REACH_M`` = 0.90 m from the
base's centre of rotation: the Pioneer 2-DX's nose lies 0.26 m ahead of it (``world2d.robot``
footprint) and an assistive arm of the Kinova JACO class (0.90 m maximum reach from its shoulder)
mounted at the front covers about 0.65 m horizontally at table height. The world's gripper checks
the same 0.90 m (``agents.world.WorldAgentConfig.reach_m``); plans keep ``REACH_MARGIN_M`` in hand
for the path follower's goal tolerance, so ``REACH_M`` (what plans use) is 0.85 m.

An arm does not reach through things: ``arm_clear`` keeps base cells whose straight line to the
object crosses no wall and no furniture other than the object's own support.
"""
from __future__ import annotations

import numpy as np

from skills.grid import Grid
from skills.scene import Entity

ARM_REACH_M = 0.90  # base centre to the farthest point the gripper reaches (see the module docstring)
REACH_MARGIN_M = 0.05  # the path follower's goal tolerance
REACH_M = ARM_REACH_M - REACH_MARGIN_M  # what plans use
GRASP_STANDOFF_M = 0.45  # preferred base-to-object distance
GRASP_SIGMA_M = 0.20  # fall-off beyond the stand-off: g(REACH_M) ≈ 0.22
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


def arm_clear(grid: Grid, point, allowed: np.ndarray, reach: float = REACH_M) -> np.ndarray:
    """(H, W) bool: the straight line from the cell centre to ``point`` crosses no occupied cell
    except those in ``allowed`` (the support the object rests on); False beyond the window."""
    sl = _window(grid, point, reach)
    px, py = float(point[0]), float(point[1])
    xs, ys = grid.xs[sl][..., None], grid.ys[sl][..., None]
    t = np.linspace(0.0, 1.0, ARM_SAMPLES)[None, None, :]
    sx, sy = xs + t * (px - xs), ys + t * (py - ys)
    res = grid.resolution
    ci = np.clip((sy / res).astype(np.int64), 0, grid.height - 1)
    cj = np.clip((sx / res).astype(np.int64), 0, grid.width - 1)
    blocked = grid.occupied & ~allowed
    out = np.zeros(grid.shape, bool)
    out[sl] = ~blocked[ci, cj].any(axis=-1)
    return out
