"""The database agent: coach records into SQLite, one transaction each; history and progress served.

Seed §4.4: the database module stores performance and session history and makes it "available for
retrieval during interaction by the behavior module" (continuity) and "for reporting user
performance and progress". The store lives in the data folder (``--data``, ``$HEARTH_DATA``, the
per-user folder). Session dates are calendar facts and come from the wall clock; session times are
the coach's clock seconds carried in each record.
"""
from __future__ import annotations

import sqlite3
from pathlib import Path
from typing import Any

import msgspec

from bus_schemas import database as topics
from bus_schemas.database import (
    HistoryRequest,
    HistoryResult,
    ProgressRequest,
    ProgressResult,
    RecordEvent,
    RecordResult,
    SessionMeasures,
)
from agents.runtime.agent import Agent, on, serves
from agents.database.store import DATABASE_NAME, SessionReport, Store, StoreError, data_dir

SESSION_FIELDS = ("user", "condition", "game_selection", "embodiment", "schedule")


class DatabaseConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    data_dir: str | None = None  # None: $HEARTH_DATA, else the per-user data folder
    database: str = DATABASE_NAME  # file inside the data folder (an absolute path is used as is)
    synchronous: str = "FULL"  # SQLite synchronous pragma; FULL survives power loss too


def measures(report: SessionReport) -> SessionMeasures:
    fields = report.to_dict()
    fields.pop("session_id")
    fields["games"] = tuple(fields["games"])
    return SessionMeasures(**fields)


class DatabaseAgent(Agent):
    name = "database"
    publishes = (topics.RECORD_RESULT,)
    Config = DatabaseConfig

    def __init__(self, bus, clock=None, config: DatabaseConfig | None = None):
        super().__init__(bus, clock, config)
        self.store: Store | None = None
        self._sessions: dict[str, int] = {}  # coach session key -> database session id

    @property
    def path(self) -> Path:
        return data_dir(self.config.data_dir) / self.config.database

    async def setup(self) -> None:
        self.store = Store.open(self.path, synchronous=self.config.synchronous)
        self.log.info("database.opened", path=str(self.store.path))

    async def teardown(self) -> None:
        if self.store is not None:
            self.store.close()

    @on(topics.RECORD)
    async def on_record(self, msg: RecordEvent) -> None:
        try:
            event_id = self._store(msg)
        except (StoreError, sqlite3.Error) as exc:  # bad record, or the disk/lock failed: nothing was written
            self.log.warning("database.record_refused", session=msg.session, kind=msg.kind, reason=str(exc))
            self.publish(topics.RECORD_RESULT, RecordResult(session=msg.session, kind=msg.kind, stored=False,
                                                            reason=str(exc)))
            return
        self.publish(topics.RECORD_RESULT, RecordResult(session=msg.session, kind=msg.kind, stored=True,
                                                        event_id=event_id))

    def _session_id(self, key: str) -> int:
        sid = self._sessions.get(key)
        if sid is None:
            sid = self.store.session_for_key(key)
            if sid is None:
                raise StoreError(f"no session with key {key!r}: its session_start record never arrived")
            self._sessions[key] = sid
        return sid

    def _store(self, msg: RecordEvent) -> int:
        if msg.kind == "session_start":
            return self._start(msg)
        sid = self._session_id(msg.session)
        if msg.kind == "summary":
            self.store.save_summary(sid, msg.data)
            return sid
        return self.store.record(sid, msg.kind, msg.t_s, msg.data)

    def _start(self, msg: RecordEvent) -> int:
        data: dict[str, Any] = dict(msg.data)
        if "user" not in data:
            raise StoreError("session_start record needs field 'user'")
        schedule = data.get("schedule") or ()
        condition = data.get("condition")
        if condition is None and isinstance(data.get("relational"), bool):  # the coach's flag (Study 1)
            condition = "relational" if data["relational"] else "plain"
        sid = self.store.start_session(
            data["user"], key=msg.session, condition=condition,
            game_selection=data.get("game_selection"), embodiment=data.get("embodiment"),
            schedule=schedule, config={k: v for k, v in data.items() if k not in SESSION_FIELDS})
        self._sessions[msg.session] = sid
        return sid

    @serves(topics.HISTORY)
    async def history(self, req: HistoryRequest) -> HistoryResult:
        try:
            exclude = self.store.session_for_key(req.exclude_session) if req.exclude_session else None
            h = self.store.history(req.user, exclude_session=exclude)
        except (StoreError, sqlite3.Error) as exc:  # a bad name, or a damaged file: say so, never "a stranger"
            self.log.warning("database.history_failed", user=req.user, reason=str(exc))
            return HistoryResult(request_id=req.request_id, user=req.user, known=False, error=str(exc))
        return HistoryResult(
            request_id=req.request_id, user=h.user, known=h.known, sessions_count=h.sessions_count,
            last_session_at=h.last_session_at, last_session_date=h.last_session_date,
            games_played=dict(h.games_played), high_scores=dict(h.high_scores),
            previous_orders=h.previous_orders, next_session=h.next_session,
            last_session=None if h.last_session is None else measures(h.last_session))

    @serves(topics.PROGRESS)
    async def progress(self, req: ProgressRequest) -> ProgressResult:
        try:
            p = self.store.progress(req.user)
        except (StoreError, sqlite3.Error) as exc:  # includes UnknownUserError
            return ProgressResult(request_id=req.request_id, user=req.user, known=False, error=str(exc))
        return ProgressResult(request_id=req.request_id, user=p.user, known=True,
                              sessions=tuple(measures(r) for r in p.sessions), high_scores=dict(p.high_scores))
