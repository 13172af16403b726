"""Memory game (seed-coach §4.4; Fasola §4.3.4): an ever-longer fixed random sequence.

At the start of each Memory segment a long random sequence is drawn (no pose twice in a row) and
stays fixed for the game. Each round the robot shows the next two gestures with their numbers;
the user then performs the whole sequence from gesture one, pressing the attempt button in each
pose. A correct pose is counted aloud; a wrong one gets empathy and the pose again ("Oh, that's
too bad! Here is gesture five again.") and the round no longer counts as unaided. An unaided full
recall adds two gestures; after a helped round the user retries the same length (IMPL, §12 #9).
No attempt for ``memory_remind_s`` → "Show me gesture k" (§4.6.2); a second reminder re-shows it.

Ending (IMPL): a round, once started, is played to its end (never cut mid-count); a round starts
only if it should end within the segment's grace, judged from this user's own time per attempt;
a wrong answer always gets its empathy and the right pose. After a break the same sequence
resumes: the gestures shown so far are shown again and the round at that length is replayed.

Score (IMPL, ``SCORE_RULE``): the number of consecutive correct gestures from gesture one before the
first mistake in a round (the shown length for an unaided round); the game's score is its best round.
"""
from __future__ import annotations

from skills.coach import phrases as P
from skills.coach.config import MEMORY
from skills.coach.engine import FRAME, SPEECH, Behaviour
from skills.coach.games.base import Game
from skills.coach.gestures import MEMORY_POOL, Gesture, same_target
from skills.coach.types import Button, RestArms

ATTEMPT_ESTIMATE_S = 8.0  # IMPL: ≈ Table 6.3's 7.64 s per Memory attempt, before the user's own are known
SHOW_ESTIMATE_S = 3.5  # IMPL: showing one gesture to remember (demonstration, hold, its number)

SCORE_RULE = "longest_correct_prefix"
SEQUENCE_LENGTH = 60  # "no inherent limit": longer than any session can reach
REVEAL = 2  # TEXT: two additional gestures after each full recall; IMPL: two at the start


class Memory(Game):
    name = MEMORY

    def draw_sequence(self) -> list[Gesture]:
        rng, tol = self.ctx.rng, self.ctx.config.tolerance
        seq: list[Gesture] = []
        while len(seq) < SEQUENCE_LENGTH:
            g = rng.choice(MEMORY_POOL)
            if not seq or not same_target(g, seq[-1], tol):
                seq.append(g)
        return seq

    def __init__(self, ctx, end_time: float) -> None:
        super().__init__(ctx, end_time)
        self.sequence: list[Gesture] | None = None  # kept over a break: the same sequence resumes
        self.shown = 0
        self.best = 0
        self.intervals: list[float] = []
        self._round_end: float | None = None  # estimated end of the round in progress

    def _attempt_s(self) -> float:
        recent = self.intervals[-6:]
        return sum(recent) / len(recent) if recent else ATTEMPT_ESTIMATE_S * self.ctx.pace()

    def _fits(self, attempts: int, shows: int = 0) -> bool:
        """Would a round of ``attempts`` (after ``shows`` new gestures) end within the grace?"""
        t = self.ctx.config.timing
        needed = shows * SHOW_ESTIMATE_S + 6.0 + attempts * self._attempt_s()
        return self.ctx.now + needed <= min(self.end_time + t.item_grace_s, self.ctx.hard_end)

    def extra_grace_s(self) -> float:
        if self._round_end is None:
            return 0.0
        return max(0.0, self._round_end - (self.end_time + self.ctx.config.timing.item_grace_s)) + 15.0

    def play(self, intro: str) -> Behaviour:
        ctx = self.ctx
        yield from self.introduce(intro)
        best_before = ctx.state.high_scores.get(MEMORY, 0)
        if (best_before and ctx.config.continuity and intro != "resume"
                and MEMORY not in ctx.state.record_mentioned):
            ctx.state.record_mentioned.add(MEMORY)  # the record is mentioned once a session
            ctx.say(ctx.voice.picker.pick(P.MEMORY_BEST).format(best=best_before), "score")
            yield SPEECH
        resume = intro == "resume" and self.sequence is not None and self.shown > 0
        if self.sequence is None:
            self.sequence = self.draw_sequence()
        seq = self.sequence
        if resume:  # the same sequence: show what was shown, then replay that round
            ctx.say(ctx.voice.picker.pick(P.MEMORY_RESHOW), "instruction")
            yield SPEECH
            for k in range(1, self.shown + 1):
                yield from self.show(seq[k - 1], k, f"Gesture {P.number_word(k)}.")
            ctx.emit(RestArms())
        while resume or (not self.time_up and self._fits(self.shown + REVEAL, REVEAL)):
            if not resume:
                for k in range(self.shown + 1, self.shown + REVEAL + 1):
                    yield from self.show(seq[k - 1], k, f"Gesture {P.number_word(k)}.")
                self.shown += REVEAL
                ctx.emit(RestArms())
            resume = False
            shown = self.shown
            while True:  # rounds at this length until one is unaided
                helped, score, complete = yield from self.recall(seq, shown)
                ctx.record("memory_round", shown=shown, score=score, helped=helped, complete=complete)
                self._score(score)
                if not complete:
                    break
                if not helped:
                    ctx.emit(ctx.voice.praise())  # on the schedule; the count of gestures follows anyway
                    bank = P.MEMORY_ALL if ctx.config.praise else P.MEMORY_PLAIN_ALL
                    ctx.say(ctx.voice.picker.pick(bank, n=shown).format(n=shown), "score")
                    yield SPEECH
                    break
                if self.time_up or not self._fits(shown):
                    break
                ctx.say(ctx.voice.picker.pick(P.MEMORY_RETRY), "instruction")
                yield SPEECH

    def recall(self, seq: list[Gesture], shown: int) -> Behaviour:
        """One round, played to its end; returns (helped, score, complete)."""
        ctx, t = self.ctx, self.ctx.config.timing
        ctx.say(ctx.voice.picker.pick(P.MEMORY_YOUR_TURN), "your_turn")
        yield SPEECH
        ctx.clear_buttons(Button.ATTEMPT)
        self._round_end = ctx.now + shown * self._attempt_s()
        k, helped, score, reminders = 1, False, None, 0
        t_prev = ctx.now
        remind_s = t.memory_remind_s * ctx.pace()
        self.current = {"game": MEMORY, "gesture": seq[0].name, "position": 1, "t_start": t_prev}
        ctx.expect()
        while k <= shown:
            yield FRAME
            if ctx.take(Button.ATTEMPT) is None:
                if ctx.now - t_prev >= remind_s * (reminders + 1) and not ctx.voice.busy():
                    reminders += 1
                    kw = P.number_word(k)
                    if reminders >= 2:
                        helped = True
                        score = k - 1 if score is None else score
                        ctx.clear_buttons(Button.ATTEMPT)
                        ctx.emit(ctx.voice.empathy(ctx.voice.picker.pick(P.MEMORY_AGAIN).format(k=kw)))
                        yield from self.show(seq[k - 1], k, None)
                        t_prev, reminders = ctx.now, 0
                    else:
                        ctx.say(ctx.voice.picker.pick(P.MEMORY_REMIND, k=kw).format(k=kw), "reminder")
                continue
            g = seq[k - 1]
            correct = self.user_matches(g)
            ctx.record("memory_attempt", position=k, correct=correct, interval_s=ctx.now - t_prev,
                       gesture=g.name, shown=shown)
            self.intervals.append(ctx.now - t_prev)
            t_prev, reminders = ctx.now, 0
            if correct:
                ctx.say(P.count_word(k) + "!", "count", count=k)
                k += 1
                if k <= shown:
                    self.current = {"game": MEMORY, "gesture": seq[k - 1].name, "position": k, "t_start": t_prev}
            else:
                helped = True
                score = k - 1 if score is None else score
                ctx.clear_buttons(Button.ATTEMPT)  # presses from now on answer the pose shown again
                kw = P.number_word(k)
                ctx.emit(ctx.voice.empathy(ctx.voice.picker.pick(P.MEMORY_AGAIN).format(k=kw)))
                yield from self.show(g, k, None)
                ctx.emit(RestArms())
                t_prev = ctx.now
        self.current = None
        self._round_end = None
        ctx.expect_nothing()
        return helped, shown if score is None else score, True

    def _score(self, score: int) -> bool:
        """Keep the game's and the session's best; True for a new best this game."""
        ctx = self.ctx
        improved = score > self.best
        self.best = max(self.best, score)
        ctx.state.memory_best = max(ctx.state.memory_best, score)
        previous = ctx.state.high_scores.get(MEMORY, 0)
        if score > previous:
            ctx.state.high_scores[MEMORY] = score
            ctx.record("high_score", game=MEMORY, score=score, previous=previous)
            if previous:
                ctx.say(f"That's a new high score: {score}!", "score")
        return improved

    def interrupt(self) -> None:
        # An unfinished Memory round is not an exercise attempt; nothing to record but the rest.
        self.current = None
        self._round_end = None
        super().interrupt()
