"""Recording a running system over Zenoh: in process, and with the ``hearth record`` command."""
from __future__ import annotations

import asyncio
import os
import subprocess
import sys

import pytest

from bus_schemas import system
from bus_schemas._base import Header
from bus_schemas.system import Ping
from agents.tools.recording import Recorder, Recording, replay
from agents.runtime.ports import free_port as _free_port

pytestmark = pytest.mark.zenoh




async def _until(cond, timeout=5.0):
    loop = asyncio.get_running_loop()
    deadline = loop.time() + timeout
    while not cond():
        assert loop.time() < deadline, "condition not reached in time"
        await asyncio.sleep(0.01)


async def test_recorder_over_zenoh_and_replay_back(tmp_path, home):
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    port = _free_port()
    path = tmp_path / "live.mcap"
    rec_bus = ZenohBus(home, zenoh_config(listen=[f"tcp/127.0.0.1:{port}"]))
    pub_bus = ZenohBus(home, zenoh_config(connect=[f"tcp/127.0.0.1:{port}"]))
    try:
        async with Recorder(rec_bus, path, ["system/*"]) as rec:
            assert await pub_bus.wait_for_matching(system.PING, timeout=5.0)
            for n in range(50):
                pub_bus.publish(system.PING, Ping(n=n, header=Header(stamp=10.0 + n * 0.01, source="t", seq=n + 1)))
            await _until(lambda: rec.received >= 50)
        msgs = list(Recording(path).messages())
        assert [m.decode().n for m in msgs] == list(range(50))
        assert msgs[0].time == 10.0

        # and back onto the bus: the publisher's side hears the replay at 10× speed
        got = pub_bus.subscribe(system.PING)
        assert await rec_bus.wait_for_matching(system.PING, timeout=5.0)
        stats = await replay(rec_bus, path, speed=10.0)
        assert stats.published == 50
        seen = [(await asyncio.wait_for(got.receive(), 5.0)).msg.n for _ in range(50)]
        assert seen == list(range(50))
    finally:
        await pub_bus.close()
        await rec_bus.close()


@pytest.mark.slow
async def test_hearth_record_command_records_a_remote_publisher(tmp_path, home):
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    port = _free_port()
    out = tmp_path / "cli.mcap"
    proc = subprocess.Popen([sys.executable, "-m", "agents", "record", "--out", str(out), "--home", home,
                             "--listen", f"tcp/127.0.0.1:{port}", "--duration", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    bus = ZenohBus(home, zenoh_config(connect=[f"tcp/127.0.0.1:{port}"]))
    try:
        assert await bus.wait_for_matching(system.PING, timeout=10.0), "recorder never subscribed"
        for n in range(20):
            bus.publish(system.PING, Ping(n=n, header=Header(stamp=1.0 + n, source="t", seq=n + 1)))
        _, err = await asyncio.get_running_loop().run_in_executor(None, lambda: proc.communicate(timeout=20))
    finally:
        await bus.close()
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err.decode()
    assert b"wrote 20 messages" in err
    assert [m.decode().n for m in Recording(out).messages()] == list(range(20))
