"""Shared pieces of the reliability tests: a live system of every real agent, probes that
show each agent still answers, child processes that are always reaped, free ports."""
from __future__ import annotations

import asyncio
import concurrent.futures
import os
import queue
import signal
import subprocess
import sys
import threading
import uuid
from pathlib import Path

import pytest

from agents.runtime.ports import free_port  # noqa: F401
from tests.support.processes import Children, wait_port  # noqa: F401

REPO = Path(__file__).resolve().parents[2]
DEPLOY = REPO / "deploy"
ALL_AGENTS = ("echo", "world", "grounding", "dialogue", "planning", "action", "coach", "speech", "database",
              "perception", "user_sim", "inspector")  # the inspector decodes every key by the registry




def unique_home(prefix: str = "rel") -> str:
    return f"{prefix}{os.getpid()}x{uuid.uuid4().hex[:8]}"


def agent_configs(data_dir: str) -> dict:
    from agents.coach import CoachAgentConfig
    from agents.database import DatabaseConfig
    from agents.speech import SpeechConfig

    return {"database": DatabaseConfig(data_dir=data_dir), "speech": SpeechConfig(engine="estimate"),
            "coach": CoachAgentConfig(user="Probe", minutes=1.0, autostart=False)}


class LiveSystem:
    """Every real agent on one ``MemoryBus`` and virtual clock, served by a thread of its own.

    ``call(fn)`` runs ``await fn(system)`` on that loop with all agents live. Between calls the loop
    is parked in a blocking ``queue.get()``: nothing runs and no simulated time passes, so a
    hypothesis example costs only its own work, however long the test thinks between examples.
    """

    def __init__(self, home: str, data_dir: str, names: tuple[str, ...] = ALL_AGENTS):
        self.home, self.data_dir, self.names = home, data_dir, names
        self._jobs: queue.Queue = queue.Queue()
        self._ready: concurrent.futures.Future = concurrent.futures.Future()
        self._thread = threading.Thread(target=self._main, name="live-system", daemon=True)
        self._thread.start()
        self._ready.result(120)

    def _main(self) -> None:
        from agents.runtime.clock import run_virtual

        try:
            run_virtual(self._serve)
        except BaseException as exc:  # noqa: BLE001 - reported to whoever waits
            if not self._ready.done():
                self._ready.set_exception(exc)

    async def _serve(self, clock) -> None:
        from agents.systems.registry import agent_class
        from agents.runtime.memory_bus import MemoryBus
        from agents.runtime.runner import Runner

        self.clock = clock
        self.bus = MemoryBus(self.home)
        cfgs = agent_configs(self.data_dir)
        agents = [agent_class(n)(self.bus, clock, cfgs.get(n)) for n in self.names]
        try:
            async with Runner(self.bus, clock) as runner:
                await runner.start(*agents)
                self.runner = runner
                self.agents = {a.name: a for a in agents}
                self._ready.set_result(True)
                while True:
                    job = self._jobs.get()  # blocks the loop on purpose: simulated time stands still
                    if job is None:
                        return
                    fn, fut = job
                    try:
                        fut.set_result(await fn(self))
                    except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread
                        fut.set_exception(exc)
        finally:
            await self.bus.close()

    def call(self, fn, timeout: float = 120.0):
        fut: concurrent.futures.Future = concurrent.futures.Future()
        self._jobs.put((fn, fut))
        return fut.result(timeout)

    def close(self) -> None:
        self._jobs.put(None)
        self._thread.join(30)


@pytest.fixture(scope="module")
def live(tmp_path_factory):
    system = LiveSystem(unique_home("fuzz"), str(tmp_path_factory.mktemp("live-db")))
    try:
        yield system
    finally:
        system.close()


async def next_matching(sub, pred, timeout: float):
    """The next decoded message on ``sub`` satisfying ``pred`` (TimeoutError after ``timeout`` s)."""

    async def scan():
        while True:
            s = await sub.receive()
            if s.msg is not None and pred(s.msg):
                return s.msg

    return await asyncio.wait_for(scan(), timeout)
