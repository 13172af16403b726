"""``hearth bench vision --session``: the timed camera session row (the timing itself is not asserted)."""
from __future__ import annotations

import pytest

from agents.tools.bench import vision_session


@pytest.mark.slow
def test_session_row_times_both_sessions_of_the_same_camera_run(monkeypatch):
    calls = []
    real = vision_session.timed_session

    def spy(minutes, overlap, seed=vision_session.SESSION_SEED):
        calls.append(overlap)
        return real(minutes, overlap, seed)

    monkeypatch.setattr(vision_session, "timed_session", spy)
    (row,) = vision_session.rows(1.0)
    assert calls == [False, True]  # the baseline in turn on one thread, then ours overlapped
    assert row["name"] == "camera_session_wall_s" and row["better"] == "lower"
    assert row["target"] == pytest.approx(3.0)  # 60 s per 20 minutes
    assert row["ours"] > 0 and row["baseline"] > 0 and row["ratio"] == pytest.approx(row["ours"] / row["baseline"])
    assert row["cpu_s"] > 0 and row["baseline_cpu_s"] > 0
    assert row["frames"] > 0 and row["perceived"] >= row["frames"] - 1  # every frame but the last in flight
    assert len(row["load_before"]) == 3 and len(row["load_after"]) == 3


def test_a_failing_session_is_reported_with_its_last_error_line(monkeypatch):
    class Failed:
        returncode = 1
        stderr = "Traceback...\nValueError: minutes must be within 1..180, got 0.1\n"

    monkeypatch.setattr(vision_session.subprocess, "run", lambda *a, **k: Failed())
    with pytest.raises(RuntimeError, match="minutes must be within"):
        vision_session.timed_session(0.1, overlap=True)
