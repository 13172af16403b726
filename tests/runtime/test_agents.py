"""Agents and runner: handlers, supervision, restarts, decode fuzzing, clock determinism, shutdown."""
from __future__ import annotations

import pytest

import asyncio
import random

import msgspec
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bus_schemas import action as A
from bus_schemas import system
from bus_schemas._base import Header
from bus_schemas.system import AgentStatus, Ping
from agents.runtime.agent import Agent, every, on
from agents.runtime.clock import VirtualClock, run_virtual
from agents.runtime.memory_bus import MemoryBus
from agents.runtime.runner import Runner


class Echo(Agent):
    name = "echo"
    publishes = (system.PONG,)

    @on(system.PING)
    async def on_ping(self, msg: Ping) -> None:
        if msg.n < 0:
            raise ValueError("negative ping")
        self.publish(system.PONG, Ping(n=msg.n))


async def test_handler_error_logged_and_agent_keeps_serving(home, agent_failures):
    bus = MemoryBus(home)
    pongs = bus.subscribe(system.PONG)
    async with Runner(bus) as runner:
        echo = Echo(bus)
        await runner.start(echo)
        bus.publish(system.PING, Ping(n=-1))
        bus.publish(system.PING, Ping(n=2))
        got = await asyncio.wait_for(pongs.receive(), 1)
    assert got.msg.n == 2 and got.msg.header.source == "echo" and got.msg.header.seq == 1
    assert echo.stats.handler_errors == 1 and echo.stats.handled == 1
    [failure] = agent_failures.failures
    assert (failure.event, failure.agent, failure.context["key"]) == ("agent.handler_error", "echo", bus.key(system.PING))
    assert failure.error == "ValueError: negative ping"


async def test_publish_outside_declared_outputs_is_refused(home):
    bus = MemoryBus(home)
    echo = Echo(bus)
    try:
        echo.publish(system.PING, Ping(n=1))
    except ValueError as exc:
        assert "does not declare" in str(exc)
    else:
        raise AssertionError("publish of an undeclared topic must fail")


class Flaky(Agent):
    name = "flaky"
    publishes = (system.AGENT_STATUS,)

    def __init__(self, bus, clock, dies: int):
        super().__init__(bus, clock)
        self.dies = dies
        self.started = 0

    async def run(self) -> None:
        self.started += 1
        if self.started <= self.dies:
            raise RuntimeError("task died")
        self.publish(system.AGENT_STATUS, AgentStatus(agent=self.name, restarts=self.stats.restarts))
        await asyncio.Event().wait()


def test_dead_task_restarted_with_backoff(agent_failures):
    async def main(clock: VirtualClock):
        bus = MemoryBus("restart")
        status = bus.subscribe(system.AGENT_STATUS)
        async with Runner(bus, clock, backoff_s=(0.1, 5.0)) as runner:
            agent = Flaky(bus, clock, dies=3)
            await runner.start(agent)
            got = await asyncio.wait_for(status.receive(), 10)
        return got.msg, clock.now(), agent.started

    msg, t, started = run_virtual(main)
    assert started == 4 and msg.restarts == 3
    assert abs(t - (0.1 + 0.2 + 0.4)) < 1e-6  # exponential backoff, measured on the virtual clock
    assert [(f.event, f.context["task"], f.context["restart_in_s"]) for f in agent_failures.failures] == [
        ("agent.task_died", "run", 0.1), ("agent.task_died", "run", 0.2), ("agent.task_died", "run", 0.4)]


@pytest.mark.slow  # seconds, not milliseconds: among the slowest tests of the quick selection
@settings(max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(payloads=st.lists(st.binary(max_size=64), min_size=1, max_size=5))
def test_decode_fuzz_agent_survives_and_counts(payloads):
    async def main(clock):
        bus = MemoryBus("fuzz")
        pongs = bus.subscribe(system.PONG)
        async with Runner(bus, clock) as runner:
            echo = Echo(bus, clock)
            await runner.start(echo)
            bad = 0
            for p in payloads:
                try:
                    msgspec.msgpack.Decoder(Ping).decode(p)
                    valid = True
                except msgspec.DecodeError:
                    valid = False
                bad += not valid
                bus.publish_raw("system/ping", p)
            bus.publish(system.PING, Ping(n=10**6))
            while (s := await asyncio.wait_for(pongs.receive(), 5)).msg.n != 10**6:
                pass
            return bad, bus.stats.decode_errors[bus.key(system.PING)]

    bad, counted = run_virtual(main)
    assert bad == counted


class Talker(Agent):
    """Publishes at seeded random intervals; the trace must repeat for the same seed."""

    name = "talker"
    publishes = (system.PING,)

    def __init__(self, bus, clock, seed):
        super().__init__(bus, clock)
        self.rng = random.Random(seed)

    async def run(self):
        for n in range(50):
            await self.clock.sleep(self.rng.uniform(0.0, 120.0))
            self.publish(system.PING, Ping(n=n))


class Listener(Agent):
    name = "listener"
    publishes = (system.PONG,)

    def __init__(self, bus, clock, trace):
        super().__init__(bus, clock)
        self.trace = trace

    @on(system.PING)
    async def on_ping(self, msg: Ping):
        await self.clock.sleep(0.5)
        self.trace.append((round(self.clock.now(), 6), msg.n, msg.header.stamp))

    @every(60.0)
    async def tick(self):
        self.trace.append((round(self.clock.now(), 6), "tick"))


def run_trace(seed: int):
    async def main(clock):
        bus = MemoryBus("det")
        trace: list = []
        async with Runner(bus, clock) as runner:
            await runner.start(Talker(bus, clock, seed), Listener(bus, clock, trace))
            await clock.sleep(50 * 120.0)
        return trace

    return run_virtual(main)


def test_virtual_clock_same_seed_same_trace():
    import time

    t0 = time.perf_counter()
    a, b, c = run_trace(1), run_trace(1), run_trace(2)
    assert a == b and a != c
    assert len([e for e in a if e[1] != "tick"]) == 50
    assert a[-1][0] > 1000  # hours of simulated time ...
    assert time.perf_counter() - t0 < 5  # ... in a few wall seconds


async def test_stop_is_prompt_and_complete(home):
    bus = MemoryBus(home)
    runner = Runner(bus)
    await runner.start(Echo(bus), Listener(bus, None, []))
    loop = asyncio.get_running_loop()
    t0 = loop.time()
    await runner.stop()
    assert loop.time() - t0 < 2.0
    assert await bus.alive_agents() == []
    assert all(t.done() for t in runner._tasks)


class Driver(Agent):
    """Counts drive commands it executes."""

    name = "driver"
    publishes = ()

    def __init__(self, bus, clock=None):
        super().__init__(bus, clock)
        self.executed: list[float] = []

    @on(A.DRIVE)
    async def on_drive(self, msg) -> None:
        self.executed.append(msg.v)


async def test_resent_commands_run_once_and_a_restarted_sender_is_heard(home):
    bus = MemoryBus(home)
    async with Runner(bus) as runner:
        driver = Driver(bus)
        await runner.start(driver)
        for epoch, seqs in ((7, (1, 2, 3, 1, 2, 3, 4)), (8, (1, 2))):  # a re-send, then a restart
            for seq in seqs:
                bus.publish(A.DRIVE, A.VelocityCmd(v=float(seq), omega=0.0,
                                                   header=Header(source="action", seq=seq, epoch=epoch)))
        bus.publish(A.DRIVE, A.VelocityCmd(v=-1.0, omega=0.0, header=Header(source="action", seq=3, epoch=8)))
        async def until_last():
            while not driver.executed or driver.executed[-1] != -1.0:
                await asyncio.sleep(0)
        await asyncio.wait_for(until_last(), 1)
    assert driver.executed == [1.0, 2.0, 3.0, 4.0, 1.0, 2.0, -1.0]


def test_an_overridden_handler_subscribes_once():
    class Base(Agent):
        name = "base"

        @on(system.PING)
        async def on_ping(self, msg):
            pass

    class Child(Base):
        name = "child"

        @on(system.PING)
        async def on_ping(self, msg):
            pass

    assert [h[0] for h in Child.handlers()] == ["on_ping"]
