"""Dialogue messages and the interpretation vocabulary of DESIGN.md ("Interpretation vocabulary").

These Structs are also the shared vocabulary between ``dialogue/`` (which produces them) and
``skills/`` (which plans them), so their field names follow the JSON of ``hearth interpret``.
"""
from __future__ import annotations

from typing import Literal

import msgspec

from bus_schemas._base import Message, QoS, Topic

Command = Literal["robot_movement", "robot_orientation", "object_movement", "object_retrieval", "object_action"]
Polarity = Literal["prefer", "avoid"]
# An instruction's field alteration: the relation its goal is shifted by ("a little more to the left" is
# ``left_of``), or ``cancel`` on the first instruction of a turn that calls off the last one.
ObjectAction = Literal["pick_up", "put_down", "grasp", "release"]  # an object_action's verb
Alteration = Literal["left_of", "right_of", "near", "in_front_of", "behind", "away_from", "cancel"]


class Constraint(msgspec.Struct, frozen=True, kw_only=True):
    """A soft preference on the path: "stay away from the TV", "walk along the wall"."""

    polarity: Polarity
    dsr: str | None = None  # e.g. "through", "along"
    ssr: str | None = None  # e.g. "away_from", "near"
    reference: tuple[str, ...] = ()  # ids; empty for "the wall" meaning any wall
    weight: float = 1.0
    within: tuple[str, ...] = ()  # ids of the rooms/regions it holds in ("... while in the kitchen"); empty = everywhere


class Instruction(msgspec.Struct, frozen=True, kw_only=True):
    """One interpreted command (a spatial language instruction, seed-spatial §5)."""

    command: Command
    dsr: str | None = None
    ssr: str | None = None
    figure: str = "robot"  # object id, person id or "robot"
    reference: tuple[str, ...] = ()
    constraints: tuple[Constraint, ...] = ()
    probability: float = 1.0
    action: ObjectAction | None = None  # the verb of an object_action
    recipient: str | None = None  # object_retrieval: person id the object goes to
    alteration: Alteration | None = None  # feedback such as "a little more to the left" (field alteration)
    text: str = ""  # the words this instruction came from
    alteration_amount: float = 0.0  # robot widths to shift by for an alteration ("a little" = 0.5)
    put_back: bool = False  # "put it back", "return the mug": to where the held object was picked up


CANCEL: Alteration = "cancel"  # Instruction.alteration of the first instruction of a turn that calls off the last one


def runnable(instructions: tuple[Instruction, ...]) -> tuple[Instruction, ...]:
    """The instructions of a turn that are work to do: all but its cancel marker ("forget it",
    "no wait, the bedroom" start with one; it asks whoever runs tasks to stop the open turns)."""
    return tuple(i for i in instructions if i.alteration != CANCEL)


class Clarification(msgspec.Struct, frozen=True, kw_only=True):
    kind: Literal["which", "confirm"]
    text: str
    candidates: tuple[str, ...] = ()


class Interpretation(Message, frozen=True):
    """The meaning of one utterance: what the robot will do, or what it must ask first."""

    utterance: str
    instructions: tuple[Instruction, ...] = ()
    clarification: Clarification | None = None
    reply: str = ""
    turn: int = 0  # the dialogue's count of utterances so far (its discourse position), not an id
    turn_id: str = ""  # the utterance's turn id


class UtteranceEvent(Message, frozen=True):
    """Words from the user (operator console, simulated user or a speech recogniser).

    ``turn_id`` is minted by the sender (``agents.runtime.turns.mint_turn_id``), unique across senders
    and processes; every message of the turn carries it, so a sender follows its own turn only.
    A sender that leaves it empty gets one minted by the dialogue and cannot follow the turn.
    """

    text: str
    speaker: str = "user"
    turn_id: str = ""


ReplyKind = Literal["reply", "question", "report"]  # the answer, a clarification question, a task report


class SpokenReply(Message, frozen=True):
    """What the robot says in the home dialogue (also sent to speech when one runs)."""

    text: str
    kind: ReplyKind = "reply"
    turn_id: str = ""


TurnEnd = Literal["succeeded", "failed", "canceled", "answered"]
# Why a turn ended as it did, for code that branches on it (the ``reason`` beside it is for people):
# ``done`` its tasks succeeded; ``answered`` it asked for no work (a reply, a question, a stop);
# ``task_failed``/``task_canceled`` a task's own report; ``executor_lost`` the planner or the body died;
# ``no_world_model`` the dialogue could not see the house; ``not_understood`` interpreting failed.
TurnCause = Literal["done", "answered", "task_failed", "task_canceled", "executor_lost", "no_world_model",
                    "not_understood"]


class TurnStatus(Message, frozen=True):
    """How one utterance's turn ended, all of it, sent once per turn as its last message (the dialogue's
    account: it issued the turn's instructions, so it also closes turns whose planner or body died and
    cannot report). ``reports`` counts the spoken reports of the turn sent before it, so a follower
    knows when it has heard everything even if this status overtakes them."""

    status: TurnEnd
    turn_id: str = ""
    cause: TurnCause = "done"
    reason: str = ""  # the first failure's reason, or why the turn was given up
    tasks: int = 0  # instructions in the turn
    reports: int = 0  # SpokenReply(kind="report") messages of this turn sent before this status


UTTERANCE = Topic("dialogue", "utterance", UtteranceEvent, QoS.EVENT, "user words; many senders")
INTERPRETATION = Topic("dialogue", "interpretation", Interpretation, QoS.EVENT)
REPLY = Topic("dialogue", "reply", SpokenReply, QoS.EVENT)
TURN_STATUS = Topic("dialogue", "turn", TurnStatus, QoS.EVENT, "how a turn ended; the last message of every turn")
