"""Coach messages: the user's buttons and the coach's session events (seed-coach §5.4).

The Wiimote of the seed: yes / no (answers to prompts), break (a rest at any time), attempt (the
Memory game's "I'm ready" signal).
"""
from __future__ import annotations

from typing import Any, Literal

import msgspec

from bus_schemas._base import Message, QoS, Topic
from bus_schemas.perception import ArmAngles

Button = Literal["yes", "no", "break", "attempt"]


class ButtonEvent(Message, frozen=True):
    button: Button
    user: str = "user"


BUTTON = Topic("coach", "button", ButtonEvent, QoS.EVENT, "Wiimote presses; many senders (user_sim, operator)")


# -- the coach's outputs (agents/coach.py binds skills.coach.Session to these) -------------------
class GestureCmd(Message, frozen=True):
    """A platform-independent arm action; the ``action`` agent drives the chosen embodiment.

    ``kind``: ``demonstrate`` (show a gesture), ``rest`` (arms down), ``mirror`` (Imitation game,
    one per camera frame). ``robot_left``/``robot_right`` are the robot's own joint targets
    (seed-coach §4.0 angle convention, mirror mapping and joint limits already applied);
    ``user_left``/``user_right`` are the demonstrated target in the user's frame.
    """

    kind: Literal["demonstrate", "rest", "mirror"]
    robot_left: ArmAngles | None = None
    robot_right: ArmAngles | None = None
    duration_s: float = 1.0  # s, time to reach the pose
    gesture: str = ""  # gesture name, e.g. "L:up/R:out" (skills.coach.gestures)
    user_left: ArmAngles | None = None
    user_right: ArmAngles | None = None
    game: str | None = None
    position: int | None = None  # 1-based place in a Sequence pair or Memory sequence


class ExpressionCmd(Message, frozen=True):
    """Facial expression: ``happy`` (praise: eyebrows up), ``concerned`` (empathy), ``neutral``."""

    expression: Literal["happy", "concerned", "neutral"]


SessionKind = Literal["started", "game_start", "game_end", "break", "ended"]


class SessionEvent(Message, frozen=True):
    """Session and game progress: ``started``, ``game_start``, ``game_end``, ``break``, ``ended``."""

    session: str  # the coach's session key (also on every database record)
    kind: SessionKind
    user: str
    t_s: float = 0.0  # s since the session started
    game: str | None = None
    summary: dict[str, Any] = msgspec.field(default_factory=dict)  # Table 6.3 measures on "ended"


class StartSessionCmd(Message, frozen=True):
    """Ask the coach to run a session now (ignored while one is running)."""

    user: str
    minutes: float = 20.0
    relational: bool = True
    game_selection: str = "schedule"  # schedule | random | user_choice | fixed_cycle
    seed: int | None = None  # None: the coach draws one (and stores it, so the session can be replayed)
    next_session: str | None = None  # the next planned session, named in the farewell (e.g. "Thursday")


class AlertEvent(Message, frozen=True):
    """Someone should look in on the user now: a safety check-in went unanswered.

    She showed no movement, pressed nothing and did not answer "Are you all right?" (``reason``
    ``no_response``), or answered No (``not_ok``). The session is paused until she moves or
    presses a button."""

    user: str
    session: str  # the coach's session key
    reason: str
    t_s: float  # s since the session started
    time: str  # wall-clock time, ISO-8601 UTC
    still_s: float = 0.0  # s without movement or a press before the alert


GESTURE = Topic("coach", "gesture", GestureCmd, QoS.COMMAND, "demonstrations and rest")
MIRROR = Topic("coach", "mirror", GestureCmd, QoS.STATE, "Imitation game: the robot's targets, one per frame")
EXPRESSION = Topic("coach", "expression", ExpressionCmd, QoS.COMMAND, "praise / empathy faces")
SESSION = Topic("coach", "session", SessionEvent, QoS.EVENT, "session and game events; summary at the end")
START_SESSION = Topic("coach", "start_session", StartSessionCmd, QoS.COMMAND, "start a session (operator, demo)")
ALERT = Topic("coach", "alert", AlertEvent, QoS.EVENT, "the user needs a person: an unanswered safety check-in")
