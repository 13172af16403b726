"""Following one turn of the home dialogue by its id (DESIGN.md "Key space": an utterance's sender mints
a turn id that every message of that turn carries).

A sender mints the id (``mint_turn_id``), opens ``follow_turn`` — which subscribes to the turn's topics
before anything is said, so no message is missed — publishes the utterance with that id, and iterates:
it gets the turn's messages, and only this turn's, as they arrive (interpretation, spoken replies,
plans, task statuses), and the iteration ends with the turn's ``TurnStatus`` once every spoken report
it counts has been heard, or when a timeout passes. The ``Turn`` collects what came. Two senders saying
the same words at the same time each see their own turn only.
"""
from __future__ import annotations

import asyncio
import contextlib
import uuid
from collections.abc import AsyncIterator, Callable
from dataclasses import dataclass, field

from bus_schemas import dialogue as D
from bus_schemas import planning as P
from agents.runtime.bus import Bus
from agents.runtime.inbox import Inbox

TURN_TOPICS = (D.INTERPRETATION, D.REPLY, P.TASK_STATUS, D.TURN_STATUS)
TurnMessage = D.Interpretation | D.SpokenReply | P.TaskPlan | P.TaskStatus | D.TurnStatus


def mint_turn_id(sender: str) -> str:
    """A turn id unique across senders, processes and restarts: the sender's name and 48 random bits."""
    return f"{sender}-{uuid.uuid4().hex[:12]}"


@dataclass
class Turn:
    """What one turn produced so far, in arrival order."""

    turn_id: str
    interpretation: D.Interpretation | None = None
    replies: list[D.SpokenReply] = field(default_factory=list)  # the answer (reply or question), then reports
    plans: list[P.TaskPlan] = field(default_factory=list)
    tasks: dict[int, P.TaskStatus] = field(default_factory=dict)  # each instruction's final status
    status: D.TurnStatus | None = None  # how the turn ended (the dialogue's account)

    def add(self, msg) -> bool:
        """Keep ``msg`` if it belongs to this turn; False for anything else."""
        if getattr(msg, "turn_id", None) != self.turn_id:
            return False
        match msg:
            case D.Interpretation() if self.interpretation is None:
                self.interpretation = msg
            case D.SpokenReply():
                self.replies.append(msg)
            case P.TaskPlan():
                self.plans.append(msg)
            case P.TaskStatus(final=True):
                self.tasks[msg.index] = msg
            case D.TurnStatus() if self.status is None:
                self.status = msg
            case D.Interpretation() | D.TurnStatus() | P.TaskStatus():
                pass
            case _:
                return False
        return True

    @property
    def reports(self) -> list[D.SpokenReply]:
        return [r for r in self.replies if r.kind == "report"]

    @property
    def answered(self) -> bool:
        """The interpretation came, and its spoken answer too when it has one."""
        i = self.interpretation
        return i is not None and (not i.reply or any(r.kind != "report" for r in self.replies))

    @property
    def ended(self) -> bool:
        """The turn status came, and the answer and every report it counts were heard (over Zenoh
        messages on different keys may arrive in any order)."""
        return self.status is not None and self.answered and len(self.reports) >= self.status.reports

    @property
    def runnable(self) -> tuple[D.Instruction, ...]:
        """The instructions the turn asked to be carried out (none while a question is open)."""
        i = self.interpretation
        return () if i is None or i.clarification is not None else D.runnable(i.instructions)


class TurnFollower:
    """The turn topics of one bus, subscribed; ``follow(turn)`` yields that turn's messages."""

    def __init__(self, inbox: Inbox):
        self._inbox = inbox

    async def follow(self, turn: Turn, *, answer_timeout_s: float,
                     follow_s: float | Callable[[Turn], float] = 0.0) -> AsyncIterator[TurnMessage]:
        """Yield ``turn``'s messages (recording them on it) until the turn has ended, or — with
        ``follow_s`` 0 — until it is answered; ``answer_timeout_s`` bounds the wait for the answer and
        ``follow_s`` (seconds, or a function of the answered turn) the wait after it. Messages of other
        turns are dropped."""
        loop = asyncio.get_running_loop()
        deadline = loop.time() + answer_timeout_s
        following = False
        while not turn.ended:
            sample = await self._inbox.get(deadline)
            if sample is None:
                return
            if not turn.add(sample.msg):
                continue
            yield sample.msg
            if not following and turn.answered:
                wait_s = follow_s(turn) if callable(follow_s) else follow_s
                if wait_s <= 0:
                    return
                following, deadline = True, loop.time() + wait_s


@contextlib.asynccontextmanager
async def turn_topics(bus: Bus, *, plans: bool = False) -> AsyncIterator[TurnFollower]:
    """Subscribe to the turn topics (and the plans, which are large, when asked) for as long as the
    block runs; one follower serves any number of turns one after another."""
    async with Inbox(bus, TURN_TOPICS + ((P.PLAN,) if plans else ())) as inbox:
        yield TurnFollower(inbox)


async def follow_turn(bus: Bus, utterance: D.UtteranceEvent, *, answer_timeout_s: float,
                      follow_s: float | Callable[[Turn], float] = 0.0, plans: bool = False,
                      on_message: Callable[[TurnMessage], None] | None = None) -> Turn:
    """Say ``utterance`` (it must carry a minted ``turn_id``) and follow its turn (see
    ``TurnFollower.follow``); returns what the turn produced, ``Turn.ended`` False when a timeout
    cut it short. ``on_message`` sees each of the turn's messages as it arrives."""
    if not utterance.turn_id:
        raise ValueError("the utterance needs a turn id (mint_turn_id) to be followed")
    turn = Turn(utterance.turn_id)
    async with turn_topics(bus, plans=plans) as turns:
        bus.publish(D.UTTERANCE, utterance)
        async for msg in turns.follow(turn, answer_timeout_s=answer_timeout_s, follow_s=follow_s):
            if on_message is not None:
                on_message(msg)
    return turn
