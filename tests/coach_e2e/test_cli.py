"""``hearth coach`` and ``hearth coach history`` as a user runs them (subprocesses)."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest


def hearth(*args: str, env_data: str | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    if env_data is not None:
        env["HEARTH_DATA"] = env_data
    return subprocess.run([sys.executable, "-m", "agents", *args], capture_output=True, text=True, env=env,
                          timeout=120)


@pytest.mark.slow
def test_coach_json_prints_one_document_and_history_reads_it_back(tmp_path):
    data = str(tmp_path / "d")
    run = hearth("coach", "--user", "Eve", "--minutes", "2", "--seed", "1", "--perception", "direct", "--json",
                 "--data", data)
    assert run.returncode == 0, run.stderr[-2000:]
    doc = json.loads(run.stdout)  # the whole of stdout is one JSON document
    assert doc["user"] == "Eve" and doc["perception"] == "direct"
    assert doc["database"].startswith(data) and os.path.exists(doc["database"])
    assert {"workout", "sequence", "memory", "imitation", "session"} <= set(doc["measures"])
    assert "robot says: " in run.stderr and "robot shows: " in run.stderr, "the transcript goes to stderr"

    hist = hearth("coach", "history", "--user", "Eve", "--json", env_data=data)  # $HEARTH_DATA, no --data
    assert hist.returncode == 0, hist.stderr
    progress = json.loads(hist.stdout)
    assert progress["user"] == "Eve" and len(progress["sessions"]) == 1
    assert progress["sessions"][0]["total_exercises"] == doc["measures"]["session"]["total_exercises"]

    table = hearth("coach", "history", "--user", "Eve", "--data", data)
    assert table.returncode == 0 and table.stdout.startswith("Eve: 1 session")


@pytest.mark.slow
def test_bad_arguments_and_unknown_users_fail_with_a_reason(tmp_path):
    bad = hearth("coach", "--user", "Eve", "--minutes", "0", "--data", str(tmp_path))
    assert bad.returncode == 2 and "minutes" in bad.stderr and bad.stdout == ""
    unknown = hearth("coach", "history", "--user", "Nobody", "--data", str(tmp_path))
    assert unknown.returncode == 1 and "no database" in unknown.stderr


@pytest.mark.slow
def test_an_unusable_data_folder_or_database_is_reported_not_a_traceback(tmp_path):
    a_file = tmp_path / "file"
    a_file.write_text("x")
    not_folder = hearth("coach", "--user", "Eve", "--minutes", "2", "--perception", "direct", "--data", str(a_file))
    assert not_folder.returncode == 2 and "not a folder" in not_folder.stderr
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "hearth.sqlite3").write_text("not sqlite at all " * 100)
    junk = hearth("coach", "--user", "Eve", "--minutes", "2", "--perception", "direct",
                  "--data", str(tmp_path / "junk"))
    assert junk.returncode == 2 and "database" in junk.stderr and "Traceback" not in junk.stderr


def _damage_a_page(path) -> None:
    """Overwrite most of one inner page of a real SQLite file (its header stays intact)."""
    import sqlite3

    conn = sqlite3.connect(path)
    page = conn.execute("PRAGMA page_size").fetchone()[0]
    conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    conn.close()
    assert os.path.getsize(path) >= 4 * page
    with open(path, "r+b") as f:
        f.seek(2 * page + 8)
        f.write(b"\xff" * (page - 16))


@pytest.mark.slow
def test_a_database_damaged_inside_a_page_stops_coach_and_history_with_one_line(tmp_path):
    data = str(tmp_path / "d")
    first = hearth("coach", "--user", "Dee", "--minutes", "2", "--seed", "3", "--perception", "direct",
                   "--data", data)
    assert first.returncode == 0, first.stderr[-2000:]
    db = os.path.join(data, "hearth.sqlite3")
    _damage_a_page(db)
    run = hearth("coach", "--user", "Dee", "--minutes", "2", "--seed", "3", "--perception", "direct", "--data", data)
    assert run.returncode == 2 and run.stdout == ""
    lines = [ln for ln in run.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "damaged" in lines[0] and "no session was run" in lines[0], run.stderr
    assert "Traceback" not in run.stderr and "stored" not in run.stderr
    hist = hearth("coach", "history", "--user", "Dee", "--data", data)
    assert hist.returncode == 2 and hist.stdout == ""
    lines = [ln for ln in hist.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "damaged" in lines[0] and "Traceback" not in hist.stderr


@pytest.mark.slow
def test_without_a_seed_each_session_draws_its_own_and_can_be_replayed(tmp_path):
    docs = []
    for name in ("Ann", "Ben"):  # two new users, no --seed
        run = hearth("coach", "--user", name, "--minutes", "3", "--perception", "direct", "--json",
                     "--data", str(tmp_path / name))
        assert run.returncode == 0, run.stderr[-2000:]
        doc = json.loads(run.stdout)
        assert doc["seed_drawn"] and f"seed {doc['seed']}" in run.stderr and "--seed" in run.stderr
        docs.append((doc, run.stderr))
    (a, a_err), (b, b_err) = docs
    assert a["seed"] != b["seed"]
    transcript = lambda err: [ln.split("  ", 1)[1] for ln in err.splitlines() if "robot " in ln]  # noqa: E731
    assert transcript(a_err)[1:] != transcript(b_err)[1:], "two new users get different sessions"
    again = hearth("coach", "--user", "Ann", "--minutes", "3", "--perception", "direct", "--json",
                   "--seed", str(a["seed"]), "--data", str(tmp_path / "Ann2"))
    assert again.returncode == 0
    replay = json.loads(again.stdout)
    assert not replay["seed_drawn"] and replay["measures"]["session"] == a["measures"]["session"]
    assert transcript(again.stderr) == transcript(a_err), "the stored seed replays the session"
    import sqlite3
    conn = sqlite3.connect(a["database"])
    config = conn.execute("SELECT config_json FROM sessions").fetchone()[0]
    assert json.loads(config)["seed"] == a["seed"], "the seed is stored with the session"


@pytest.mark.slow
def test_user_events_drive_the_simulated_person_and_json_reports_safety(tmp_path):
    run = hearth("coach", "--user", "Fay", "--minutes", "6", "--seed", "5", "--perception", "direct", "--json",
                 "--user-events", "freeze@60-200,press:break@260", "--data", str(tmp_path))
    assert run.returncode == 0, run.stderr[-2000:]
    doc = json.loads(run.stdout)
    safety = doc["safety"]
    assert safety["check_ins"] >= 1 and safety["alerts"] == 1 and safety["alert_reasons"] == ["no_response"]
    assert 0.0 < safety["first_check_in_after_s"] <= 40.0
    assert "ALERT for Fay" in run.stderr and "Are you all right? Press Yes" in run.stderr
    assert doc["measures"]["session"]["break_button"] == 1
    assert 0.0 <= doc["speech"]["exact_repeat_fraction"] <= 0.15
    assert "exact_repeat_fraction" in run.stderr.splitlines()[-4] or "exact_repeat_fraction" in run.stderr
    bad = hearth("coach", "--user", "Fay", "--user-events", "jump@3", "--data", str(tmp_path))
    assert bad.returncode == 2 and "bad user event 'jump@3'" in bad.stderr and "Traceback" not in bad.stderr
