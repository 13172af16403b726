"""``world``: steps the pymunk home on the clock; publishes state, laser, camera and clock;
applies drive, gripper, arm and face commands (DESIGN.md "Agents").

It owns the world model: the only agent that reads a map file. ``world/map`` serves the map it
simulates (name, TOML, revision = a digest of the text) and every ``world/state`` names that
revision, so other agents (``agents.runtime.world_map.MapFollower``) build their scene from it and
fetch it again when it changes. ``world/load_map`` replaces the home by a map sent as TOML: a map
that breaks the format's rules is refused with the reason; an accepted one restarts the physics
from its initial state (the robot at the map's pose, empty-handed).

Safety: a drive command holds for ``drive_timeout_s`` only — if the commander goes silent (or
dies), the base stops by itself.
"""
from __future__ import annotations

import hashlib
import math

import msgspec
import numpy as np

from bus_schemas import action as A
from bus_schemas import world as W
from bus_schemas.perception import ArmAngles
from agents.runtime.agent import Agent, on, serves
from world2d.layout import MapError, parse_map, read_map_text
from world2d.world import World, WorldConfig as PhysicsConfig


class WorldAgentConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    map: str = "home"  # shipped map name or a TOML path
    start: tuple[float, float, float] | None = None  # robot pose, else the map's
    holding: str | None = None  # an object already in the gripper
    seed: int = 0
    step_hz: float = 20.0  # physics ticks per clock second
    state_hz: float = 10.0
    camera_hz: float = 0.0  # 0 = no camera (the home scenario); the coach uses ~10-20 Hz
    camera_encoding: str = "png"  # "png" (small on a wire or in a recording) or "mono8" (raw: no
    #                               encode/decode cost, for one-process runs; agents.systems.coach_run)
    drive_timeout_s: float = 0.5
    people_walk: bool = True  # people with routes walk them
    reach_m: float = 1.0  # gripper reach from the base centre: the 0.26 m nose plus a JACO-class
    #                       arm's ~0.74 m at table height (skills.manipulation.grasp)


def map_revision(toml: str) -> str:
    """The revision of a map: the same text gives the same revision on every host and after a restart."""
    return hashlib.sha256(toml.encode()).hexdigest()[:16]


def to_world_state(snap, map_name: str, revision: str = "") -> W.WorldState:
    r = snap.robot
    joints = dict(snap.joints)
    robot = W.RobotState(
        pose=tuple(float(v) for v in r.pose), velocity=tuple(float(v) for v in r.velocity),
        odometry=tuple(float(v) for v in r.odometry), room=r.room, holding=r.holding, bumper=r.bumper,
        left_arm=ArmAngles(joints.get("left_shoulder", 0.0), joints.get("left_elbow", 0.0)),
        right_arm=ArmAngles(joints.get("right_shoulder", 0.0), joints.get("right_elbow", 0.0)))
    objects = tuple(W.ObjectState(id=o.id, position=(float(o.position[0]), float(o.position[1])), room=o.room,
                                  on=o.on, in_=o.in_, held=o.held, held_by=o.held_by) for o in snap.objects)
    people = tuple(W.PersonState(id=p.id, position=(float(p.position[0]), float(p.position[1])),
                                 heading=float(p.heading), room=p.room,
                                 moving=math.hypot(*p.velocity) > 0.05) for p in snap.people)
    return W.WorldState(map_name=map_name, map_revision=revision, robot=robot, objects=objects, people=people, sim_time=snap.time)


class WorldAgent(Agent):
    name = "world"
    publishes = (W.WORLD_STATE, W.LASER, W.CAMERA, W.CLOCK, W.GRIPPER_RESULT)
    Config = WorldAgentConfig

    def __init__(self, bus, clock=None, config: WorldAgentConfig | None = None, *, world: World | None = None):
        super().__init__(bus, clock, config)
        cfg = self.config
        if cfg.camera_encoding not in ("png", "mono8"):
            raise ValueError(f"camera_encoding must be 'png' or 'mono8', got {cfg.camera_encoding!r}")
        text, source = read_map_text(cfg.map)
        self.layout = parse_map(text, source=source)
        self.map = W.WorldMap(name=self.layout.map.name, revision=map_revision(text), toml=text)
        self.world = world or World(self.layout, PhysicsConfig(seed=cfg.seed, reach_m=cfg.reach_m), start_pose=cfg.start)
        if cfg.holding:
            res = self.world.give_robot(cfg.holding)
            if not res.ok:
                raise ValueError(f"cannot start holding {cfg.holding!r}: {res.detail or res.reason}")
        self._cmd = (0.0, 0.0)
        self._cmd_until = -1.0
        self._user = (ArmAngles(0.0, 0.0), ArmAngles(0.0, 0.0), False)
        self._camera = None
        self._frame_seq = 0

    @serves(W.MAP)
    async def serve_map(self, req: W.MapRequest) -> W.WorldMap:
        return self.map

    @serves(W.LOAD_MAP)
    async def load_map(self, req: W.LoadMapRequest) -> W.LoadMapReply:
        """Replace the home: parse and check the map, rebuild the physics, announce the new revision."""
        cfg = self.config
        try:
            layout = parse_map(req.toml, source="the map sent to world/load_map")
            world = World(layout, PhysicsConfig(seed=cfg.seed, reach_m=cfg.reach_m))
        except (MapError, ValueError) as exc:
            self.log.warning("world.map_refused", error=str(exc))
            return W.LoadMapReply(ok=False, revision=self.map.revision, name=self.map.name, error=str(exc))
        self.layout, self.world = layout, world
        self.map = W.WorldMap(name=layout.map.name, revision=map_revision(req.toml), toml=req.toml)
        self._cmd, self._cmd_until = (0.0, 0.0), -1.0
        self.log.info("world.map_loaded", map=self.map.name, revision=self.map.revision)
        self._publish_state()  # followers see the new revision now, not at the next tick
        return W.LoadMapReply(ok=True, revision=self.map.revision, name=self.map.name)

    def _publish_state(self) -> None:
        self.publish(W.WORLD_STATE, to_world_state(self.world.snapshot(), self.map.name, self.map.revision))

    @on(A.DRIVE)
    async def on_drive(self, msg: A.VelocityCmd) -> None:
        if not (math.isfinite(msg.v) and math.isfinite(msg.omega)):
            raise ValueError(f"non-finite drive command {msg}")
        self._cmd = (msg.v, msg.omega)
        self._cmd_until = self.clock.now() + self.config.drive_timeout_s

    @on(A.GRIPPER)
    async def on_gripper(self, msg: A.GripperCmd) -> None:
        w = self.world
        if msg.action == "pick":
            res = w.pick_up(msg.object_id)
        elif msg.action == "place":
            res = w.put_down(msg.point)
        elif msg.action == "handover":
            res = w.hand_over(msg.person_id or "")
        else:
            self.publish(W.GRIPPER_RESULT, W.GripperResult(request_id=msg.request_id, ok=False,
                                                           reason=f"I don't know how to {msg.action}."))
            return
        reason = "" if res.ok else (res.detail or str(res.reason.value).replace("_", " "))
        self.publish(W.GRIPPER_RESULT, W.GripperResult(request_id=msg.request_id, ok=res.ok, reason=reason,
                                                       object_id=res.object_id, on=res.on, in_=res.in_))

    @on(A.ARMS)
    async def on_arms(self, msg: A.ArmCmd) -> None:
        targets = {}
        for side, arm in (("left", msg.left), ("right", msg.right)):
            if arm is not None:
                targets[f"{side}_shoulder"] = arm.shoulder_deg
                targets[f"{side}_elbow"] = arm.elbow_deg
        self.world.set_joint_targets(targets)

    @on(A.FACE)
    async def on_face(self, msg: A.FaceCmd) -> None:
        targets = {}
        if msg.mouth_open is not None:
            targets["mouth"] = 1.0 if msg.mouth_open else 0.0
        if msg.eyebrows is not None:
            targets["eyebrows"] = msg.eyebrows
        if msg.neck_pan is not None:
            targets["neck_pan"] = math.degrees(msg.neck_pan)
        if msg.neck_tilt is not None:
            targets["neck_tilt"] = math.degrees(msg.neck_tilt)
        self.world.set_joint_targets(targets)

    @on(W.USER_ARMS)
    async def on_user_arms(self, msg: W.UserArmsCmd) -> None:
        self._user = (msg.left, msg.right, msg.present)

    def _render_camera(self) -> None:
        import cv2

        if self._camera is None:
            from world2d.camera import UserCamera

            self._camera = UserCamera(seed=self.config.seed)
        left, right, present = self._user
        frame = self._camera.render(left, right, present=present)
        if self.config.camera_encoding == "mono8":
            data = frame.image.tobytes()
        else:
            data = cv2.imencode(".png", frame.image, [cv2.IMWRITE_PNG_COMPRESSION, 1])[1].tobytes()
        self._frame_seq += 1
        h, w = frame.image.shape
        self.publish(W.CAMERA, W.CameraFrame(width=w, height=h, encoding=self.config.camera_encoding, data=data,
                                             frame_seq=self._frame_seq))

    def _publish_scans(self) -> None:
        for scan in self.world.drain_scans():
            angles = scan.angles
            self.publish(W.LASER, W.LaserScan(
                pose=tuple(float(v) for v in scan.origin), angle_min=float(angles[0]),
                angle_increment=float(angles[1] - angles[0]) if len(angles) > 1 else 0.0,
                range_max=float(self.world.config.laser.max_range_m),
                ranges=np.asarray(scan.ranges, dtype="<f4").tobytes()))

    async def run(self) -> None:
        cfg = self.config
        dt = 1.0 / cfg.step_hz
        state_every = max(1, round(cfg.step_hz / cfg.state_hz))
        cam_every = max(1, round(cfg.step_hz / cfg.camera_hz)) if cfg.camera_hz > 0 else 0
        tick = 0
        next_t = self.clock.now()
        self._publish_state()
        while True:
            now = self.clock.now()
            v, w = self._cmd if now <= self._cmd_until else (0.0, 0.0)
            self.world.command(v, w)
            self.world.step(dt)
            tick += 1
            self._publish_scans()
            if tick % state_every == 0:
                self._publish_state()
                self.publish(W.CLOCK, W.Clock(sim_time=self.world.time))
            if cam_every and tick % cam_every == 0:
                self._render_camera()
            next_t += dt
            await self.clock.sleep(max(0.0, next_t - self.clock.now()))
