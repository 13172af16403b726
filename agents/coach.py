"""``coach``: the behaviour module on the bus (seed §4.4, §4.6; seed-coach §3, §5.4).

Binds the pure ``skills.coach.Session`` to keys. Listens: the user's arms
(``perception/arm_pose``), Wiimote buttons (``coach/button``), speech state (``speech/state``),
session requests (``coach/start_session``). Says: speech requests (``speech/say``), arm actions
(``coach/gesture``: demonstrate / rest; ``coach/mirror``: the Imitation stream; both for the
``action`` agent), faces
(``coach/expression``), progress (``coach/session``), safety alerts (``coach/alert``: an
unanswered "Are you all right?", for an operator or caregiver) and every record for the database
(``database/record``, session times from 0, plus a ``summary`` with the Table 6.3 measures).

A session starts when asked (``coach/start_session``: the user's device or ``hearth operator
start``); ``autostart`` (off by default, so a deployed robot never begins a 20-minute session
on its own) runs one at start-up, as ``hearth coach`` does. A request without a seed gets one
drawn at random, logged and stored with the session so it can be replayed.

At session start it asks the database for the user's history (continuity); with no database it
carries on with a first-session history. The session is stepped at least every 50 ms of clock
time, with the latest arm state, the buttons pressed since and the speech state.

The conversions between the coach's actions and their bus messages are in ``skills.coach.messages``.
"""
from __future__ import annotations

import asyncio
import hashlib
import math
import random
from datetime import datetime, timezone

import msgspec

from bus_schemas import coach as C
from bus_schemas import database as D
from bus_schemas import perception as PER
from bus_schemas import speech as SP
from bus_schemas.perception import ArmAngles
from agents.runtime.agent import Agent, on
from skills.coach import (Action, Alert, CoachConfig, Demonstrate, FaceExpression, History, MirrorUser,
                          Observation, Record, RestArms, Say, Session, SessionEnded)
from skills.coach.config import GAME_SELECTIONS
from skills.coach.messages import gesture_cmd, history_from_reply
from skills.coach.types import Button, CoachError

CONDITIONS = {"relational": True, "plain": False}


ARM_STATE_STALE_S = 1.0  # an arm state older than this is not a user the camera sees now


class CoachAgentConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    user: str = "friend"
    minutes: float = 20.0
    condition: str = "relational"  # relational | plain (Study 1)
    game_selection: str = "schedule"  # schedule | random | user_choice | fixed_cycle (Study 2)
    embodiment: str = "physical"  # physical | virtual (ch. 6), stored with the session
    seed: int | None = None  # None: drawn per session (stored, replayable)
    autostart: bool = False  # run one session at start-up; otherwise wait for coach/start_session
    history_timeout_s: float = 2.0
    next_session: str | None = None  # the next planned session, for the autostarted one's farewell

    def __post_init__(self) -> None:
        if self.condition not in CONDITIONS:
            raise ValueError(f"condition must be one of {sorted(CONDITIONS)}, got {self.condition!r}")
        if self.game_selection not in GAME_SELECTIONS:
            raise ValueError(f"game_selection must be one of {GAME_SELECTIONS}, got {self.game_selection!r}")
        if not 1.0 <= self.minutes <= 180.0:
            raise ValueError(f"minutes must be within 1..180, got {self.minutes}")


class CoachAgent(Agent):
    name = "coach"
    publishes = (SP.SAY, C.GESTURE, C.MIRROR, C.EXPRESSION, C.SESSION, C.ALERT, D.RECORD)
    Config = CoachAgentConfig

    def __init__(self, bus, clock=None, config: CoachAgentConfig | None = None):
        super().__init__(bus, clock, config)
        self._left: ArmAngles | None = None
        self._seen_at = -math.inf  # clock time of the last arm state
        self._right: ArmAngles | None = None
        self._buttons: list[Button] = []
        self._speaking = False
        self._finished_bus = 0  # highest finished utterance id on the bus (all senders)
        self._uid_base = 0  # bus id = base + session id, so sessions never reuse ids
        self._requests: asyncio.Queue[C.StartSessionCmd] = asyncio.Queue()
        self.session: Session | None = None
        self.session_key = ""
        self.summaries: list[dict] = []
        self.alerts: list[C.AlertEvent] = []
        self._autostarted = False

    # -- inputs --------------------------------------------------------------------------------
    @on(PER.ARM_POSE)
    async def on_arm_pose(self, msg: PER.UserArmState) -> None:
        left, right = (msg.left, msg.right) if msg.present else (None, None)
        if any(a is not None and not (math.isfinite(a.shoulder_deg) and math.isfinite(a.elbow_deg)) for a in (left, right)):
            raise ValueError(f"non-finite arm angles {left} {right}")  # a handler error; the session goes on
        self._left, self._right = left, right
        self._seen_at = self.clock.now()

    @on(C.BUTTON)
    async def on_button(self, msg: C.ButtonEvent) -> None:
        self._buttons.append(Button(msg.button))

    @on(SP.SPEECH_STATE)
    async def on_speech_state(self, msg: SP.SpeechState) -> None:
        self._speaking = msg.speaking
        if msg.finished_utterance is not None:
            self._finished_bus = max(self._finished_bus, msg.finished_utterance)

    @on(C.START_SESSION)
    async def on_start_session(self, msg: C.StartSessionCmd) -> None:
        self._requests.put_nowait(msg)

    # -- main ----------------------------------------------------------------------------------
    async def run(self) -> None:
        cfg: CoachAgentConfig = self.config
        if cfg.autostart and not self._autostarted:  # once, even if the runner restarts run()
            self._autostarted = True
            await self.run_session(C.StartSessionCmd(user=cfg.user, minutes=cfg.minutes,
                                                  relational=CONDITIONS[cfg.condition],
                                                  game_selection=cfg.game_selection, seed=cfg.seed,
                                                  next_session=cfg.next_session))
        while True:
            req = await self._requests.get()
            try:
                await self.run_session(req)
            except CoachError as exc:  # a bad request: say why, keep serving
                self.log.warning("coach.bad_start", user=req.user, reason=str(exc))

    async def run_session(self, req: C.StartSessionCmd) -> dict:
        t0 = self.clock.now()
        seed = req.seed if req.seed is not None else random.SystemRandom().randrange(2**31)
        # the agent instance's random epoch makes keys unique across runs (a virtual clock starts at 0 each time)
        key = hashlib.sha1(f"{req.user}|{seed}|{t0:.6f}|{self._uid_base}|{self._epoch}".encode()).hexdigest()[:16]
        history = await self._history(req.user, key)
        session = Session(CoachConfig(user_name=req.user, session_minutes=req.minutes, relational=req.relational,
                                      game_selection=req.game_selection, next_session=req.next_session),
                          history, rng=seed)
        self.session, self.session_key = session, key
        base = self._uid_base = max(self._uid_base, self._finished_bus)
        self._buttons.clear()
        self.publish(C.SESSION, C.SessionEvent(session=key, kind="started", user=req.user))
        self.log.info("coach.session_started", user=req.user, session=key, minutes=req.minutes, seed=seed)
        while not session.done:
            now = self.clock.now()
            finished = self._finished_bus - base if self._finished_bus > base else None
            fresh = now - self._seen_at <= ARM_STATE_STALE_S  # perception may have died
            left, right = (self._left, self._right) if fresh else (None, None)
            obs = Observation(left, right, tuple(self._buttons), self._speaking, finished)
            self._buttons.clear()
            for action in session.step(now, obs):
                self._execute(action, key, t0, base, req.user)
            if not session.done:
                await self.clock.sleep(max(0.0, session.next_wakeup(now) - self.clock.now()))
        self._uid_base = base + session.ctx.voice.speaker.last_said
        summary = dict(session.summary or {})
        self.summaries.append(summary)
        return summary

    async def _history(self, user: str, key: str) -> History:
        try:
            reply = await self.request(D.HISTORY, D.HistoryRequest(request_id=key, user=user, exclude_session=key),
                                       timeout=self.config.history_timeout_s)
        except (TimeoutError, RuntimeError, OSError) as exc:
            self.log.warning("coach.no_history", user=user, reason=str(exc))
            return History(user)
        if reply.error:  # the database could not read her history: say so in the log, carry on fresh
            self.log.warning("coach.history_unreadable", user=user, reason=reply.error)
        if not reply.known:
            return History(user)
        return history_from_reply(reply)

    def _execute(self, a: Action, key: str, t0: float, base: int, user: str) -> None:
        if isinstance(a, Say):
            self.publish(SP.SAY, SP.SayRequest(utterance_id=base + a.utterance_id, text=a.text,
                                               category=a.category, game=a.game, count=a.count, asks=a.asks))
        elif isinstance(a, MirrorUser):
            self.publish(C.MIRROR, gesture_cmd(a))
        elif isinstance(a, (Demonstrate, RestArms)):
            self.publish(C.GESTURE, gesture_cmd(a))
        elif isinstance(a, FaceExpression):
            self.publish(C.EXPRESSION, C.ExpressionCmd(expression=a.expression))
        elif isinstance(a, Record):
            data = dict(a.data)
            if a.kind == "session_start":
                data.update(condition="relational" if data.get("relational") else "plain",
                            embodiment=self.config.embodiment)
            self.publish(D.RECORD, D.RecordEvent(session=key, kind=a.kind, t_s=max(0.0, a.t - t0), data=data))
            if a.kind in ("game_start", "game_end", "break"):
                self.publish(C.SESSION, C.SessionEvent(session=key, kind=a.kind, user=user, t_s=a.t - t0,
                                                       game=data.get("game")))
        elif isinstance(a, Alert):
            alert = C.AlertEvent(user=user, session=key, reason=a.reason, t_s=max(0.0, a.t - t0),
                                 time=datetime.now(timezone.utc).isoformat(timespec="seconds"),
                                 still_s=a.still_s)
            self.alerts.append(alert)
            self.publish(C.ALERT, alert)
            self.log.warning("coach.alert", user=user, session=key, reason=a.reason, still_s=a.still_s)
        elif isinstance(a, SessionEnded):
            summary = dict(a.summary)
            self.publish(D.RECORD, D.RecordEvent(session=key, kind="summary", t_s=self.clock.now() - t0,
                                                 data=summary))
            self.publish(C.SESSION, C.SessionEvent(session=key, kind="ended", user=user,
                                                   t_s=self.clock.now() - t0, summary=summary))
            self.log.info("coach.session_ended", session=key,
                          exercises=summary.get("session", {}).get("total_exercises"))
