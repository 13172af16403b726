"""World messages: the simulated home's state, sensors and clock (published by ``world``; the body
commands it obeys are ``bus_schemas.action``).

World frame: metres, x east, y north, counter-clockwise radians (DESIGN.md "Map format").
"""
from __future__ import annotations

import msgspec

from bus_schemas._base import Message, QoS, Service, Topic
from bus_schemas.perception import ArmAngles


class ObjectState(msgspec.Struct, frozen=True, kw_only=True):
    id: str
    position: tuple[float, float]  # m, world frame
    room: str | None = None
    on: str | None = None  # furniture id it rests on
    in_: str | None = msgspec.field(default=None, name="in")  # receptacle id it lies in
    held: bool = False  # in the robot's gripper
    held_by: str | None = None  # person id after a hand-over


class PersonState(msgspec.Struct, frozen=True, kw_only=True):
    id: str
    position: tuple[float, float]  # m
    heading: float = 0.0  # rad
    room: str | None = None
    moving: bool = False


class RobotState(msgspec.Struct, frozen=True, kw_only=True):
    pose: tuple[float, float, float]  # m, m, rad (ground truth in simulation)
    velocity: tuple[float, float] = (0.0, 0.0)  # m/s forward, rad/s
    odometry: tuple[float, float, float] | None = None  # m, m, rad (noisy wheel odometry)
    room: str | None = None
    holding: str | None = None  # object id in the gripper
    bumper: bool = False  # in contact now
    left_arm: ArmAngles | None = None  # Bandit's arms, seed-coach §4.0 convention
    right_arm: ArmAngles | None = None


class WorldState(Message, frozen=True):
    """A full snapshot of the home (10 Hz)."""

    map_name: str
    robot: RobotState
    objects: tuple[ObjectState, ...] = ()
    people: tuple[PersonState, ...] = ()
    sim_time: float = 0.0  # s
    map_revision: str = ""  # the revision of the map ``world/map`` serves now: fetch it when it changes


class LaserScan(Message, frozen=True):
    pose: tuple[float, float, float]  # sensor pose at the scan, world frame
    angle_min: float  # rad, robot frame
    angle_increment: float  # rad
    range_max: float  # m
    ranges: bytes  # float32 little-endian, one per beam, m (range_max = no return)


class CameraFrame(Message, frozen=True):
    """One grayscale camera frame (PNG- or raw-encoded to keep the wire and recordings small)."""

    width: int  # px
    height: int  # px
    encoding: str  # "mono8" (raw bytes, row-major) or "png"
    data: bytes
    frame_seq: int = 0


class GripperResult(Message, frozen=True):
    request_id: str
    ok: bool
    reason: str = ""  # why it failed, as a sentence the robot can say
    object_id: str | None = None
    on: str | None = None  # where a placed object ended up
    in_: str | None = msgspec.field(default=None, name="in")


class UserArmsCmd(Message, frozen=True):
    """The simulated older adult's own arm angles (from ``user_sim``, rendered by the camera)."""

    left: ArmAngles
    right: ArmAngles
    present: bool = True


class Clock(Message, frozen=True):
    sim_time: float  # s


class MapRequest(Message, frozen=True):
    """Ask ``world`` for the map it simulates now."""

    request_id: str = ""


class WorldMap(Message, frozen=True):
    """The home as ``world`` simulates it: the map file's text (DESIGN.md map format) and its revision.

    The revision is a digest of the text, so the same map has the same revision on every host and
    after a restart; every ``WorldState`` names the current one."""

    name: str
    revision: str
    toml: str


class LoadMapRequest(Message, frozen=True):
    """Replace the simulated home by this map (TOML text); the world restarts from its initial state."""

    toml: str
    request_id: str = ""


class LoadMapReply(Message, frozen=True):
    ok: bool
    revision: str = ""  # the revision now served (the old one when the map was refused)
    name: str = ""
    error: str = ""  # why the map was refused, one sentence naming the entry


WORLD_STATE = Topic("world", "state", WorldState, QoS.STATE, "home snapshot, 10 Hz")
LASER = Topic("world", "laser", LaserScan, QoS.STATE, "laser scan, 10 Hz")
CAMERA = Topic("world", "camera", CameraFrame, QoS.STATE, "coach camera frames")
CLOCK = Topic("world", "clock", Clock, QoS.STATE, "simulation time")
GRIPPER_RESULT = Topic("world", "gripper_result", GripperResult, QoS.EVENT)
USER_ARMS = Topic("user_sim", "arms", UserArmsCmd, QoS.STATE, "simulated user's arm angles")
MAP = Service("world", "map", MapRequest, WorldMap, "the map world simulates now, with its revision")
LOAD_MAP = Service("world", "load_map", LoadMapRequest, LoadMapReply,
                   "replace the simulated home by a map given as TOML")
