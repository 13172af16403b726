"""Action messages: what the ``action`` agent commands its body to do, and how each plan step ended.

The Pioneer base and gripper of the home robot, and the Bandit's arms and face (physical, or drawn
on screen as the virtual embodiment of ch. 6). World frame: metres, x east, y north, radians.
"""
from __future__ import annotations

from typing import Literal

from bus_schemas._base import Message, QoS, Topic
from bus_schemas.perception import ArmAngles
from bus_schemas.world import CameraFrame

# How one body step ended: ``ok``; ``blocked`` by something not in the map (replan around
# ``blocked_by``); ``canceled``/``superseded`` by a cancel or a newer request; ``failed`` otherwise.
ActionCode = Literal["ok", "blocked", "canceled", "superseded", "failed"]


class VelocityCmd(Message, frozen=True):
    """Differential-drive command for the Pioneer base (robot frame)."""

    v: float  # m/s forward
    omega: float  # rad/s counter-clockwise


class GripperCmd(Message, frozen=True):
    """Pick an object, place what is held at a point, or hand it to a person."""

    request_id: str
    action: str  # "pick" | "place" | "handover"
    object_id: str | None = None
    point: tuple[float, float] | None = None  # m, world frame, for "place"
    person_id: str | None = None  # for "handover"


class ArmCmd(Message, frozen=True):
    """Bandit arm targets (the coach's demonstrations, imitation); reached with limited speed."""

    left: ArmAngles | None = None
    right: ArmAngles | None = None
    duration_s: float = 1.0  # s, time to reach the target


class FaceCmd(Message, frozen=True):
    mouth_open: bool | None = None
    eyebrows: float | None = None  # -1 (frown) .. +1 (raised)
    neck_pan: float | None = None  # rad
    neck_tilt: float | None = None  # rad


class ActionResult(Message, frozen=True):
    request_id: str
    ok: bool
    code: ActionCode = "ok"
    reason: str = ""  # for people and logs; code says what happened
    blocked_by: tuple[tuple[float, float, float], ...] = ()  # (x, y, radius) of unmapped obstacles
    path: tuple[tuple[float, float], ...] = ()  # what the body actually drove


DRIVE = Topic("action", "drive", VelocityCmd, QoS.COMMAND, "base velocity command")
GRIPPER = Topic("action", "gripper", GripperCmd, QoS.COMMAND)
ARMS = Topic("action", "arms", ArmCmd, QoS.COMMAND, "Bandit arm targets")
FACE = Topic("action", "face", FaceCmd, QoS.COMMAND, "Bandit face: mouth, eyebrows, neck")
RESULT = Topic("action", "result", ActionResult, QoS.EVENT, "how each planning/action_request step ended")
ROBOT_VIEW = Topic("action", "robot_view", CameraFrame, QoS.STATE,
                   "the virtual Bandit on screen (ch. 6): mono8 frames, redrawn when its pose or face changes")
