"""The coach store: schema, records, continuity across sessions, and clear errors for bad input."""
from __future__ import annotations

import sqlite3
from datetime import datetime, timedelta, timezone

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from agents.database.store import (
    LATEST_VERSION,
    RECORD_KINDS,
    SchemaVersionError,
    Store,
    StoreError,
    UnknownSessionError,
    UnknownUserError,
)
from agents.database.store.schema import migrate

DAY1 = datetime(2026, 12, 1, 10, 0, tzinfo=timezone.utc)
DAY2 = DAY1 + timedelta(days=3)


def play_session(store: Store, user: str, started_at: datetime, *, memory_score: int, workout_done: int = 2,
                 end: bool = True) -> int:
    """A short session: Workout (one failure, one correction), Memory, one break; returns its id."""
    sid = store.start_session(user, condition="relational", game_selection="schedule", embodiment="physical",
                              schedule=[["workout", 120.0], ["memory", 120.0]], started_at=started_at)
    store.record(sid, "game_start", 30.0, {"game": "workout", "planned_s": 120.0, "chosen_by": "schedule",
                                           "first_time": True})
    for i in range(workout_done):
        store.record(sid, "exercise", 40.0 + 10 * i, {"game": "workout", "gesture": f"g{i}", "t_start": 35.0 + 10 * i,
                                                      "completion_s": 2.0 + i, "outcome": "success",
                                                      "feedback": i == 0, "prompts": 0})
    store.record(sid, "feedback", 41.0, {"game": "workout", "category": "correction",
                                         "text": "Raise your left arm and lower your right arm."})
    store.record(sid, "feedback", 70.0, {"game": "workout", "category": "prompt", "text": "Try moving your arms."})
    store.record(sid, "exercise", 90.0, {"game": "workout", "gesture": "gx", "t_start": 60.0,
                                         "completion_s": None, "outcome": "fail", "feedback": 2, "prompts": 1})
    store.record(sid, "exercise", 95.0, {"game": "workout", "gesture": "gy", "outcome": "interrupted"})
    store.record(sid, "game_end", 150.0, {"game": "workout", "active_s": 120.0})
    store.record(sid, "break_offer", 151.0, {"accepted": True})
    store.record(sid, "break", 152.0, {"requested_by": "offer", "duration_s": 30.0})
    store.record(sid, "game_start", 185.0, {"game": "memory"})
    store.record(sid, "memory_attempt", 200.0, {"position": 1, "correct": True, "interval_s": 4.0, "shown": 2})
    store.record(sid, "memory_attempt", 205.0, {"position": 2, "correct": False, "interval_s": 5.0, "shown": 2})
    store.record(sid, "memory_round", 210.0, {"shown": 2, "score": memory_score, "helped": False})
    store.record(sid, "high_score", 211.0, {"game": "memory", "score": memory_score})
    store.record(sid, "game_end", 300.0, {"game": "memory", "active_s": 115.0})
    if end:
        store.end_session(sid, 320.0, {"exercises": workout_done, "breaks": 1, "next_session": "Thursday"})
    return sid


def counts(store: Store) -> dict[str, int]:
    conn = sqlite3.connect(store.path)
    try:
        return {t: conn.execute(f"SELECT COUNT(*) FROM {t}").fetchone()[0]
                for t in ("users", "sessions", "games", "exercises", "events", "breaks", "high_scores")}
    finally:
        conn.close()


def test_fresh_database_is_wal_and_at_the_latest_version(store):
    conn = sqlite3.connect(store.path)
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    assert conn.execute("PRAGMA user_version").fetchone()[0] == LATEST_VERSION
    conn.close()
    assert store.integrity_check() == "ok"


def test_a_new_user_has_an_empty_history(store):
    h = store.history("Alice")
    assert not h.known and not h.returning and h.sessions_count == 0 and h.last_session is None
    with pytest.raises(UnknownUserError, match="Alice"):
        store.progress("Alice")


def test_the_second_session_sees_the_first(store):
    """Continuity (seed-coach §3.5): the second greeting can say "nice to see you again, last time ..."."""
    first = play_session(store, "Alice", DAY1, memory_score=4)
    second = store.start_session("alice", started_at=DAY2)  # names match case-insensitively
    h = store.history("ALICE", exclude_session=second)
    assert h.known and h.returning and h.user == "Alice"
    assert h.sessions_count == 1
    assert h.last_session_date == "2026-12-01" and h.last_session_at == "2026-12-01T10:00:00+00:00"
    assert h.games_played == {"workout": 1, "memory": 1}
    assert h.high_scores == {"memory": 4}
    assert h.previous_orders == (("workout", "memory"),)
    assert h.next_session == "Thursday"
    last = h.last_session
    # ended_at is the wall clock when session_end was stored (the fixture's clock stands at DAY1)
    assert last.session_id == first and last.finished and last.ended_at == "2026-12-01T10:00:00+00:00"
    assert (last.exercises_completed, last.failures, last.prompts) == (2, 1, 1)
    assert last.workout_mean_completion_s == pytest.approx(2.5)
    assert last.feedback_pct == pytest.approx(100 * 2 / 3)  # g0 and gx needed correction, g1 did not
    assert last.exercises_given == 3  # the interrupted gesture does not count
    assert last.workout_seconds_per_exercise == pytest.approx(120.0 / 2)
    assert (last.breaks_offered, last.breaks_taken, last.memory_max) == (1, 1, 4)
    assert (last.memory_attempts, last.memory_correct, last.memory_time_per_attempt_s) == (2, 1, 4.5)
    assert last.total_exercises == 2 + 1
    # Without the exclusion the running session counts too.
    assert store.history("Alice").sessions_count == 2


def test_high_scores_only_go_up_and_exclusion_uses_earlier_sessions(store):
    play_session(store, "Bob", DAY1, memory_score=6)
    play_session(store, "Bob", DAY2, memory_score=3)
    assert store.history("Bob").high_scores == {"memory": 6}
    third = play_session(store, "Bob", DAY2 + timedelta(days=2), memory_score=9, end=False)
    assert store.history("Bob").high_scores == {"memory": 9}
    assert store.history("Bob", exclude_session=third).high_scores == {"memory": 6}


def test_progress_lists_every_session_in_order(store):
    play_session(store, "Carol", DAY1, memory_score=4, workout_done=3)
    play_session(store, "Carol", DAY2, memory_score=5, workout_done=5, end=False)
    p = store.progress("carol")
    assert [s.index for s in p.sessions] == [1, 2]
    assert [s.exercises_completed for s in p.sessions] == [3, 5]
    assert [s.finished for s in p.sessions] == [True, False]
    assert p.high_scores == {"memory": 5}
    assert p.to_dict()["sessions"][1]["games"] == ["workout", "memory"]


def test_summary_is_kept_with_the_session(store):
    sid = play_session(store, "Dan", DAY1, memory_score=2)
    store.save_summary(sid, {"workout": {"mean_completion_s": 2.5}, "breaks": 1})
    assert store.history("Dan").last_session.summary == {"workout": {"mean_completion_s": 2.5}, "breaks": 1}
    with pytest.raises(UnknownSessionError):
        store.save_summary(999, {})


def test_every_coach_record_kind_is_understood():
    coach_types = pytest.importorskip("skills.coach.types", reason="the coach skill is not in this checkout")
    assert set(coach_types.RECORD_KINDS) == set(RECORD_KINDS)


@pytest.mark.parametrize("kind, data, match", [
    ("nonsense", {}, "unknown record kind"),
    ("session_start", {"user": "A"}, "start_session"),
    ("exercise", {"game": "workout", "outcome": "success"}, "needs field 'gesture'"),
    ("exercise", {"game": "workout", "gesture": "g", "outcome": "success", "prompts": -1}, "'prompts' must be count"),
    ("exercise", {"game": "workout", "gesture": "g", "outcome": 3}, "'outcome' must be str"),
    ("memory_round", {"score": "7"}, "'score' must be int"),
    ("memory_round", {"score": True}, "'score' must be int"),
    ("break", {"duration_s": float("nan")}, "'duration_s' must be float"),
    ("feedback", {"category": "praise", "text": "Well done", "extra": object()}, "not storable as JSON"),
    ("break_offer", "yes", "must be a mapping"),
    ("game_end", {"game": "memory"}, "no 'memory' game is open"),
])
def test_bad_records_raise_and_write_nothing(store, kind, data, match):
    sid = store.start_session("Eve", started_at=DAY1)
    store.record(sid, "game_start", 1.0, {"game": "workout"})
    before = counts(store)
    with pytest.raises(StoreError, match=match):
        store.record(sid, kind, 2.0, data)
    assert counts(store) == before
    assert store.integrity_check() == "ok"


@pytest.mark.parametrize("session_id, t_s, match", [
    ("1", 1.0, "session_id must be an int"), (True, 1.0, "session_id must be an int"),
    (1, -1.0, "t_s must be"), (1, float("inf"), "t_s must be"), (1, "soon", "t_s must be"),
])
def test_bad_ids_and_times_are_rejected(store, session_id, t_s, match):
    store.start_session("Eve", started_at=DAY1)
    with pytest.raises(StoreError, match=match):
        store.record(session_id, "break_offer", t_s, {"accepted": False})


def test_unknown_and_ended_sessions_are_rejected(store):
    with pytest.raises(UnknownSessionError, match="no session with id 42"):
        store.record(42, "break_offer", 1.0, {"accepted": True})
    sid = store.start_session("Frank", started_at=DAY1)
    store.end_session(sid, 10.0)
    with pytest.raises(StoreError, match="already ended"):
        store.record(sid, "break_offer", 11.0, {"accepted": True})


@pytest.mark.parametrize("user", ["", "   ", 7, None, "a" * 101, "bad\x00name", "tab\x07bell"])
def test_bad_user_names_are_rejected(store, user):
    with pytest.raises(StoreError, match="user name"):
        store.start_session(user, started_at=DAY1)
    assert counts(store)["users"] == 0


def test_naive_start_time_and_bad_session_options_are_rejected(store):
    with pytest.raises(StoreError, match="timezone-aware"):
        store.start_session("Gus", started_at=datetime(2026, 1, 1))
    with pytest.raises(StoreError, match="condition"):
        store.start_session("Gus", condition=1, started_at=DAY1)
    with pytest.raises(StoreError, match="schedule"):
        store.start_session("Gus", schedule="workout", started_at=DAY1)
    assert counts(store)["sessions"] == 0


def test_a_file_that_is_not_a_database_is_a_clear_error(tmp_path):
    bad = tmp_path / "junk.sqlite3"
    bad.write_bytes(b"definitely not sqlite" * 100)
    with pytest.raises(StoreError, match="not a usable Hearth database"):
        Store.open(bad)


def test_an_unusable_location_is_a_clear_error(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(StoreError, match="cannot open database"):
        Store.open(tmp_path / "file" / "hearth.sqlite3")
    with pytest.raises(StoreError, match="is a folder"):
        Store.open(tmp_path)


def test_a_database_from_a_newer_hearth_is_refused(tmp_path):
    path = tmp_path / "new.sqlite3"
    conn = sqlite3.connect(path)
    conn.execute("PRAGMA user_version = 99")
    conn.close()
    with pytest.raises(SchemaVersionError, match="99"):
        Store.open(path)


def test_migrations_run_in_order_and_stop_at_a_failing_step(tmp_path):
    conn = sqlite3.connect(tmp_path / "m.sqlite3", isolation_level=None)
    steps = ("CREATE TABLE a (x INTEGER);", "ALTER TABLE a ADD COLUMN y TEXT;")
    assert migrate(conn, steps) == 2
    assert [r[1] for r in conn.execute("PRAGMA table_info(a)")] == ["x", "y"]
    broken = steps + ("CREATE TABLE b (z INTEGER); CREATE TABLE a (dup INTEGER);",)
    with pytest.raises(sqlite3.OperationalError):
        migrate(conn, broken)
    # The failed step left nothing behind: still version 2, no table b.
    assert conn.execute("PRAGMA user_version").fetchone()[0] == 2
    assert conn.execute("SELECT COUNT(*) FROM sqlite_master WHERE name = 'b'").fetchone()[0] == 0
    conn.close()


def test_sessions_are_found_again_by_their_key(store):
    sid = store.start_session("Jo", key="c0ffee", started_at=DAY1)
    assert store.session_for_key("c0ffee") == sid and store.session_for_key("other") is None
    with pytest.raises(StoreError, match="already exists"):
        store.start_session("Jo", key="c0ffee", started_at=DAY1)
    with pytest.raises(StoreError, match="session key"):
        store.start_session("Jo", key="", started_at=DAY1)
    assert counts(store)["sessions"] == 1


def test_reopening_keeps_everything(tmp_path):
    path = tmp_path / "hearth.sqlite3"
    with Store.open(path) as s:
        play_session(s, "Hana", DAY1, memory_score=3)
    with Store.open(path) as s:
        assert s.history("Hana").sessions_count == 1 and s.users() == ["Hana"]


_json_values = st.recursive(st.none() | st.booleans() | st.integers(-5, 5) | st.floats(allow_nan=True)
                            | st.text(max_size=5), lambda inner: st.lists(inner, max_size=3), max_leaves=5)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(kind=st.sampled_from(sorted(RECORD_KINDS)),
       data=st.dictionaries(st.sampled_from(["game", "gesture", "outcome", "score", "accepted", "category",
                                             "text", "duration_s", "feedback", "prompts", "x"]), _json_values))
def test_property_any_record_is_stored_or_cleanly_refused(store, kind, data):
    sid = store.start_session("Ivy", started_at=DAY1)
    try:
        store.record(sid, kind, 5.0, data)
    except StoreError:
        pass
    assert store.integrity_check() == "ok"


def test_start_and_end_times_are_both_wall_clock_times(tmp_path):
    """A session run on a virtual clock stores t_s = 1200 in seconds of wall time: its end is the
    wall-clock moment it ended, not start + 1200 s."""
    wall = [datetime(2026, 12, 1, 10, 0, tzinfo=timezone.utc)]
    with Store.open(tmp_path / "w.sqlite3", now=lambda: wall[0]) as s:
        sid = s.start_session("Wanda")
        wall[0] = wall[0].replace(second=7)  # seven wall seconds later the 20-minute session ends
        s.end_session(sid, 1200.0, {"exercises": 1})
        last = s.progress("Wanda").sessions[-1]
    assert last.started_at == "2026-12-01T10:00:00+00:00" and last.ended_at == "2026-12-01T10:00:07+00:00"
    assert last.duration_s == 1200.0


def _damage_a_page(path):
    """Overwrite the middle of one page of a real SQLite file (not its header) with garbage."""
    import sqlite3
    conn = sqlite3.connect(path)
    page = conn.execute("PRAGMA page_size").fetchone()[0]
    conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    conn.close()
    size = path.stat().st_size
    assert size >= 4 * page, "enough pages to damage one"
    with open(path, "r+b") as f:
        f.seek(2 * page + 8)  # page 3: a b-tree page of some table; keep its first bytes' layout plausible
        f.write(b"\xff" * (page - 16))


def test_a_database_damaged_inside_a_page_is_refused_with_a_clear_error(tmp_path):
    from agents.database.store import DatabaseDamagedError
    path = tmp_path / "d.sqlite3"
    with Store.open(path, now=lambda: DAY1) as s:
        for i in range(3):
            play_session(s, "Alice", DAY1, memory_score=i + 1)
    _damage_a_page(path)
    with pytest.raises(DatabaseDamagedError, match="damaged"):
        Store.open(path)



def test_last_time_means_the_last_session_and_best_means_best_ever(store):
    """The coach's history: the greeting's "last time" facts come from the last session (best 2),
    "your best" from the best ever (4)."""
    import asyncio

    from bus_schemas.database import HistoryRequest
    from agents.database import DatabaseAgent, DatabaseConfig
    from skills.coach.messages import history_from_reply
    from agents.runtime.memory_bus import MemoryBus

    play_session(store, "Alice", DAY1, memory_score=4)
    play_session(store, "Alice", DAY2, memory_score=2)
    agent = DatabaseAgent(MemoryBus("hist"), None, DatabaseConfig())
    agent.store = store
    reply = asyncio.run(agent.history(HistoryRequest(request_id="r", user="Alice")))
    h = history_from_reply(reply)
    assert h.last_session["memory_max"] == 2 and h.high_scores["memory"] == 4
    assert h.last_session["total_exercises"] == 2 + 1  # two Workout completions, one correct Memory gesture
    assert h.last_workout_completion_s == pytest.approx(2.5)
