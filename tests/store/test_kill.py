"""Kill safety: a writer SIGKILLed at random moments never loses a committed record or corrupts the file."""
from __future__ import annotations

import random
import signal
import sqlite3
import subprocess
import sys
import textwrap


from agents.database.store import Store

# The child prints "<session> <event id>" only after record() returned, i.e. after COMMIT.
CHILD = textwrap.dedent("""
    import sys
    from agents.database.store import Store
    store = Store.open(sys.argv[1])
    sid = store.start_session(sys.argv[2], condition="relational")
    print("session", sid, flush=True)
    store.record(sid, "game_start", 0.0, {"game": "workout"})
    n = 0
    while True:
        n += 1
        eid = store.record(sid, "exercise", float(n), {"game": "workout", "gesture": f"g{n}",
                                                      "outcome": "success", "completion_s": 1.5, "n": n})
        print(sid, eid, flush=True)
""")


def _note(line: str, committed: set[int], sessions: list[int]) -> bool:
    """Record one child line; True if it reports a committed exercise."""
    fields = line.split()
    if len(fields) != 2:
        return False  # a line cut short by the kill is not a report
    if fields[0] == "session":
        sessions.append(int(fields[1]))
        return False
    committed.add(int(fields[1]))
    return True


def test_sigkill_at_random_moments_keeps_every_committed_record(tmp_path):
    db = tmp_path / "hearth.sqlite3"
    rng = random.Random(20141)
    committed: set[int] = set()
    sessions: list[int] = []
    runs = 10
    for run in range(runs):
        child = subprocess.Popen([sys.executable, "-c", CHILD, str(db), f"user{run % 2}"],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # Let it commit a random number of records (none on the first run: killed while it creates the
        # schema or the session), then kill it while it keeps writing.
        wanted = 0 if run == 0 else rng.randint(1, 200)
        seen = 0
        while seen < wanted:
            line = child.stdout.readline()
            if not line:
                break
            seen += _note(line, committed, sessions)
        child.send_signal(signal.SIGKILL)
        rest, err = child.communicate(timeout=30)
        assert child.returncode == -signal.SIGKILL, err
        for line in rest.splitlines():  # printed before death, so committed too
            _note(line, committed, sessions)
    conn = sqlite3.connect(db)
    try:
        assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        stored = {r[0] for r in conn.execute("SELECT id FROM events WHERE kind = 'exercise'")}
        assert committed <= stored, f"lost committed records: {sorted(committed - stored)[:10]}"
        # Beyond the reported ones, only the record in flight at each kill may have landed.
        assert len(stored - committed) <= runs
        assert conn.execute("SELECT COUNT(*) FROM exercises").fetchone()[0] == len(stored)
        assert {r[0] for r in conn.execute("SELECT id FROM sessions")} >= set(sessions)
    finally:
        conn.close()
    assert len(committed) > 100 and len(sessions) >= runs - 1
    with Store.open(db) as store:  # the store itself still opens and reads it
        assert store.integrity_check() == "ok"
        assert sum(store.history(f"user{u}").sessions_count for u in (0, 1)) >= len(sessions)
