"""Restart the Zenoh router mid-session: clients reconnect on their own, traffic resumes within 2 s
of the router being back, and no command is executed twice — not even when the sender re-sends
everything it is unsure of (an at-least-once sender) after the outage."""
from __future__ import annotations

import asyncio
import collections
import os
import signal

import pytest

from bus_schemas import action as A
from bus_schemas import system
from bus_schemas._base import Header
from bus_schemas.system import Ping
from bus_schemas.action import VelocityCmd
from agents.runtime.agent import Agent, on
from agents.runtime.runner import Runner
from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

from .conftest import DEPLOY, free_port, wait_alive, wait_port

pytestmark = [pytest.mark.zenoh, pytest.mark.slow]
CLIENT = str(DEPLOY / "zenoh" / "client.json5")
ROUTER = DEPLOY / "zenoh" / "router.json5"


class DriveReceiver(Agent):
    """Stands in for the action agent: executes drive commands, once each."""

    name = "action"

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.executed: list[tuple[str, int]] = []
        self.done = asyncio.Event()
        self.last_seq = 0

    @on(A.DRIVE)
    async def on_drive(self, cmd: VelocityCmd) -> None:
        self.executed.append((cmd.header.source, cmd.header.seq))
        if cmd.header.seq >= self.last_seq:
            self.done.set()


def drive(seq: int) -> VelocityCmd:
    """A command as the planning agent would stamp it (same header on every re-send)."""
    return VelocityCmd(v=0.1 * seq, omega=0.0,
                       header=Header(stamp=1000.0 + seq, source="planning", seq=seq, epoch=42))


async def until_executed(receiver: DriveReceiver, seq: int) -> None:
    receiver.last_seq = seq
    while not any(s == seq for _, s in receiver.executed):
        receiver.done.clear()
        await asyncio.wait_for(receiver.done.wait(), 5)


async def test_router_restart_resumes_traffic_within_2s_and_commands_run_once(children, home):
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    router = children.router(endpoint, ROUTER, home=home)
    await wait_port(port, proc=router)
    children.spawn("-m", "agents", "agent", "run", "echo", "--home", home, "--mode", "client",
                   "--connect", endpoint, "--zenoh-config", CLIENT)
    buses = [ZenohBus(home, zenoh_config(mode="client", connect=[endpoint], config_file=CLIENT)) for _ in range(3)]
    probe, sender, robot = buses
    receiver = DriveReceiver(robot)
    raw = collections.Counter()
    try:
        async with Runner(robot) as runner:
            await runner.start(receiver)
            arrivals = robot.subscribe(A.DRIVE)
            watch = probe.watch_liveliness("*")
            pongs = probe.subscribe(system.PONG)
            await wait_alive(watch, "echo", True, timeout=15)
            assert await probe.wait_for_matching(system.PING, timeout=5)
            probe.publish(system.PING, Ping(n=0))
            await asyncio.wait_for(pongs.receive(), 5)

            assert await sender.wait_for_matching(A.DRIVE, timeout=5)
            for seq in range(1, 6):
                sender.publish(A.DRIVE, drive(seq))
            await until_executed(receiver, 5)

            loop = asyncio.get_running_loop()
            os.kill(router.pid, signal.SIGKILL)
            t_kill = loop.time()
            await wait_alive(watch, "echo", False, timeout=5)  # the session noticed the router's death
            t_lost = loop.time()
            for seq in range(6, 11):  # published during the outage
                sender.publish(A.DRIVE, drive(seq))
            # reap the old router first: a dying process may still hold its listening socket for a
            # moment after its connections closed, and a probe would mistake it for the new one
            await asyncio.to_thread(router.wait, 5)

            router = children.router(endpoint, ROUTER, home=home)
            await wait_port(port, timeout=10, proc=router)
            t_up = loop.time()
            n = 0
            while True:  # a probe every 20 ms until the echo agent answers again
                n += 1
                probe.publish(system.PING, Ping(n=n))
                try:
                    reply = await asyncio.wait_for(pongs.receive(), 0.02)
                except TimeoutError:
                    assert loop.time() - t_up < 5.0, "traffic did not resume"
                    continue
                if reply.msg.n > 0:
                    break
            resumed_s = loop.time() - t_up
            await wait_alive(watch, "echo", True, timeout=5)
            print(f"router death noticed after {(t_lost - t_kill) * 1000:.0f} ms, down {t_up - t_kill:.2f} s; "
                  f"traffic resumed {resumed_s * 1000:.0f} ms after it was back")
            assert resumed_s < 2.0

            # the sender re-sends everything since the last command it knows was executed (here: all)
            assert await sender.wait_for_matching(A.DRIVE, timeout=5)
            for seq in range(1, 12):
                sender.publish(A.DRIVE, drive(seq))
            await until_executed(receiver, 11)
            while True:  # every arrival, in order, up to the last command sent (seq 11)
                seq = (await asyncio.wait_for(arrivals.receive(), 5)).msg.header.seq
                raw[seq] += 1
                if seq == 11:
                    break

            seqs = [s for _, s in receiver.executed]
            assert sorted(seqs) == list(range(1, 12))  # each command exactly once
            assert all(raw[s] == 2 for s in range(1, 6)), dict(raw)  # duplicates did reach the robot ...
            assert receiver.stats.duplicates == 5  # ... and the runtime dropped them (the replay guard, Agent._refused)
            # zenoh neither queued nor replayed the outage's puts: they arrived once, from the re-send
            assert all(raw[s] == 1 for s in range(6, 12)), dict(raw)
    finally:
        for b in reversed(buses):
            await b.close()
