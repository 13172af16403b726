"""The behaviour module's main loop as a pure state machine (seed-coach §3, §3.8; Fasola §4.6).

``Session(config, history, rng).step(now_s, observation) -> list[Action]``; see the package doc.
Flow: greeting (continuity from history) → repeat {select the next game (schedule, random,
fixed cycle or the user's choice) → transition → introduction (full the first time, a short
reminder for a known game) → play until its time is up and the current item is done → break
offer when due} → farewell with the user's name and the next session. The break button pauses
whatever is going on (a game item in progress is abandoned and recorded as interrupted), gives a
30-s break, then resumes the game.

Safety first (IMPL, beyond the seed): while a response is expected (a gesture asked for, a Memory
round, Imitation), a user who shows no movement and presses nothing for ``CHECK_IN_AFTER_S`` is
no longer corrected: the game stops and the robot asks "Are you all right? Press Yes if you're
fine, or Break to rest." Yes resumes the game, Break gives a rest until she presses Yes; no
answer within ``CHECK_IN_ANSWER_S`` (or No) pauses the session and emits an ``Alert`` for a
caregiver; movement or a press resumes it. An unanswered break offer means a break (the seed
reads silence as No; an older adult who does not answer may well need the rest). The break
button gives a rest that lasts until she presses Yes ("press Yes when you're ready"), at most
``LONG_BREAK_MAX_S``. A game is never cut in the middle of speech or right after a correction.

IMPL choices: a break offer is made at a game boundary; in ``schedule`` mode the generated
schedule puts boundaries at the planned offer times, in the other modes the game in progress
ends at its next item once the offer is due (after playing at least ``MIN_BEFORE_BREAK_S``). A game whose item outlives its time by
``item_grace_s`` is stopped, and any game ``farewell_s`` before the end. Scheduled segments aim at
their planned end times (``schedule.planned_ends``), shrinking or growing by at most 25 % and
staying within the segment bounds (1–2.5 min, Imitation 1–1.5 min).
"""
from __future__ import annotations

import math
import random
from dataclasses import replace

from skills.coach import phrases as P
from skills.coach import schedule as S
from skills.coach.config import FIXED_CYCLE_ORDER, IMITATION, WORKOUT, CoachConfig, History, Segment
from skills.coach.engine import FRAME, SPEECH, Behaviour, Context, Proc, Until
from skills.coach.games import GAME_CLASSES, Game
from skills.coach.games.base import MotionTracker
from skills.coach.measures import compute, speech_stats
from skills.coach.types import (Action, Alert, Button, CoachError, Observation, Record, RestArms,
                                SessionEnded)

CATCH_UP = 0.25  # IMPL: a scheduled segment may shrink/grow this much to stay on the plan
MIN_GAME_S = 30.0  # IMPL: don't start a game with less time than this left
MIN_RESUME_S = 15.0  # IMPL: after a button break, resume the game only with this much of it left
MIN_BEFORE_BREAK_S = 60.0  # IMPL: timer-mode break offers wait until the game played a minute
PRESENCE_PROMPT_S = (10.0, 20.0)  # IMPL: user unseen this long → ask them to sit in view; repeat gap
PRESENCE_PAUSE_S = 3.0  # IMPL: a game pauses once the user has been out of sight this long
CHECK_IN_AFTER_S = 20.0  # no movement and no press this long while a response is expected → check in
CHECK_IN_ANSWER_S = 15.0  # no answer to the check-in this long → pause and alert
ALERT_REMIND_S = 30.0  # while paused after an alert, a gentle line this often
LONG_BREAK_MAX_S = 300.0  # a requested break lasts until Yes, at most this long
BREAK_REMIND_S = 60.0
CUT_AFTER_CORRECTION_S = 5.0  # a game is not cut sooner than this after a correction
PRESENCE_WAIT = (  # IMPL: said while paused for a user out of sight, every PRESENCE_PROMPT_S[1] s
    "I can't see you. Please sit in front of me; I'll wait.",
    "Are you still there? I'll wait until I can see you again.",
    "I'll wait until I can see you. Come back to your seat when you're ready.",
)


class Session:
    """One exercise session. Feed it every observation; execute what it returns."""

    tick_s = 0.05  # call step at least this often (20 Hz, the seed's vision rate)

    def __init__(self, config: CoachConfig, history: History | None = None,
                 rng: random.Random | int | None = 0) -> None:
        if history is None:
            history = History(config.user_name)
        if history.user_name != config.user_name:  # the database's name is the user's name
            config = replace(config, user_name=history.user_name)
        self.config, self.history = config, history
        self.seed = rng if isinstance(rng, int) else None
        self.rng = rng if isinstance(rng, random.Random) else random.Random(rng)
        self.ctx = Context(config, history, self.rng)
        self._motion = MotionTracker(0.0, config.timing.movement_deg)
        self.check_ins = 0
        self.alerts = 0
        self._alert_open = False
        self._was_present = True
        self.plan: tuple[Segment, ...] = ()
        if config.game_selection == "schedule":
            self.plan = config.schedule if config.schedule is not None else S.generate(
                config, self.rng, history.previous_orders)
        self._plan_i = 0
        self._plan_ends = S.planned_ends(self.plan)
        self._markers = any(s.break_after for s in self.plan)
        self.t0: float | None = None
        self.t_end = math.inf
        self._last_now = -math.inf
        self._main: Proc | None = None
        self._game: Game | None = None
        self._game_proc: Proc | None = None
        self._game_break_s = 0.0
        self._break_proc: Proc | None = None
        self._resume_game: Game | None = None
        self.phase = "new"  # new, intro, between, game, break, farewell, ended
        self.offers = 0
        self._offer_ref = 0.0
        self._offer_gap = self.rng.uniform(*config.timing.break_interval_s)
        self._last_seen = 0.0
        self._last_presence_prompt = -math.inf
        self.records: list[Record] = []
        self.summary: dict | None = None

    # ------------------------------------------------------------------ public API
    @property
    def done(self) -> bool:
        return self.phase == "ended"

    @property
    def current_game(self) -> str | None:
        return self._game.name if self._game is not None and self._game_proc is not None else None

    def next_wakeup(self, now: float) -> float:
        """The latest time the next ``step`` call is needed, even with no new input."""
        if self.done:
            return math.inf
        times = [now + self.tick_s]
        for p in (self._main, self._game_proc, self._break_proc):
            if p is not None and (d := p.deadline()) is not None and d > now:
                times.append(d)  # a deadline already passed (a paused behaviour) is no reason to spin
        return min(times)

    def step(self, now: float, obs: Observation) -> list[Action]:
        if not isinstance(obs, Observation):
            raise CoachError(f"step needs an Observation, got {type(obs).__name__}")
        if not math.isfinite(now) or now < self._last_now:
            raise CoachError(f"step time must be finite and non-decreasing: {now} after {self._last_now}")
        self._last_now = now
        if self.done:
            return []
        ctx = self.ctx
        ctx.begin_step(now, obs)
        if self._main is None:
            self.t0, self.t_end = now, now + self.config.session_s
            ctx.hard_end = self.t_end - self.config.timing.farewell_s
            self._offer_ref = now
            self._last_seen = now
            ctx.last_activity = now
            self._motion = MotionTracker(now, self.config.timing.movement_deg)
            self._main = Proc(self._main_behaviour(), ctx)
        if obs.user_present:
            before = self._motion.last_move
            self._motion.update(now, obs)
            if self._motion.last_move > before or not self._was_present:  # moved, or came into view
                ctx.last_activity = now
        self._was_present = obs.user_present
        if obs.buttons:
            ctx.last_activity = now
        if Button.BREAK in obs.buttons:
            ctx.break_pressed = True
            self._button_break()
        if self._break_proc is not None:
            if self._break_proc.run():
                self._break_proc = None
                self._after_button_break()
        if self._break_proc is None:
            self._supervise_game()
            if self._game_proc is not None and self._game_proc.run():
                self._game_proc = None
            self._main.run()
        self._presence()
        self._watch_safety()
        out = ctx.flush()
        self.records.extend(a for a in out if isinstance(a, Record))
        if self._main.done and not self.done:
            self.phase = "ended"
            self.summary = compute(self.records)
            self.summary["speech"] = speech_stats(ctx.voice.log)
            out.append(SessionEnded(self.summary))
        return out

    # ------------------------------------------------------------------ main behaviour
    def _main_behaviour(self) -> Behaviour:
        ctx, cfg = self.ctx, self.config
        ctx.record("session_start", user=cfg.user_name, relational=cfg.relational,
                   game_selection=cfg.game_selection, session_s=cfg.session_s,
                   schedule=[(s.game, s.seconds, s.break_after) for s in self.plan],
                   session_index=self.history.sessions_count + 1, seed=self.seed,
                   next_session=cfg.next_session)
        self.phase = "intro"
        yield from self._intro()
        previous: str | None = None
        while self.t_end - cfg.timing.outro_reserve_s - ctx.now >= MIN_GAME_S:
            self.phase = "between"
            seg, chosen_by = yield from self._next_segment(previous)
            same = seg.game == previous  # the user chose to go on, or only one game is enabled
            if previous is not None and not same and cfg.game_selection != "user_choice":
                ctx.emit(ctx.voice.bank(P.TRANSITION, "transition"))
                yield SPEECH
            yield from self._run_game(seg, chosen_by, carry_on=same)
            previous = seg.game
            if self._offer_due(seg):
                yield from self._break_offer()
        yield from self._farewell()

    def _intro(self) -> Behaviour:
        ctx, cfg, h = self.ctx, self.config, self.history
        if not cfg.relational:
            ctx.say(ctx.voice.picker.pick(P.GREETING_PLAIN), "greeting")
        elif h.returning and cfg.continuity:
            ctx.say(ctx.voice.picker.pick(P.GREETING_RETURN).format(name=cfg.user_name), "greeting")
            facts = [k for k in P.LAST_TIME_FACTS if h.last_session.get(k)]
            if facts:  # one concrete, true fact of the last session
                fact = self.rng.choice(facts)
                line = self.rng.choice(P.LAST_TIME_FACTS[fact]).format(v=h.last_session[fact])
                ctx.say(line, "greeting")
        else:
            ctx.say(ctx.voice.picker.pick(P.GREETING_FIRST).format(name=cfg.user_name), "greeting")
        ctx.say("Press the break button any time you would like a rest.", "instruction")
        yield SPEECH

    def _farewell(self) -> Behaviour:
        ctx, cfg = self.ctx, self.config
        self.phase = "farewell"
        ctx.emit(RestArms())
        if cfg.relational and self._alert_open:
            ctx.say(ctx.voice.picker.pick(P.FAREWELL_CONCERN).format(name=cfg.user_name), "farewell")
        elif cfg.relational:
            nxt = f", on {cfg.next_session}" if cfg.next_session else ""
            ctx.say(ctx.voice.picker.pick(P.FAREWELL).format(name=cfg.user_name, next=nxt), "farewell")
        else:
            ctx.say(ctx.voice.picker.pick(P.FAREWELL_PLAIN), "farewell")
        n = ctx.state.workout_count
        previous = self.history.high_scores.get(WORKOUT, 0)
        if n > previous:
            ctx.record("high_score", game=WORKOUT, score=n, previous=previous)
        yield SPEECH
        so_far = compute(self.records)["session"]
        ctx.record("session_end", duration_s=ctx.now - self.t0, exercises=so_far["total_exercises"],
                   breaks=so_far["breaks_taken"], workout_count=n, memory_best=ctx.state.memory_best,
                   breaks_offered=self.offers, next_session=cfg.next_session,
                   check_ins=self.check_ins, alerts=self.alerts)

    # ------------------------------------------------------------------ game selection
    def _next_segment(self, previous: str | None) -> Behaviour:
        cfg, ctx = self.config, self.ctx
        mode = cfg.game_selection
        if mode == "schedule" and self._plan_i < len(self.plan):
            seg, planned_end = self.plan[self._plan_i], self.t0 + self._plan_ends[self._plan_i]
            self._plan_i += 1
            # Aim at the planned end so delays do not pile up, within ±CATCH_UP of the duration.
            lo, hi = seg.seconds * (1 - CATCH_UP), seg.seconds * (1 + CATCH_UP)
            blo, bhi = self.config.imitation_segment_s if seg.game == IMITATION else self.config.segment_s
            seconds = min(max(planned_end - self.ctx.now, lo, blo), hi, bhi)
            return Segment(seg.game, seconds, seg.break_after), "schedule"
        if mode == "fixed_cycle":
            order = [g for g in FIXED_CYCLE_ORDER if g in cfg.games] or list(cfg.games)
            game = order[(order.index(previous) + 1) % len(order)] if previous in order else order[0]
            return self._timed(game, cfg.choice_segment_s), "cycle"
        if mode == "user_choice":
            if previous is not None:
                switch = yield from self._ask(P.CHOICE_ANOTHER, "choice_question")
                if switch is not Button.YES:
                    ctx.record("choice", game=previous, by="continue")
                    return self._timed(previous, cfg.choice_segment_s), "user"
            game = yield from self._choose()
            return self._timed(game, cfg.choice_segment_s), "user"
        return S.random_segment(cfg, self.rng, previous), "random"

    def _timed(self, game: str, span: tuple[float, float]) -> Segment:
        lo, hi = span
        if game == IMITATION:
            lo, hi = self.config.imitation_segment_s
        return Segment(game, self.rng.uniform(lo, hi))

    def _choose(self) -> Behaviour:
        """Study 2: call out each game; the user presses Yes on the one they want (§3.7)."""
        ctx, cfg = self.ctx, self.config
        ctx.say(ctx.voice.picker.pick(P.CHOICE_INSTRUCTION), "instruction")
        yield SPEECH
        for _ in range(2):
            for game in cfg.games:
                ctx.clear_buttons(Button.YES, Button.NO)
                ctx.voice.game = game
                ctx.say(f"{P.GAME_NAMES[game]}?", "choice_offer")
                ctx.voice.game = None
                yield SPEECH
                until = ctx.now + cfg.timing.choice_item_s
                while ctx.now < until:
                    if ctx.take(Button.YES):
                        ctx.record("choice", game=game, by="user")
                        return game
                    yield FRAME
        game = self.rng.choice(cfg.games)
        ctx.record("choice", game=game, by="random")
        return game

    def _ask(self, bank: tuple[str, ...], category: str) -> Behaviour:
        """A yes/no question; returns the button or None after the answer timeout."""
        ctx = self.ctx
        ctx.clear_buttons(Button.YES, Button.NO)
        ctx.say(ctx.voice.picker.pick(bank), category)
        yield SPEECH
        until = ctx.now + self.config.timing.answer_timeout_s
        while True:
            b = ctx.take(Button.YES, Button.NO)
            if b is not None or ctx.now >= until:
                return b
            yield FRAME

    # ------------------------------------------------------------------ games
    def _run_game(self, seg: Segment, chosen_by: str, carry_on: bool = False) -> Behaviour:
        ctx, cfg = self.ctx, self.config
        known = seg.game in ctx.state.played or (cfg.continuity and seg.game in self.history.games_played)
        intro = "none" if carry_on else "short" if known else "full"
        ctx.state.played.add(seg.game)
        ctx.voice.game = seg.game
        end_time = min(ctx.now + seg.seconds, self.t_end - cfg.timing.outro_reserve_s)
        game = GAME_CLASSES[seg.game](ctx, end_time)
        ctx.record("game_start", game=seg.game, planned_s=seg.seconds, chosen_by=chosen_by, intro=intro)
        self._game, self._game_break_s, started = game, 0.0, ctx.now
        self._game_proc = Proc(game.play(intro), ctx)
        self.phase = "game"
        while self._game_proc is not None:
            yield FRAME
        ctx.record("game_end", game=seg.game, active_s=ctx.now - started - self._game_break_s)
        ctx.voice.game = None
        self._game = None
        self.phase = "between"

    def _supervise_game(self) -> None:
        g, ctx, t = self._game, self.ctx, self.config.timing
        if self._game_proc is None or g is None:
            return
        if not self._markers and self._offer_timer_due() and ctx.now - g.started >= MIN_BEFORE_BREAK_S:
            g.end_time = min(g.end_time, ctx.now)
        limit = min(g.end_time + t.item_grace_s + g.extra_grace_s(), self.t_end - t.farewell_s)
        settled = not ctx.voice.busy() and ctx.now - ctx.last_correction_t >= CUT_AFTER_CORRECTION_S
        if ctx.now > limit and (settled or ctx.now >= self.t_end):
            g.interrupt()
            self._game_proc.close()
            self._game_proc = None
            ctx.say(ctx.voice.picker.pick(P.GAME_CUT), "instruction")

    # ------------------------------------------------------------------ breaks
    def _offer_timer_due(self) -> bool:
        return self.offers < self.config.timing.break_count and self.ctx.now - self._offer_ref >= self._offer_gap

    def _offer_due(self, seg: Segment) -> bool:
        t = self.config.timing
        if self.offers >= t.break_count:
            return False
        if self.t_end - t.outro_reserve_s - self.ctx.now < t.break_s + MIN_GAME_S:
            return False
        return seg.break_after if self._markers else self._offer_timer_due()

    def _break_offer(self) -> Behaviour:
        ctx = self.ctx
        answer = yield from self._ask(P.BREAK_OFFER, "break_offer")
        accepted = answer is Button.YES
        self.offers += 1
        self._offer_ref, self._offer_gap = ctx.now, self.rng.uniform(*self.config.timing.break_interval_s)
        ctx.record("break_offer", accepted=accepted, answered=answer is not None)
        if accepted:
            yield from self._take_break("offer")
        elif answer is None:  # no answer is not a "no": she may need the rest
            yield from self._take_break("unanswered")
        else:
            ctx.say(ctx.voice.picker.pick(P.BREAK_DECLINED), "break_end")
            yield SPEECH

    def _take_break(self, requested_by: str) -> Behaviour:
        """A 30-s break (offer accepted or unanswered), or — asked for with the break button or at
        a check-in, or the button pressed again during a break — a rest until she presses Yes."""
        ctx, t = self.ctx, self.config.timing
        before, self.phase = self.phase, "break"
        ctx.emit(RestArms())
        long = requested_by in ("button", "check_in")
        bank = {"offer": P.BREAK_START, "unanswered": P.BREAK_UNANSWERED}.get(requested_by, P.BREAK_BUTTON)
        ctx.say(ctx.voice.picker.pick(bank), "break_start", asks="yes" if bank is P.BREAK_BUTTON else "")
        yield SPEECH
        start = ctx.now
        ctx.clear_buttons(Button.YES)
        ctx.break_pressed = False
        while not long and ctx.now < start + t.break_s - 1e-6:
            if ctx.break_pressed:  # asked for more rest: until she is ready
                ctx.break_pressed, long = False, True
                ctx.say(ctx.voice.picker.pick(P.BREAK_BUTTON), "break_start", asks="yes")
                yield SPEECH
                ctx.clear_buttons(Button.YES)
                break
            yield Until(min(ctx.now + 0.5, start + t.break_s))
        if long:
            reminded = ctx.now
            while ctx.now < start + LONG_BREAK_MAX_S and ctx.now < self.t_end - t.outro_reserve_s:
                if ctx.take(Button.YES):
                    break
                if ctx.now - reminded >= BREAK_REMIND_S and not ctx.voice.busy():
                    reminded = ctx.now
                    ctx.say(ctx.voice.picker.pick(P.BREAK_WAITING), "break_start", asks="yes")
                yield FRAME
        ctx.record("break", requested_by=requested_by, duration_s=ctx.now - start)
        ctx.say(ctx.voice.picker.pick(P.BREAK_END), "break_end")
        yield SPEECH
        ctx.clear_buttons(Button.BREAK)
        ctx.break_pressed = False
        self.phase = before
        ctx.last_activity = max(ctx.last_activity, ctx.now)
        return ctx.now

    # ------------------------------------------------------------------ safety
    def _watch_safety(self) -> None:
        """Check in with a user who shows no movement and presses nothing while a response is expected."""
        ctx = self.ctx
        if (self.phase != "game" or self._game_proc is None or self._break_proc is not None
                or ctx.awaiting_since is None or ctx.voice.busy()):
            return
        still = ctx.now - max(ctx.last_activity, ctx.awaiting_since)
        if still >= CHECK_IN_AFTER_S and ctx.now < self.t_end - self.config.timing.outro_reserve_s:
            self._interrupt_game()
            self._break_proc = Proc(self._check_in(ctx.now - ctx.last_activity), ctx)

    def _check_in(self, still: float) -> Behaviour:
        ctx = self.ctx
        before, self.phase = self.phase, "check_in"
        game = self._resume_game.name if self._resume_game is not None else None
        ctx.emit(RestArms())
        self.check_ins += 1
        ctx.record("check_in", still_s=still, game=game)
        ctx.clear_buttons(Button.YES, Button.NO)
        ctx.break_pressed = False
        ctx.say(P.CHECK_IN, "check_in", asks="yes_or_break")
        yield SPEECH
        asked = ctx.now
        answer = None
        while ctx.now < asked + CHECK_IN_ANSWER_S:
            if ctx.break_pressed:
                answer = Button.BREAK
            else:
                answer = ctx.take(Button.YES, Button.NO)
            if answer is not None:
                break
            yield FRAME
        ctx.record("check_in_answer", answer=answer.value if answer is not None else "none",
                   after_s=ctx.now - asked)
        if answer is Button.YES:
            ctx.say(ctx.voice.picker.pick(P.CHECK_IN_OK), "check_in")
            yield SPEECH
        elif answer is Button.BREAK:
            self.phase = before
            yield from self._take_break("check_in")
        else:
            yield from self._alert("not_ok" if answer is Button.NO else "no_response",
                                   ctx.now - ctx.last_activity)
        self.phase = before
        ctx.last_activity = max(ctx.last_activity, ctx.now)
        return ctx.now

    def _alert(self, reason: str, still: float) -> Behaviour:
        """Pause the session and tell a caregiver; resume on movement or a press."""
        ctx = self.ctx
        self.phase = "alert"
        self.alerts += 1
        self._alert_open = True
        raised = ctx.now
        ctx.emit(Alert(reason, ctx.now, round(still, 2)))
        ctx.record("alert", reason=reason, still_s=still)
        ctx.say(ctx.voice.picker.pick(P.ALERT_PAUSE), "check_in", asks="yes")
        yield SPEECH
        ctx.clear_buttons(Button.YES, Button.NO)
        ctx.break_pressed = False
        reminded = ctx.now
        last_call = self.t_end - self.config.timing.outro_reserve_s
        while ctx.now < last_call:
            if ctx.last_activity > raised + 0.5 or ctx.take(Button.YES, Button.NO) or ctx.break_pressed:
                self._alert_open = False
                ctx.break_pressed = False
                ctx.say(ctx.voice.picker.pick(P.ALERT_RESUMED), "check_in")
                yield SPEECH
                break
            if ctx.now - reminded >= ALERT_REMIND_S and not ctx.voice.busy():
                reminded = ctx.now
                ctx.say(ctx.voice.picker.pick(P.ALERT_WAITING), "check_in", asks="yes")
            yield Until(ctx.now + 0.25)

    def _button_break(self) -> None:
        if (self.phase in ("break", "paused", "check_in", "alert", "farewell", "ended")
                or self._break_proc is not None):
            return
        self._interrupt_game()
        self._break_proc = Proc(self._take_break("button"), self.ctx)

    def _interrupt_game(self) -> None:
        """Stop the running game where it is; ``_after_button_break`` resumes it."""
        if self._game_proc is not None and self._game is not None:
            self._game.interrupt()
            self._game_proc.close()
            self._game_proc = None
            self._resume_game = self._game
        self._break_started = self.ctx.now

    def _after_button_break(self) -> None:
        g, self._resume_game = self._resume_game, None
        if g is None:
            return
        paused = self.ctx.now - self._break_started
        self._game_break_s += paused
        g.end_time = min(g.end_time + paused, self.t_end - self.config.timing.outro_reserve_s)
        if g.end_time - self.ctx.now >= MIN_RESUME_S:  # else the game is over: on to what comes next
            self._game_proc = Proc(g.play("resume"), self.ctx)

    def _presence(self) -> None:
        """A game pauses while the user cannot be seen (left the chair, or the camera failed) and
        resumes, with its time extended, once they are seen again — as after a button break."""
        ctx = self.ctx
        if ctx.obs.user_present or self.phase != "game":
            self._last_seen = ctx.now if ctx.obs.user_present else self._last_seen
            return
        last_call = self.t_end - self.config.timing.outro_reserve_s
        if ctx.now - self._last_seen >= PRESENCE_PAUSE_S and self._break_proc is None and ctx.now < last_call:
            self._interrupt_game()
            self._break_proc = Proc(self._wait_for_user(), self.ctx)
            return
        lo, gap = PRESENCE_PROMPT_S  # past the last call: no pause, only a request to sit in view
        if ctx.now - self._last_seen >= lo and ctx.now - self._last_presence_prompt >= gap and not ctx.voice.busy():
            self._last_presence_prompt = ctx.now
            ctx.say("I can't see you. Please sit in front of me.", "presence")

    def _wait_for_user(self) -> Behaviour:
        ctx = self.ctx
        before, self.phase = self.phase, "paused"
        ctx.emit(RestArms())
        start = ctx.now
        lo, gap = PRESENCE_PROMPT_S
        prompted = -math.inf
        last_call = self.t_end - self.config.timing.outro_reserve_s  # the session still ends on time
        while not ctx.obs.user_present and ctx.now < last_call:
            if ctx.now - prompted >= gap and not ctx.voice.busy():
                prompted = ctx.now
                ctx.say(ctx.voice.picker.pick(PRESENCE_WAIT), "presence")
            yield Until(ctx.now + 0.5)
        ctx.record("break", requested_by="presence", duration_s=ctx.now - start)
        if ctx.obs.user_present:
            ctx.say("There you are! Let's carry on.", "presence")
            yield SPEECH
        self.phase = before
        self._last_seen = ctx.now
        return ctx.now
