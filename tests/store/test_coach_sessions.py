"""Contract with the coach: simulated sessions' records go through the database agent, the stored
measures agree with the coach's own (``skills.coach.measures``), and the next session's greeting
uses the history the database returns."""
from __future__ import annotations

import pytest

from bus_schemas.database import HISTORY, RECORD, RECORD_RESULT, HistoryRequest, RecordEvent
from agents.database import DatabaseAgent, DatabaseConfig
from skills.coach.messages import history_from_reply
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus

simulate = pytest.importorskip("skills.coach.simulate", reason="the coach skill is not in this checkout")
user_model = pytest.importorskip("world2d.user_model", reason="the simulated user is not in this checkout")
from skills.coach.config import CoachConfig, History  # noqa: E402  (after the skips above)


def run(name: str, history: History | None, seed: int):
    config = CoachConfig(user_name=name, session_minutes=8)
    return simulate.simulate_session(config, user_model.SimulatedUser(seed=seed), history=history, seed=seed)


async def store_session(h: Harness, key: str, result) -> None:
    start = len(h.outputs[RECORD_RESULT.key])
    for r in result.records:
        h.publish(RECORD, RecordEvent(session=key, kind=r.kind, t_s=r.t, data=dict(r.data)))
    h.publish(RECORD, RecordEvent(session=key, kind="summary", t_s=result.records[-1].t, data=result.measures))
    n = len(result.records) + 1
    await h.wait_for(RECORD_RESULT, after=start + n - 1, timeout_s=10)
    refused = [m.reason for m in h.outputs[RECORD_RESULT.key][start:] if not m.stored]
    assert refused == []


async def test_two_coach_sessions_through_the_database(home, tmp_path):
    first = run("Alice", None, seed=11)
    async with Harness(MemoryBus(home)) as h:
        await h.start(DatabaseAgent(h.bus, h.clock, DatabaseConfig(data_dir=str(tmp_path))))
        await store_session(h, "s1", first)
        reply = await h.bus.request(HISTORY, HistoryRequest(request_id="r", user="Alice"))
        second = run("Alice", history_from_reply(reply), seed=12)
        await store_session(h, "s2", second)
        after = await h.bus.request(HISTORY, HistoryRequest(request_id="r2", user="Alice"))

    m, s = first.measures, reply.last_session
    assert s.condition == "relational" and s.summary == m
    assert s.exercises_completed == m["workout"]["completed"] + m["sequence"]["completed"]
    assert s.failures == m["workout"]["failures"] + m["sequence"]["failures"]
    assert s.prompts == sum(m[g]["prompts"] for g in ("workout", "sequence", "imitation"))
    assert s.total_exercises == m["session"]["total_exercises"]
    assert s.sequences == m["sequence"]["sequences"] and s.sequence_pairs == m["sequence"]["pairs"]
    assert (s.memory_max or 0) == m["memory"]["max_score"]
    assert (s.breaks_taken, s.breaks_offered) == (m["session"]["breaks_taken"], m["session"]["breaks_offered"])
    if m["workout"]["completed"]:
        assert s.workout_mean_completion_s == pytest.approx(m["workout"]["time_to_completion_s"], abs=1e-3)
        assert s.workout_seconds_per_exercise == pytest.approx(m["workout"]["seconds_per_exercise"], abs=1e-3)
    if m["memory"]["attempts"]:
        assert s.memory_time_per_attempt_s == pytest.approx(m["memory"]["time_per_attempt_s"], abs=1e-3)
    given = m["workout"]["gestures_given"] + m["sequence"]["gestures_given"]
    assert s.exercises_given == given

    # The second session greets a returning user, with the first session's facts.
    assert reply.known and reply.sessions_count == 1
    greeting = next(line for line in second.transcript if "Alice" in line)
    from skills.coach.phrases import GREETING_RETURN

    assert any(g.format(name="Alice") in greeting for g in GREETING_RETURN), greeting
    assert after.sessions_count == 2 and after.previous_orders[0] == reply.previous_orders[0]
