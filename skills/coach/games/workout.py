"""Workout game (seed-coach §4.1; Fasola §4.3.1): one gesture at a time, corrections, praise.

Flow per exercise: pick a gesture different from the last one (and not already satisfied by the
user's pose) → demonstrate it (sometimes with a short spoken cue) → monitor: corrections naming arm
and direction, movement prompts, failure after the timeout → praise on success (relational),
score every ``score_every`` completions → wait for the robot to finish speaking → next.

Completion time is measured from the moment the demonstration is shown (the robot's arms reach the
pose, ``demo_s`` after the demo starts) to the detected completion (IMPL reading of §9.1).
"""
from __future__ import annotations

from skills.coach import phrases as P
from skills.coach.config import WORKOUT
from skills.coach.engine import SPEECH, Behaviour
from skills.coach.games.base import Game, GestureAttempt, wait_frames_until
from skills.coach.gestures import LIBRARY, Gesture

DEMO_CUE_P = 0.3  # IMPL: share of demonstrations that also get a spoken cue ("Now this one.")


class Workout(Game):
    name = WORKOUT

    def pick(self, previous: Gesture | None) -> Gesture:
        rng = self.ctx.rng
        for _ in range(50):
            g = rng.choice(LIBRARY)
            if g is not previous and not self.user_matches(g):
                return g
        return g

    def play(self, intro: str) -> Behaviour:
        ctx, t = self.ctx, self.ctx.config.timing
        yield from self.introduce(intro)
        previous: Gesture | None = None
        first = True
        while not self.time_up:
            g = self.pick(previous)
            previous = g
            self.demonstrate(g)
            if first or ctx.rng.random() < DEMO_CUE_P:
                ctx.say(ctx.voice.picker.pick(P.WORKOUT_DEMO), "demo")
            first = False
            t_shown = ctx.now + t.demo_s
            attempt = GestureAttempt(ctx, g, t_shown, t.feedback_delay_s * ctx.pace())
            self.current = {"game": WORKOUT, "gesture": g.name, "position": None, "t_start": t_shown}
            while True:
                outcome = yield from wait_frames_until(ctx, attempt)
                if outcome != "redemo":
                    break
                self.demonstrate(g)  # two corrections did not help: show it again instead of a third
                ctx.say(ctx.voice.picker.pick(P.WORKOUT_REDEMO), "redemo")
            self.current = None
            done = outcome == "done"
            completion = max(0.0, ctx.now - t_shown)
            usual = ctx.recent_completion(WORKOUT)
            ctx.record("exercise", game=WORKOUT, gesture=g.name, position=None, t_start=t_shown,
                       completion_s=completion, outcome="success" if done else "fail",
                       feedback=attempt.feedback, prompts=attempt.prompts, pace=round(attempt.pace, 3))
            if done:
                ctx.note_completion(WORKOUT, completion)
                ctx.state.workout_count += 1
                ctx.emit(ctx.voice.praise(effort=attempt.feedback > 0,
                                          improved=usual is not None and completion < 0.75 * usual,
                                          both=g.left is not None and g.left == g.right))
                self._maybe_report_score()
            else:
                ctx.emit(ctx.voice.empathy(ctx.voice.picker.pick(P.WORKOUT_FAILED)))
            yield SPEECH

    def _maybe_report_score(self) -> None:
        ctx = self.ctx
        n = ctx.state.workout_count
        if n % ctx.config.timing.score_every:
            return
        text = ctx.voice.picker.pick(P.SCORE, n=n).format(n=n)
        best = ctx.history.high_scores.get(WORKOUT)
        if ctx.config.continuity and best and WORKOUT not in ctx.state.record_mentioned:
            # the best ever (seed-coach §12 #25), mentioned once a session, not at every report
            ctx.state.record_mentioned.add(WORKOUT)
            text += " " + ctx.voice.picker.pick(P.SCORE_BEST).format(best=best)
        ctx.emit(ctx.voice.say(text, "score"))
