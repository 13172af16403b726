"""Reading a user's past back: continuity facts and per-session progress (seed-coach §3.5, §9.1, §10).

Measures follow seed-coach §9.1 and the coach's own ``skills.coach.measures`` definitions: gestures
given are those that ended in success or failure (not interrupted ones); completion time is
demonstration to success; seconds per exercise is Workout active time over Workout completions;
feedback percentage is the share of Workout and Sequence gestures that needed correction; movement
prompts are ``prompt`` feedback; total exercises are Workout and Sequence completions plus correct
Memory gestures; Memory's score is the best round; breaks taken are rests actually taken.
"""
from __future__ import annotations

import json
import sqlite3
from dataclasses import asdict, dataclass, field
from datetime import datetime
from typing import Any, Mapping

from agents.database.store.records import UnknownUserError

SUCCESS, FAIL = "success", "fail"
FEEDBACK_GAMES = ("workout", "sequence")


@dataclass(frozen=True)
class SessionReport:
    """One session's measures, computed from its records."""

    session_id: int
    index: int  # 1-based among the user's sessions
    started_at: str  # ISO-8601 UTC
    ended_at: str | None  # None: never ended (interrupted)
    duration_s: float | None
    condition: str | None
    game_selection: str | None
    embodiment: str | None
    games: tuple[str, ...]  # in the order played
    exercises_given: int  # Workout and Sequence gestures that succeeded or failed
    exercises_completed: int  # of those, succeeded
    failures: int
    prompts: int  # movement prompts, all games
    feedback_pct: float | None  # % of Workout+Sequence gestures with corrective feedback
    workout_mean_completion_s: float | None
    workout_seconds_per_exercise: float | None
    sequence_pairs: int
    sequences: int
    memory_max: int | None
    memory_attempts: int
    memory_correct: int
    memory_time_per_attempt_s: float | None
    total_exercises: int  # exercises_completed + memory_correct (Table 6.3)
    breaks_offered: int
    breaks_taken: int
    next_session: str | None = None
    summary: Mapping[str, Any] | None = None  # the coach's own end-of-session measures

    @property
    def finished(self) -> bool:
        return self.ended_at is not None

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["games"] = list(self.games)
        d["summary"] = None if self.summary is None else dict(self.summary)
        return d


@dataclass(frozen=True)
class UserHistory:
    """Continuity facts for a greeting ("It's nice to see you again, Alice; last time was fun.")."""

    user: str
    known: bool
    sessions_count: int = 0
    last_session_at: str | None = None  # ISO-8601 UTC start of the previous session
    games_played: Mapping[str, int] = field(default_factory=dict)  # game -> times played
    high_scores: Mapping[str, int] = field(default_factory=dict)
    previous_orders: tuple[tuple[str, ...], ...] = ()  # game order of each earlier session
    next_session: str | None = None  # planned at the end of the previous session
    last_session: SessionReport | None = None

    @property
    def returning(self) -> bool:
        return self.sessions_count > 0

    @property
    def last_session_date(self) -> str | None:
        """ISO date of the previous session."""
        return None if self.last_session_at is None else datetime.fromisoformat(self.last_session_at).date().isoformat()

    def to_dict(self) -> dict[str, Any]:
        return {"user": self.user, "known": self.known, "sessions_count": self.sessions_count,
                "last_session_at": self.last_session_at, "last_session_date": self.last_session_date,
                "games_played": dict(self.games_played), "high_scores": dict(self.high_scores),
                "previous_orders": [list(o) for o in self.previous_orders], "next_session": self.next_session,
                "last_session": None if self.last_session is None else self.last_session.to_dict()}


@dataclass(frozen=True)
class Progress:
    """A user's measures across sessions, oldest first."""

    user: str
    sessions: tuple[SessionReport, ...]
    high_scores: Mapping[str, int]

    def to_dict(self) -> dict[str, Any]:
        return {"user": self.user, "high_scores": dict(self.high_scores),
                "sessions": [s.to_dict() for s in self.sessions]}


def _user(conn: sqlite3.Connection, name: str) -> tuple[int, str] | None:
    row = conn.execute("SELECT id, name FROM users WHERE name = ?", (name,)).fetchone()
    return None if row is None else (int(row[0]), row[1])


def _grouped(conn: sqlite3.Connection, sql: str, user_id: int) -> dict[int, tuple]:
    return {row[0]: row[1:] for row in conn.execute(sql, (user_id,))}


_MINE = "session_id IN (SELECT id FROM sessions WHERE user_id = ?)"


def session_reports(conn: sqlite3.Connection, user_id: int) -> list[SessionReport]:
    """Every session of one user, oldest first, with measures aggregated in SQL."""
    sessions = conn.execute(
        "SELECT id, started_at, ended_at, duration_s, condition, game_selection, embodiment, next_session,"
        " summary_json FROM sessions WHERE user_id = ? ORDER BY id", (user_id,)).fetchall()
    ex = _grouped(conn, f"""
        SELECT session_id, COUNT(*), TOTAL(outcome = '{SUCCESS}'), TOTAL(outcome = '{FAIL}'),
               TOTAL(feedback > 0), AVG(CASE WHEN game = 'workout' AND outcome = '{SUCCESS}' THEN completion_s END),
               TOTAL(game = 'workout' AND outcome = '{SUCCESS}')
        FROM exercises WHERE {_MINE} AND outcome IN ('{SUCCESS}', '{FAIL}') AND game IN {FEEDBACK_GAMES}
        GROUP BY session_id""", user_id)
    prompts = _grouped(conn, f"""SELECT session_id, COUNT(*) FROM feedback WHERE {_MINE} AND category = 'prompt'
                                 GROUP BY session_id""", user_id)
    active = _grouped(conn, f"""SELECT session_id, TOTAL(active_s) FROM games WHERE {_MINE} AND game = 'workout'
                                GROUP BY session_id""", user_id)
    ev = _grouped(conn, f"""SELECT session_id, TOTAL(kind = 'sequence_pair'), TOTAL(kind = 'sequence_done')
                            FROM events WHERE {_MINE} GROUP BY session_id""", user_id)
    mem = _grouped(conn, f"SELECT session_id, MAX(score) FROM memory_rounds WHERE {_MINE} GROUP BY session_id",
                   user_id)
    att = _grouped(conn, f"""SELECT session_id, COUNT(*), TOTAL(correct), AVG(interval_s) FROM memory_attempts
                             WHERE {_MINE} GROUP BY session_id""", user_id)
    brk = _grouped(conn, f"""SELECT session_id, TOTAL(kind = 'offer'), TOTAL(kind = 'break')
                             FROM breaks WHERE {_MINE} GROUP BY session_id""", user_id)
    games: dict[int, list[str]] = {}
    for sid, game in conn.execute(f"SELECT session_id, game FROM games WHERE {_MINE} ORDER BY id", (user_id,)):
        games.setdefault(sid, []).append(game)
    reports = []
    for index, (sid, started, ended, dur, cond, sel, emb, nxt, summary) in enumerate(sessions, start=1):
        given, done, fails, fb_needed, mean_c, w_done = ex.get(sid, (0, 0, 0, 0, None, 0))
        pairs, seqs = ev.get(sid, (0, 0))
        offered, taken = brk.get(sid, (0, 0))
        tries, correct, per_try = att.get(sid, (0, 0, None))
        w_active = active.get(sid, (0.0,))[0]
        reports.append(SessionReport(
            session_id=sid, index=index, started_at=started, ended_at=ended, duration_s=dur, condition=cond,
            game_selection=sel, embodiment=emb, games=tuple(games.get(sid, ())), exercises_given=int(given),
            exercises_completed=int(done), failures=int(fails), prompts=int(prompts.get(sid, (0,))[0]),
            feedback_pct=(100.0 * fb_needed / given) if given else None,
            workout_mean_completion_s=mean_c,
            workout_seconds_per_exercise=(w_active / w_done) if w_done else None,
            sequence_pairs=int(pairs), sequences=int(seqs), memory_max=mem.get(sid, (None,))[0],
            memory_attempts=int(tries), memory_correct=int(correct), memory_time_per_attempt_s=per_try,
            total_exercises=int(done) + int(correct), breaks_offered=int(offered), breaks_taken=int(taken),
            next_session=nxt, summary=None if summary is None else json.loads(summary)))
    return reports


def _high_scores(conn: sqlite3.Connection, user_id: int, exclude_session: int | None) -> dict[str, int]:
    if exclude_session is None:
        return {g: s for g, s in conn.execute("SELECT game, score FROM high_scores WHERE user_id = ? ORDER BY game",
                                               (user_id,))}
    # The best score recorded outside the excluded session, from the raw high_score records.
    rows = conn.execute(f"""
        SELECT json_extract(data_json, '$.game') AS g, MAX(json_extract(data_json, '$.score'))
        FROM events WHERE kind = 'high_score' AND {_MINE} AND session_id != ? GROUP BY g ORDER BY g""",
                        (user_id, exclude_session))
    return {g: int(s) for g, s in rows}


def user_history(conn: sqlite3.Connection, name: str, exclude_session: int | None = None) -> UserHistory:
    """Continuity facts for ``name``; ``exclude_session`` leaves out the session now running."""
    found = _user(conn, name)
    if found is None:
        return UserHistory(user=name, known=False)
    user_id, display = found
    reports = [r for r in session_reports(conn, user_id) if r.session_id != exclude_session]
    played: dict[str, int] = {}
    for r in reports:
        for g in r.games:
            played[g] = played.get(g, 0) + 1
    last = reports[-1] if reports else None
    return UserHistory(
        user=display, known=True, sessions_count=len(reports),
        last_session_at=None if last is None else last.started_at, games_played=played,
        high_scores=_high_scores(conn, user_id, exclude_session),
        previous_orders=tuple(r.games for r in reports if r.games),
        next_session=None if last is None else last.next_session, last_session=last)


def progress(conn: sqlite3.Connection, name: str) -> Progress:
    """All of a user's sessions with measures (raises ``UnknownUserError`` for a stranger)."""
    found = _user(conn, name)
    if found is None:
        raise UnknownUserError(f"no user named {name!r} in the database")
    user_id, display = found
    return Progress(user=display, sessions=tuple(session_reports(conn, user_id)),
                    high_scores=_high_scores(conn, user_id, None))
