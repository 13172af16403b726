"""The database agent on the in-memory bus: records committed one by one, history and progress served."""
from __future__ import annotations

import sqlite3

from bus_schemas.database import (
    HISTORY,
    PROGRESS,
    RECORD,
    RECORD_RESULT,
    HistoryRequest,
    ProgressRequest,
    RecordEvent,
)
from agents.database import DatabaseAgent, DatabaseConfig
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus
from agents.database.store import DATABASE_NAME

SESSION_1 = [
    ("session_start", 0.0, {"user": "Alice", "condition": "relational", "game_selection": "schedule",
                            "schedule": [["workout", 120.0], ["memory", 150.0]], "seed": 3}),
    ("game_start", 20.0, {"game": "workout", "planned_s": 120.0, "chosen_by": "schedule", "first_time": True}),
    ("exercise", 30.0, {"game": "workout", "gesture": "arms_up", "t_start": 25.0, "completion_s": 5.0,
                        "outcome": "success", "feedback": 1, "prompts": 0}),
    ("feedback", 28.0, {"game": "workout", "category": "correction", "text": "Raise your left arm."}),
    ("game_end", 140.0, {"game": "workout", "active_s": 120.0}),
    ("game_start", 141.0, {"game": "memory"}),
    ("memory_round", 200.0, {"shown": 4, "score": 4, "helped": False}),
    ("high_score", 200.0, {"game": "memory", "score": 4, "previous": 0}),
    ("game_end", 290.0, {"game": "memory"}),
    ("session_end", 300.0, {"exercises": 1, "breaks": 0, "next_session": "Thursday"}),
    ("summary", 300.0, {"total_exercises": 1}),
]


async def send_all(h: Harness, session: str, records) -> list:
    """Publish records and wait for one result each (results arrive in order)."""
    start = len(h.outputs[RECORD_RESULT.key])
    for kind, t, data in records:
        h.publish(RECORD, RecordEvent(session=session, kind=kind, t_s=t, data=data))
    n = len(records)
    await h.wait_for(RECORD_RESULT, lambda m: True, after=start + n - 1)
    return h.outputs[RECORD_RESULT.key][start:start + n]


def agent(h: Harness, tmp_path) -> DatabaseAgent:
    return DatabaseAgent(h.bus, h.clock, DatabaseConfig(data_dir=str(tmp_path)))


async def test_the_second_session_greeting_uses_the_first(home, tmp_path):
    async with Harness(MemoryBus(home)) as h:
        await h.start(agent(h, tmp_path))
        results = await send_all(h, "s1", SESSION_1)
        assert all(r.stored for r in results), [r.reason for r in results if not r.stored]
        assert [r.kind for r in results] == [k for k, _, _ in SESSION_1]
        await send_all(h, "s2", [("session_start", 0.0, {"user": "alice"})])
        reply = await h.bus.request(HISTORY, HistoryRequest(request_id="q1", user="Alice", exclude_session="s2"))
    assert reply.request_id == "q1" and reply.known and reply.user == "Alice"
    assert reply.sessions_count == 1 and reply.last_session_date is not None
    assert reply.games_played == {"workout": 1, "memory": 1} and reply.high_scores == {"memory": 4}
    assert reply.previous_orders == (("workout", "memory"),) and reply.next_session == "Thursday"
    last = reply.last_session
    assert last.exercises_completed == 1 and last.workout_mean_completion_s == 5.0 and last.memory_max == 4
    assert last.summary == {"total_exercises": 1} and last.condition == "relational"


async def test_each_record_is_committed_when_its_result_is_published(home, tmp_path):
    async with Harness(MemoryBus(home)) as h:
        await h.start(agent(h, tmp_path))
        results = await send_all(h, "s1", SESSION_1[:3])
        # Another connection sees the rows already: they were committed, not buffered.
        conn = sqlite3.connect(tmp_path / DATABASE_NAME)
        ids = {r[0] for r in conn.execute("SELECT id FROM events")}
        conn.close()
    assert {r.event_id for r in results[1:]} <= ids and len(ids) == 2


async def test_refused_records_say_why_and_the_agent_keeps_going(home, tmp_path):
    async with Harness(MemoryBus(home)) as h:
        await h.start(agent(h, tmp_path))
        results = await send_all(h, "s9", [
            ("exercise", 1.0, {"game": "workout"}),  # no session_start for s9 yet
            ("session_start", 0.0, {"condition": "plain"}),  # no user
            ("session_start", 0.0, {"user": "Bob"}),
            ("exercise", 2.0, {"game": "workout", "gesture": "g"}),  # no outcome
            ("bogus", 3.0, {}),
            ("break_offer", 4.0, {"accepted": False}),
        ])
    assert [r.stored for r in results] == [False, False, True, False, False, True]
    assert "session_start record never arrived" in results[0].reason
    assert "needs field 'user'" in results[1].reason
    assert "needs field 'outcome'" in results[3].reason and "unknown record kind" in results[4].reason


async def test_a_restarted_agent_finds_the_running_session_by_its_key(home, tmp_path):
    async with Harness(MemoryBus(home)) as h:
        await h.start(agent(h, tmp_path))
        await send_all(h, "s1", SESSION_1[:2])
    async with Harness(MemoryBus(home)) as h:
        await h.start(agent(h, tmp_path))
        (result,) = await send_all(h, "s1", SESSION_1[2:3])
        progress = await h.bus.request(PROGRESS, ProgressRequest(request_id="p", user="Alice"))
    assert result.stored
    assert progress.known and [s.exercises_completed for s in progress.sessions] == [1]


async def test_unknown_users_get_empty_answers(home, tmp_path):
    async with Harness(MemoryBus(home)) as h:
        await h.start(agent(h, tmp_path))
        history = await h.bus.request(HISTORY, HistoryRequest(request_id="a", user="Zed"))
        progress = await h.bus.request(PROGRESS, ProgressRequest(request_id="b", user="Zed"))
        bad = await h.bus.request(HISTORY, HistoryRequest(request_id="c", user="   "))
    assert not history.known and history.sessions_count == 0 and history.error == ""
    assert not progress.known and "no user named 'Zed'" in progress.error
    assert not bad.known and "user name" in bad.error
