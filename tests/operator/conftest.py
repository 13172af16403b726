"""Shared helpers for the operator tests: a recorded coach session, free ports, fake agents."""
from __future__ import annotations

from datetime import datetime, timezone
from pathlib import Path

from agents.database.store import Store
from agents.runtime.ports import free_port

DAY1 = datetime(2026, 12, 1, 10, 0, tzinfo=timezone.utc)




def record_alice_session(db: Path) -> None:
    """One finished session for Alice: a Workout game with two completed gestures, and a Memory
    round whose score 4 is her high score."""
    with Store.open(db, now=lambda: DAY1) as s:
        sid = s.start_session("Alice", condition="relational", game_selection="schedule", embodiment="physical")
        s.record(sid, "game_start", 5.0, {"game": "workout"})
        for i in range(2):
            s.record(sid, "exercise", 10.0 + 5 * i, {"game": "workout", "gesture": f"g{i}", "outcome": "success",
                                                      "completion_s": 3.0 + i})
        s.record(sid, "game_end", 60.0, {"game": "workout"})
        s.record(sid, "game_start", 61.0, {"game": "memory"})
        s.record(sid, "memory_round", 90.0, {"score": 4})
        s.record(sid, "high_score", 90.0, {"game": "memory", "score": 4})
        s.record(sid, "game_end", 120.0, {"game": "memory"})
        s.end_session(sid, 300.0, {"exercises": 2, "next_session": "Thursday"})
