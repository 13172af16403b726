"""The dialogue closes every turn it started with one ``dialogue/turn`` status: from the tasks'
final reports, or — when the planner dies mid-turn and no report will come — by itself."""
from __future__ import annotations

import pytest

from bus_schemas import dialogue as D
from bus_schemas import planning as P
from agents.dialogue import DialogueAgent
from agents.runtime.clock import run_virtual
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus
from agents.world import WorldAgent, WorldAgentConfig


def _turn(reports=(), *, lose=None, utterance="Go to the kitchen and then go to the bedroom"):
    """Say ``utterance`` with stand-in planning and action agents alive; send ``reports`` (status,
    reason) as the tasks' final statuses, and/or drop the liveliness of ``lose``; return
    (instructions sent, turn statuses, replies of the turn)."""
    async def main(clock):
        async with Harness(MemoryBus("turns"), clock) as h:
            tokens = {a: h.bus.declare_token(a) for a in ("planning", "action")}  # (stand-ins, alive)
            await h.start(WorldAgent(h.bus, clock, WorldAgentConfig(map="home")), DialogueAgent(h.bus, clock))
            h.publish(D.UTTERANCE, D.UtteranceEvent(text=utterance))
            seq = await h.wait_for(P.INSTRUCTIONS, timeout_s=30.0)
            for i, (status, reason, *cause) in enumerate(reports):
                h.publish(P.TASK_STATUS, P.TaskStatus(turn_id=seq.turn_id, index=i, status=status, reason=reason,
                                                      cause=cause[0] if cause else "", final=True))
            if lose is not None:
                tokens[lose].undeclare()
            turn = await h.wait_for(D.TURN_STATUS, lambda m: m.turn_id == seq.turn_id, timeout_s=30.0)
            # A late report for a closed turn closes nothing again.
            h.publish(P.TASK_STATUS, P.TaskStatus(turn_id=seq.turn_id, index=0, status="failed", reason="late", final=True))
            await h.wait_for(P.TASK_STATUS, lambda m: m.reason == "late", timeout_s=5.0)
            replies = [r.text for r in h.outputs[D.REPLY.key] if r.turn_id == seq.turn_id]
            return seq, [t for t in h.outputs[D.TURN_STATUS.key] if t.turn_id == seq.turn_id], replies

    return run_virtual(main)


def test_a_turn_whose_tasks_all_succeed_ends_succeeded():
    seq, turns, replies = _turn([("succeeded", None), ("succeeded", None)])
    assert len(seq.instructions) == 2
    assert [(t.status, t.tasks, t.reason) for t in turns] == [("succeeded", 2, "")]
    assert "Done." in replies


def test_a_failed_task_fails_the_turn_with_its_reason():
    seq, turns, replies = _turn([("failed", "I can't get into the kitchen from here."), ("failed", "I did not do this")])
    assert [(t.status, t.reason) for t in turns] == [("failed", "I can't get into the kitchen from here.")]
    assert "I can't get into the kitchen from here." in replies


def test_a_step_skipped_after_a_failure_is_not_said_and_the_turn_counts_its_reports():
    first = "I stopped at step 1 of 2: I can't get into the kitchen from here."
    seq, turns, replies = _turn([("failed", first, "cannot_plan"),
                                 ("failed", "I did not do this because I stopped at step 1.", "earlier_failed")])
    assert replies[1:] == [first]  # after the answer: the failure, not the skipped step
    (turn,) = turns
    assert (turn.status, turn.cause, turn.reason, turn.reports) == ("failed", "task_failed", first, 1)


def test_a_turn_that_asks_for_no_work_ends_answered_with_the_senders_turn_id():
    async def main(clock):
        async with Harness(MemoryBus("turns"), clock) as h:
            await h.start(WorldAgent(h.bus, clock, WorldAgentConfig(map="home")), DialogueAgent(h.bus, clock))
            h.publish(D.UTTERANCE, D.UtteranceEvent(text="what time is it", turn_id="sender-1"))
            status = await h.wait_for(D.TURN_STATUS, lambda m: m.turn_id == "sender-1", timeout_s=30.0)
            return status, h.outputs[D.INTERPRETATION.key], h.outputs[D.REPLY.key]

    status, interps, replies = run_virtual(main)
    assert (status.status, status.cause, status.tasks) == ("answered", "answered", 0)
    assert [(i.turn_id, i.instructions) for i in interps] == [("sender-1", ())]
    assert [r.turn_id for r in replies] == ["sender-1"] and replies[0].kind == "reply"


def test_a_canceled_turn_ends_canceled():
    _, turns, _ = _turn([("succeeded", None), ("canceled", "stop")])
    assert [(t.status, t.reason) for t in turns] == [("canceled", "stop")]


@pytest.mark.parametrize("done_first", [0, 1])
def test_a_turn_whose_planner_dies_is_closed_by_the_dialogue(done_first):
    reports = [("succeeded", None)] * done_first
    _, turns, replies = _turn(reports, lose="planning")
    assert len(turns) == 1 and turns[0].status == "failed" and "planning" in turns[0].reason
    assert any("lost my plan" in r for r in replies)


def test_a_lost_body_is_reported_once_even_when_planning_reports_it_too():
    # The dialogue notices the body's loss and tells the user; planning's own failure report of the
    # step (the "late" one _turn sends after the turn closed) is not said a second time.
    _, turns, replies = _turn(lose="action")
    assert [t.status for t in turns] == ["failed"] and "action" in turns[0].reason
    assert sum("can't move" in r for r in replies) == 1 and "late" not in replies


@pytest.mark.parametrize("fix", ["no wait, the bedroom", "cancel that, go to the bedroom"])
def test_a_correction_cancels_the_running_turn_and_sends_only_the_new_instruction(fix):
    async def main(clock):
        async with Harness(MemoryBus("correct"), clock) as h:
            tokens = {a: h.bus.declare_token(a) for a in ("planning", "action")}  # (stand-ins, alive)
            await h.start(WorldAgent(h.bus, clock, WorldAgentConfig(map="home")), DialogueAgent(h.bus, clock))
            h.publish(D.UTTERANCE, D.UtteranceEvent(text="go to the kitchen"))
            first = await h.wait_for(P.INSTRUCTIONS, timeout_s=30.0)
            h.publish(D.UTTERANCE, D.UtteranceEvent(text=fix))
            second = await h.wait_for(P.INSTRUCTIONS, lambda m: m.turn_id != first.turn_id, timeout_s=30.0)
            cancels = [c for c in h.outputs[P.CANCEL.key]]
            del tokens
            return first, second, cancels

    first, second, cancels = run_virtual(main)
    assert [c.turn_id for c in cancels] == [first.turn_id]  # only the corrected turn stops
    assert [(i.command, i.reference, i.alteration) for i in second.instructions] == [
        ("robot_movement", ("bedroom",), None)]  # the cancel marker never reaches the planner
