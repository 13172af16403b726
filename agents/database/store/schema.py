"""The coach database schema and its migrations, versioned with ``PRAGMA user_version`` (seed-coach §10).

``MIGRATIONS[i]`` turns a version-``i`` database into version ``i + 1``; each runs in one
transaction together with the version bump, so a kill mid-migration leaves the old version intact.
Times: ``*_at`` columns are ISO-8601 UTC wall times; ``*_s`` columns are seconds on the session clock
(0 at session start, virtual or wall).
"""
from __future__ import annotations

import sqlite3

_V1 = """
CREATE TABLE users (
    id          INTEGER PRIMARY KEY,
    name        TEXT NOT NULL UNIQUE COLLATE NOCASE CHECK (length(trim(name)) > 0),
    created_at  TEXT NOT NULL
);
CREATE TABLE sessions (
    id              INTEGER PRIMARY KEY,
    user_id         INTEGER NOT NULL REFERENCES users(id),
    key             TEXT UNIQUE,       -- the coach's own session id (bus records carry it)
    started_at      TEXT NOT NULL,
    ended_at        TEXT,
    duration_s      REAL CHECK (duration_s IS NULL OR duration_s >= 0),
    condition       TEXT,              -- relational | plain (Study 1)
    game_selection  TEXT,              -- schedule | random | user_choice | fixed_cycle (Study 2)
    embodiment      TEXT,              -- physical | virtual (ch. 6)
    schedule_json   TEXT NOT NULL DEFAULT '[]',
    config_json     TEXT NOT NULL DEFAULT '{}',
    exercises       INTEGER,           -- total exercises completed (session_end)
    breaks          INTEGER,           -- breaks taken (session_end)
    next_session    TEXT,              -- planned next session, for the farewell
    summary_json    TEXT               -- the coach's end-of-session measures (Table 6.3)
);
CREATE INDEX sessions_by_user ON sessions(user_id, id);
CREATE TABLE games (
    id          INTEGER PRIMARY KEY,
    session_id  INTEGER NOT NULL REFERENCES sessions(id),
    game        TEXT NOT NULL,
    start_s     REAL NOT NULL,
    end_s       REAL,
    active_s    REAL,
    planned_s   REAL,
    chosen_by   TEXT,
    first_time  INTEGER
);
CREATE INDEX games_by_session ON games(session_id, id);
CREATE TABLE exercises (
    id            INTEGER PRIMARY KEY,
    session_id    INTEGER NOT NULL REFERENCES sessions(id),
    game_id       INTEGER REFERENCES games(id),
    game          TEXT NOT NULL,
    gesture       TEXT NOT NULL,
    position      INTEGER,
    t_s           REAL NOT NULL,     -- when it was recorded
    start_s       REAL,              -- when the robot demonstrated it
    completion_s  REAL,              -- demonstration to success, NULL unless succeeded
    outcome       TEXT NOT NULL,     -- success | fail | ...
    feedback      INTEGER NOT NULL DEFAULT 0 CHECK (feedback >= 0),  -- corrective comments given
    prompts       INTEGER NOT NULL DEFAULT 0 CHECK (prompts >= 0)    -- movement prompts given
);
CREATE INDEX exercises_by_session ON exercises(session_id);
CREATE TABLE memory_attempts (
    id          INTEGER PRIMARY KEY,
    session_id  INTEGER NOT NULL REFERENCES sessions(id),
    game_id     INTEGER REFERENCES games(id),
    t_s         REAL NOT NULL,
    position    INTEGER,
    correct     INTEGER NOT NULL,
    interval_s  REAL,
    gesture     TEXT,
    shown       INTEGER
);
CREATE TABLE memory_rounds (
    id          INTEGER PRIMARY KEY,
    session_id  INTEGER NOT NULL REFERENCES sessions(id),
    game_id     INTEGER REFERENCES games(id),
    t_s         REAL NOT NULL,
    shown       INTEGER,
    score       INTEGER NOT NULL,
    helped      INTEGER
);
CREATE TABLE feedback (
    id          INTEGER PRIMARY KEY,
    session_id  INTEGER NOT NULL REFERENCES sessions(id),
    game_id     INTEGER REFERENCES games(id),
    t_s         REAL NOT NULL,
    game        TEXT,
    category    TEXT NOT NULL,
    text        TEXT NOT NULL
);
CREATE INDEX feedback_by_session ON feedback(session_id);
CREATE TABLE breaks (
    id            INTEGER PRIMARY KEY,
    session_id    INTEGER NOT NULL REFERENCES sessions(id),
    t_s           REAL NOT NULL,
    kind          TEXT NOT NULL CHECK (kind IN ('offer', 'break')),
    accepted      INTEGER,            -- offers: did the user say yes
    requested_by  TEXT,               -- breaks: offer | button
    duration_s    REAL
);
CREATE TABLE high_scores (
    user_id      INTEGER NOT NULL REFERENCES users(id),
    game         TEXT NOT NULL,
    score        INTEGER NOT NULL,
    session_id   INTEGER REFERENCES sessions(id),
    achieved_at  TEXT NOT NULL,
    PRIMARY KEY (user_id, game)
);
CREATE TABLE events (                 -- every record as the coach sent it, in order
    id          INTEGER PRIMARY KEY,
    session_id  INTEGER NOT NULL REFERENCES sessions(id),
    t_s         REAL NOT NULL,
    kind        TEXT NOT NULL,
    data_json   TEXT NOT NULL
);
CREATE INDEX events_by_session ON events(session_id, kind);
"""

MIGRATIONS: tuple[str, ...] = (_V1,)
LATEST_VERSION = len(MIGRATIONS)


class SchemaVersionError(RuntimeError):
    """The database was written by a newer Hearth than this one."""


def statements(script: str) -> list[str]:
    """Split a DDL script into statements (ours hold no ';' inside literals), dropping comments."""
    lines = [line.split("--", 1)[0] for line in script.splitlines()]
    return [s.strip() for s in "\n".join(lines).split(";") if s.strip()]


def migrate(conn: sqlite3.Connection, migrations: tuple[str, ...] = MIGRATIONS) -> int:
    """Bring the database to the latest version, one transaction per step; return the version.

    ``conn`` must be in autocommit mode (``isolation_level=None``).
    """
    while True:
        conn.execute("BEGIN IMMEDIATE")  # read and bump the version under one write lock
        try:
            version = conn.execute("PRAGMA user_version").fetchone()[0]
            if version > len(migrations):
                raise SchemaVersionError(f"database schema version {version} is newer than this Hearth "
                                         f"understands ({len(migrations)})")
            if version == len(migrations):
                conn.execute("COMMIT")
                return version
            for stmt in statements(migrations[version]):
                conn.execute(stmt)
            conn.execute(f"PRAGMA user_version = {int(version) + 1}")
            conn.execute("COMMIT")
        except BaseException:
            conn.execute("ROLLBACK")
            raise
