"""World + action agents on the in-memory bus and virtual clock: driving, blocking, gripper."""
from __future__ import annotations

import math

from bus_schemas import action as A
from bus_schemas import planning as P
from agents.action import ActionAgent
from agents.runtime.clock import run_virtual
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus
from agents.world import WorldAgent, WorldAgentConfig


def run_steps(steps, *, start=None, timeout_s=120.0):
    async def main(clock):
        async with Harness(MemoryBus("act"), clock) as h:
            world = WorldAgent(h.bus, clock, WorldAgentConfig(map="home", start=start))
            await h.start(world, ActionAgent(h.bus, clock))
            results = []
            for i, step in enumerate(steps):
                req = P.ActionRequest(request_id=f"r{i}", step=step)
                h.publish(P.ACTION_REQUEST, req)
                res = await h.wait_for(A.RESULT, lambda m, r=req: m.request_id == r.request_id,
                                       timeout_s=timeout_s)
                results.append(res)
            return results, world.world.snapshot(), clock.now()

    return run_virtual(main)


def test_drive_through_door_ends_within_tolerance():
    path = ((5.75, 5.75), (5.75, 4.5), (3.0, 4.5))
    (res,), snap, t = run_steps([P.PlanStep(kind="drive", path=path, goal=(3.0, 4.5, math.pi))])
    assert res.ok, res.reason
    assert math.dist(snap.robot.pose[:2], (3.0, 4.5)) < 0.2
    assert abs(math.remainder(snap.robot.pose[2] - math.pi, 2 * math.pi)) < 0.15
    assert snap.robot.room == "living_room" and t < 60


def test_person_on_the_path_blocks_and_reports_the_obstacle():
    path = ((5.75, 5.75), (5.75, 3.5), (5.2, 1.0))
    (res,), snap, _ = run_steps([P.PlanStep(kind="drive", path=path)])
    assert not res.ok and res.code == "blocked"
    (x, y, r), *_ = res.blocked_by
    assert math.dist((x, y), (5.2, 2.3)) < 0.4  # the user standing at (5.2, 2.3)
    assert math.dist(snap.robot.pose[:2], (5.2, 2.3)) > 0.4  # stopped short of them


def approach(object_id: str, standoff: float):
    """A start pose 1 m out from the object's furniture edge, and the pose ``standoff`` from it."""
    from world2d.layout import load_map

    layout = load_map("home")
    obj = layout.entity(object_id)
    poly = layout.entity(obj.on).polygon
    best = None
    for a, b in zip(poly, poly[1:] + poly[:1]):  # nearest edge point of the table to the object
        ax, ay = a
        dx, dy = b[0] - ax, b[1] - ay
        t = max(0.0, min(1.0, ((obj.position[0] - ax) * dx + (obj.position[1] - ay) * dy) / (dx * dx + dy * dy)))
        q = (ax + t * dx, ay + t * dy)
        d = math.dist(q, obj.position)
        if best is None or d < best[0]:
            n = (dy / math.hypot(dx, dy), -dx / math.hypot(dx, dy))  # outward normal of a CCW polygon
            best = (d, q, n)
    _, (qx, qy), (nx, ny) = best
    heading = math.atan2(-ny, -nx)
    near = (qx + nx * standoff, qy + ny * standoff)
    far = (qx + nx * 1.0, qy + ny * 1.0)
    return (*far, heading), near, heading


def test_pick_out_of_reach_then_in_reach():
    start, near, heading = approach("B3", 0.32)
    far = P.PlanStep(kind="pick", object_id="B3")
    drive = P.PlanStep(kind="drive", path=(start[:2], near), goal=(*near, heading))
    pick = P.PlanStep(kind="pick", object_id="B3")
    (r1, r2, r3), snap, _ = run_steps([far, drive, pick], start=start)
    assert not r1.ok and "reach" in r1.reason
    assert r2.ok, r2.reason
    assert r3.ok, r3.reason
    assert snap.robot.holding == "B3"
