"""Replay: timing on the virtual clock, key filters, home rewriting, and compare into a fresh agent."""
from __future__ import annotations

import asyncio

import pytest

import agents.systems.registry
from bus_schemas import action as A
from bus_schemas import system
from bus_schemas.system import Ping
from agents.tools.recording import Recording, compare_messages, compare_replay, diff, replay
from agents.runtime.agent import Agent, on
from agents.runtime.clock import run_virtual
from agents.runtime.memory_bus import MemoryBus


def _replay_collect(path, bus_home, **kw):
    """Replay into a MemoryBus on a virtual clock; return [(clock time, key, payload)] and stats."""

    async def main(clock):
        bus = MemoryBus(bus_home)
        tap = bus.subscribe("hearth/**", raw=True)
        seen = []
        stats = await replay(bus, path, clock=clock,
                             on_publish=lambda m, key: seen.append((clock.now(), m.time)), **kw)
        got = []
        while (s := tap.receive_nowait()) is not None:
            got.append((s.key, s.payload))
        await bus.close()
        return seen, got, stats

    return run_virtual(main)


def test_replay_keeps_original_timing_and_bytes(scenario):
    seen, got, stats = _replay_collect(scenario.path, scenario.home, origin=0.0)
    assert stats.complete and stats.problems == [] and stats.skipped == 0
    assert all(abs(now - t) < 1e-9 for now, t in seen)  # published at its recorded clock time
    ours = [(k, p) for k, p in got if not k.endswith("/system/pong")]
    assert ours == scenario.published


def test_speed_and_as_fast_as_possible(scenario):
    seen, _, _ = _replay_collect(scenario.path, scenario.home, speed=4.0)
    t0 = seen[0][1]
    assert all(abs(now - (t - t0) / 4.0) < 1e-9 for now, t in seen)
    seen, _, _ = _replay_collect(scenario.path, scenario.home, as_fast_as_possible=True)
    assert max(now for now, _ in seen) == 0.0  # no waiting at all


def test_keys_filter_and_home_rewrite(scenario):
    _, got, stats = _replay_collect(scenario.path, "elsewhere", keys=["world/*"], exclude=["world/laser"],
                                    home="elsewhere")
    keys = {k for k, _ in got}
    assert keys == {"hearth/elsewhere/world/state", "hearth/elsewhere/world/camera"}
    assert stats.published == 20 + 41


def test_replay_into_fresh_echo_agent_reproduces_recorded_outputs(scenario):
    report = compare_replay(scenario.path, "system/pong")
    assert report.agent == "echo"
    assert report.recorded == report.replayed == report.identical == 10
    assert report.ok, report.format()
    # with the virtual clock started where the recorder's did, even the headers agree (stamp,
    # source, seq), all but the epoch, which every agent instance draws at random
    strict = compare_replay(scenario.path, "system/pong", ignore=("header.epoch",))
    assert strict.ok, strict.format()
    assert not compare_replay(scenario.path, "system/pong", ignore=()).ok


class _DriftingEcho(Agent):
    """An echo that gets ping 3 and later wrong — what a regression would look like."""

    name = "echo"
    publishes = (system.PONG,)

    @on(system.PING)
    async def on_ping(self, msg: Ping) -> None:
        self.publish(system.PONG, Ping(n=msg.n + (1 if msg.n >= 3 else 0), body=msg.body))


def test_compare_reports_the_differences_of_a_changed_agent(scenario, monkeypatch):
    monkeypatch.setattr(agents.systems.registry, "agent_class", lambda name: _DriftingEcho)
    report = compare_replay(scenario.path, f"hearth/{scenario.home}/system/pong", agent="echo")
    assert not report.ok
    assert report.identical == 3 and len(report.differing) == 7
    assert [pid for pid, _ in report.differing] == list(range(3, 10))
    assert all([d.path for d in ds] == ["n"] for _, ds in report.differing)
    assert report.max_abs_error == {"n": 1.0}
    assert "DIFFERENT" in report.format() and "n: 3 -> 4" in report.format()


def test_diff_tolerance_paths_and_pairing():
    a = {"x": 1.0, "arm": {"angle": 90.0}, "pts": [[1.0, 2.0]], "name": "a", "header": {"seq": 1}}
    b = {"x": 1.0 + 1e-9, "arm": {"angle": 90.5}, "pts": [[1.0, 2.0], [3.0, 4.0]], "name": "b", "header": {"seq": 2}}
    ds = {d.path: (d.recorded, d.replayed) for d in diff(a, b)}
    assert ds == {"arm.angle": (90.0, 90.5), "pts.length": (1, 2), "name": ("a", "b")}
    assert [d.path for d in diff(a, b, abs_tol=1.0, ignore=("header", "name", "pts"))] == []
    assert {d.path for d in diff(a, b, ignore=())} >= {"header.seq"}
    # pairing by a field tolerates a missing message in the middle
    rec = [{"frame_seq": i, "v": i} for i in range(5)]
    new = [{"frame_seq": i, "v": i} for i in (0, 1, 3, 4, 5)]
    r = compare_messages("k", "a", rec, new, match="frame_seq")
    assert r.missing == [2] and r.extra == [5] and r.identical == 4 and not r.ok
    by_order = compare_messages("k", "a", rec, new)
    assert len(by_order.differing) == 3


def test_relative_compare_key_needs_a_single_home(scenario, tmp_path):
    rec = Recording(scenario.path)
    assert rec.homes() == [] and list(rec.messages(keys=())) == [] and rec.homes() == [scenario.home]
    assert len(rec.read_channels()) == 8
    with pytest.raises(agents.systems.registry.UnknownAgent):
        compare_replay(scenario.path, "nobody/output")


def test_recorder_exclude_and_overlapping_expressions(tmp_path, home):
    """Overlapping expressions record each message once; excluded keys are not recorded."""
    from agents.tools.recording import Recorder
    from bus_schemas import world
    from bus_schemas.world import Clock

    path = tmp_path / "sel.mcap"

    async def main(clock):
        bus = MemoryBus(home)
        async with Recorder(bus, path, ["system/*", "**"], exclude=["world/clock"], clock=clock):
            for n in range(3):
                bus.publish(system.PING, Ping(n=n))
                bus.publish(world.CLOCK, Clock(sim_time=n))
                bus.publish(system.AGENT_STATUS, system.AgentStatus(agent="a"))
                await clock.sleep(0.1)
        await bus.close()

    run_virtual(main)
    keys = [m.channel.relative_key for m in Recording(path).messages()]
    assert keys == ["system/ping", "system/status"] * 3


@pytest.mark.parametrize("count", [1, 63, 64, 65, 200])
def test_batched_deliveries_are_written_in_publish_order(tmp_path, home, count):
    """The first expression's deliveries are collected in batches, the second's written at once:
    the file still holds every message in the order published, the last partial batch too."""
    from agents.tools.recording import Recorder
    from bus_schemas import world
    from bus_schemas.world import Clock

    path = tmp_path / "order.mcap"

    async def main(clock):
        bus = MemoryBus(home)
        async with Recorder(bus, path, ["system/*", "world/*"], clock=clock) as rec:
            for n in range(count):
                bus.publish(system.PING, Ping(n=n))
                if n % 3 == 0:
                    bus.publish(world.CLOCK, Clock(sim_time=n))
                await clock.sleep(0.01)
        await bus.close()
        return rec.received

    received = run_virtual(main)
    got = [(m.channel.relative_key, m.decode()) for m in Recording(path).messages()]
    want = []
    for n in range(count):
        want.append(("system/ping", n))
        if n % 3 == 0:
            want.append(("world/clock", float(n)))
    assert [(k, msg.n if k == "system/ping" else msg.sim_time) for k, msg in got] == want
    assert received == len(want)


from bus_schemas._base import Service  # noqa: E402
from agents.runtime.agent import serves  # noqa: E402

DOUBLE = Service("server", "double", Ping, Ping, "test service")


class _Server(Agent):
    name = "server"

    @serves(DOUBLE)
    async def double(self, req: Ping) -> Ping:
        return Ping(n=2 * req.n)


class _Client(Agent):
    """Answers each ping with a pong computed by asking the server (a query: not recorded)."""

    name = "client"
    publishes = (system.PONG,)

    @on(system.PING)
    async def on_ping(self, msg: Ping) -> None:
        try:
            reply = await self.request(DOUBLE, Ping(n=msg.n), timeout=0.5)
            n = reply.n
        except TimeoutError:
            n = -1
        self.publish(system.PONG, Ping(n=n))


def test_compare_runs_the_services_an_agent_needs_beside_it(tmp_path, home, monkeypatch):
    from agents.tools.recording import record_bus
    from agents.runtime.runner import Runner

    path = tmp_path / "svc.mcap"

    async def main(clock):
        bus = MemoryBus(home)
        async with record_bus(bus, path, clock):
            async with Runner(bus, clock) as runner:
                await runner.start(_Client(bus, clock), _Server(bus, clock))
                for n in range(4):
                    bus.publish(system.PING, Ping(n=n))
                    await clock.sleep(1.0)
        await bus.close()

    run_virtual(main)
    monkeypatch.setattr(agents.systems.registry, "agent_class", {"client": _Client, "server": _Server}.__getitem__)
    alone = compare_replay(path, "system/pong", agent="client")
    assert not alone.ok and {d.replayed for _, ds in alone.differing for d in ds} == {-1}
    together = compare_replay(path, "system/pong", agent="client", with_agents=["server"])
    assert together.ok and together.identical == 4, together.format()


def test_new_epochs_let_a_running_agent_take_the_same_commands_again(tmp_path, home):
    """Commands are run once per (sender, epoch, seq): a second replay needs fresh epochs."""
    from bus_schemas._base import Header
    from bus_schemas.action import VelocityCmd
    from agents.tools.recording import record_bus
    from agents.runtime.runner import Runner

    path = tmp_path / "cmd.mcap"

    async def record(clock):
        bus = MemoryBus(home)
        async with record_bus(bus, path, clock):
            for seq in (1, 2, 3):
                bus.publish(A.DRIVE, VelocityCmd(v=0.1 * seq, omega=0.0,
                                                     header=Header(stamp=clock.now(), source="planner", seq=seq, epoch=7)))
                await clock.sleep(0.1)
        await bus.close()

    run_virtual(record)

    class Base(Agent):
        name = "base"

        async def setup(self) -> None:
            self.got = []

        @on(A.DRIVE)
        async def drive(self, msg: VelocityCmd) -> None:
            self.got.append(msg.v)

    async def twice(clock, new_epochs):
        bus = MemoryBus(home)
        base = Base(bus, clock)
        async with Runner(bus, clock) as runner:
            await runner.start(base)
            await replay(bus, path, clock=clock)
            await replay(bus, path, clock=clock, new_epochs=new_epochs)
            await clock.sleep(0.5)
        await bus.close()
        return len(base.got)

    assert run_virtual(lambda c: twice(c, False)) == 3  # the repeats were dropped
    assert run_virtual(lambda c: twice(c, True)) == 6


def test_a_failing_writer_is_reported_when_the_recording_stops(tmp_path, home, monkeypatch):
    from agents.tools.recording import RecordingWriteError, record_bus
    from agents.tools.recording.writer import BusWriter

    def broken(self, key, payload, recv_time):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(BusWriter, "write", broken)

    async def main(clock):
        bus = MemoryBus(home)
        try:
            with pytest.raises(RecordingWriteError, match="No space left on device"):
                async with record_bus(bus, tmp_path / "full.mcap", clock):
                    for n in range(5):  # the loop never blocks on the dead writer
                        bus.publish(system.PING, Ping(n=n))
                        await clock.sleep(0.1)
        finally:
            await bus.close()

    run_virtual(main)
    assert Recording(tmp_path / "full.mcap").read_channels() == {}  # closed properly, just empty


def test_a_writer_that_falls_behind_holds_the_loop_back_and_loses_nothing(tmp_path, home):
    from agents.tools.recording import Recorder

    path = tmp_path / "tight.mcap"

    async def main(clock):
        bus = MemoryBus(home)
        async with Recorder(bus, path, clock=clock, max_pending_bytes=1) as rec:  # every batch waits
            for n in range(300):
                bus.publish(system.PING, Ping(n=n, body=b"x" * 100))
                await asyncio.sleep(0)
        await bus.close()
        return rec.received

    assert run_virtual(main) == 300
    assert [m.decode().n for m in Recording(path).messages()] == list(range(300))
