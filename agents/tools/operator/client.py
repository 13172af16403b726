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
import weakref
from dataclasses import dataclass, field
from typing import get_args

import structlog

from bus_schemas import coach as C
from bus_schemas import database as DB
from bus_schemas import dialogue as D
from bus_schemas import grounding as G
from bus_schemas import planning as P
from bus_schemas import speech as S
from bus_schemas._base import Header, Service, Topic
from bus_schemas.keys import REGISTRY, SERVICES
from agents.runtime.bus import Bus, Sample
from agents.runtime.inbox import Inbox
from agents.runtime.turns import follow_turn, mint_turn_id
from bus_schemas.system import AGENT_STATUS, AgentStatus

log = structlog.get_logger("hearth.operator")

OPERATOR = "operator"
BUTTONS: tuple[str, ...] = get_args(C.Button)
REACTION_QUIET_S = 0.3  # s: a reaction burst (speech, event, record) ends after this long without more
SETTLE_S = 0.3  # s: liveliness tokens from several processes arrive in bursts; quiet this long = all seen
STATUS_WAIT_S = 2.5  # s: agents report system/status about once a second


class OperatorError(Exception):
    """A command that cannot be done; the message is one line for people."""


class NoAnswer(OperatorError):
    """Nobody on the bus heard or answered within the timeout."""


def operator_header(bus: Bus) -> Header:
    """The header of what this operator connection sends. Each connection is its own sender instance
    (a random epoch, its own sequence): two operators, even in one process, never look like one stream
    whose messages arrived out of order (which the agents' replay guard would drop)."""
    sender = _SENDERS.get(bus)
    if sender is None:
        sender = _SENDERS[bus] = (random.SystemRandom().getrandbits(31), itertools.count(1))
    epoch, seq = sender
    return Header(stamp=0.0, source=OPERATOR, seq=next(seq), epoch=epoch)


_SENDERS: weakref.WeakKeyDictionary[Bus, tuple[int, itertools.count]] = weakref.WeakKeyDictionary()


def _check_user(user: str) -> str:
    user = user.strip()
    if not user:
        raise OperatorError("a user name is needed (--user NAME)")
    return user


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
    turn_id: str = ""  # the id this operator minted for the turn


async def say(bus: Bus, text: str, *, timeout: float = 5.0, follow_s: float = 0.0,
              speaker: str = "user") -> SayOutcome:
    """Send ``text`` as the user's words and return the robot's interpretation and reply.

    With ``follow_s > 0`` also wait (up to that long) for the turn to end — the dialogue's turn
    status, which comes also when the planner died and no task report will, and the spoken reports
    it counts ("Done.", or why a task failed). Only this utterance's turn is followed: another
    operator saying the same words at the same time gets its own turn.
    """
    text = " ".join(text.split())
    if not text:
        raise OperatorError("nothing to say: the utterance is empty")
    await _wait_heard(bus, D.UTTERANCE, "dialogue agent", timeout)
    event = D.UtteranceEvent(header=operator_header(bus), text=text, speaker=speaker, turn_id=mint_turn_id(OPERATOR))
    turn = await follow_turn(bus, event, answer_timeout_s=timeout, follow_s=follow_s)
    if turn.interpretation is None:
        raise NoAnswer(f"the dialogue agent heard {text!r} but did not answer within {timeout:g} s")
    complete = follow_s <= 0 or turn.ended
    return SayOutcome(text, turn.interpretation, tuple(turn.replies), tuple(sorted(turn.tasks.values(),
                      key=lambda s: s.index)), complete, turn.status, turn.turn_id)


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
        bus.publish(C.BUTTON, C.ButtonEvent(header=operator_header(bus), button=button, user=user))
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
        bus.publish(C.START_SESSION, C.StartSessionCmd(header=operator_header(bus), user=user, minutes=minutes,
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


# -- grounding -------------------------------------------------------------------------------------
async def ground(bus: Bus, text: str, *, timeout: float = 5.0) -> G.GroundReply:
    """The grounding agent's candidates for a noun phrase (``grounding/ground``)."""
    if not text.strip():
        raise OperatorError("say which noun phrase to ground, e.g. \"the cup by the sink\"")
    req = G.GroundRequest(header=operator_header(bus), request_id=uuid.uuid4().hex, text=text.strip())
    try:
        return await bus.request(G.GROUND, req, timeout=timeout)
    except TimeoutError:
        raise NoAnswer(f"no grounding agent answered on {bus.key(G.GROUND)} within {timeout:g} s; "
                       f"is it running in home {bus.home!r}?") from None
    except RuntimeError as exc:
        raise OperatorError(f"the grounding agent failed: {exc}") from None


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
    req = DB.HistoryRequest(header=operator_header(bus), request_id=uuid.uuid4().hex, user=_check_user(user))
    reply = await _ask(bus, DB.HISTORY, req, timeout)
    if reply.error:
        raise OperatorError(f"the database refused the query: {reply.error}")
    return reply


async def progress(bus: Bus, user: str, *, timeout: float = 5.0) -> DB.ProgressResult:
    """Every recorded session of ``user`` with its measures (the database agent's PROGRESS query)."""
    req = DB.ProgressRequest(header=operator_header(bus), request_id=uuid.uuid4().hex, user=_check_user(user))
    reply = await _ask(bus, DB.PROGRESS, req, timeout)
    if not reply.known:
        return reply  # an unknown user comes back with an error text too; the caller says so
    if reply.error:
        raise OperatorError(f"the database refused the query: {reply.error}")
    return reply
