"""Sequence game (seed-coach §4.2; Fasola §4.3.2): two gestures, in order, three repetitions.

The robot demonstrates gesture A then B, then counts each completed pair aloud ("One", "Two",
"Three") while giving feedback throughout; a user stuck on a gesture gets it re-demonstrated
(counted as feedback for that gesture, §6.5.2). Six completions make a sequence; then praise and a
new pair of two distinct gestures.

Choices (IMPL): a gesture's completion time runs from when it becomes the expected one (end of the
pair's demonstration, or the previous completion); corrections wait ``sequence_feedback_delay`` —
twice the Workout delay, because each pose of a periodic movement is held a moment; a new
sequence starts only with at least ``MIN_SEQUENCE_S`` of the segment left, and once the time is
up the current one is finished only if that takes under ``FINISH_WITHIN_S``. The time is looked
at only when a repetition has been counted, never in the middle of one. After a break the same
pair resumes at the repetition that was interrupted.
"""
from __future__ import annotations

from skills.coach import phrases as P
from skills.coach.config import SEQUENCE
from skills.coach.engine import SPEECH, Behaviour
from skills.coach.games.base import Game, GestureAttempt, wait_frames_until
from skills.coach.gestures import LIBRARY, Gesture, same_target

REPETITIONS = 3  # TEXT
MIN_SEQUENCE_S = 20.0  # IMPL
FINISH_WITHIN_S = 24.0  # IMPL: after time is up, finish the sequence only if it ends this soon
GESTURE_ESTIMATE_S = 6.0  # IMPL: ≈ Table 6.3 time per Sequence gesture
class Sequence(Game):
    name = SEQUENCE

    def pick_pair(self) -> tuple[Gesture, Gesture]:
        rng = self.ctx.rng
        for _ in range(100):
            a, b = rng.sample(LIBRARY, 2)
            if not same_target(a, b, self.ctx.config.tolerance) and not self.user_matches(a):
                return a, b
        return a, b

    def __init__(self, ctx, end_time: float) -> None:
        super().__init__(ctx, end_time)
        self.pair: tuple[Gesture, Gesture] | None = None  # the pair in progress (kept over a break)
        self.reps_done = 0

    def play(self, intro: str) -> Behaviour:
        ctx, t = self.ctx, self.ctx.config.timing
        yield from self.introduce(intro)
        resume = intro == "resume" and self.pair is not None
        while resume or self.remaining() >= MIN_SEQUENCE_S:
            picker = ctx.voice.picker
            if resume:
                a, b = self.pair
                ctx.say(picker.pick(P.SEQUENCE_RESUME), "instruction")
                yield SPEECH
            else:
                a, b = self.pair = self.pick_pair()
                self.reps_done = 0
            resume = False
            yield from self.show(a, 1, picker.pick(P.SEQUENCE_FIRST))
            yield from self.show(b, 2, picker.pick(P.SEQUENCE_SECOND))
            ctx.say(picker.pick(P.SEQUENCE_GO), "your_turn")
            yield SPEECH
            delay = 2 * t.feedback_delay_s * ctx.pace()
            t_ready = ctx.now
            outcome, effort = "done", False
            for rep in range(self.reps_done + 1, REPETITIONS + 1):
                for position, g in ((1, a), (2, b)):
                    outcome, feedback = yield from self._perform(g, position, t_ready, delay)
                    effort = effort or feedback > 0
                    t_ready = ctx.now
                    if outcome != "done":
                        break
                if outcome != "done":
                    break
                self.reps_done = rep
                ctx.record("sequence_pair", rep=rep)
                ctx.say(P.count_word(rep) + "!", "count", count=rep)
                left = 2 * (REPETITIONS - rep)
                if rep < REPETITIONS and self.time_up and left * GESTURE_ESTIMATE_S * ctx.pace() > FINISH_WITHIN_S:
                    outcome = "out_of_time"  # stop after a count rather than overrun the segment
                    break
            self.pair = None
            if outcome == "fail":
                ctx.emit(ctx.voice.empathy(ctx.voice.picker.pick(P.SEQUENCE_NEW_PAIR)))
            elif outcome == "done":
                ctx.record("sequence_done", gestures=2 * REPETITIONS)
                ctx.emit(ctx.voice.praise(effort=effort, both=a.left == a.right and b.left == b.right))
            yield SPEECH

    def _perform(self, g: Gesture, position: int, t_ready: float, delay: float) -> Behaviour:
        """One gesture of the sequence, re-demonstrated when the user is stuck; returns the
        outcome and the feedback it needed."""
        ctx = self.ctx
        attempt = GestureAttempt(ctx, g, t_ready, delay,
                                 stuck_s=ctx.config.timing.sequence_redemo_s * ctx.pace())
        self.current = {"game": SEQUENCE, "gesture": g.name, "position": position, "t_start": t_ready}
        while True:
            outcome = yield from wait_frames_until(ctx, attempt)
            if outcome not in ("stuck", "redemo"):
                break
            self.demonstrate(g, position)
            k = P.number_word(position)
            ctx.say(ctx.voice.picker.pick(P.SEQUENCE_REDEMO, k=k).format(k=k), "redemo")
        self.current = None
        completion = max(0.0, ctx.now - t_ready)
        if outcome == "done":
            ctx.note_completion(SEQUENCE, completion)
        ctx.record("exercise", game=SEQUENCE, gesture=g.name, position=position, t_start=t_ready,
                   completion_s=completion, outcome="success" if outcome == "done" else "fail",
                   feedback=attempt.feedback, prompts=attempt.prompts, pace=round(attempt.pace, 3))
        return outcome, attempt.feedback
