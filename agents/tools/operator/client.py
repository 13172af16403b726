"""The operator's actions on a running system, as plain async functions over any ``Bus``.

Each one waits only as long as its ``timeout`` and raises ``NoAnswer`` (a one-line reason for
people) when no agent of the system is there to hear or answer, so the command line can fail
cleanly. Everything the operator sends is stamped ``source="operator"``; the stamp time stays 0
because the operator does not share the system's clock.
"""
from __future__ import annotations

import asyncio
import dataclasses
import itertools
import random
import uuid
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import get_args

import structlog

from bus_schemas import coach as C
from bus_schemas import database as DB
from bus_schemas import dialogue as D
from bus_schemas import planning as P
from bus_schemas import speech as S
from bus_schemas._base import Header, Service, Topic
from bus_schemas.keys import REGISTRY, SERVICES
from agents.runtime.bus import Bus, Sample
from bus_schemas.system import AGENT_STATUS, AgentStatus

log = structlog.get_logger("hearth.operator")

OPERATOR = "operator"
BUTTONS: tuple[str, ...] = get_args(C.Button)
REPORT_GRACE_S = 1.0  # s: after a turn's last task ends, how long to wait for the robot's spoken report
REACTION_QUIET_S = 0.3  # s: a reaction burst (speech, event, record) ends after this long without more
SETTLE_S = 0.3  # s: liveliness tokens from several processes arrive in bursts; quiet this long = all seen
STATUS_WAIT_S = 2.5  # s: agents report system/status about once a second
_seq = itertools.count(1)


class OperatorError(Exception):
    """A command that cannot be done; the message is one line for people."""


class NoAnswer(OperatorError):
    """Nobody on the bus heard or answered within the timeout."""


# A sender instance's identity beside its name, where the header has one (a restarted sender, or a
# second operator, starts a new sequence rather than repeating the first one's numbers).
_EPOCH = {"epoch": random.SystemRandom().getrandbits(31)} if "epoch" in Header.__struct_fields__ else {}


def operator_header() -> Header:
    return Header(stamp=0.0, source=OPERATOR, seq=next(_seq), **_EPOCH)


def _check_user(user: str) -> str:
    user = user.strip()
    if not user:
        raise OperatorError("a user name is needed (--user NAME)")
    return user


class Inbox:
    """Several subscriptions merged into one queue in arrival order (``async with``)."""

    def __init__(self, bus: Bus, exprs: Sequence[Topic | str]):
        self.bus, self.exprs = bus, tuple(exprs)
        self._queue: asyncio.Queue[Sample] = asyncio.Queue()
        self._subs: list = []
        self._tasks: list[asyncio.Task] = []

    async def _pump(self, sub) -> None:
        while True:  # one bad delivery must not end the stream (the bus drops undecodable ones itself)
            try:
                sample = await sub.receive()
            except StopAsyncIteration:
                return
            except Exception:
                log.exception("operator.receive_failed", expr=sub.expr)
                continue
            self._queue.put_nowait(sample)

    async def __aenter__(self) -> Inbox:
        for expr in self.exprs:
            sub = self.bus.subscribe(expr, maxsize=0)
            self._subs.append(sub)
            self._tasks.append(asyncio.ensure_future(self._pump(sub)))
        await asyncio.sleep(0)  # park every pump on its subscription, so they wake in arrival order
        return self

    async def get(self, deadline: float) -> Sample | None:
        """The next sample, or None once the loop time passes ``deadline``."""
        remaining = deadline - asyncio.get_running_loop().time()
        if remaining <= 0:
            return None
        if not self._queue.empty():
            return self._queue.get_nowait()
        if deadline == float("inf"):
            return await self._queue.get()
        try:
            return await asyncio.wait_for(self._queue.get(), remaining)
        except TimeoutError:
            return None

    def statistics(self) -> list[dict]:
        return [s.statistics() for s in self._subs]

    async def __aexit__(self, *exc) -> None:
        for sub in self._subs:
            sub.close()
        for t in self._tasks:
            t.cancel()
        await asyncio.gather(*self._tasks, return_exceptions=True)


def _now() -> float:
    return asyncio.get_running_loop().time()


async def _wait_heard(bus: Bus, topic: Topic, who: str, timeout: float) -> None:
    if not await bus.wait_for_matching(topic, timeout=timeout):
        raise NoAnswer(f"no {who} is listening on {bus.key(topic)} (waited {timeout:g} s); "
                       f"is the system running in home {bus.home!r} and reachable?")


# -- say -------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SayOutcome:
    """What the robot made of one utterance, and (when followed) how its tasks ended."""

    utterance: str
    interpretation: D.Interpretation
    replies: tuple[D.SpokenReply, ...] = ()  # the answer (reply or question), then reports
    tasks: tuple[P.TaskStatus, ...] = ()  # final status of each instruction, when followed
    complete: bool = True  # False when following stopped before the turn ended
    turn: D.TurnStatus | None = None  # how the turn ended (the dialogue's account), when followed


async def say(bus: Bus, text: str, *, timeout: float = 5.0, follow_s: float = 0.0,
              speaker: str = "user") -> SayOutcome:
    """Send ``text`` as the user's words and return the robot's interpretation and reply.

    With ``follow_s > 0`` also wait (up to that long) for the turn to end — every instruction's
    final status, or the dialogue's turn status, which also comes when the planner died and no
    task report will — and for the robot's spoken report ("Done.", or why it failed).
    """
    text = " ".join(text.split())
    if not text:
        raise OperatorError("nothing to say: the utterance is empty")
    exprs = [D.INTERPRETATION, D.REPLY] + ([P.TASK_STATUS, D.TURN_STATUS] if follow_s > 0 else [])
    async with Inbox(bus, exprs) as inbox:
        await _wait_heard(bus, D.UTTERANCE, "dialogue agent", timeout)
        bus.publish(D.UTTERANCE, D.UtteranceEvent(header=operator_header(), text=text, speaker=speaker))
        deadline = _now() + timeout
        interp: D.Interpretation | None = None
        replies: list[D.SpokenReply] = []
        statuses: list[P.TaskStatus] = []
        turns: list[D.TurnStatus] = []
        answered = False
        reports_before_end: int | None = None  # the turn's spoken reports when its last task ended
        while True:
            sample = await inbox.get(deadline)
            if sample is None:
                break
            msg = sample.msg
            if isinstance(msg, D.Interpretation) and interp is None and msg.utterance == text:
                interp = msg
            elif isinstance(msg, D.SpokenReply):
                replies.append(msg)
            elif isinstance(msg, P.TaskStatus) and msg.final:
                statuses.append(msg)
            elif isinstance(msg, D.TurnStatus):
                turns.append(msg)
            if interp is None:
                continue
            mine = [r for r in replies if r.turn == interp.turn]
            if not answered and (not interp.reply or any(r.kind != "report" for r in mine)):
                answered = True
                if follow_s <= 0 or not D.runnable(interp.instructions) or interp.clarification is not None:
                    break
                deadline = _now() + follow_s
            reports = sum(1 for r in mine if r.kind == "report")
            if reports_before_end is None:
                ended = any(t.turn == interp.turn for t in turns) or len(
                    {s.index for s in statuses if s.turn == interp.turn}) >= len(D.runnable(interp.instructions))
                if answered and ended:
                    reports_before_end = reports
                    deadline = min(deadline, _now() + REPORT_GRACE_S)
            elif reports > reports_before_end:
                break  # the robot's report on the ended turn ("Done.", or why the last task failed)
    if interp is None:
        raise NoAnswer(f"the dialogue agent heard {text!r} but did not answer within {timeout:g} s")
    turn = interp.turn
    mine = tuple(r for r in replies if r.turn == turn)
    tasks = tuple(sorted((s for s in statuses if s.turn == turn), key=lambda s: s.index))
    ended = next((t for t in turns if t.turn == turn), None)
    complete = follow_s <= 0 or interp.clarification is not None or ended is not None or len(
        {s.index for s in tasks}) >= len(D.runnable(interp.instructions))
    return SayOutcome(text, interp, mine, tasks, complete, ended)


# -- press -----------------------------------------------------------------------------------------
REACTION_KEYS: tuple[str, ...] = ("coach/**", S.SAY.key, DB.RECORD.key)


@dataclass(frozen=True)
class PressOutcome:
    button: str
    reactions: tuple[Sample, ...] = field(default_factory=tuple)  # what the coach said or did next


async def press(bus: Bus, button: str, *, timeout: float = 5.0, wait_s: float = 3.0,
                user: str = "user") -> PressOutcome:
    """Press a Wiimote button of the coach and collect its next outputs within ``wait_s``.

    The reactions are the coach's next speech requests, coach events and records after the
    press (not button events). In the middle of a game they may be what the coach was about
    to say anyway: the bus has no "in reply to" for a button.
    """
    if button not in BUTTONS:
        raise OperatorError(f"unknown button {button!r}; the Wiimote has {', '.join(BUTTONS)}")
    await _wait_heard(bus, C.BUTTON, "coach", timeout)  # before subscribing coach/**, which matches it too
    async with Inbox(bus, REACTION_KEYS) as inbox:
        bus.publish(C.BUTTON, C.ButtonEvent(header=operator_header(), button=button, user=user))
        start = _now()
        deadline = start + wait_s
        reactions: list[Sample] = []
        while (sample := await inbox.get(deadline)) is not None:
            msg = sample.msg
            if isinstance(msg, C.ButtonEvent) or getattr(getattr(msg, "header", None), "source", "") == OPERATOR:
                continue
            reactions.append(sample)
            deadline = min(_now() + REACTION_QUIET_S, start + wait_s + REACTION_QUIET_S)
    return PressOutcome(button, tuple(reactions))


# -- start a coach session ------------------------------------------------------------------------
async def start_session(bus: Bus, user: str, *, minutes: float = 20.0, relational: bool = True,
                        game_selection: str = "schedule", seed: int | None = None,
                        timeout: float = 5.0) -> C.SessionEvent:
    """Ask the coach to run an exercise session for ``user`` now; returns its "started" event.

    The coach ignores the request while a session runs: then nothing starts and ``NoAnswer`` says so.
    """
    from skills.coach.config import GAME_SELECTIONS

    user = _check_user(user)
    if not 1.0 <= minutes <= 180.0:
        raise OperatorError(f"--minutes must be within 1..180, got {minutes:g}")
    if game_selection not in GAME_SELECTIONS:
        raise OperatorError(f"game selection must be one of {', '.join(GAME_SELECTIONS)}, got {game_selection!r}")
    async with Inbox(bus, [C.SESSION]) as inbox:
        await _wait_heard(bus, C.START_SESSION, "coach", timeout)
        bus.publish(C.START_SESSION, C.StartSessionCmd(header=operator_header(), user=user, minutes=minutes,
                                                       relational=relational, game_selection=game_selection,
                                                       seed=seed))
        deadline = _now() + timeout
        while (sample := await inbox.get(deadline)) is not None:
            ev = sample.msg
            if ev.kind == "started" and ev.user == user:
                return ev
    raise NoAnswer(f"the coach heard the request but started no session for {user!r} within {timeout:g} s "
                   f"(it ignores requests while a session is running)")


# -- agents ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class AgentInfo:
    """A live agent and the keys it declares (from its class when this build has it)."""

    name: str
    publishes: tuple[str, ...] = ()
    listens: tuple[str, ...] = ()
    serves: tuple[str, ...] = ()
    known: bool = True  # False: not in this build; the keys are those whose owner segment is the name
    status: AgentStatus | None = None  # its latest system/status report, None if none arrived in time


def _key_text(x) -> str:
    return x.key if isinstance(x, (Topic, Service)) else str(x)


def describe_agent(name: str) -> AgentInfo:
    """The keys an agent publishes, listens to and serves, from the registry of this build."""
    from agents.systems.registry import UnknownAgent, agent_class

    try:
        cls = agent_class(name)
    except (UnknownAgent, ImportError, SyntaxError):  # not in this build, or it cannot be imported here
        owned = tuple(sorted(k for k, t in REGISTRY.items() if t.agent == name))
        served = tuple(sorted(k for k, s in SERVICES.items() if s.agent == name))
        return AgentInfo(name, publishes=owned, serves=served, known=False)
    pubs = ("*",) if not isinstance(cls.publishes, tuple) or cls.publishes == ("*",) else tuple(
        _key_text(t) for t in cls.publishes)
    listens = tuple(dict.fromkeys(_key_text(h[1]) for h in cls.handlers()))
    serves = tuple(_key_text(s) for _, s in cls.services())
    return AgentInfo(name, pubs, listens, serves, True)


async def live_agents(bus: Bus, *, timeout: float = 5.0, settle_s: float = SETTLE_S) -> list[AgentInfo]:
    """Agents whose liveliness tokens are up, with their keys; ``NoAnswer`` when none is.

    Tokens of agents in other processes reach a new session shortly after it connects, so this
    listens until no token has appeared for ``settle_s`` (or ``timeout`` passes with none).
    """
    watch = bus.watch_liveliness("*", history=True)
    reports = bus.subscribe(AGENT_STATUS, maxsize=256)
    alive: set[str] = set(await bus.alive_agents(timeout=min(timeout, 1.0)))
    try:
        start = _now()
        deadline = start + (settle_s if alive else timeout)
        while True:
            remaining = deadline - _now()
            if remaining <= 0:
                break
            try:
                ev = await asyncio.wait_for(watch.receive(), remaining)
            except (TimeoutError, StopAsyncIteration):
                break
            (alive.add if ev.alive else alive.discard)(ev.agent)
            deadline = min(_now() + settle_s, start + timeout + settle_s) if alive else start + timeout
        if alive:
            statuses = await _statuses(reports, alive, min(timeout, STATUS_WAIT_S))
    finally:
        watch.close()
        reports.close()
    if not alive:
        raise NoAnswer(f"no agent is alive in home {bus.home!r} (no token on {bus.key('alive/*')} "
                       f"within {timeout:g} s); is the system running and reachable?")
    return [dataclasses.replace(describe_agent(name), status=statuses.get(name)) for name in sorted(alive)]


async def _statuses(reports, agents: set[str], wait_s: float) -> dict[str, AgentStatus]:
    """The latest ``system/status`` of each agent, waiting up to ``wait_s`` for the missing ones
    (agents report about once a second; one hosted in-process by a test may never report)."""
    got: dict[str, AgentStatus] = {}
    deadline = _now() + wait_s
    while not agents <= set(got):
        while (sample := reports.receive_nowait()) is not None:
            got[sample.msg.agent] = sample.msg
        remaining = deadline - _now()
        if agents <= set(got) or remaining <= 0:
            break
        try:
            sample = await asyncio.wait_for(reports.receive(), remaining)
        except (TimeoutError, StopAsyncIteration):
            break
        got[sample.msg.agent] = sample.msg
    return got


# -- database --------------------------------------------------------------------------------------
async def _ask(bus: Bus, service: Service, request, timeout: float):
    try:
        return await bus.request(service, request, timeout=timeout)
    except TimeoutError:
        raise NoAnswer(f"no database agent answered on {bus.key(service)} within {timeout:g} s; "
                       f"is it running in home {bus.home!r}?") from None
    except RuntimeError as exc:
        raise OperatorError(f"the database agent failed: {exc}") from None


async def history(bus: Bus, user: str, *, timeout: float = 5.0) -> DB.HistoryResult:
    """The continuity facts the coach would get for ``user`` (the database agent's HISTORY query)."""
    req = DB.HistoryRequest(header=operator_header(), request_id=uuid.uuid4().hex, user=_check_user(user))
    reply = await _ask(bus, DB.HISTORY, req, timeout)
    if reply.error:
        raise OperatorError(f"the database refused the query: {reply.error}")
    return reply


async def progress(bus: Bus, user: str, *, timeout: float = 5.0) -> DB.ProgressResult:
    """Every recorded session of ``user`` with its measures (the database agent's PROGRESS query)."""
    req = DB.ProgressRequest(header=operator_header(), request_id=uuid.uuid4().hex, user=_check_user(user))
    reply = await _ask(bus, DB.PROGRESS, req, timeout)
    if not reply.known:
        return reply  # an unknown user comes back with an error text too; the caller says so
    if reply.error:
        raise OperatorError(f"the database refused the query: {reply.error}")
    return reply
