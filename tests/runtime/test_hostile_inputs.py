"""What a stranger's payloads cannot do to an agent: any decoder exception (RecursionError on deep
nesting included) and any oversize payload is dropped and counted per key, logged once per key per
interval; a handler failure never ends the subscription; restart back-off resets after a healthy
run; guarded inputs need a header and are never taken twice; a stuck consumer shows in its lag."""
from __future__ import annotations

import asyncio
import math
import time

import msgspec
import pytest
import structlog

from bus_schemas import action as A
from bus_schemas import dialogue as D
from bus_schemas import system
from bus_schemas._base import Header
from bus_schemas.keys import max_bytes
from bus_schemas.system import Ping
from agents.runtime.agent import Agent, on
from agents.runtime.bus import LogLimiter, Rejected, decode_checked, decoder_for
from agents.runtime.clock import run_virtual
from agents.runtime.memory_bus import MemoryBus
from agents.runtime.replay import REPEAT, STALE, UNSTAMPED, ReplayGuard
from agents.runtime.runner import Runner


def nested_utterance(depth: int) -> bytes:
    head = msgspec.msgpack.encode({"type": "UtteranceEvent", "text": "go to the kitchen"})
    return bytes([head[0] + 1]) + head[1:] + msgspec.msgpack.encode("x") + b"\x91" * depth + b"\xc0"


def test_deep_nesting_raises_recursion_error_in_msgspec_and_the_bus_turns_it_into_a_drop():
    payload = nested_utterance(5_000)
    with pytest.raises(RecursionError):
        msgspec.msgpack.Decoder(D.UtteranceEvent).decode(payload)
    with pytest.raises(Rejected) as rejected:
        decode_checked(decoder_for(D.UtteranceEvent), payload, max_bytes("dialogue/utterance"))
    assert rejected.value.code == "decode_error" and "RecursionError" in str(rejected.value)
    with pytest.raises(Rejected) as big:
        decode_checked(decoder_for(D.UtteranceEvent), b"\x00" * (max_bytes("dialogue/utterance") + 1),
                       max_bytes("dialogue/utterance"))
    assert big.value.code == "oversize"


class Listener(Agent):
    name = "listener"
    publishes = (D.REPLY,)

    def __init__(self, bus, clock=None):
        super().__init__(bus, clock)
        self.heard: list[str] = []

    @on(D.UTTERANCE)
    async def on_utterance(self, msg: D.UtteranceEvent) -> None:
        if msg.text == "boom":
            raise RuntimeError("handler bug")
        self.heard.append(msg.text)


async def _settle(runner) -> None:
    while any(s.statistics()["depth"] for s in runner._subs):
        await asyncio.sleep(0)
    await asyncio.sleep(0)


async def test_nested_huge_and_failing_inputs_are_counted_and_the_consumer_keeps_going(home, agent_failures):
    bus = MemoryBus(home)
    key = bus.key(D.UTTERANCE)
    with structlog.testing.capture_logs() as logs:
        async with Runner(bus) as runner:
            agent = Listener(bus)
            await runner.start(agent)
            for _ in range(5):
                bus.publish_raw(D.UTTERANCE.key, nested_utterance(5_000))
            bus.publish_raw(D.UTTERANCE.key, msgspec.msgpack.encode({"type": "UtteranceEvent", "text": "x" * 10**6}))
            bus.publish(D.UTTERANCE, D.UtteranceEvent(text="boom"))
            bus.publish(D.UTTERANCE, D.UtteranceEvent(text="hello"))
            await _settle(runner)
            status = runner.status(agent)
    assert agent.heard == ["hello"] and agent.stats.handler_errors == 1 and agent.stats.restarts == 0
    assert [(f.event, f.agent, f.error) for f in agent_failures.failures] == [
        ("agent.handler_error", "listener", "RuntimeError: handler bug")]
    assert bus.stats.decode_errors[key] == 5 and bus.stats.oversize[key] == 1
    assert status.drops == {f"decode_error {key}": 5, f"oversize {key}": 1} and status.decode_errors == 5
    decode_logs = [e for e in logs if e["event"] == "bus.decode_error"]
    assert len(decode_logs) == 1 and decode_logs[0]["key"] == key  # five in a row: logged once per interval


def test_the_log_limiter_logs_once_per_key_per_interval_and_counts_the_rest(monkeypatch):
    now = [100.0]
    monkeypatch.setattr(time, "monotonic", lambda: now[0])
    limiter = LogLimiter(interval_s=10.0)
    with structlog.testing.capture_logs() as logs:
        for _ in range(5):
            limiter.warning("bus.decode_error", "k1")
        limiter.warning("bus.decode_error", "k2")
        now[0] += 10.0
        limiter.warning("bus.decode_error", "k1")
    assert [(e["key"], e["suppressed"]) for e in logs] == [("k1", 0), ("k2", 0), ("k1", 4)]


def test_the_replay_guard_drops_unstamped_repeated_and_stale_samples():
    g = ReplayGuard(window_s=30.0, max_streams=2)
    h = lambda seq, stamp=100.0, src="op", epoch=1: Header(stamp=stamp, source=src, seq=seq, epoch=epoch)  # noqa: E731
    assert g.check("k", None) == UNSTAMPED and g.check("k", Header()) == UNSTAMPED
    assert g.check("k", h(1, stamp=math.nan)) == UNSTAMPED
    assert g.check("k", h(1)) is None and g.check("k", h(1)) == REPEAT and g.check("k", h(0, src="x")) == UNSTAMPED
    assert g.check("k", h(2, stamp=60.0)) == STALE  # 40 s behind this stream's newest stamp
    assert g.check("k", h(3, stamp=80.0)) is None
    assert g.check("k", h(1, epoch=2)) is None  # a restarted sender: a new stream
    assert g.check("other", h(1)) is None  # per key
    assert len(g._streams) == 2  # bounded: the stream seen first was forgotten


class Driver(Agent):
    name = "driver"
    publishes = ()

    def __init__(self, bus, clock=None):
        super().__init__(bus, clock)
        self.commands: list[float] = []

    @on(A.DRIVE)
    async def on_drive(self, msg: A.VelocityCmd) -> None:
        self.commands.append(msg.v)


async def test_guarded_inputs_need_a_header_and_run_once(home):
    bus = MemoryBus(home)
    key = bus.key(A.DRIVE)
    async with Runner(bus) as runner:
        agent = Driver(bus)
        await runner.start(agent)
        bare = msgspec.msgpack.encode({"type": "VelocityCmd", "v": 9.0, "omega": 0.0})  # a stranger's, no header
        bus.publish_raw(A.DRIVE.key, bare)
        stamped = A.VelocityCmd(v=1.0, omega=0.0, header=Header(stamp=5.0, source="op", seq=1, epoch=3))
        for _ in range(3):
            bus.publish(A.DRIVE, stamped)
        bus.publish(A.DRIVE, A.VelocityCmd(v=2.0, omega=0.0))  # our own bus stamps what a script leaves bare
        bus.publish(A.DRIVE, A.VelocityCmd(v=3.0, omega=0.0))
        await _settle(runner)
        status = runner.status(agent)
    assert agent.commands == [1.0, 2.0, 3.0]
    assert status.drops == {f"unstamped {key}": 1, f"repeat {key}": 2} and agent.stats.duplicates == 2


class Stuck(Agent):
    name = "stuck"
    publishes = ()

    def __init__(self, bus, clock=None):
        super().__init__(bus, clock)
        self.release = asyncio.Event()
        self.entered = asyncio.Event()

    @on(system.PING)
    async def on_ping(self, msg: Ping) -> None:
        self.entered.set()
        await self.release.wait()


async def test_a_consumer_that_does_not_drain_shows_a_growing_lag(home):
    bus = MemoryBus(home)
    async with Runner(bus) as runner:
        agent = Stuck(bus)
        await runner.start(agent)
        bus.publish(system.PING, Ping(n=1))
        bus.publish(system.PING, Ping(n=2))
        await asyncio.wait_for(agent.entered.wait(), 5)
        assert runner.status(agent).queued == 1
        t0 = time.monotonic()
        while runner.status(agent).lag_s < 0.05:  # real time passes while the handler is stuck
            assert time.monotonic() - t0 < 10
            await asyncio.sleep(0.01)
        agent.release.set()
        await _settle(runner)
        assert runner.status(agent).lag_s == 0.0 and runner.status(agent).queued == 0


class Dies(Agent):
    name = "dies"
    publishes = ()

    def __init__(self, bus, clock, plan):
        super().__init__(bus, clock)
        self.plan = list(plan)  # seconds each run lives before it dies
        self.starts: list[float] = []

    async def run(self) -> None:
        self.starts.append(self.clock.now())
        if not self.plan:
            await asyncio.Event().wait()
        await self.clock.sleep(self.plan.pop(0))
        raise RuntimeError("died")


def test_backoff_resets_after_a_healthy_period(agent_failures):
    async def main(clock):
        bus = MemoryBus("backoff")
        async with Runner(bus, clock, backoff_s=(1.0, 64.0), healthy_after_s=10.0) as runner:
            agent = Dies(bus, clock, [0.0, 0.0, 0.0, 50.0, 0.0])
            await runner.start(agent)
            while len(agent.starts) < 6:
                await clock.sleep(1.0)
        return agent.starts

    starts = run_virtual(main)
    gaps = [round(b - a, 3) for a, b in zip(starts, starts[1:])]
    # dies at once three times (1, 2, 4 s back-off), then lives 50 s: the next delay starts over at 1 s
    assert gaps == [1.0, 2.0, 4.0, 51.0, 2.0], gaps
    assert agent_failures.events() == ["agent.task_died"] * 5


def test_the_dialogue_reads_a_bounded_utterance_before_any_per_word_work():
    from agents.dialogue import bounded
    from bus_schemas.keys import UTTERANCE_TEXT_MAX_CHARS
    from dialogue.discourse import MAX_TOKENS

    t0 = time.perf_counter()
    huge = bounded("go " * 5_000_000)  # 15 MB, as a process-local publisher could hand it over
    assert time.perf_counter() - t0 < 1.0
    assert len(huge) <= UTTERANCE_TEXT_MAX_CHARS and len(huge.split()) == MAX_TOKENS + 1
    assert bounded("go to the kitchen") == "go to the kitchen"
    assert len(bounded("x" * 10**6)) == UTTERANCE_TEXT_MAX_CHARS


class TwoHandlers(Agent):
    name = "two"
    publishes = ()

    def __init__(self, bus, clock=None):
        super().__init__(bus, clock)
        self.seen: list[str] = []

    @on(A.DRIVE)
    async def first(self, msg: A.VelocityCmd) -> None:
        self.seen.append("first")

    @on(A.DRIVE)
    async def second(self, msg: A.VelocityCmd) -> None:
        self.seen.append("second")


async def test_each_handler_of_a_guarded_key_takes_each_command_once(home):
    bus = MemoryBus(home)
    async with Runner(bus) as runner:
        agent = TwoHandlers(bus)
        await runner.start(agent)
        cmd = A.VelocityCmd(v=1.0, omega=0.0, header=Header(stamp=1.0, source="op", seq=1, epoch=1))
        bus.publish(A.DRIVE, cmd)
        bus.publish(A.DRIVE, cmd)
        await _settle(runner)
    assert sorted(agent.seen) == ["first", "second"] and agent.stats.duplicates == 2
