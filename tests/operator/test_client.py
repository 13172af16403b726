"""The operator's actions on the in-memory bus, against small stand-in agents and the real database agent."""
from __future__ import annotations

import asyncio
import contextlib

import pytest

from bus_schemas import coach as C
from bus_schemas import database as DB
from bus_schemas import dialogue as D
from bus_schemas import planning as P
from bus_schemas import speech as S
from bus_schemas._base import Header
from agents.database import DatabaseAgent, DatabaseConfig
from agents.tools.operator import NoAnswer, OperatorError, history, live_agents, press, progress, say
from agents.tools.operator.render import history_text, say_text
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus

from .conftest import record_alice_session

KITCHEN = D.Instruction(command="robot_movement", dsr="to", ssr="at", reference=("kitchen",), probability=0.9)


@contextlib.asynccontextmanager
async def serving(bus, topic, handler):
    """A stand-in agent: ``handler(msg)`` for every message on ``topic``, until the block ends."""
    sub = bus.subscribe(topic)

    async def loop():
        async for sample in sub:
            await handler(sample.msg)

    task = asyncio.ensure_future(loop())
    try:
        yield
    finally:
        sub.close()
        task.cancel()
        await asyncio.gather(task, return_exceptions=True)


def from_(agent: str, seq: int = 1) -> Header:
    return Header(stamp=1.0, source=agent, seq=seq)


@pytest.fixture
async def bus(home):
    b = MemoryBus(home)
    try:
        yield b
    finally:
        await b.close()


async def test_say_returns_interpretation_and_reply_even_when_the_reply_comes_first(bus):
    heard = []

    async def dialogue(msg: D.UtteranceEvent):
        heard.append(msg)
        await asyncio.sleep(0)
        bus.publish(D.REPLY, D.SpokenReply(header=from_("dialogue"), turn_id="other-turn", text="Something else.",
                                           kind="report"))
        bus.publish(D.REPLY, D.SpokenReply(header=from_("dialogue"), turn_id=msg.turn_id,
                                           text="Okay, I'll go to the kitchen."))
        bus.publish(D.INTERPRETATION, D.Interpretation(header=from_("dialogue"), utterance=msg.text,
                                                       instructions=(KITCHEN,), turn_id=msg.turn_id,
                                                       reply="Okay, I'll go to the kitchen.", turn=7))

    async with serving(bus, D.UTTERANCE, dialogue):
        out = await say(bus, "  go to   the kitchen ", timeout=2)
    assert heard[0].text == "go to the kitchen" and heard[0].header.source == "operator"
    assert heard[0].turn_id.startswith("operator-") and out.turn_id == heard[0].turn_id
    assert out.interpretation.turn == 7 and out.interpretation.instructions == (KITCHEN,)
    assert [r.text for r in out.replies] == ["Okay, I'll go to the kitchen."]  # the other turn's report is not ours
    assert say_text(out) == ("you: go to the kitchen\n  understood: robot_movement robot to/at kitchen p=0.9\n"
                             "robot: Okay, I'll go to the kitchen.\n")


async def test_say_shows_a_clarification_question_with_its_candidates(bus):
    async def dialogue(msg):
        q = D.Clarification(kind="which", text="Which cup?", candidates=("C1", "C2"))
        bus.publish(D.INTERPRETATION, D.Interpretation(utterance=msg.text, clarification=q, reply="Which cup?",
                                                       turn_id=msg.turn_id))
        bus.publish(D.REPLY, D.SpokenReply(turn_id=msg.turn_id, text="Which cup?", kind="question"))
        bus.publish(D.TURN_STATUS, D.TurnStatus(turn_id=msg.turn_id, status="answered", cause="answered"))

    loop = asyncio.get_running_loop()
    async with serving(bus, D.UTTERANCE, dialogue):
        t0 = loop.time()
        out = await say(bus, "pick up the cup", timeout=2, follow_s=30)  # nothing to follow: returns at once
    assert loop.time() - t0 < 5.0, "ended by the turn status, not by the follow timeout"
    assert out.complete and out.tasks == () and out.turn.status == "answered"
    assert say_text(out).splitlines()[1:] == ["robot (question): Which cup?", "  candidates: C1, C2"]


async def test_say_follow_waits_for_the_answer_when_the_turn_status_overtakes_it(bus):
    async def dialogue(msg):  # over Zenoh, messages on different keys may arrive in any order
        bus.publish(D.TURN_STATUS, D.TurnStatus(turn_id=msg.turn_id, status="answered", cause="answered"))
        await asyncio.sleep(0)
        bus.publish(D.INTERPRETATION, D.Interpretation(utterance=msg.text, reply="Hello.", turn_id=msg.turn_id))
        await asyncio.sleep(0)
        bus.publish(D.REPLY, D.SpokenReply(turn_id=msg.turn_id, text="Hello."))

    async with serving(bus, D.UTTERANCE, dialogue):
        out = await say(bus, "hello", timeout=2, follow_s=5)
    assert out.complete and out.turn.status == "answered" and [r.text for r in out.replies] == ["Hello."]


async def test_say_follow_waits_for_the_tasks_and_the_spoken_report(bus):
    async def dialogue(msg):
        t = msg.turn_id
        bus.publish(D.INTERPRETATION, D.Interpretation(utterance=msg.text, instructions=(KITCHEN, KITCHEN),
                                                       reply="Okay.", turn_id=t))
        bus.publish(D.REPLY, D.SpokenReply(turn_id=t, text="Okay."))
        for i in (1, 0):
            await asyncio.sleep(0)  # the statuses come on later loop turns, after the reply
            bus.publish(P.TASK_STATUS, P.TaskStatus(turn_id=t, index=i, status="running"))
            bus.publish(P.TASK_STATUS, P.TaskStatus(turn_id=t, index=i, status="succeeded", cause="done", final=True))
        # the turn status overtakes the report it counts: following waits for the report too
        bus.publish(D.TURN_STATUS, D.TurnStatus(turn_id=t, status="succeeded", tasks=2, reports=1))
        await asyncio.sleep(0)
        bus.publish(D.REPLY, D.SpokenReply(turn_id=t, text="Done.", kind="report"))

    async with serving(bus, D.UTTERANCE, dialogue):
        out = await say(bus, "go to the kitchen and then the kitchen", timeout=2, follow_s=5)
    assert out.complete and [(t.index, t.status) for t in out.tasks] == [(0, "succeeded"), (1, "succeeded")]
    assert [r.text for r in out.replies] == ["Okay.", "Done."]
    assert say_text(out).splitlines()[-4:] == ["  task 0: succeeded", "  task 1: succeeded", "robot: Done.",
                                               "  turn: succeeded"]


async def test_say_follow_ends_with_the_turn_when_no_task_report_will_come(bus):
    # The planner died after the first task: the dialogue reports and closes the turn itself.
    async def dialogue(msg):
        t = msg.turn_id
        bus.publish(D.INTERPRETATION, D.Interpretation(utterance=msg.text, instructions=(KITCHEN, KITCHEN),
                                                       reply="Okay.", turn_id=t))
        bus.publish(D.REPLY, D.SpokenReply(turn_id=t, text="Okay."))
        await asyncio.sleep(0)
        bus.publish(P.TASK_STATUS, P.TaskStatus(turn_id=t, index=0, status="succeeded", final=True))
        bus.publish(D.REPLY, D.SpokenReply(turn_id=t, text="I lost my plan, so I stopped.", kind="report"))
        bus.publish(D.TURN_STATUS, D.TurnStatus(turn_id=t, status="failed", cause="executor_lost",
                                                reason="the planning agent stopped", tasks=2, reports=1))

    loop = asyncio.get_running_loop()
    async with serving(bus, D.UTTERANCE, dialogue):
        t0 = loop.time()
        out = await say(bus, "go to the kitchen and then the kitchen", timeout=2, follow_s=30)
    assert loop.time() - t0 < 5.0, "ended by the turn status, not by the 30 s follow timeout"
    assert out.complete and out.turn is not None and out.turn.status == "failed"
    assert [(t.index, t.status) for t in out.tasks] == [(0, "succeeded")]
    assert say_text(out).splitlines()[-2:] == ["robot: I lost my plan, so I stopped.",
                                               "  turn: failed (the planning agent stopped)"]


async def test_two_operators_saying_the_same_words_at_once_each_follow_their_own_turn(bus):
    # A dialogue that answers the second utterance first and finishes the first one last: matching
    # by words would give both operators the same turn.
    heard: list[D.UtteranceEvent] = []
    both = asyncio.Event()

    async def dialogue(msg):
        heard.append(msg)
        if len(heard) < 2:
            return
        both.set()
        for k, m in enumerate(reversed(heard)):
            t = m.turn_id
            bus.publish(D.INTERPRETATION, D.Interpretation(utterance=m.text, instructions=(KITCHEN,),
                                                           reply=f"Okay ({k}).", turn_id=t))
            bus.publish(D.REPLY, D.SpokenReply(turn_id=t, text=f"Okay ({k})."))
        for k, m in enumerate(heard):
            await asyncio.sleep(0)
            t = m.turn_id
            bus.publish(P.TASK_STATUS, P.TaskStatus(turn_id=t, index=0, status="succeeded", reason=f"report {k}",
                                                    final=True))
            bus.publish(D.REPLY, D.SpokenReply(turn_id=t, text=f"report {k}", kind="report"))
            bus.publish(D.TURN_STATUS, D.TurnStatus(turn_id=t, status="succeeded", tasks=1, reports=1))

    async with serving(bus, D.UTTERANCE, dialogue):
        a, b = await asyncio.gather(say(bus, "go to the kitchen", timeout=5, follow_s=10),
                                    say(bus, "go to the kitchen", timeout=5, follow_s=10))
    assert both.is_set() and a.turn_id != b.turn_id
    assert {a.turn_id, b.turn_id} == {m.turn_id for m in heard}
    for out in (a, b):
        assert out.complete and out.turn.turn_id == out.turn_id
        assert {r.turn_id for r in out.replies} == {out.turn_id} and len(out.replies) == 2
        assert [t.turn_id for t in out.tasks] == [out.turn_id]
    k_a = [m.turn_id for m in heard].index(a.turn_id)
    assert [r.text for r in a.replies] == [f"Okay ({1 - k_a}).", f"report {k_a}"]


async def test_say_with_no_dialogue_agent_fails_at_once_with_the_key(bus):
    with pytest.raises(NoAnswer, match=f"no dialogue agent is listening on hearth/{bus.home}/dialogue/utterance"):
        await say(bus, "hello", timeout=0.5)


async def test_say_heard_but_unanswered_times_out(bus):
    async def silent(msg):
        pass

    loop = asyncio.get_running_loop()
    async with serving(bus, D.UTTERANCE, silent):
        t0 = loop.time()
        with pytest.raises(NoAnswer, match="heard 'hello' but did not answer within 0.2 s"):
            await say(bus, "hello", timeout=0.2)
    assert 0.2 <= loop.time() - t0 < 1.0


async def test_say_rejects_an_empty_utterance(bus):
    with pytest.raises(OperatorError, match="empty"):
        await say(bus, "   ")


async def test_press_sends_the_button_and_collects_the_coach_reaction(bus):
    presses = []

    async def coach(msg: C.ButtonEvent):
        presses.append(msg)
        bus.publish(S.SAY, S.SayRequest(header=from_("coach"), utterance_id=9, text="Okay, let's take a break.",
                                        category="break"))

    async with serving(bus, C.BUTTON, coach):
        out = await press(bus, "break", timeout=1, wait_s=1)
    assert [(p.button, p.header.source) for p in presses] == [("break", "operator")]
    assert [s.msg.text for s in out.reactions] == ["Okay, let's take a break."]  # its own ButtonEvent is not one


async def test_press_validates_the_button_and_needs_a_listener(bus):
    with pytest.raises(OperatorError, match="unknown button 'maybe'; the Wiimote has yes, no, break, attempt"):
        await press(bus, "maybe")
    with pytest.raises(NoAnswer, match="no coach is listening on"):
        await press(bus, "yes", timeout=0.2)


async def test_press_without_reaction_returns_none_after_the_wait(bus):
    async def coach(msg):
        pass

    async with serving(bus, C.BUTTON, coach):
        out = await press(bus, "yes", timeout=1, wait_s=0.1)
    assert out.reactions == ()


async def test_live_agents_lists_keys_from_the_agent_classes(bus):
    bus.declare_token("dialogue")
    bus.declare_token("mystery")
    agents = await live_agents(bus, timeout=1, settle_s=0.05)
    assert [a.name for a in agents] == ["dialogue", "mystery"]
    dialogue, mystery = agents
    assert dialogue.known and "dialogue/utterance" in dialogue.listens and "dialogue/reply" in dialogue.publishes
    assert not mystery.known and mystery.publishes == ()


async def test_live_agents_with_none_alive_fails(bus):
    with pytest.raises(NoAnswer, match=f"no agent is alive in home '{bus.home}'"):
        await live_agents(bus, timeout=0.1)


async def test_history_and_progress_through_the_real_database_agent(bus, tmp_path):
    record_alice_session(tmp_path / "hearth.sqlite3")
    async with Harness(bus) as h:
        await h.start(DatabaseAgent(bus, h.clock, DatabaseConfig(data_dir=str(tmp_path))))
        alice = await history(bus, "Alice", timeout=2)
        sessions = await progress(bus, "Alice", timeout=2)
        nobody = await history(bus, "Bob", timeout=2)
        with pytest.raises(OperatorError, match="user name is needed"):
            await history(bus, " ")
    assert alice.known and alice.sessions_count == 1 and alice.high_scores == {"memory": 4}
    assert alice.last_session.exercises_completed == 2 and alice.last_session.workout_mean_completion_s == 3.5
    assert [s.index for s in sessions.sessions] == [1]
    text = history_text(alice)
    assert text.startswith("Alice: 1 session, last on 2026-12-01\n")
    assert "games played: memory 1x, workout 1x" in text and "high scores: memory 4" in text
    assert "next session: Thursday" in text and "workout 3.5 s to complete" in text
    assert not nobody.known and history_text(nobody) == "Bob: no sessions recorded\n"


async def test_history_without_a_database_agent_times_out(bus):
    with pytest.raises(NoAnswer, match=f"no database agent answered on hearth/{bus.home}/database/history"):
        await history(bus, "Alice", timeout=0.1)


@pytest.mark.agent_errors_expected  # the queryable fails on purpose
async def test_a_database_error_reply_is_reported(bus):
    async def broken(req):
        raise RuntimeError("disk on fire")

    bus.declare_queryable(DB.HISTORY, broken)
    with pytest.raises(OperatorError, match="database agent failed: .*disk on fire"):
        await history(bus, "Alice", timeout=1)


async def test_start_session_through_the_real_coach_and_a_second_start_is_ignored(bus):
    from agents.coach import CoachAgent, CoachAgentConfig
    from agents.tools.operator import start_session

    async with Harness(bus) as h:
        await h.start(CoachAgent(bus, h.clock, CoachAgentConfig(autostart=False, history_timeout_s=0.05)))
        ev = await start_session(bus, "Dana", minutes=5, timeout=2)
        assert (ev.kind, ev.user, ev.header.source) == ("started", "Dana", "coach")
        started = await h.wait_for(S.SAY)  # the session is running: the coach greets
        assert started.header.source == "coach"
        with pytest.raises(NoAnswer, match="started no session for 'Eve' within 0.3 s"):
            await start_session(bus, "Eve", minutes=5, timeout=0.3)
    with pytest.raises(OperatorError, match="--minutes must be within 1..180"):
        await start_session(bus, "Dana", minutes=0.5)
    with pytest.raises(OperatorError, match="game selection must be one of schedule, random"):
        await start_session(bus, "Dana", game_selection="lottery")
    with pytest.raises(NoAnswer, match="no coach is listening on"):
        await start_session(bus, "Dana", timeout=0.1)


async def test_inbox_returns_queued_samples_at_once_and_nothing_after_its_deadline(bus):
    from agents.runtime.inbox import Inbox

    loop = asyncio.get_running_loop()
    async with Inbox(bus, [D.REPLY, D.UTTERANCE]) as inbox:
        bus.publish(D.UTTERANCE, D.UtteranceEvent(text="first"))
        bus.publish(D.REPLY, D.SpokenReply(turn_id="t1", text="second"))
        await asyncio.sleep(0)  # let the pumps move both into the inbox
        t0 = loop.time()
        got = [await inbox.get(t0 + 5), await inbox.get(t0 + 5)]
        assert [s.msg.text for s in got] == ["first", "second"]  # arrival order across keys
        assert loop.time() - t0 < 1  # queued: no waiting
        bus.publish(D.REPLY, D.SpokenReply(turn_id="t1", text="late"))
        await asyncio.sleep(0)
        assert await inbox.get(loop.time() - 1) is None  # past its deadline, even with one queued
        assert (await inbox.get(float("inf"))).msg.text == "late"
