"""Session configuration, timing constants and the user's history (seed-coach §3.2, §7.6, §8.1).

Every number the dissertation leaves open is a named, documented default here (seed-coach §12);
the study conditions of ch. 5–6 are flags: ``relational`` (Study 1), ``game_selection``
(Study 2: ``user_choice`` vs ``fixed_cycle``; Study 1/ch. 6: ``schedule``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

from skills.coach.types import CoachError

WORKOUT, SEQUENCE, IMITATION, MEMORY = "workout", "sequence", "imitation", "memory"
GAMES: tuple[str, ...] = (WORKOUT, SEQUENCE, IMITATION, MEMORY)
GAME_SELECTIONS = ("schedule", "random", "user_choice", "fixed_cycle")
# Study 2's "No Choice" order (§5.2.1): Workout, Imitation, Memory, then around again.
FIXED_CYCLE_ORDER: tuple[str, ...] = (WORKOUT, IMITATION, MEMORY)
# §4.6.1 time shares; the remaining 10 % is intro, transitions, breaks and farewell.
SHARES: Mapping[str, float] = {WORKOUT: 0.25, SEQUENCE: 0.25, MEMORY: 0.25, IMITATION: 0.15}


@dataclass(frozen=True)
class Timing:
    """Behaviour timings in seconds. Values marked IMPL are seed-coach §7.6/§12 proposals."""

    dwell_s: float = 0.25  # IMPL: pose held this long counts as done (5 frames at 20 Hz)
    feedback_delay_s: float = 2.5  # IMPL: a wrong, settled pose this long after the demo → correction
    feedback_repeat_s: float = 3.5  # IMPL: minimum gap between corrections for one gesture
    settle_s: float = 1.0  # IMPL: "settled" = no angle change above settle_deg for this long
    settle_deg: float = 5.0
    movement_prompt_s: float = 6.0  # IMPL: Workout/Sequence no-movement prompt
    movement_deg: float = 5.0
    imitation_prompt_s: float = 5.0  # IMPL: Imitation "brief period" without a change > 8°
    imitation_move_deg: float = 8.0
    imitation_comment_s: tuple[float, float] = (10.0, 20.0)  # IMPL: commentary interval
    imitation_alpha: float = 0.3  # IMPL: EMA smoothing of mirrored joint targets
    workout_fail_s: float = 30.0  # IMPL: Workout/Sequence gesture failure timeout
    sequence_redemo_s: float = 10.0  # IMPL: stuck this long on a Sequence gesture → re-demonstrate
    memory_remind_s: float = 15.0  # IMPL: no attempt for this long → "Show me gesture k"
    demo_s: float = 1.2  # IMPL: robot arm motion to show a gesture
    show_hold_s: float = 1.0  # IMPL: a gesture to remember (Sequence, Memory) is held this long
    item_grace_s: float = 20.0  # IMPL: after a game's time is up, finish the item within this
    break_s: float = 30.0  # TEXT: an accepted break lasts 30 s
    break_interval_s: tuple[float, float] = (300.0, 360.0)  # TEXT: every 5–6 min
    break_count: int = 3  # TEXT: three per session
    answer_timeout_s: float = 10.0  # IMPL: no Yes/No to a break offer → treated as No
    choice_item_s: float = 3.0  # IMPL: pause after each game name in user-choice mode
    outro_reserve_s: float = 20.0  # IMPL: games end this long before the session end
    farewell_s: float = 10.0  # IMPL: an item in progress is cut this long before the end
    speech_timeout_pad_s: float = 3.0  # IMPL: speech never reported done → assume done after est.+pad
    score_every: int = 5  # IMPL: Workout score report every n completions


@dataclass(frozen=True)
class Tolerance:
    """Pose match tolerance per constrained arm (seed-coach §4.0, §12 #2)."""

    shoulder_deg: float = 20.0
    elbow_deg: float = 25.0


@dataclass(frozen=True)
class History:
    """What the database knows about the user before this session (continuity, §3.5).

    ``games_played``: games the user has played in any earlier session (short re-introductions).
    ``high_scores``: best per-session Workout count and best Memory score so far.
    ``previous_orders``: game orders of earlier sessions, so a generated schedule is unique.
    """

    user_name: str
    sessions_count: int = 0
    last_session_date: str | None = None  # ISO date of the previous session
    games_played: frozenset[str] = frozenset()
    high_scores: Mapping[str, int] = field(default_factory=dict)
    previous_orders: tuple[tuple[str, ...], ...] = ()
    next_session: str | None = None  # what the previous session planned for this one (e.g. "Thursday")
    # Facts of the last session for a truthful greeting (``phrases.LAST_TIME_FACTS`` keys:
    # total_exercises, memory_max, sequences), and its mean Workout completion time (the pace).
    last_session: Mapping[str, int] = field(default_factory=dict)
    last_workout_completion_s: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.user_name, str) or not self.user_name.strip():
            raise CoachError("History.user_name must be a non-empty string")
        unknown = set(self.games_played) - set(GAMES)
        if unknown:
            raise CoachError(f"History.games_played has unknown games {sorted(unknown)}; known {GAMES}")
        object.__setattr__(self, "games_played", frozenset(self.games_played))

    @property
    def returning(self) -> bool:
        return self.sessions_count > 0


@dataclass(frozen=True)
class Segment:
    """One planned game segment; ``break_after`` asks for a break offer when it ends."""

    game: str
    seconds: float
    break_after: bool = False


@dataclass(frozen=True)
class CoachConfig:
    """One session's configuration. ``schedule=None`` in ``schedule`` mode means "generate one"."""

    user_name: str = "friend"
    session_minutes: float = 20.0
    relational: bool = True
    game_selection: str = "schedule"
    games: tuple[str, ...] = GAMES
    schedule: tuple[Segment, ...] | None = None
    segment_s: tuple[float, float] = (60.0, 150.0)  # TEXT: games change every 1–2.5 min
    imitation_segment_s: tuple[float, float] = (60.0, 90.0)  # TEXT: Imitation 1–1.5 min
    choice_segment_s: tuple[float, float] = (60.0, 120.0)  # TEXT: Study 2 segments 1–2 min
    mirror_demo: bool = True  # IMPL: robot's right arm shows the user's left arm
    next_session: str | None = None  # the next planned session (e.g. "Thursday"), named in the farewell
    timing: Timing = field(default_factory=Timing)
    tolerance: Tolerance = field(default_factory=Tolerance)

    def __post_init__(self) -> None:
        if self.game_selection not in GAME_SELECTIONS:
            raise CoachError(f"game_selection {self.game_selection!r} not in {GAME_SELECTIONS}")
        if not self.games or set(self.games) - set(GAMES):
            raise CoachError(f"games must be a non-empty subset of {GAMES}, got {self.games}")
        if not (math.isfinite(self.session_minutes) and 1.0 <= self.session_minutes <= 180.0):
            raise CoachError(f"session_minutes must be within 1..180, got {self.session_minutes}")
        for name in ("segment_s", "imitation_segment_s", "choice_segment_s"):
            lo, hi = getattr(self, name)
            if not 0 < lo <= hi:
                raise CoachError(f"{name} must be (low, high) with 0 < low <= high, got {(lo, hi)}")
        if self.schedule is not None:
            for seg in self.schedule:
                if seg.game not in self.games or not seg.seconds > 0:
                    raise CoachError(f"bad schedule segment {seg}: game must be in {self.games}, seconds > 0")

    @property
    def session_s(self) -> float:
        return self.session_minutes * 60.0

    # The relational condition toggles these together (§8.1); split for readability only.
    @property
    def praise(self) -> bool:
        return self.relational

    @property
    def empathy(self) -> bool:
        return self.relational

    @property
    def humor(self) -> bool:
        return self.relational

    @property
    def use_name(self) -> bool:
        return self.relational

    @property
    def continuity(self) -> bool:
        return self.relational
