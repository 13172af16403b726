"""What every game shares: the segment clock, introductions, demonstrations and pose monitoring.

``GestureAttempt`` is the Workout/Sequence monitoring loop of seed-coach §4.1 (W_MONITOR): a pose
held within tolerance for the dwell completes the gesture; a wrong pose the user has *settled* in
(no change above ``settle_deg`` for ``settle_s``) draws a correction naming the arm and direction,
repeated no sooner than ``feedback_repeat_s`` after the last comment and, unless twice that has
passed, only once the user has settled again; a user who has not moved at all since the gesture
was asked for gets a movement prompt first (IMPL: a correction answers an attempt, a prompt
answers no attempt), then corrections; a gesture not done within the timeout fails.
"""
from __future__ import annotations

from typing import ClassVar

from skills.coach import phrases as P
from skills.coach.engine import FRAME, SPEECH, Behaviour, Context, Until
from skills.coach.feedback import correction
from skills.coach.gestures import HoldDetector, Gesture, matches, robot_targets
from skills.coach.types import Demonstrate, RestArms


class Game:
    """One game segment. ``play(intro)`` is its behaviour; ``intro`` is full, short or resume."""

    name: ClassVar[str] = ""

    def __init__(self, ctx: Context, end_time: float) -> None:
        self.ctx = ctx
        self.end_time = end_time  # session time after which the game ends at an item boundary
        self.started = ctx.now
        self.current: dict | None = None  # the item in progress, for interruption records

    @property
    def time_up(self) -> bool:
        return self.ctx.now >= self.end_time

    def remaining(self) -> float:
        return self.end_time - self.ctx.now

    def play(self, intro: str) -> Behaviour:
        raise NotImplementedError

    def extra_grace_s(self) -> float:
        """How much longer than the usual grace the item in progress may run (a Memory round)."""
        return 0.0

    def interrupt(self) -> None:
        """Abandon the item in progress (break button, hard end); records it as interrupted."""
        if self.current is not None:
            item = dict(self.current, outcome="interrupted")
            self.ctx.record("exercise", **item)
            self.current = None
        self.ctx.expect_nothing()
        self.ctx.emit(RestArms())

    # ------------------------------------------------------------------ shared pieces
    def introduce(self, intro: str) -> Behaviour:
        ctx = self.ctx
        if intro == "full":
            ctx.say(P.INTRO_FULL[self.name], "game_intro")
        elif intro == "short":
            ctx.say(ctx.voice.picker.pick(P.INTRO_SHORT[self.name]), "game_intro")
        elif intro == "resume":
            title = P.GAME_TITLES[self.name]
            line = ctx.voice.picker.pick(P.GAME_RESUME, title=title, title_cap=title[0].upper() + title[1:])
            ctx.say(line.format(title=title, title_cap=title[0].upper() + title[1:]), "game_intro")
        yield SPEECH

    def demonstrate(self, g: Gesture, position: int | None = None) -> Demonstrate:
        ctx = self.ctx
        left = g.left.angles if g.left else None
        right = g.right.angles if g.right else None
        rl, rr = robot_targets(left, right, ctx.config.mirror_demo)
        d = Demonstrate(g.name, left, right, rl, rr, ctx.config.timing.demo_s, self.name, position)
        ctx.emit(ctx.voice.relax_face())
        ctx.emit(d)
        return d

    def show(self, g: Gesture, position: int | None, words: str | None, category: str = "demo") -> Behaviour:
        """Demonstrate a gesture to remember (Sequence, Memory) and hold it a moment; say something."""
        self.demonstrate(g, position)
        if words:
            self.ctx.say(words, category)
        t = self.ctx.config.timing
        yield Until(self.ctx.now + t.demo_s + t.show_hold_s * min(self.ctx.pace(), 1.5))
        yield SPEECH

    def user_matches(self, g: Gesture) -> bool:
        obs = self.ctx.obs
        return matches(g, obs.left, obs.right, self.ctx.config.tolerance)


def _angles(obs) -> tuple[float, float, float, float] | None:
    if obs.left is None and obs.right is None:
        return None
    l, r = obs.left, obs.right
    return (l.shoulder_deg if l else 0.0, l.elbow_deg if l else 0.0,
            r.shoulder_deg if r else 0.0, r.elbow_deg if r else 0.0)


class MotionTracker:
    """When the user's arms last moved by more than ``deg`` from a reference pose."""

    def __init__(self, now: float, deg: float) -> None:
        self.deg = deg
        self.ref: tuple[float, float, float, float] | None = None
        self.last_move = now
        self.moved = False  # changed by more than ``deg`` since the first observation

    def update(self, now: float, obs) -> None:
        cur = _angles(obs)
        if cur is None:
            self.last_move = now  # nobody there: not "not moving"
            return
        if self.ref is None:
            self.ref = cur
        elif max(abs(a - b) for a, b in zip(cur, self.ref)) > self.deg:
            self.ref, self.last_move, self.moved = cur, now, True

    def still_for(self, now: float) -> float:
        return now - self.last_move


MAX_CORRECTIONS = 2  # per gesture; then a re-demonstration, then moving on (IMPL)
MAX_PROMPTS = 2  # movement prompts per gesture; a user still after these gets the safety check-in


class GestureAttempt:
    """Monitors one requested gesture; ``update()`` returns ``"done"``, ``"fail"``, ``"stuck"``,
    ``"redemo"`` or None.

    ``t_shown`` is when the demonstration is complete (the completion-time origin, §9.1);
    ``feedback_delay_s`` is how long after that a settled wrong pose waits for a correction (the
    game scales it with the user's pace). ``stuck_s`` (Sequence) asks the game to re-demonstrate
    after that long without success. At most ``MAX_CORRECTIONS`` corrections, then ``"redemo"``
    once (the game shows the gesture again), then no more comments until done or failed. A user
    who has not moved gets at most ``MAX_PROMPTS`` gentle prompts and never a correction; a pose
    the user was already in when asked counts only once she has moved.
    """

    def __init__(self, ctx: Context, g: Gesture, t_shown: float, feedback_delay_s: float,
                 stuck_s: float | None = None) -> None:
        t = ctx.config.timing
        self.ctx, self.g, self.t_shown = ctx, g, t_shown
        pace = ctx.pace()
        self.pace = pace
        self.delay = feedback_delay_s
        self.stuck_s = stuck_s
        self.prompt_s = t.movement_prompt_s * pace
        self.fail_s = t.workout_fail_s * max(1.0, pace)
        self.hold = HoldDetector(t.dwell_s)
        self.settle = MotionTracker(ctx.now, t.settle_deg)
        self.motion = MotionTracker(ctx.now, t.movement_deg)
        self.feedback = 0
        self.corrections = 0
        self._corrected_at = -1e9
        self.redemos = 0
        self.prompts = 0
        self.last_comment = -1e9
        self.last_stuck = t_shown
        self._absent_from: float | None = None
        self.settle.update(ctx.now, ctx.obs)  # reference: the pose when the gesture was asked for
        self.motion.update(ctx.now, ctx.obs)
        self.started_matching = matches(g, ctx.obs.left, ctx.obs.right, ctx.config.tolerance)
        ctx.voice.new_item()
        ctx.expect()

    def update(self) -> str | None:
        ctx, t = self.ctx, self.ctx.config.timing
        now, obs = ctx.now, ctx.obs
        if not obs.user_present:  # nobody in view: the gesture's clocks stop (IMPL)
            if self._absent_from is None:
                self._absent_from = now
            self.hold.reset()
            return None
        if self._absent_from is not None:
            gone = now - self._absent_from
            self.t_shown += gone
            self.last_stuck += gone
            self._absent_from = None
        ok = matches(self.g, obs.left, obs.right, ctx.config.tolerance)
        self.settle.update(now, obs)
        self.motion.update(now, obs)
        if self.hold.update(now, ok) and (self.motion.moved or not self.started_matching):
            return "done"
        since = now - self.t_shown
        if since > self.fail_s:
            return "fail"
        if ctx.voice.busy():
            return None
        if self.stuck_s is not None and now - self.last_stuck >= self.stuck_s and now - self.last_comment >= t.feedback_repeat_s:
            self.last_stuck = now
            self.last_comment = now
            self.feedback += 1
            return "stuck"
        gap = now - self.last_comment
        settled = self.settle.still_for(now) >= t.settle_s
        overdue = since >= 2 * self.delay + t.settle_s if self.feedback == 0 else gap >= 2 * t.feedback_repeat_s
        # a correction answers an attempt (she moved since the gesture was asked); a user who never
        # moved is not corrected, and nobody more than MAX_CORRECTIONS times
        tried = self.motion.moved
        if tried and not ok and since >= self.delay and gap >= t.feedback_repeat_s and (settled or overdue):
            if self.corrections >= MAX_CORRECTIONS:
                if self.redemos == 0:
                    self.redemos += 1
                    self.feedback += 1
                    self.last_comment = now
                    return "redemo"
                return None
            c = correction(self.g, obs.left, obs.right, ctx.config.tolerance, ctx.voice.last_correction)
            if c is not None:
                ctx.emit(ctx.voice.correct(c))
                self.feedback += 1
                self.corrections += 1
                self._corrected_at = now
                self.last_comment = now
                ctx.last_correction_t = now
                return None
        if (self.prompts < MAX_PROMPTS and self.motion.still_for(now) >= self.prompt_s
                and now - self.last_comment >= self.prompt_s):
            ctx.emit(ctx.voice.bank(P.PROMPT_MOVE, "prompt"))
            self.prompts += 1
            self.last_comment = now
            self.motion.last_move = now
        return None


def wait_frames_until(ctx: Context, attempt: GestureAttempt) -> Behaviour:
    """Yield frames until the attempt resolves; returns its outcome ("redemo" included)."""
    while True:
        yield FRAME
        outcome = attempt.update()
        if outcome is not None:
            if outcome in ("done", "fail"):
                ctx.expect_nothing()
            return outcome
