"""A readable transcript of a coaching session, from the bus (``hearth coach``, ``hearth demo``).

``SessionWatch(bus, clock, say)`` subscribes (before the agents start: the in-memory bus delivers
synchronously) to what the robot says as it starts saying it (``speech/audio``), what it shows
(``coach/gesture`` demonstrations, ``coach/mirror`` in Imitation), its faces (``coach/expression``),
the user's buttons, the exercise records (``database/record``) and the session events, and hands
one line per event to ``say``, stamped with the session clock (mm:ss from the session start). It also keeps what a run
summary needs: the session key, the greeting, the end event and whether the ``summary`` record
reached the database, everything said (``said``, for ``measures.speech_stats``: the repeat
fraction is also the transcript's last line), the safety check-ins and the alerts (``coach/alert``);
and for the physical body it checks every demonstration against the
Bandit's joints in ``world/state`` (reached within ``REACH_TOL_DEG`` before the next arm command).
"""
from __future__ import annotations

import asyncio
from collections.abc import Callable

from bus_schemas import coach as C
from bus_schemas import database as D
from bus_schemas import speech as SP
from bus_schemas import world as W
from bus_schemas.perception import ArmAngles
from agents.runtime.tasks import TaskSet

REACH_TOL_DEG = 3.0
_FACES = {"happy": "smiles, eyebrows up", "concerned": "looks concerned", "neutral": "relaxes its face"}


def _near(a: ArmAngles | None, b: ArmAngles | None) -> bool:
    return (a is not None and b is not None and abs(a.shoulder_deg - b.shoulder_deg) <= REACH_TOL_DEG
            and abs(a.elbow_deg - b.elbow_deg) <= REACH_TOL_DEG)


class SessionWatch:
    """See the module docstring; ``await watch.ended`` for the session's ``ended`` event."""

    def __init__(self, bus, clock, say: Callable[[str], None] = lambda s: None, *, watch_body: bool = True):
        self.bus, self.clock, self.say = bus, clock, say
        self.lines: list[str] = []
        self.session: str | None = None
        self.t0: float | None = None
        self.greeting: str | None = None
        self.ended: asyncio.Future = asyncio.get_running_loop().create_future()
        self.summary_stored: asyncio.Future = asyncio.get_running_loop().create_future()
        self.records_refused: list[str] = []
        self.said: list[str] = []
        self.check_ins: list[float] = []  # session times of "Are you all right?" check-ins
        self.alerts: list[C.AlertEvent] = []
        self.demonstrations = 0
        self.reached = 0
        self._pending: C.GestureCmd | None = None
        self.user = "user"
        self._mirroring = False
        handlers = {SP.AUDIO: self._audio, C.GESTURE: self._gesture, C.MIRROR: self._mirror,
                    C.EXPRESSION: self._expression, C.ALERT: self._alert,
                    C.BUTTON: self._button, C.SESSION: self._session, D.RECORD: self._record,
                    D.RECORD_RESULT: self._record_result}
        if watch_body:
            handlers[W.WORLD_STATE] = self._world
        self._subs = [(bus.subscribe(topic), fn) for topic, fn in handlers.items()]
        self._tasks = TaskSet()
        for sub, fn in self._subs:
            self._tasks.start(self._pump(sub, fn))

    async def close(self) -> None:
        await self._tasks.close()
        for sub, _ in self._subs:
            sub.close()

    async def _pump(self, sub, fn) -> None:
        async for sample in sub:
            if sample.msg is not None:
                fn(sample.msg)

    # -- lines ---------------------------------------------------------------------------------
    def _line(self, text: str) -> None:
        t = self.clock.now() - (self.t0 if self.t0 is not None else 0.0)
        line = f"{int(t // 60):02d}:{t % 60:04.1f}  {text}"
        self.lines.append(line)
        self.say(line)

    def _audio(self, m: SP.AudioEvent) -> None:
        if self.greeting is None:  # the first thing the robot says: the greeting
            self.greeting = m.text
        self.said.append(m.text)
        self._line(f"robot says: {m.text}")

    def _alert(self, m: C.AlertEvent) -> None:
        if m.session != self.session:
            return
        self.alerts.append(m)
        self._line(f"ALERT for {m.user}: {m.reason} ({m.still_s:.0f} s without movement or a press), "
                   f"sent to the caregiver at {m.time}")

    def _gesture(self, m: C.GestureCmd) -> None:
        self._pending = m if m.kind == "demonstrate" else None
        if m.kind == "demonstrate":
            self.demonstrations += 1
            where = f" #{m.position}" if m.position else ""
            self._line(f"robot shows{where}: {m.gesture} ({m.game})")

    def _mirror(self, m: C.GestureCmd) -> None:
        self._pending = None
        if not self._mirroring:
            self._mirroring = True
            self._line(f"robot mirrors {self.user}'s arms")

    def _expression(self, m: C.ExpressionCmd) -> None:
        if m.expression != "neutral":
            self._line(f"robot {_FACES.get(m.expression, m.expression)}")

    def _button(self, m: C.ButtonEvent) -> None:
        self._line(f"{m.user} presses {m.button.upper()}")

    def _session(self, m: C.SessionEvent) -> None:
        if m.kind == "started" and self.session is None:
            self.session, self.t0, self.user = m.session, self.clock.now(), m.user
            self._line(f"session {m.session} for {m.user} starts")
        elif m.session != self.session:
            return
        elif m.kind == "game_start":
            self._mirroring = False
            self._line(f"--- {m.game} ---")
        elif m.kind == "break":
            self._line("break over")
        elif m.kind == "ended":
            from skills.coach.measures import speech_stats

            self._line(f"session ends after {m.t_s / 60:.1f} min")
            st = speech_stats(self.said)
            self._line(f"speech: {st['utterances']} utterances, {st['exact_repeats']} exact repeats "
                       f"(exact_repeat_fraction {st['exact_repeat_fraction']:.3f}; counts and \"Gesture N.\" not counted)")
            if not self.ended.done():
                self.ended.set_result(m)

    def _record(self, m: D.RecordEvent) -> None:
        if m.session != self.session:
            return
        d = m.data
        if m.kind == "exercise" and d.get("outcome") == "success":
            self._line(f"  {self.user} did {d.get('gesture')} in {d.get('completion_s', 0.0):.1f} s")
        elif m.kind == "exercise" and d.get("outcome") == "fail":
            self._line(f"  {self.user} did not manage {d.get('gesture')}")
        elif m.kind == "memory_attempt":
            self._line(f"  memory gesture {d.get('position')}: {'right' if d.get('correct') else 'wrong'}")
        elif m.kind == "high_score":
            self._line(f"  new high score in {d.get('game')}: {d.get('score')}")
        elif m.kind == "check_in":
            self.check_ins.append(m.t_s)
            self._line(f"  check-in: {self.user} showed no movement and pressed nothing for {d.get('still_s', 0):.0f} s")
        elif m.kind == "check_in_answer":
            self._line(f"  check-in answer: {d.get('answer')}")

    def _record_result(self, m: D.RecordResult) -> None:
        if m.session != self.session:
            return
        if not m.stored:
            self.records_refused.append(f"{m.kind}: {m.reason}")
        if m.kind == "summary" and not self.summary_stored.done():
            self.summary_stored.set_result(m.stored)

    def _world(self, m: W.WorldState) -> None:
        p = self._pending
        if p is not None and _near(m.robot.left_arm, p.robot_left) and _near(m.robot.right_arm, p.robot_right):
            self.reached += 1
            self._pending = None
