"""Structured concurrency: an agent's background work lives in its task group, and failures show."""
from __future__ import annotations

import asyncio

import pytest

from bus_schemas import system
from bus_schemas.system import Ping
from agents.runtime.agent import Agent, on
from agents.runtime.memory_bus import MemoryBus
from agents.runtime.runner import Runner
from tests.support.failures import no_unexpected_failures


class Spawner(Agent):
    """Each ping starts background work: n >= 0 waits forever, n < 0 raises."""

    name = "spawner"
    publishes = (system.PONG,)

    def __init__(self, bus, clock=None):
        super().__init__(bus, clock)
        self.started = asyncio.Event()
        self.cleaned_up = 0

    @on(system.PING)
    async def on_ping(self, msg: Ping) -> None:
        self.spawn(self._work(msg.n), name=f"work{msg.n}")

    async def _work(self, n: int) -> None:
        if n < 0:
            raise ValueError("background bug")
        try:
            self.started.set()
            self.publish(system.PONG, Ping(n=n))
            await asyncio.get_running_loop().create_future()
        finally:
            await asyncio.sleep(0)  # cleanup that itself awaits: stop() must wait for it
            self.cleaned_up += 1


async def test_stopping_the_runner_cancels_and_awaits_what_an_agent_spawned(home):
    bus = MemoryBus(home)
    runner = Runner(bus)
    agent = Spawner(bus)
    await runner.start(agent)
    bus.publish(system.PING, Ping(n=1))
    bus.publish(system.PING, Ping(n=2))
    pongs = bus.subscribe(system.PONG)
    await asyncio.wait_for(agent.started.wait(), 5)
    await runner.stop()
    assert agent.cleaned_up == 2
    with pytest.raises(RuntimeError, match="spawner: spawn"):
        agent.spawn(agent._work(3))  # a stopped agent starts nothing
    pongs.close()


async def test_a_spawned_task_that_raises_is_logged_and_the_agent_keeps_serving(home, agent_failures):
    bus = MemoryBus(home)
    pongs = bus.subscribe(system.PONG)
    async with Runner(bus) as runner:
        agent = Spawner(bus)
        await runner.start(agent)
        bus.publish(system.PING, Ping(n=-1))
        bus.publish(system.PING, Ping(n=7))
        got = await asyncio.wait_for(pongs.receive(), 5)
    assert got.msg.n == 7
    [failure] = agent_failures.failures
    assert (failure.event, failure.agent, failure.context["task"]) == ("agent.task_died", "spawner", "work-1")
    assert failure.error == "ValueError: background bug"


def test_spawn_before_the_runner_started_the_agent_is_refused():
    agent = Spawner(MemoryBus("nostart"))
    with pytest.raises(RuntimeError, match="needs the agent started"):
        agent.spawn(agent._work(1))


async def test_an_unexpected_handler_error_fails_the_test_and_names_agent_and_key(home, agent_failures):
    class Broken(Agent):
        name = "broken"

        @on(system.PING)
        async def on_ping(self, msg: Ping) -> None:
            raise KeyError("missing")

    bus = MemoryBus(home)
    with pytest.raises(pytest.fail.Exception) as failed:
        with no_unexpected_failures():
            async with Runner(bus) as runner:
                agent = Broken(bus)
                await runner.start(agent)
                bus.publish(system.PING, Ping(n=1))
                while agent.stats.handler_errors == 0:
                    await asyncio.sleep(0)
    text = str(failed.value)
    assert agent_failures.events() == ["agent.handler_error"]  # this test's own watch heard it too
    assert f"agent.handler_error in broken (key={bus.key(system.PING)} seq=0): KeyError: 'missing'" in text


@pytest.mark.agent_errors_expected
async def test_a_test_marked_as_expecting_agent_errors_passes_with_them(home):
    bus = MemoryBus(home)
    async with Runner(bus) as runner:
        agent = Spawner(bus)
        await runner.start(agent)
        bus.publish(system.PING, Ping(n=-1))
        while agent.stats.handled == 0:
            await asyncio.sleep(0)
        await asyncio.sleep(0)


# --- @on checks the handler's annotation against what the key delivers, when the class is made

def test_a_handler_annotated_with_another_type_than_its_topic_is_refused_at_class_creation():
    from bus_schemas.system import AgentStatus

    with pytest.raises(TypeError) as err:
        class Crossed(Agent):
            name = "crossed"

            @on(system.PING)
            async def on_ping(self, msg: AgentStatus) -> None:
                pass
    assert str(err.value) == ("agent 'crossed': handler Crossed.on_ping is annotated AgentStatus "
                              "but @on('system/ping') delivers Ping")


def test_a_sample_handler_must_take_a_sample():
    with pytest.raises(TypeError, match=r"handler Tap.on_any is annotated Ping but @on\('system/\*'\) delivers Sample"):
        class Tap(Agent):
            name = "tap"

            @on("system/*")
            async def on_any(self, sample: Ping) -> None:
                pass


def test_matching_supertype_union_and_unannotated_handlers_are_accepted():
    from agents.runtime.bus import Sample
    from bus_schemas._base import Message

    class Fine(Agent):
        name = "fine"

        @on(system.PING)
        async def exact(self, msg: Ping) -> None: ...

        @on(system.PING)
        async def base(self, msg: Message) -> None: ...

        @on(system.PING)
        async def union(self, msg: Ping | None) -> None: ...

        @on(system.PING)
        async def bare(self, msg) -> None: ...

        @on(system.PING, sample=True)
        async def raw(self, sample: Sample) -> None: ...

    assert len(Fine.handlers()) == 5


def test_an_annotation_naming_a_later_defined_class_is_checked_by_name():
    with pytest.raises(TypeError, match="annotated NotYetDefined but @on"):
        class Early(Agent):
            name = "early"

            @on(system.PING)
            async def on_ping(self, msg: "NotYetDefined") -> None:  # noqa: F821
                pass


async def test_background_work_cancelled_before_it_started_leaves_no_unawaited_coroutine(home):
    bus = MemoryBus(home)
    async with Runner(bus) as runner:
        agent = Spawner(bus)
        await runner.start(agent)
        task = agent.spawn(agent._work(1))
        task.cancel()  # before the loop ever ran it: filterwarnings=error turns a "never awaited" into a failure
        with pytest.raises(asyncio.CancelledError):
            await task
    import gc

    gc.collect()
    assert agent.cleaned_up == 0


# --- work in threads on the virtual clock: time stands still while it runs, results come in order

class Worker(Agent):
    """Hands each ping to a thread that takes a random real time; notes when the result came back."""

    publishes = ()

    def __init__(self, bus, clock, name: str, trace: list):
        self.name = name
        super().__init__(bus, clock)
        self.trace = trace

    @on(system.PING)
    async def on_ping(self, msg: Ping) -> None:
        import random as real_random
        import time

        def work(n: int) -> int:
            time.sleep(real_random.uniform(0.0, 0.004))  # thread timing that differs run to run
            return n

        n = await self.run_in_thread(work, msg.n)
        self.trace.append((round(self.clock.now(), 6), self.name, n))


def _thread_trace() -> list:
    from agents.runtime.clock import run_virtual

    async def main(clock):
        bus = MemoryBus("threads")
        trace: list = []
        async with Runner(bus, clock) as runner:
            workers = [Worker(bus, clock, f"w{i}", trace) for i in range(3)]
            await runner.start(*workers)
            for n in range(8):
                bus.publish(system.PING, Ping(n=n))
                await clock.sleep(0.5)
            while len(trace) < 24:
                await clock.sleep(0.5)
        return trace

    return run_virtual(main)


def test_thread_results_arrive_in_a_deterministic_order_at_the_instant_the_work_started():
    a, b, c = _thread_trace(), _thread_trace(), _thread_trace()
    assert a == b == c
    assert [t for t, _, _ in a] == [0.5 * n for n in range(8) for _ in range(3)]  # no simulated time passed
    assert [(w, n) for _, w, n in a] == [(f"w{i}", n) for n in range(8) for i in range(3)]  # in hand-out order


# --- TaskSet: the tasks of a tool or an assembly end with their owner

async def test_a_task_set_cancels_and_awaits_its_tasks_and_then_refuses_new_ones():
    from agents.runtime.tasks import TaskSet

    ended: list[str] = []

    async def forever(tag: str) -> None:
        try:
            await asyncio.get_running_loop().create_future()
        finally:
            await asyncio.sleep(0)
            ended.append(tag)

    async def fails() -> None:
        raise ValueError("pump bug")

    async with TaskSet() as tasks:
        tasks.start(forever("a"))
        tasks.start(forever("b"))
        failing = tasks.start(fails())
        with pytest.raises(ValueError, match="pump bug"):
            await failing  # the awaiter gets the exception, as with any task
        await asyncio.sleep(0)
        assert len(tasks) == 2
    assert sorted(ended) == ["a", "b"] and len(tasks) == 0
    with pytest.raises(RuntimeError, match="closed"):
        tasks.start(forever("c"))
