"""Planning and execution: instructions become task plans, executed and reported (seed §7.4–7.6, §9.2)."""
from __future__ import annotations

from typing import Literal

import msgspec

from bus_schemas._base import Message, QoS, Topic
from bus_schemas.dialogue import Instruction

Status = Literal["planned", "running", "succeeded", "failed", "canceled"]
# Why a task ended as it did, for code that branches on it (``TaskStatus.reason`` is the sentence for
# people): ``done`` it succeeded; ``stopped`` the user called it off; ``earlier_failed`` an earlier
# step of its sequence failed so it never ran; ``cannot_plan`` the instruction has no plan here (not
# reachable, not held, nowhere to put it); ``blocked`` no way around what blocks the path;
# ``body_failed`` the body failed a step, did not answer or died. "" on reports that are not final.
TaskCause = Literal["", "done", "stopped", "earlier_failed", "cannot_plan", "blocked", "body_failed"]


class InstructionSequence(Message, frozen=True):
    """What the dialogue wants done for one utterance, in order (seed §9.1.1)."""

    utterance: str
    instructions: tuple[Instruction, ...]
    turn_id: str = ""


class CancelRequest(Message, frozen=True):
    turn_id: str = ""  # the turn to stop; "": everything running or queued
    reason: str = ""


class PlanStep(msgspec.Struct, frozen=True, kw_only=True):
    kind: Literal["drive", "turn", "pick", "place", "handover"]
    path: tuple[tuple[float, float], ...] = ()  # m, world frame, for drives
    goal: tuple[float, float, float] | None = None  # m, m, rad
    object_id: str | None = None
    point: tuple[float, float] | None = None  # placement point, m
    target: str | None = None  # furniture the object should end on/in
    person_id: str | None = None


class TaskPlan(Message, frozen=True):
    index: int  # instruction index within the turn
    instruction: Instruction
    steps: tuple[PlanStep, ...]
    turn_id: str = ""
    attempt: int = 0  # 0 first plan, 1.. replans
    summary: str = ""
    field_png: bytes = b""  # the field used, as a grayscale PNG, for inspection


class TaskStatus(Message, frozen=True):
    index: int
    status: Status
    turn_id: str = ""
    cause: TaskCause = ""  # set on final reports
    reason: str | None = None  # the sentence the robot can say about it
    path: tuple[tuple[float, float], ...] = ()  # the executed path so far
    final: bool = False  # no more updates for this task


class ActionRequest(Message, frozen=True):
    """One step for the body: drive a path, turn, pick, place, hand over."""

    request_id: str
    step: PlanStep


INSTRUCTIONS = Topic("dialogue", "instructions", InstructionSequence, QoS.COMMAND)
CANCEL = Topic("dialogue", "cancel", CancelRequest, QoS.COMMAND)
PLAN = Topic("planning", "plan", TaskPlan, QoS.EVENT)
TASK_STATUS = Topic("planning", "status", TaskStatus, QoS.EVENT)
ACTION_REQUEST = Topic("planning", "action_request", ActionRequest, QoS.COMMAND)
