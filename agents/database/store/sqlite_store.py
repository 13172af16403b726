"""The coach's SQLite store: users, sessions, games, exercises, feedback, breaks, high scores (seed §4.4).

The seed's database module keeps "the date and time of previous sessions, exercise performance in each
of the exercise games, number of breaks taken, high scores" for continuity and progress reports
(seed-coach §5.2 item 6, §10). Durability: WAL journal, ``synchronous=FULL`` by default, and one
``BEGIN IMMEDIATE … COMMIT`` per record, so a kill at any moment loses at most the record being
written and never a committed one. Input is validated before the transaction opens
(:mod:`agents.database.store.records`), so bad input raises ``StoreError`` and writes nothing.
"""
from __future__ import annotations

import re
import sqlite3
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from agents.database.store import history as _history
from agents.database.store.history import Progress, UserHistory
from agents.database.store.records import (
    DatabaseDamagedError,
    StoreError,
    UnknownSessionError,
    check_record,
    check_time,
    to_json,
)
from agents.database.store.schema import migrate

_SYNC_MODES = ("OFF", "NORMAL", "FULL", "EXTRA")
_CONTROL = re.compile(r"[\x00-\x1f\x7f]")
MAX_NAME_LEN = 100


def _utc_now() -> datetime:
    return datetime.now(timezone.utc)


def iso(dt: datetime) -> str:
    """ISO-8601 UTC to the second; naive datetimes are rejected (their zone is unknown)."""
    if not isinstance(dt, datetime) or dt.tzinfo is None:
        raise StoreError(f"times must be timezone-aware datetimes, got {dt!r}")
    return dt.astimezone(timezone.utc).isoformat(timespec="seconds")


def check_user(name: Any) -> str:
    """A user's display name: a non-empty string without control characters, ≤ 100 characters."""
    if not isinstance(name, str):
        raise StoreError(f"user name must be a string, got {type(name).__name__}")
    name = " ".join(name.split())
    if not name or len(name) > MAX_NAME_LEN or _CONTROL.search(name):
        raise StoreError(f"user name must be 1..{MAX_NAME_LEN} printable characters, got {name!r}")
    return name


def _check_id(session_id: Any) -> int:
    if isinstance(session_id, bool) or not isinstance(session_id, int):
        raise StoreError(f"session_id must be an int, got {session_id!r}")
    return session_id


def _opt_str(value: Any, what: str) -> str | None:
    if value is not None and not isinstance(value, str):
        raise StoreError(f"{what} must be a string or None, got {value!r}")
    return value


class Store:
    """One open coach database. Thread-safe (one lock); use :meth:`open`, and close when done."""

    def __init__(self, conn: sqlite3.Connection, path: Path, now: Callable[[], datetime]) -> None:
        self._conn, self._path, self._now = conn, path, now
        self._lock = threading.RLock()

    @classmethod
    def open(cls, path: str | Path, *, synchronous: str = "FULL",
             now: Callable[[], datetime] | None = None) -> Store:
        """Open (creating and migrating as needed) the database at ``path``.

        Args:
            synchronous: SQLite's ``synchronous`` pragma. ``FULL`` also survives power loss; ``NORMAL``
                survives a killed process (WAL) and is faster.
            now: wall-clock source for session dates (default UTC now).

        Raises:
            StoreError: the file is not a SQLite database, or ``synchronous`` is unknown.
            SchemaVersionError: the database comes from a newer Hearth.
        """
        if synchronous.upper() not in _SYNC_MODES:
            raise StoreError(f"synchronous must be one of {_SYNC_MODES}, got {synchronous!r}")
        path = Path(path)
        if path.exists() and path.is_dir():
            raise StoreError(f"database path {path} is a folder")
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            conn = sqlite3.connect(str(path), isolation_level=None, check_same_thread=False, timeout=10.0)
        except (OSError, sqlite3.Error) as exc:
            raise StoreError(f"cannot open database {path}: {exc}") from None
        try:
            mode = conn.execute("PRAGMA journal_mode=WAL").fetchone()[0]
            if mode.lower() != "wal":
                raise StoreError(f"{path}: could not switch to WAL journaling (got {mode})")
            conn.execute(f"PRAGMA synchronous={synchronous.upper()}")
            conn.execute("PRAGMA foreign_keys=ON")
            verdict = " ".join(", ".join(row[0] for row in conn.execute("PRAGMA quick_check(5)")).split())
            if verdict != "ok":  # a page is damaged: refuse it rather than read half a history
                raise DatabaseDamagedError(f"the database {path} is damaged (SQLite: {verdict[:200]}); "
                                           "move it aside or restore a backup")
            migrate(conn)
        except DatabaseDamagedError:
            conn.close()
            raise
        except sqlite3.DatabaseError as exc:
            conn.close()
            if "malformed" in str(exc) or "corrupt" in str(exc):
                raise DatabaseDamagedError(f"the database {path} is damaged (SQLite: {' '.join(str(exc).split())}); "
                                           "move it aside or restore a backup") from None
            raise StoreError(f"{path} is not a usable Hearth database: {exc}") from None
        except BaseException:
            conn.close()
            raise
        return cls(conn, path, now or _utc_now)

    @property
    def path(self) -> Path:
        return self._path

    def close(self) -> None:
        with self._lock:
            self._conn.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @contextmanager
    def _transaction(self) -> Iterator[sqlite3.Connection]:
        with self._lock:
            self._conn.execute("BEGIN IMMEDIATE")
            try:
                yield self._conn
            except sqlite3.IntegrityError as exc:
                self._conn.execute("ROLLBACK")
                raise StoreError(f"rejected by the database: {exc}") from None
            except BaseException:
                self._conn.execute("ROLLBACK")
                raise
            self._conn.execute("COMMIT")

    def integrity_check(self) -> str:
        """SQLite's ``PRAGMA integrity_check`` verdict (``"ok"`` when healthy)."""
        with self._lock:
            return ", ".join(row[0] for row in self._conn.execute("PRAGMA integrity_check"))

    # ------------------------------------------------------------------ writes
    def start_session(self, user: str, *, condition: str | None = None, game_selection: str | None = None,
                      embodiment: str | None = None, schedule: Sequence[Any] = (),
                      config: Mapping[str, Any] | None = None, started_at: datetime | None = None,
                      key: str | None = None) -> int:
        """Register the user if new and open a session for them; returns the session id.

        ``key`` is the caller's own name for the session (unique), found again with :meth:`session_for_key`.
        """
        name = check_user(user)
        if key is not None and (not isinstance(key, str) or not key.strip()):
            raise StoreError(f"session key must be a non-empty string or None, got {key!r}")
        fields = {k: _opt_str(v, k) for k, v in
                  (("condition", condition), ("game_selection", game_selection), ("embodiment", embodiment))}
        if isinstance(schedule, (str, bytes)) or not isinstance(schedule, Sequence):
            raise StoreError(f"schedule must be a sequence, got {type(schedule).__name__}")
        if config is not None and not isinstance(config, Mapping):
            raise StoreError(f"config must be a mapping, got {type(config).__name__}")
        schedule_json = to_json(list(schedule), "schedule")
        config_json = to_json(dict(config or {}), "config")
        start = iso(started_at if started_at is not None else self._now())
        with self._transaction() as c:
            c.execute("INSERT INTO users(name, created_at) VALUES (?, ?) ON CONFLICT(name) DO NOTHING",
                      (name, start))
            user_id = c.execute("SELECT id FROM users WHERE name = ?", (name,)).fetchone()[0]
            if key is not None and c.execute("SELECT 1 FROM sessions WHERE key = ?", (key,)).fetchone():
                raise StoreError(f"a session with key {key!r} already exists")
            cur = c.execute(
                "INSERT INTO sessions(user_id, key, started_at, condition, game_selection, embodiment,"
                " schedule_json, config_json) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                (user_id, key, start, fields["condition"], fields["game_selection"], fields["embodiment"],
                 schedule_json, config_json))
            return int(cur.lastrowid)

    def record(self, session_id: int, kind: str, t_s: float, data: Mapping[str, Any] | None = None) -> int:
        """Store one coach ``Record`` (kind, session time, data) in one transaction; returns its event id.

        Raises:
            StoreError: unknown kind, bad fields, or the session has already ended.
            UnknownSessionError: no such session.
        """
        session_id = _check_id(session_id)
        t = check_time(t_s)
        fields = check_record(kind, {} if data is None else data)
        with self._transaction() as c:
            row = c.execute("SELECT user_id, started_at, duration_s FROM sessions WHERE id = ?",
                            (session_id,)).fetchone()
            if row is None:
                raise UnknownSessionError(f"no session with id {session_id}")
            user_id, _started_at, ended = row
            if ended is not None:
                raise StoreError(f"session {session_id} has already ended; cannot record {kind}")
            cur = c.execute("INSERT INTO events(session_id, t_s, kind, data_json) VALUES (?, ?, ?, ?)",
                            (session_id, t, kind, to_json(fields, kind)))
            # Calendar times are wall-clock times, like started_at (a session on a virtual clock
            # runs its 20 minutes in seconds; started_at + t_s would be a time that never was).
            at = iso(self._now())
            _WRITERS[kind](c, session_id, user_id, t, at, fields)
            return int(cur.lastrowid)

    def end_session(self, session_id: int, t_s: float, data: Mapping[str, Any] | None = None) -> int:
        """Shorthand for ``record(session_id, "session_end", t_s, data)``."""
        return self.record(session_id, "session_end", t_s, data)

    def save_summary(self, session_id: int, summary: Mapping[str, Any]) -> None:
        """Keep the coach's end-of-session measures (``SessionEnded.summary``) with the session."""
        session_id = _check_id(session_id)
        if not isinstance(summary, Mapping):
            raise StoreError(f"summary must be a mapping, got {type(summary).__name__}")
        text = to_json(dict(summary), "summary")
        with self._transaction() as c:
            if c.execute("UPDATE sessions SET summary_json = ? WHERE id = ?", (text, session_id)).rowcount != 1:
                raise UnknownSessionError(f"no session with id {session_id}")

    # ------------------------------------------------------------------ reads
    def session_for_key(self, key: str) -> int | None:
        """The id of the session started with ``key``, or ``None``."""
        with self._lock:
            row = self._conn.execute("SELECT id FROM sessions WHERE key = ?", (key,)).fetchone()
        return None if row is None else int(row[0])

    def users(self) -> list[str]:
        with self._lock:
            return [r[0] for r in self._conn.execute("SELECT name FROM users ORDER BY name")]

    def history(self, user: str, *, exclude_session: int | None = None) -> UserHistory:
        """What the coach needs for continuity; an unknown user gets an empty history (``known=False``)."""
        name = check_user(user)
        if exclude_session is not None:
            _check_id(exclude_session)
        with self._lock:
            return _history.user_history(self._conn, name, exclude_session)

    def progress(self, user: str) -> Progress:
        """Per-session measures across all of a user's sessions (raises ``UnknownUserError``)."""
        with self._lock:
            return _history.progress(self._conn, check_user(user))


# --------------------------------------------------------------------- per-kind writers
def _open_game(c: sqlite3.Connection, session_id: int, game: str | None) -> int | None:
    if game is None:
        row = c.execute("SELECT id FROM games WHERE session_id = ? AND end_s IS NULL ORDER BY id DESC LIMIT 1",
                        (session_id,)).fetchone()
    else:
        row = c.execute("SELECT id FROM games WHERE session_id = ? AND game = ? AND end_s IS NULL"
                        " ORDER BY id DESC LIMIT 1", (session_id, game)).fetchone()
    return None if row is None else int(row[0])


def _game_start(c, sid, uid, t, at, d):
    c.execute("INSERT INTO games(session_id, game, start_s, planned_s, chosen_by, first_time)"
              " VALUES (?, ?, ?, ?, ?, ?)",
              (sid, d["game"], t, d.get("planned_s"), d.get("chosen_by"), d.get("first_time")))


def _game_end(c, sid, uid, t, at, d):
    game_id = _open_game(c, sid, d["game"])
    if game_id is None:
        raise StoreError(f"game_end for {d['game']!r} but no {d['game']!r} game is open in session {sid}")
    c.execute("UPDATE games SET end_s = ?, active_s = ? WHERE id = ?", (t, d.get("active_s"), game_id))


def _exercise(c, sid, uid, t, at, d):
    c.execute("INSERT INTO exercises(session_id, game_id, game, gesture, position, t_s, start_s, completion_s,"
              " outcome, feedback, prompts) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
              (sid, _open_game(c, sid, d["game"]), d["game"], d["gesture"], d.get("position"), t,
               d.get("t_start"), d.get("completion_s"), d["outcome"], int(d.get("feedback") or 0),
               int(d.get("prompts") or 0)))


def _feedback(c, sid, uid, t, at, d):
    c.execute("INSERT INTO feedback(session_id, game_id, t_s, game, category, text) VALUES (?, ?, ?, ?, ?, ?)",
              (sid, _open_game(c, sid, d.get("game")), t, d.get("game"), d["category"], d["text"]))


def _memory_attempt(c, sid, uid, t, at, d):
    c.execute("INSERT INTO memory_attempts(session_id, game_id, t_s, position, correct, interval_s, gesture, shown)"
              " VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
              (sid, _open_game(c, sid, "memory"), t, d.get("position"), int(d["correct"]), d.get("interval_s"),
               d.get("gesture"), d.get("shown")))


def _memory_round(c, sid, uid, t, at, d):
    c.execute("INSERT INTO memory_rounds(session_id, game_id, t_s, shown, score, helped) VALUES (?, ?, ?, ?, ?, ?)",
              (sid, _open_game(c, sid, "memory"), t, d.get("shown"), d["score"],
               None if d.get("helped") is None else int(d["helped"])))


def _high_score(c, sid, uid, t, at, d):
    c.execute("INSERT INTO high_scores(user_id, game, score, session_id, achieved_at) VALUES (?, ?, ?, ?, ?)"
              " ON CONFLICT(user_id, game) DO UPDATE SET score = excluded.score, session_id = excluded.session_id,"
              " achieved_at = excluded.achieved_at WHERE excluded.score > high_scores.score",
              (uid, d["game"], d["score"], sid, at))


def _break_offer(c, sid, uid, t, at, d):
    c.execute("INSERT INTO breaks(session_id, t_s, kind, accepted) VALUES (?, ?, 'offer', ?)",
              (sid, t, int(d["accepted"])))


def _break(c, sid, uid, t, at, d):
    c.execute("INSERT INTO breaks(session_id, t_s, kind, requested_by, duration_s) VALUES (?, ?, 'break', ?, ?)",
              (sid, t, d.get("requested_by"), d.get("duration_s")))


def _session_end(c, sid, uid, t, at, d):
    c.execute("UPDATE sessions SET ended_at = ?, duration_s = ?, exercises = ?, breaks = ?,"
              " next_session = COALESCE(?, next_session) WHERE id = ?",
              (at, t, d.get("exercises"), d.get("breaks"), d.get("next_session"), sid))
    c.execute("UPDATE games SET end_s = ? WHERE session_id = ? AND end_s IS NULL", (t, sid))


def _event_only(c, sid, uid, t, at, d):
    """Kept in ``events`` only (sequence pairs, choices): counted from there."""


_WRITERS: dict[str, Callable[..., None]] = {
    "game_start": _game_start, "game_end": _game_end, "exercise": _exercise, "feedback": _feedback,
    "sequence_pair": _event_only, "sequence_done": _event_only, "memory_attempt": _memory_attempt,
    "memory_round": _memory_round, "high_score": _high_score, "break_offer": _break_offer,
    "break": _break, "choice": _event_only, "session_end": _session_end,
    "check_in": _event_only, "check_in_answer": _event_only, "alert": _event_only,
}
