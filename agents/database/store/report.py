"""``hearth coach history --user NAME``: a user's progress across sessions (seed §4.4 "reporting user
performance and progress"), as a table for people or one JSON document with ``--json``."""
from __future__ import annotations

import json as _json
import os
import sqlite3
import sys
from typing import IO

from agents.database.store.history import Progress, SessionReport
from agents.database.store.paths import DATABASE_NAME, DataDirError, data_dir as resolve_data_dir
from agents.database.store.records import DatabaseDamagedError, StoreError, UnknownUserError
from agents.database.store.schema import SchemaVersionError
from agents.database.store.sqlite_store import Store

_GAME_LETTERS = {"workout": "W", "sequence": "S", "imitation": "I", "memory": "M"}


def print_history(user: str, data_dir: str | os.PathLike[str] | None = None, json: bool = False, *,
                  out: IO[str] | None = None, err: IO[str] | None = None) -> int:
    """Print ``user``'s progress from the database in the data folder; returns the exit status.

    0 on success; 1 when there is no database or no such user; 2 when SQLite reports the database
    damaged (the reason, one line, goes to ``err``). With ``json=True`` ``out`` receives exactly one JSON document.
    """
    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    try:
        folder = resolve_data_dir(data_dir, create=False)
    except DataDirError as exc:
        print(f"error: {exc}", file=err)
        return 1
    db = folder / DATABASE_NAME
    if not db.exists():
        print(f"error: no database at {db}: no sessions have been recorded there yet", file=err)
        return 1
    try:
        with Store.open(db) as store:
            progress = store.progress(user)
    except UnknownUserError:
        print(f"error: no user named {user!r} in {db}", file=err)
        return 1
    except DatabaseDamagedError as exc:
        print(f"error: {exc}", file=err)
        return 2
    except sqlite3.DatabaseError as exc:  # damage quick_check did not see, found while reading
        print(f"error: the database {db} is damaged (SQLite: {exc}); move it aside or restore a backup", file=err)
        return 2
    except (StoreError, SchemaVersionError) as exc:
        print(f"error: {exc}", file=err)
        return 1
    print(f"read {db}", file=err)
    if json:
        doc = {"database": str(db), **progress.to_dict()}
        out.write(_json.dumps(doc, indent=2) + "\n")
    else:
        out.write(format_progress(progress))
    return 0


def _fmt(value: float | int | None, spec: str = "") -> str:
    return "-" if value is None else format(value, spec)


def _row(r: SessionReport) -> list[str]:
    minutes = None if r.duration_s is None else r.duration_s / 60.0
    games = "".join(_GAME_LETTERS.get(g, "?") for g in r.games) or "-"
    return [str(r.index), r.started_at[:10], _fmt(minutes, ".1f") + ("" if r.finished else "*"), games,
            str(r.total_exercises), str(r.failures), str(r.prompts), _fmt(r.feedback_pct, ".0f"),
            _fmt(r.workout_mean_completion_s, ".1f"), f"{r.sequences}/{r.sequence_pairs}", _fmt(r.memory_max),
            f"{r.breaks_taken}/{r.breaks_offered}"]


_HEADER = ["#", "date", "min", "games", "exercises", "failed", "prompts", "feedback%", "workout s",
           "seq/pairs", "memory", "breaks"]


def format_progress(progress: Progress) -> str:
    """A plain-text table: one row per session, then a legend."""
    s = progress.sessions
    lines = [f"{progress.user}: {len(s)} session{'s' if len(s) != 1 else ''}"
             + (f", {s[0].started_at[:10]} to {s[-1].started_at[:10]}" if s else "")]
    if progress.high_scores:
        lines.append("high scores: " + ", ".join(f"{g} {v}" for g, v in sorted(progress.high_scores.items())))
    rows = [_HEADER] + [_row(r) for r in s]
    widths = [max(len(row[i]) for row in rows) for i in range(len(_HEADER))]
    lines.append("")
    lines += ["  ".join(cell.rjust(w) if i != 3 else cell.ljust(w) for i, (cell, w) in enumerate(zip(row, widths)))
              .rstrip() for row in rows]
    lines += ["", "games: W workout, S sequence, I imitation, M memory; * session did not end normally;",
              "exercises: completed (Workout, Sequence, correct Memory gestures); workout s: mean seconds",
              "from demonstration to completion; breaks: taken/offered"]
    return "\n".join(lines) + "\n"
