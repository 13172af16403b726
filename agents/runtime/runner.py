"""Hosts agents on one event loop and one bus: readiness, supervision, clean shutdown.

``async with Runner(bus, clock) as runner: await runner.start(*agents)`` declares every agent's
subscriptions, queryables and liveliness token first, and only then starts handlers, periodic
tasks and ``run()`` mains — so nothing an agent publishes at start-up is lost to a sibling that
was not yet listening. ``stop()`` cancels everything and returns within a bounded time.

Each agent's tasks (its handlers, periodic tasks, ``run()`` and whatever it starts with
``Agent.spawn``) live in one ``asyncio.TaskGroup`` the runner holds open for that agent, so stopping
the agent cancels and awaits all of them; no task of an agent outlives it.
"""
from __future__ import annotations

import asyncio
import functools
import signal

import msgspec
import structlog

from bus_schemas.system import AGENT_STATUS, AgentStatus
from agents.runtime.agent import Agent
from agents.runtime.bus import Bus, Declaration
from agents.runtime.clock import Clock, WallClock
from agents.runtime.failures import TASK_DIED, log_failure

log = structlog.get_logger("hearth.runner")
MAX_DROP_ENTRIES = 64  # per status report: the keys are the agent's own inputs, this is a backstop


class Runner:
    """``backoff_s`` = (first delay, cap) of restarts; a task that then ran ``healthy_after_s``
    without dying starts again from the first delay. ``status_period_s``: publish each agent's
    ``system/status`` this often (wall seconds; None: never, as in single-process tests)."""

    def __init__(self, bus: Bus, clock: Clock | None = None, *, backoff_s: tuple[float, float] = (0.1, 5.0),
                 healthy_after_s: float = 10.0, status_period_s: float | None = None):
        self.bus = bus
        self.clock = clock if clock is not None else WallClock()
        self.agents: list[Agent] = []
        self._tasks: set[asyncio.Task] = set()  # the runner's own: one host per agent, the status reporter
        self._declarations: list[Declaration] = []
        self._subs: list = []
        self._subs_of: dict[str, list] = {}
        self._backoff = backoff_s
        self._healthy_after_s = healthy_after_s
        self._status_period_s = status_period_s
        self.stopped = asyncio.Event()

    async def __aenter__(self) -> "Runner":
        return self

    async def __aexit__(self, *exc) -> None:
        await self.stop()

    def _spawn(self, coro, name: str) -> asyncio.Task:
        task = asyncio.get_running_loop().create_task(coro, name=name)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)
        return task

    async def start(self, *agents: Agent) -> None:
        """Declare all inputs of all agents, run their setup, announce them alive (liveliness), then
        start them. Returns when ready."""
        wiring = []
        for agent in agents:
            for attr, expr, wants_sample, maxsize in agent.handlers():
                sub = self.bus.subscribe(expr, maxsize=maxsize)
                self._subs.append(sub)
                self._subs_of.setdefault(agent.name, []).append(sub)
                wiring.append((agent, getattr(agent, attr), sub, wants_sample))
            for attr, service in agent.services():
                self._declarations.append(self.bus.declare_queryable(service, getattr(agent, attr)))
        for agent in agents:
            await agent.setup()
            self.agents.append(agent)
        for agent in agents:  # alive = subscribed and set up: ready to serve
            self._declarations.append(self.bus.declare_token(agent.name))
        readies = []
        for agent in agents:
            ready = asyncio.get_running_loop().create_future()
            mine = [(fn, sub, w) for a, fn, sub, w in wiring if a is agent]
            host = self._spawn(self._host(agent, mine, ready), f"{agent.name}:group")
            host.add_done_callback(lambda _, r=ready: r.done() or r.set_result(None))  # stopped before it ran
            readies.append(ready)
        await asyncio.gather(*readies)
        if self._status_period_s:
            self._spawn(self._report_status(self._status_period_s), "runner:status")

    async def _host(self, agent: Agent, wiring, ready: asyncio.Future) -> None:
        """Hold the agent's task group open until cancelled: its handlers, periodic tasks, ``run()``
        and spawned work all run in it, supervised, and end with it."""
        try:
            async with asyncio.TaskGroup() as group:
                for fn, sub, wants_sample in wiring:
                    group.create_task(self._supervise(agent, f"on:{sub.expr}", functools.partial(
                        agent._consume, fn, sub, wants_sample)), name=f"{agent.name}:{sub.expr}")
                for attr, period in agent.periodic():
                    group.create_task(self._supervise(agent, f"every:{attr}", functools.partial(
                        self._periodic, agent, getattr(agent, attr), period)), name=f"{agent.name}:{attr}")
                if agent.has_run():
                    group.create_task(self._supervise(agent, "run", agent.run), name=f"{agent.name}:run")
                agent._attach(group)
                ready.set_result(None)
                await asyncio.get_running_loop().create_future()  # until stop() cancels this host
        finally:
            agent._detach()

    def status(self, agent: Agent) -> AgentStatus:
        """The agent's health now: its input queues' depth and lag, and what it dropped, per key."""
        subs = self._subs_of.get(agent.name, [])
        drops: dict[str, int] = {}
        for sub in subs:
            for reason, n in (("decode_error", sub.decode_errors), ("oversize", sub.oversize),
                              ("overflow", sub.dropped)):
                if n:
                    drops[f"{reason} {sub.expr}"] = drops.get(f"{reason} {sub.expr}", 0) + n
        drops.update(agent.stats.rejected)
        if len(drops) > MAX_DROP_ENTRIES:
            drops = dict(sorted(drops.items(), key=lambda kv: -kv[1])[:MAX_DROP_ENTRIES])
        return AgentStatus(agent=agent.name, decode_errors=sum(s.decode_errors for s in subs),
                           handler_errors=agent.stats.handler_errors, restarts=agent.stats.restarts,
                           handled=agent.stats.handled, queued=sum(len(s._items) for s in subs),
                           lag_s=round(max((s.stalled_s() for s in subs), default=0.0), 3), drops=drops,
                           period_s=self._status_period_s or 0.0)

    async def _report_status(self, period_s: float) -> None:
        """Publish every agent's status each ``period_s`` wall seconds (on the loop: a blocked loop
        stops the reports, which is how a watcher tells a hung process)."""
        while True:
            for agent in self.agents:
                try:
                    msg = self.status(agent)
                    self.bus.publish(AGENT_STATUS, msgspec.structs.replace(msg, header=agent.header(AGENT_STATUS.key)))
                except Exception:
                    log.exception("runner.status_failed", agent=agent.name)
            await asyncio.sleep(period_s)

    async def _periodic(self, agent: Agent, fn, period: float) -> None:
        next_t = self.clock.now()
        while True:
            await agent._dispatch(lambda _: fn(), None, f"every:{fn.__name__}")
            next_t += period
            await self.clock.sleep(max(0.0, next_t - self.clock.now()))

    async def _supervise(self, agent: Agent, what: str, make) -> None:
        """Run ``make()``; if it dies with an exception, log and restart it with exponential backoff
        (back to the first delay once it has run ``healthy_after_s`` since its last start)."""
        first, cap = self._backoff
        delay = first
        loop = asyncio.get_running_loop()
        while True:
            started = loop.time()
            try:
                await make()
                return  # finished normally
            except asyncio.CancelledError:
                raise
            except Exception:
                if loop.time() - started >= self._healthy_after_s:
                    delay = first
                agent.stats.restarts += 1
                log_failure(log, TASK_DIED, agent.name, task=what, restart_in_s=delay)
                await asyncio.sleep(delay)
                delay = min(delay * 2, cap)

    async def stop(self, timeout: float = 1.5) -> None:
        """Cancel every task, tear agents down, undeclare everything. Idempotent."""
        if self.stopped.is_set():
            return
        self.stopped.set()
        tasks = list(self._tasks)
        for agent in self.agents:
            agent._detach()  # no new background work from here on
        for t in tasks:
            t.cancel()  # a host's task group then cancels and awaits every task of its agent
        if tasks:
            await asyncio.wait(tasks, timeout=timeout)
        for agent in reversed(self.agents):
            try:
                await asyncio.wait_for(agent.teardown(), timeout)
            except Exception:
                log.exception("agent.teardown_failed", agent=agent.name)
        for sub in self._subs:
            sub.close()
        for d in self._declarations:
            d.undeclare()
        self._subs.clear()
        self._declarations.clear()


def install_signal_handlers(stop: asyncio.Event) -> None:
    """SIGINT/SIGTERM set ``stop`` so the main coroutine shuts everything down cleanly."""
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            loop.add_signal_handler(sig, stop.set)
        except (NotImplementedError, RuntimeError):
            pass
