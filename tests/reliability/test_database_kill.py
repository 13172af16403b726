"""SIGKILL the database agent again and again during a coach session.

The coach, speech and a simulated user (the real ``coach``, ``speech`` and ``user_sim`` agents,
``user_sim`` in its direct-perception mode) run in this process on a sped-up wall clock; the
``database`` agent runs in a child process, both on one Zenoh router. The test kills the child at
random moments (a seeded RNG, 0.1-0.8 s after its liveliness token appears), restarts it, and
after every kill opens the SQLite file itself. Ground truth of "committed" is the database's own
acknowledgement: a ``RecordResult(stored=True, event_id=...)`` on ``database/record_result``.
After each kill the file opens, ``PRAGMA integrity_check`` says ok, and every acknowledged record
is there (events by id and kind, the session by id, a summary in ``sessions.summary_json``).
"""
from __future__ import annotations

import asyncio
import json
import os
import random
import signal
import sqlite3

import pytest

from bus_schemas import coach as C
from bus_schemas import database as DB
from agents.coach import CoachAgent, CoachAgentConfig
from agents.runtime.clock import WallClock
from agents.runtime.runner import Runner
from agents.runtime.zenoh_bus import ZenohBus, zenoh_config
from agents.speech import SpeechAgent, SpeechConfig
from agents.user_sim import UserSimAgent, UserSimConfig

from .conftest import free_port, unique_home

pytestmark = [pytest.mark.zenoh, pytest.mark.slow]
SPEED = 40.0  # clock seconds per wall second in this process
MIN_ACKED = 15  # acknowledged records before the last kill, for the test to mean much
SESSION_MIN = 20.0  # long enough that records keep coming through every kill, however slow the restarts
KILLS = 8


def check_file(db, acked: list[DB.RecordResult]) -> dict:
    """Open the file as a stranger would, check it, and look up every acknowledged record."""
    conn = sqlite3.connect(db, timeout=5.0)
    try:
        verdict = conn.execute("PRAGMA integrity_check").fetchone()[0]
        events = dict(conn.execute("SELECT id, kind FROM events").fetchall())
        sessions = dict(conn.execute("SELECT id, summary_json FROM sessions").fetchall())
    finally:
        conn.close()
    missing = []
    for r in acked:
        if r.kind == "session_start":
            ok = r.event_id in sessions
        elif r.kind == "summary":
            ok = sessions.get(r.event_id) is not None
        else:
            ok = events.get(r.event_id) == r.kind
        if not ok:
            missing.append((r.kind, r.event_id))
    return {"integrity": verdict, "missing": missing, "events": len(events)}


async def test_killing_the_database_agent_at_random_moments_never_loses_an_acknowledged_record(children, tmp_path):
    rng = random.Random(90210)
    home, port = unique_home("dbkill"), free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    db_file = tmp_path / "hearth.sqlite3"
    db_args = ("-m", "agents", "agent", "run", "database", "--home", home, "--mode", "client", "--connect", endpoint,
               "--config", "database=" + json.dumps({"data_dir": str(tmp_path)}))
    clock = WallClock(SPEED)
    bus = ZenohBus(home, zenoh_config(mode="router", listen=[endpoint]))
    loop = asyncio.get_running_loop()
    acked: list[DB.RecordResult] = []
    checks: list[dict] = []
    try:
        watch = bus.watch_liveliness("database", history=False)
        results = bus.subscribe(DB.RECORD_RESULT)
        sessions = bus.subscribe(C.SESSION)

        async def until_alive():
            async for ev in watch:
                if ev.alive:
                    return

        more_acked = asyncio.Condition()

        async def collect():
            async for s in results:
                if s.msg.stored:
                    async with more_acked:
                        acked.append(s.msg)
                        more_acked.notify_all()

        async def until_acked(n: int) -> None:
            """Until at least ``n`` records are acknowledged (a loaded machine writes slowly)."""
            async with more_acked:
                await more_acked.wait_for(lambda: len(acked) >= n)

        collector = asyncio.ensure_future(collect())
        proc = children.spawn(*db_args)
        await asyncio.wait_for(until_alive(), 30)
        coach = CoachAgent(bus, clock, CoachAgentConfig(user="Dora", minutes=SESSION_MIN, autostart=False, seed=7))
        async with Runner(bus, clock) as runner:
            await runner.start(coach, SpeechAgent(bus, clock, SpeechConfig(engine="estimate")),
                               UserSimAgent(bus, clock, UserSimConfig(perception="direct", seed=7)))
            assert await bus.wait_for_matching(DB.RECORD, timeout=10)
            bus.publish(C.START_SESSION, C.StartSessionCmd(user="Dora", minutes=SESSION_MIN, seed=7))
            started = (await asyncio.wait_for(sessions.receive(), 30)).msg
            assert started.kind == "started"
            for kill in range(KILLS):
                # each incarnation acknowledges something before it dies, then dies at a random moment
                await asyncio.wait_for(until_acked(len(acked) + 1), 60)
                await asyncio.sleep(rng.uniform(0.1, 0.8))
                os.kill(proc.pid, signal.SIGKILL)
                await asyncio.to_thread(proc.wait, 10)
                # an ack still in flight is checked after the next kill: the file only ever grows
                checks.append(check_file(db_file, list(acked)))
                proc = children.spawn(*db_args)
                await asyncio.wait_for(until_alive(), 30)
            await asyncio.wait_for(until_acked(MIN_ACKED), 120)
            os.kill(proc.pid, signal.SIGKILL)
            await asyncio.to_thread(proc.wait, 10)
            checks.append(check_file(db_file, list(acked)))
        collector.cancel()
        await asyncio.gather(collector, return_exceptions=True)
    finally:
        await bus.close()
    print(f"{KILLS + 1} kills, {len(acked)} acknowledged records ({sorted({r.kind for r in acked})}) from "
          f"{len({r.header.epoch for r in acked})} database processes, {checks[-1]['events']} events in the file")
    assert len(checks) == KILLS + 1
    for i, c in enumerate(checks):
        assert c["integrity"] == "ok", (i, c)
        assert not c["missing"], f"after kill {i + 1}: acknowledged but not in the file: {c['missing'][:5]}"
    assert len(acked) >= MIN_ACKED
    assert len({r.kind for r in acked}) >= 3
    incarnations = {r.header.epoch for r in acked}  # a restarted agent stamps a new random epoch
    assert len(incarnations) >= KILLS // 2, f"only {len(incarnations)} database processes stored anything"
    from agents.database.store import Store

    with Store.open(db_file) as store:  # the store itself still opens (and migrates) the file
        assert store.integrity_check() == "ok"
        assert store.history("Dora").sessions_count >= 1
