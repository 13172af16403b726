"""Values exchanged with the coach's brain: what it observes and the actions it asks for.

The session is driven by ``Observation`` values (the user's arms, button presses, speech state)
and answers with frozen ``Action`` values (seed-coach §5.4 message catalogue, mapped onto plain
dataclasses so the brain stays free of the bus). The agent translates each action into a bus
message; the offline simulator (``skills.coach.simulate``) executes them directly.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from bus_schemas.perception import ArmAngles


class CoachError(ValueError):
    """Bad input to the coach (an unknown gesture, a malformed observation, a bad config)."""


class Button(enum.StrEnum):
    """Wiimote buttons (seed-coach §2.2): Yes, No, Break, and the Memory-game attempt report."""

    YES = "yes"
    NO = "no"
    BREAK = "break"
    ATTEMPT = "attempt"


def _check_angles(name: str, angles: ArmAngles | None) -> None:
    if angles is None:
        return
    if not isinstance(angles, ArmAngles):
        raise CoachError(f"Observation.{name} must be ArmAngles or None, got {type(angles).__name__}")
    if not (math.isfinite(angles.shoulder_deg) and math.isfinite(angles.elbow_deg)):
        raise CoachError(f"Observation.{name} has a non-finite angle: {angles}")


@dataclass(frozen=True, slots=True)
class Observation:
    """What the coach knows at one step.

    ``left``/``right``: the user's own arms (``bus_schemas.perception.ArmAngles``), ``None`` when
    that arm is not seen; both ``None`` means no user in front of the camera.
    ``buttons``: presses since the previous step, oldest first.
    ``speaking``: the speech engine is talking now.
    ``finished_utterance``: the highest ``Say.utterance_id`` whose playback has ended (ids
    increase), or ``None`` before the first one ended.
    """

    left: ArmAngles | None = None
    right: ArmAngles | None = None
    buttons: tuple[Button, ...] = ()
    speaking: bool = False
    finished_utterance: int | None = None

    def __post_init__(self) -> None:
        _check_angles("left", self.left)
        _check_angles("right", self.right)
        try:
            fixed = tuple(Button(b) for b in self.buttons)
        except ValueError as exc:
            raise CoachError(f"Observation.buttons: {exc}; known: {[b.value for b in Button]}") from None
        object.__setattr__(self, "buttons", fixed)

    @property
    def user_present(self) -> bool:
        return self.left is not None or self.right is not None


# ----------------------------------------------------------------------------------- actions
class Action:
    """Marker base of everything ``Session.step`` returns."""

    __slots__ = ()


@dataclass(frozen=True, slots=True)
class Say(Action):
    """Speak ``text``. ``category`` is one of ``phrases.CATEGORIES``; ``game`` is the game the
    utterance belongs to (``None`` outside games). Ids increase by one per utterance. ``count`` is
    the number a counting cue counts (0 otherwise) and ``asks`` the press the words ask for
    (``bus_schemas.speech.Asks``), so a listener need not read the words to react."""

    text: str
    category: str
    utterance_id: int
    game: str | None = None
    count: int = 0
    asks: str = ""


@dataclass(frozen=True, slots=True)
class Demonstrate(Action):
    """Show a gesture with the robot's arms, taking ``duration_s`` to reach and show it.

    ``left``/``right`` are the target in the *user's* frame (``None``: that arm rests);
    ``robot_left``/``robot_right`` are the robot's own joint targets after the configured mirror
    mapping and Bandit's joint limits. ``position`` is the 1-based place of the gesture in a
    Sequence pair or a Memory sequence, else ``None``.
    """

    gesture: str
    left: ArmAngles | None
    right: ArmAngles | None
    robot_left: ArmAngles
    robot_right: ArmAngles
    duration_s: float
    game: str | None = None
    position: int | None = None


@dataclass(frozen=True, slots=True)
class RestArms(Action):
    """Bring the robot's arms down to rest."""

    duration_s: float = 1.0


@dataclass(frozen=True, slots=True)
class MirrorUser(Action):
    """Imitation game: the robot's joint targets mirroring the user right now (smoothed)."""

    robot_left: ArmAngles
    robot_right: ArmAngles


@dataclass(frozen=True, slots=True)
class FaceExpression(Action):
    """Eyebrows/mouth expression: ``happy`` (praise), ``concerned`` (empathy), ``neutral``."""

    expression: str


@dataclass(frozen=True, slots=True)
class Record(Action):
    """A fact for the database at session time ``t`` (s). ``kind`` is one of ``RECORD_KINDS``."""

    kind: str
    t: float
    data: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class Alert(Action):
    """Someone should look in on the user: ``reason`` (``no_response``: no movement, no press and no
    answer to a check-in; ``not_ok``: she pressed No when asked whether she is all right) at session
    time ``t``; ``still_s`` is how long she had shown no movement and pressed nothing."""

    reason: str
    t: float
    still_s: float


@dataclass(frozen=True, slots=True)
class SessionEnded(Action):
    """The session is over; ``summary`` holds the Table 6.3 measures (``measures.compute``)."""

    summary: Mapping[str, Any]


RECORD_KINDS: frozenset[str] = frozenset(
    {
        "session_start",  # {user, condition, game_selection, schedule, seed}
        "game_start",  # {game, planned_s, chosen_by, first_time}
        "game_end",  # {game, active_s}
        "exercise",  # {game, gesture, position, t_start, completion_s, outcome, feedback, prompts}
        "feedback",  # {game, category, text}
        "sequence_pair",  # {rep}
        "sequence_done",  # {gestures}
        "memory_attempt",  # {position, correct, interval_s, gesture, shown}
        "memory_round",  # {shown, score, helped}
        "high_score",  # {game, score, previous}
        "break_offer",  # {accepted}
        "break",  # {requested_by: "offer"|"button", duration_s}
        "choice",  # {game, by}
        "check_in",  # {still_s, game}: "Are you all right?" after no movement and no press
        "check_in_answer",  # {answer: yes|no|break|none, after_s}
        "alert",  # {reason, still_s}: the check-in went unanswered (or was answered No)
        "session_end",  # {exercises, breaks}
    }
)
