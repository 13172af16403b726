"""``hearth up`` end to end: a SIGKILLed agent is seen within a second and restarted; SIGTERM stops
every process within a few seconds and leaves no orphan; unavailable agents are named."""
from __future__ import annotations

import asyncio
import json
import os
import signal
import subprocess
import sys

import pytest

from bus_schemas import system
from bus_schemas.system import Ping
from agents.cli import main as hearth
from agents.systems.registry import AGENTS
from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

from .conftest import DEPLOY, REPO, free_port, pid_exists, wait_alive

LAYOUT = """
[layout]
name = "echo-test"
[bus]
listen = ["tcp/127.0.0.1:{port}"]
connect = ["tcp/127.0.0.1:{port}"]
router_config = "{deploy}/zenoh/router.json5"
client_config = "{deploy}/zenoh/client.json5"
[supervisor]
backoff_initial_s = 0.2
backoff_max_s = 2.0
stop_timeout_s = 2.0
[[process]]
name = "router"
router = true
[[process]]
name = "pinger"
agents = ["echo"]
"""


class Up:
    """``hearth up --json`` as a child process, its events read line by line."""

    def __init__(self, layout_path, home: str):
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "agents", "up", str(layout_path), "--home", home, "--json"],
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=None, cwd=REPO,
            env={**os.environ, "PYTHONUNBUFFERED": "1"}, start_new_session=True)
        self.events: list[dict] = []

    async def next_event(self, name: str, timeout: float = 15.0, **match) -> dict:
        async def read():
            while True:
                line = await asyncio.to_thread(self.proc.stdout.readline)
                if not line:
                    raise EOFError(f"hearth up exited ({self.proc.poll()}) before event {name!r}")
                ev = json.loads(line)
                self.events.append(ev)
                if ev["event"] == name and all(ev.get(k) == v for k, v in match.items()):
                    return ev
        return await asyncio.wait_for(read(), timeout)

    def pids(self) -> set[int]:
        return {ev["pid"] for ev in self.events if ev["event"] == "started"}

    def close(self) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
        self.proc.wait(5)
        self.proc.stdout.close()
        for pid in self.pids():  # children run in sessions of their own: reap them too
            if pid_exists(pid):
                os.kill(pid, signal.SIGKILL)


async def ping_pong(bus: ZenohBus, pongs, n: int) -> None:
    assert await bus.wait_for_matching(system.PING, timeout=5)
    bus.publish(system.PING, Ping(n=n))
    while (await asyncio.wait_for(pongs.receive(), 5)).msg.n != n:
        pass


@pytest.mark.slow
@pytest.mark.zenoh
async def test_up_restarts_a_killed_agent_and_stops_everything_on_sigterm(tmp_path, home):
    port = free_port()
    layout = tmp_path / "echo.toml"
    layout.write_text(LAYOUT.format(port=port, deploy=DEPLOY))
    up = Up(layout, home)
    bus = None
    try:
        await up.next_event("router_ready")
        first = await up.next_event("started", process="pinger")
        bus = ZenohBus(home, zenoh_config(mode="client", connect=[f"tcp/127.0.0.1:{port}"],
                                          config_file=str(DEPLOY / "zenoh" / "client.json5")))
        watch = bus.watch_liveliness("*")
        pongs = bus.subscribe(system.PONG)
        await wait_alive(watch, "echo", True, timeout=15)
        await ping_pong(bus, pongs, 1)

        loop = asyncio.get_running_loop()
        os.kill(first["pid"], signal.SIGKILL)
        t_kill = loop.time()
        await wait_alive(watch, "echo", False, timeout=5)
        noticed_s = loop.time() - t_kill
        assert noticed_s < 1.0  # liveliness reports the death within a second
        exited = await up.next_event("exited", process="pinger")
        assert exited["returncode"] == -signal.SIGKILL
        second = await up.next_event("started", process="pinger")
        assert second["pid"] != first["pid"] and second["restarts"] == 1
        await wait_alive(watch, "echo", True, timeout=15)
        restarted_s = loop.time() - t_kill
        await ping_pong(bus, pongs, 2)  # the restarted agent serves again
        print(f"killed agent noticed after {noticed_s * 1000:.1f} ms, serving again after {restarted_s:.2f} s")

        # the router too: hearth up restarts it, and every client finds it again by itself
        router = next(ev for ev in up.events if ev["event"] == "started" and ev["process"] == "router")
        os.kill(router["pid"], signal.SIGKILL)
        t_router = loop.time()
        assert (await up.next_event("started", process="router"))["restarts"] == 1
        await ping_pong(bus, pongs, 3)
        print(f"router killed and restarted by hearth up: traffic back after {loop.time() - t_router:.2f} s")

        t_term = loop.time()
        up.proc.send_signal(signal.SIGTERM)
        rc = await asyncio.to_thread(up.proc.wait, 10)
        assert rc == 0 and loop.time() - t_term < 5.0
        assert not [pid for pid in up.pids() if pid_exists(pid)]  # no orphans
    finally:
        if bus is not None:
            await bus.close()
        up.close()


def test_unavailable_agent_is_named_and_nothing_starts(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(AGENTS, "ghost", "agents.no_such_module:GhostAgent")
    layout = tmp_path / "ghost.toml"
    layout.write_text(LAYOUT.format(port=free_port(), deploy=DEPLOY).replace('["echo"]', '["echo", "ghost"]'))
    assert hearth(["up", str(layout), "--check"]) == 2
    err = capsys.readouterr().err
    assert "process 'pinger': agent 'ghost' cannot be loaded" in err
    assert "UNAVAILABLE: ghost" in err
    assert hearth(["up", str(layout)]) == 2
    assert "refusing to start" in capsys.readouterr().err


def test_check_reports_the_commands_of_each_process(tmp_path, capsys):
    layout = tmp_path / "echo.toml"
    layout.write_text(LAYOUT.format(port=7999, deploy=DEPLOY))
    assert hearth(["up", str(layout), "--check", "--json", "--home", "k1"]) == 0
    report = json.loads(capsys.readouterr().out)
    router, pinger = report["processes"]
    assert router["command"][1:3] == ["-m", "agents.tools.deploy.router"]
    assert pinger["command"][pinger["command"].index("run") + 1] == "echo"
    assert ["--mode", "client"] == pinger["command"][pinger["command"].index("--mode"):][:2]
    assert "tcp/127.0.0.1:7999" in pinger["command"] and "k1" in pinger["command"]


@pytest.mark.slow
@pytest.mark.zenoh
async def test_up_restarts_a_hung_process_whose_agent_lost_liveliness(tmp_path, home):
    """SIGSTOP freezes the process without ending it: only liveliness can tell. A short zenoh lease
    (1 s) lets the router expire the frozen session; after the grace the supervisor kills and
    restarts the process."""
    port = free_port()
    client = tmp_path / "client.json5"
    client.write_text((DEPLOY / "zenoh" / "client.json5").read_text().rstrip().rstrip("}")
                      + "  transport: { link: { tx: { lease: 1000, keep_alive: 4 } } },\n}\n")
    layout = tmp_path / "hung.toml"
    layout.write_text(LAYOUT.format(port=port, deploy=DEPLOY)
                      .replace(f'"{DEPLOY}/zenoh/client.json5"', f'"{client}"')
                      .replace("stop_timeout_s = 2.0", "stop_timeout_s = 0.5\nliveliness_grace_s = 0.5"))
    up = Up(layout, home)
    try:
        first = await up.next_event("started", process="pinger")
        await up.next_event("agent_alive", agent="echo")
        os.kill(first["pid"], signal.SIGSTOP)
        lost = await up.next_event("agent_lost", agent="echo")
        assert lost["process_running"] is True
        timeout = await up.next_event("liveliness_timeout", agent="echo")
        assert timeout["pid"] == first["pid"] and timeout["t"] - lost["t"] >= 0.5
        second = await up.next_event("started", process="pinger")
        assert second["pid"] != first["pid"]
        await up.next_event("agent_alive", agent="echo")
        print(f"frozen process lost its token after {lost['t'] - first['t']:.2f} s, restarted at {second['t']:.2f} s")
    finally:
        up.close()


@pytest.mark.slow
@pytest.mark.zenoh
@pytest.mark.parametrize("variant", ["secure", "peers"])
async def test_up_runs_the_secured_and_the_peer_layouts(tmp_path, home, variant):
    """The other two shipped topologies under ``hearth up``: the secured router (the supervisor's
    own session logs in as the agents) and gossiping peers (the hub does not dial itself)."""
    port = free_port()
    if variant == "secure":
        from agents.tools.deploy.secrets import make_secrets

        dep = make_secrets(tmp_path / "etc", ["localhost", "127.0.0.1"], homes=[home])
        text = (DEPLOY / "layouts" / "secure.toml").read_text()
        text = (text.replace("tls/0.0.0.0:7447", f"tls/127.0.0.1:{port}")
                .replace("tls/localhost:7447", f"tls/localhost:{port}").replace("/etc/hearth", str(dep.root)))
        text = text[:text.index('[[process]]\nname = "robot-body"')] + '[[process]]\nname = "pinger"\nagents = ["echo"]\n'
        watcher_cfg = zenoh_config(mode="client", connect=[f"tls/localhost:{port}"],
                                   config_file=str(dep.configs["operator"]))
    else:
        text = (DEPLOY / "layouts" / "peers.toml").read_text().replace("7448", str(port))
        text = text.replace('"../zenoh/', f'"{DEPLOY}/zenoh/')
        text = text[:text.index('[[process]]\nname = "brain"')].replace('["world", "action"]', '["echo"]')
        watcher_cfg = zenoh_config(mode="peer", listen=["tcp/127.0.0.1:0"], connect=[f"tcp/127.0.0.1:{port}"],
                                   config_file=str(DEPLOY / "zenoh" / "peer.json5"))
    layout = tmp_path / f"{variant}.toml"
    layout.write_text(text)
    up = Up(layout, home)
    bus = None
    try:
        await up.next_event("agent_alive", agent="echo")  # seen by the supervisor's own session
        bus = ZenohBus(home, watcher_cfg)
        await wait_alive(bus.watch_liveliness("*"), "echo", True, timeout=10)
        if variant == "peers":
            await ping_pong(bus, bus.subscribe(system.PONG), 7)
        up.proc.send_signal(signal.SIGTERM)
        assert await asyncio.to_thread(up.proc.wait, 10) == 0
    finally:
        if bus is not None:
            await bus.close()
        up.close()


@pytest.mark.slow
@pytest.mark.zenoh
async def test_no_orphans_when_the_supervisor_itself_is_killed(tmp_path, home):
    layout = tmp_path / "echo.toml"
    layout.write_text(LAYOUT.format(port=free_port(), deploy=DEPLOY))
    up = Up(layout, home)
    try:
        await up.next_event("agent_alive", agent="echo")
        os.kill(up.proc.pid, signal.SIGKILL)  # no chance to stop its children itself
        up.proc.wait(5)
        loop = asyncio.get_running_loop()
        deadline = loop.time() + 5.0
        while [pid for pid in up.pids() if pid_exists(pid)]:
            assert loop.time() < deadline, "children outlived the supervisor"
            await asyncio.sleep(0.05)
    finally:
        up.close()


@pytest.mark.slow
@pytest.mark.zenoh
async def test_up_restarts_a_process_whose_consumer_stalls_or_whose_status_reports_stop(tmp_path, home):
    """Liveliness is kept by zenoh's own threads, so a hung event loop keeps its token: ``hearth up``
    watches each agent's system/status instead. A report of a queue undrained for ``stall_timeout_s``,
    and reports that stop for that long, both restart the process."""
    port = free_port()
    layout = tmp_path / "stall.toml"
    layout.write_text(LAYOUT.format(port=port, deploy=DEPLOY)
                      .replace("stop_timeout_s = 2.0", "stop_timeout_s = 0.5\nstall_timeout_s = 1.5"))
    up = Up(layout, home)
    bus = None
    try:
        first = await up.next_event("started", process="pinger")
        await up.next_event("agent_alive", agent="echo")
        bus = ZenohBus(home, zenoh_config(mode="client", connect=[f"tcp/127.0.0.1:{port}"]))
        reports = bus.subscribe(system.AGENT_STATUS, maxsize=0)
        first_epoch = (await asyncio.wait_for(reports.receive(), 10)).msg.header.epoch
        bus.publish(system.AGENT_STATUS, system.AgentStatus(agent="echo", lag_s=2.0, queued=7))
        stalled = await up.next_event("consumer_stalled", agent="echo")
        assert stalled["pid"] == first["pid"] and stalled["queued"] == 7
        second = await up.next_event("started", process="pinger")
        while (await asyncio.wait_for(reports.receive(), 10)).msg.header.epoch in (first_epoch, 0):
            pass  # until the new process has reported once, so the supervisor expects its reports
        os.kill(second["pid"], signal.SIGSTOP)  # its loop stops: no more status reports
        overdue = await up.next_event("status_overdue", process="pinger")
        assert overdue["pid"] == second["pid"] and overdue["silent_s"] >= 1.5
        third = await up.next_event("started", process="pinger")
        assert third["pid"] not in (first["pid"], second["pid"])
    finally:
        if bus is not None:
            await bus.close()
        up.close()
