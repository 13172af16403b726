"""``action``: turns plan steps into body commands for the chosen embodiment.

Drive steps run a pure-pursuit follower (``skills.control.path_follow``) against the world
state, speed-limited, and stop within the goal tolerance; the laser is watched for unmapped
obstacles on the path ahead (``skills.control.obstacles``), which stop the base and report
``code="blocked"`` so the planner can replan (seed Fig. 9.3); what the map already has (walls,
furniture, from the map ``world`` serves) does not block. Pick, place and hand-over go to the gripper.
The coach's gestures, faces and lip timing drive the physical or the virtual Bandit
(``agents.action.coach_body.CoachBody``, ``embodiment``).
"""
from __future__ import annotations

import asyncio
import math

import msgspec
import numpy as np

from bus_schemas import action as A
from bus_schemas import planning as P
from bus_schemas import world as W
from agents.action.coach_body import CoachBody
from agents.runtime.agent import Agent, on
from agents.runtime.world_map import MapFollower, MapUnavailable
from skills.control.obstacles import blocking_obstacles
from skills.control.path_follow import FollowerConfig, PathFollower, wrap
from world2d import geometry


def mapped_segments(layout) -> np.ndarray:
    """Walls and furniture outlines of a map as (n, 2, 2) segments: what the laser may hit unblocked."""
    segs = list(geometry.wall_segments(layout))
    for f in layout.furniture:
        n = len(f.polygon)
        segs += [(f.polygon[i], f.polygon[(i + 1) % n]) for i in range(n)]
    return np.asarray(segs, dtype=float).reshape(-1, 2, 2)


class ActionConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    world_timeout_s: float = 10.0  # how long a drive waits for world's map (its walls) before it fails
    control_hz: float = 20.0
    max_speed_mps: float = 0.5
    goal_tolerance_m: float = 0.05
    corridor_m: float = 0.30  # laser hits this close to the path ahead block it
    gripper_timeout_s: float = 5.0
    watch_obstacles: bool = True
    embodiment: str = "physical"  # coach side (agents.action.coach_body): physical Bandit or on-screen robot
    view_hz: float = 10.0  # virtual embodiment: joint steps and redraw checks per second


class ActionAgent(CoachBody, Agent):
    name = "action"
    publishes = (A.DRIVE, A.GRIPPER, A.RESULT, A.ARMS, A.FACE, A.ROBOT_VIEW)
    Config = ActionConfig

    def __init__(self, bus, clock=None, config: ActionConfig | None = None):
        super().__init__(bus, clock, config)
        self.world_map: MapFollower[np.ndarray] = MapFollower(self, mapped_segments)
        self._pose: tuple[float, float, float] | None = None
        self._bumper = False
        self._hits = np.zeros((0, 2))
        self._grip: dict[str, asyncio.Future] = {}
        self._current: asyncio.Task | None = None
        self._current_req: P.ActionRequest | None = None
        self._answered: set[str] = set()  # request ids that have had their ActionResult

    async def setup(self) -> None:
        if self.config.watch_obstacles:
            await self.world_map.try_now()  # the walls before the first drive, if world already serves them

    # -- inputs ------------------------------------------------------------------------------
    @on(W.WORLD_STATE)
    async def on_world_state(self, msg: W.WorldState) -> None:
        self._pose = msg.robot.pose
        self._bumper = msg.robot.bumper
        if self.config.watch_obstacles:  # the coach's body never drives: it needs no map
            await self.world_map.follow(msg.map_revision)

    @on(W.LASER)
    async def on_laser(self, msg: W.LaserScan) -> None:
        r = np.frombuffer(msg.ranges, dtype="<f4").astype(float)
        a = msg.angle_min + msg.angle_increment * np.arange(len(r)) + msg.pose[2]
        keep = r < msg.range_max - 1e-3
        self._hits = np.stack([msg.pose[0] + r[keep] * np.cos(a[keep]), msg.pose[1] + r[keep] * np.sin(a[keep])], 1)

    @on(W.GRIPPER_RESULT)
    async def on_gripper_result(self, msg: W.GripperResult) -> None:
        fut = self._grip.pop(msg.request_id, None)
        if fut is not None and not fut.done():
            fut.set_result(msg)

    @on(P.CANCEL)
    async def on_cancel(self, msg: P.CancelRequest) -> None:
        if self._current is not None and not self._current.done():
            self._current.cancel()

    @on(P.ACTION_REQUEST)
    async def on_action_request(self, msg: P.ActionRequest) -> None:
        old, old_req = self._current, self._current_req
        if old is not None and not old.done():
            old.cancel()  # a new step supersedes the old one
            await asyncio.gather(old, return_exceptions=True)
            if old_req is not None and old_req.request_id not in self._answered:
                # cancelled before it ever ran: it still gets its one result
                self._result(old_req, False, "A newer step replaced this one.", code="superseded")
        self._current_req = msg
        self._current = self.spawn(self._execute(msg), name="execute")

    async def teardown(self) -> None:
        if self._current is not None:
            self._current.cancel()
            await asyncio.gather(self._current, return_exceptions=True)

    # -- execution ---------------------------------------------------------------------------
    def _stop(self) -> None:
        self.publish(A.DRIVE, A.VelocityCmd(v=0.0, omega=0.0))

    def _result(self, req: P.ActionRequest, ok: bool, reason: str = "", *, code: A.ActionCode | None = None,
                **kw) -> None:
        if req.request_id in self._answered:
            return
        if len(self._answered) > 10_000:
            self._answered.clear()
        self._answered.add(req.request_id)
        code = code or ("ok" if ok else "failed")
        self.publish(A.RESULT, A.ActionResult(request_id=req.request_id, ok=ok, code=code, reason=reason,
                                                     **kw))

    async def _execute(self, req: P.ActionRequest) -> None:
        step = req.step
        try:
            if step.kind == "drive":
                await self._drive(req)
            elif step.kind == "turn":
                await self._turn(req)
            elif step.kind in ("pick", "place", "handover"):
                await self._gripper(req)
            else:
                self._result(req, False, f"I don't know how to {step.kind}.")
        except asyncio.CancelledError:
            self._stop()
            self._result(req, False, "I was asked to stop.", code="canceled")
            raise
        except Exception as exc:
            self._stop()
            self.log.exception("action.failed", request_id=req.request_id)
            self._result(req, False, f"Something went wrong: {exc}")

    async def _wait_pose(self) -> tuple[float, float, float]:
        while self._pose is None:
            await self.clock.sleep(1.0 / self.config.control_hz)
        return self._pose

    async def _drive(self, req: P.ActionRequest) -> None:
        cfg = self.config
        step = req.step
        path = tuple(tuple(p) for p in step.path)
        if not path:
            self._result(req, True)
            return
        heading = step.goal[2] if step.goal is not None else None
        follower = PathFollower(path, heading, FollowerConfig(max_speed_mps=cfg.max_speed_mps,
                                                              goal_tolerance_m=cfg.goal_tolerance_m))
        dt = 1.0 / cfg.control_hz
        if cfg.watch_obstacles:
            try:
                await self.world_map.get(wait_s=cfg.world_timeout_s)
            except MapUnavailable:
                self._result(req, False, "I don't know where the walls are yet, so I won't drive.")
                return
        pose = await self._wait_pose()
        length = sum(math.dist(a, b) for a, b in zip((pose[:2],) + path, path))
        deadline = self.clock.now() + length / (0.3 * cfg.max_speed_mps) + 20.0
        driven = [tuple(pose[:2])]
        # a contact already there when the step begins (the robot parked against a table to pick
        # something up) is not a new obstacle: heed the bumper only once it has cleared
        bumper_armed = not self._bumper
        while True:
            pose = self._pose
            bumper_armed = bumper_armed or not self._bumper
            if math.dist(driven[-1], pose[:2]) > 0.1:
                driven.append((round(pose[0], 3), round(pose[1], 3)))
            if cfg.watch_obstacles and not follower.done:
                static = self.world_map.current.built  # the map of this moment (world may load another)
                blocked = blocking_obstacles(self._hits, path, pose[:2], static, corridor_m=cfg.corridor_m)
                if self._bumper and bumper_armed and not blocked:  # touched something the laser cannot see
                    x, y, th = pose
                    blocked = [(x + 0.35 * math.cos(th), y + 0.35 * math.sin(th), 0.15)]
                if blocked:
                    self._stop()
                    self._result(req, False, "Something is in my way.", code="blocked", blocked_by=tuple(blocked),
                                 path=tuple(driven))
                    return
            v, w = follower.command(pose, dt)
            if follower.done:
                self._stop()
                driven.append((round(pose[0], 3), round(pose[1], 3)))
                self._result(req, True, path=tuple(driven))
                return
            if self.clock.now() > deadline:
                self._stop()
                self._result(req, False, "I could not get there in time.", path=tuple(driven))
                return
            self.publish(A.DRIVE, A.VelocityCmd(v=v, omega=w))
            await self.clock.sleep(dt)

    async def _turn(self, req: P.ActionRequest) -> None:
        target = req.step.goal[2] if req.step.goal is not None else None
        if target is None:
            self._result(req, False, "No direction to turn to.")
            return
        dt = 1.0 / self.config.control_hz
        deadline = self.clock.now() + 20.0
        while True:
            pose = await self._wait_pose()
            err = wrap(target - pose[2])
            if abs(err) < 0.05:
                self._stop()
                self._result(req, True)
                return
            if self.clock.now() > deadline:
                self._stop()
                self._result(req, False, "I could not turn that way.")
                return
            w = max(-1.5, min(1.5, 2.0 * err))
            if abs(w) < 0.2:
                w = math.copysign(0.2, w)
            self.publish(A.DRIVE, A.VelocityCmd(v=0.0, omega=w))
            await self.clock.sleep(dt)

    async def _gripper(self, req: P.ActionRequest) -> None:
        step = req.step
        fut = asyncio.get_running_loop().create_future()
        self._grip[req.request_id] = fut
        self.publish(A.GRIPPER, A.GripperCmd(request_id=req.request_id, action=step.kind,
                                             object_id=step.object_id, point=step.point,
                                             person_id=step.person_id))
        try:
            res: W.GripperResult = await asyncio.wait_for(fut, self.config.gripper_timeout_s)
        except TimeoutError:
            self._grip.pop(req.request_id, None)
            self._result(req, False, "My gripper did not answer.")
            return
        self._result(req, res.ok, res.reason)
