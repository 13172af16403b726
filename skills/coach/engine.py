"""A tiny deterministic coroutine engine for the coach's behaviours (seed-coach §3.8 FSM).

Each behaviour (intro, a game, a break, the farewell) is a generator: a state machine written
top-to-bottom. It emits actions through the shared ``Context`` and yields what it waits for:

* ``FRAME``      – the next observation (one step later);
* ``Until(t)``   – session time ``t`` (s);
* ``SPEECH``     – the robot has finished speaking (speech state, else the duration estimate).

``Proc.run`` resumes a generator until it yields a wait that is not yet satisfied. Nothing here
reads a clock: time is whatever ``Session.step`` was given.
"""
from __future__ import annotations

import random
from collections import deque
from dataclasses import dataclass, field
from statistics import median
from typing import Any, Generator, Iterable

from skills.coach.config import CoachConfig, History
from skills.coach.feedback import Voice
from skills.coach.types import Action, Button, Observation, Record


class _Frame:
    __slots__ = ()

    def __repr__(self) -> str:
        return "FRAME"


class _Speech:
    __slots__ = ()

    def __repr__(self) -> str:
        return "SPEECH"


FRAME = _Frame()
SPEECH = _Speech()


@dataclass(frozen=True, slots=True)
class Until:
    t: float


Wait = _Frame | _Speech | Until | None
Behaviour = Generator[Wait, None, Any]


@dataclass
class SessionState:
    """What persists across games within one session (scores, familiarity)."""

    workout_count: int = 0
    high_scores: dict[str, int] = field(default_factory=dict)
    played: set[str] = field(default_factory=set)
    memory_best: int = 0
    record_mentioned: set[str] = field(default_factory=set)  # games whose high score was mentioned


# Pace (IMPL): a user's completion time over Table 6.3's older adults' mean for that game. The
# waits before a correction or a prompt, the reminders and the hold of a shown gesture scale with
# it, within PACE_LIMITS, so a slow user is not corrected before she has had time to move.
PACE_REFERENCE_S = {"workout": 2.18, "sequence": 5.95}
PACE_LIMITS = (0.8, 2.5)
PACE_WINDOW = 8  # the most recent completions that count

class Context:
    """Shared per-session state handed to every behaviour."""

    def __init__(self, config: CoachConfig, history: History, rng: random.Random) -> None:
        self.config, self.history, self.rng = config, history, rng
        self.voice = Voice(config, rng)
        self.state = SessionState(high_scores=dict(history.high_scores))
        self.now = 0.0
        self.obs = Observation()
        self.step_no = 0
        self.buttons: deque[Button] = deque()
        self._out: list[Action] = []
        self.awaiting_since: float | None = None  # a response is expected from the user since then
        self.last_activity = 0.0  # the user last moved or pressed a button (Session keeps it)
        self.last_correction_t = -1e9
        self.break_pressed = False  # the break button was pressed (a break or check-in reads it)
        self.hard_end = float("inf")  # session time by which every game must have stopped
        self._recent: deque[float] = deque(maxlen=PACE_WINDOW)
        start = getattr(history, "last_workout_completion_s", None)
        if start:
            self._recent.append(start / PACE_REFERENCE_S["workout"])

    # ---------------------------------------------------------------- the user's pace and attention
    def note_completion(self, game: str, seconds: float) -> None:
        ref = PACE_REFERENCE_S.get(game)
        if ref:
            self._recent.append(seconds / ref)

    def pace(self) -> float:
        """This user's recent completion times over the reference (1.0 = Table 6.3's mean)."""
        if not self._recent:
            return 1.0
        lo, hi = PACE_LIMITS
        return min(max(median(self._recent), lo), hi)

    def recent_completion(self, game: str) -> float | None:
        """The user's typical recent completion time in ``game`` (s), for "that was quicker"."""
        ref = PACE_REFERENCE_S.get(game)
        return None if ref is None or len(self._recent) < 3 else median(self._recent) * ref

    def expect(self) -> None:
        """The user is now expected to move or press (the safety watch counts from here)."""
        if self.awaiting_since is None:
            self.awaiting_since = self.now

    def expect_nothing(self) -> None:
        self.awaiting_since = None

    # ---------------------------------------------------------------- step bookkeeping
    def begin_step(self, now: float, obs: Observation) -> None:
        self.now = now
        self.voice.now = now
        self.obs = obs
        self.step_no += 1
        self.voice.speaker.update(obs.finished_utterance)
        self.buttons.extend(b for b in obs.buttons if b is not Button.BREAK)

    def flush(self) -> list[Action]:
        out, self._out = self._out, []
        return out

    # ---------------------------------------------------------------- helpers for behaviours
    def emit(self, actions: Iterable[Action] | Action) -> None:
        if isinstance(actions, Action):
            self._out.append(actions)
        else:
            self._out.extend(actions)

    def record(self, kind: str, **data: Any) -> None:
        self._out.append(Record(kind, self.now, data))

    def say(self, text: str, category: str, *, count: int = 0, asks: str = "") -> None:
        self.emit(self.voice.say(text, category, count=count, asks=asks))

    def take(self, *wanted: Button) -> Button | None:
        """Consume the oldest pending press among ``wanted`` (others stay queued)."""
        for b in self.buttons:
            if b in wanted:
                self.buttons.remove(b)
                return b
        return None

    def clear_buttons(self, *kinds: Button) -> None:
        kinds = kinds or tuple(Button)
        self.buttons = deque(b for b in self.buttons if b not in kinds)


class Proc:
    """Drives one behaviour generator."""

    def __init__(self, gen: Behaviour, ctx: Context) -> None:
        self.gen, self.ctx = gen, ctx
        self.wait: Wait = None
        self.wait_step = -1
        self.done = False
        self.result: Any = None

    def _ready(self) -> bool:
        w, ctx = self.wait, self.ctx
        if w is None:
            return True
        if w is FRAME:
            return ctx.step_no > self.wait_step
        if w is SPEECH:
            return not ctx.voice.busy()
        if isinstance(w, Until):
            return ctx.now >= w.t - 1e-9
        raise TypeError(f"behaviour yielded {w!r}; expected FRAME, SPEECH or Until")

    def run(self) -> bool:
        """Advance as far as possible this step; True once finished."""
        guard = 0
        while not self.done and self._ready():
            guard += 1
            if guard > 10_000:
                raise RuntimeError("behaviour made no progress (yields without waiting)")
            try:
                self.wait = next(self.gen)
                self.wait_step = self.ctx.step_no
            except StopIteration as stop:
                self.done, self.result = True, stop.value
        return self.done

    def deadline(self) -> float | None:
        """When this proc next needs attention without new input, if it is a timed wait."""
        if isinstance(self.wait, Until):
            return self.wait.t
        if self.wait is SPEECH:
            return self.ctx.voice.speaker.expected_end + self.ctx.voice.speaker.pad
        return None

    def close(self) -> None:
        self.gen.close()
        self.done = True


def sleep(ctx: Context, seconds: float) -> Behaviour:
    yield Until(ctx.now + seconds)
