"""Zenoh across real OS processes on loopback: delivery, liveliness on close and on SIGKILL."""
from __future__ import annotations

import asyncio
import os
import signal
import subprocess
import sys

import pytest

from bus_schemas import system
from bus_schemas.system import Ping
from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

from tests.support.processes import wait_alive

from .conftest import free_port

pytestmark = pytest.mark.zenoh


def spawn_echo(home: str, port: int) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "agents", "agent", "run", "echo", "--home", home,
         "--connect", f"tcp/127.0.0.1:{port}"],
        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=None,
        env={**os.environ, "PYTHONUNBUFFERED": "1"})




@pytest.fixture
async def hub(home):
    port = free_port()
    bus = ZenohBus(home, zenoh_config(listen=[f"tcp/127.0.0.1:{port}"]))
    try:
        yield bus, port
    finally:
        await bus.close()


async def test_two_processes_ping_pong_and_sigkill_liveliness(hub, home):
    bus, port = hub
    watch = bus.watch_liveliness("*")
    pongs = bus.subscribe(system.PONG)
    proc = spawn_echo(home, port)
    try:
        await wait_alive(watch, "echo", True, timeout=20)
        assert await bus.wait_for_matching(system.PING, timeout=5)
        for i in range(100):
            bus.publish(system.PING, Ping(n=i))
        got = [(await asyncio.wait_for(pongs.receive(), 5)).msg for _ in range(100)]
        assert [m.n for m in got] == list(range(100))
        assert all(m.header.source == "echo" for m in got)
        proc.send_signal(signal.SIGKILL)
        loop = asyncio.get_running_loop()
        t0 = loop.time()
        await wait_alive(watch, "echo", False, timeout=5)
        assert loop.time() - t0 < 1.0  # the bound: a killed agent is noticed within a second
    finally:
        proc.kill()
        proc.wait(5)


async def test_sigterm_stops_cleanly_within_two_seconds(hub, home):
    bus, port = hub
    watch = bus.watch_liveliness("*")
    proc = spawn_echo(home, port)
    try:
        await wait_alive(watch, "echo", True, timeout=20)
        loop = asyncio.get_running_loop()
        t0 = loop.time()
        proc.send_signal(signal.SIGTERM)
        await wait_alive(watch, "echo", False, timeout=5)
        rc = await asyncio.to_thread(proc.wait, 5)
        assert rc == 0 and loop.time() - t0 < 2.0
    finally:
        proc.kill()
        proc.wait(5)
