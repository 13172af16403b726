"""``hearth coach history``: a user's progress printed as a table or one JSON document."""
from __future__ import annotations

import io
import json
from datetime import datetime, timedelta, timezone

from agents.database.store import DATABASE_NAME, Store
from agents.database.store.report import print_history

DAY1 = datetime(2026, 12, 1, 10, 0, tzinfo=timezone.utc)


def _two_sessions(folder):
    with Store.open(folder / DATABASE_NAME) as s:
        for k, score in enumerate((4, 7)):
            sid = s.start_session("Alice", condition="relational", started_at=DAY1 + timedelta(days=2 * k))
            s.record(sid, "game_start", 5.0, {"game": "workout"})
            for i in range(3 + k):
                s.record(sid, "exercise", 10.0 + i, {"game": "workout", "gesture": "g", "outcome": "success",
                                                     "completion_s": 3.0, "feedback": 0})
            s.record(sid, "game_end", 60.0, {"game": "workout"})
            s.record(sid, "game_start", 61.0, {"game": "memory"})
            s.record(sid, "memory_round", 90.0, {"score": score})
            s.record(sid, "high_score", 90.0, {"game": "memory", "score": score})
            if k == 0:
                s.end_session(sid, 1200.0, {"exercises": 3, "breaks": 0})


def _run(user, folder, as_json=False):
    out, err = io.StringIO(), io.StringIO()
    code = print_history(user, folder, json=as_json, out=out, err=err)
    return code, out.getvalue(), err.getvalue()


def test_table_has_one_row_per_session(tmp_path):
    _two_sessions(tmp_path)
    code, out, err = _run("alice", tmp_path)
    assert code == 0 and str(tmp_path / DATABASE_NAME) in err
    lines = out.splitlines()
    assert lines[0] == "Alice: 2 sessions, 2026-12-01 to 2026-12-03"
    assert lines[1] == "high scores: memory 7"
    rows = [line.split() for line in lines if line.strip()[:1].isdigit()]
    assert [r[:5] for r in rows] == [["1", "2026-12-01", "20.0", "WM", "3"], ["2", "2026-12-03", "-*", "WM", "4"]]
    assert [r[10] for r in rows] == ["4", "7"]  # Memory best per session


def test_json_is_exactly_one_document(tmp_path):
    _two_sessions(tmp_path)
    code, out, _ = _run("Alice", tmp_path, as_json=True)
    doc = json.loads(out)
    assert code == 0 and doc["user"] == "Alice" and doc["database"] == str(tmp_path / DATABASE_NAME)
    assert [s["exercises_completed"] for s in doc["sessions"]] == [3, 4]
    assert doc["high_scores"] == {"memory": 7}


def test_unknown_user_and_missing_database_exit_1_with_a_reason(tmp_path):
    code, out, err = _run("Alice", tmp_path / "empty")
    assert code == 1 and out == "" and "no database" in err
    assert not (tmp_path / "empty").exists()  # reading never creates the folder
    _two_sessions(tmp_path)
    code, out, err = _run("Bob", tmp_path)
    assert code == 1 and out == "" and "no user named 'Bob'" in err
