"""The agent base: declared inputs and outputs, supervised handlers and periodic tasks.

An agent is a small class::

    class EchoAgent(Agent):
        name = "echo"
        publishes = (keys.PONG,)

        @on(keys.PING)
        async def on_ping(self, msg: Ping) -> None:
            self.publish(keys.PONG, Ping(n=msg.n))

        @every(1.0)
        async def tick(self) -> None: ...

        @serves(SOME_SERVICE)
        async def answer(self, req: Request) -> Reply: ...

Handlers of one subscription run one at a time, in order; different subscriptions run
concurrently on the one loop. An exception in a handler is logged with the message key and the
agent keeps serving. ``run()`` (optional) is the agent's long-running main; if it dies the
runner restarts it with backoff. Other background work an agent starts with ``self.spawn(coro)``:
it runs in the agent's task group, so stopping the agent cancels and awaits it, and an exception in
it is logged (``agent.task_died``) instead of vanishing with an unawaited task. Agents never read
time ambiently: use ``self.clock``.
"""
from __future__ import annotations

import asyncio
import random
from collections.abc import Callable
from typing import Any, ClassVar, TypeVar

import msgspec
import structlog
from structlog.contextvars import bind_contextvars

from bus_schemas._base import Header, Message, Service, Topic
from bus_schemas.keys import is_guarded
from agents.runtime.bus import LIMITED_LOG, Bus, Sample
from agents.runtime.clock import Clock, WallClock
from agents.runtime.failures import HANDLER_ERROR, TASK_DIED, log_failure
from agents.runtime.handler_types import check_handler_annotation
from agents.runtime.replay import REPEAT, ReplayGuard

T = TypeVar("T")
ANY: tuple = ("*",)  # publishes = ANY for tap-like agents (operator, replay)


def on(expr: Topic | str, *, sample: bool = False, maxsize: int | None = None):
    """Mark a handler for a topic (gets the decoded message) or a key expression.

    With ``sample=True`` (or a string expression) the handler gets the ``Sample``.
    """

    def mark(fn):
        fn._hearth_on = (expr, sample or isinstance(expr, str), maxsize)
        return fn

    return mark


def every(period_s: float):
    """Mark a periodic task, called every ``period_s`` seconds of clock time."""
    if period_s <= 0:
        raise ValueError("period must be positive")

    def mark(fn):
        fn._hearth_every = period_s
        return fn

    return mark


def serves(service: Service):
    """Mark a query handler: gets the decoded request, returns the reply message."""

    def mark(fn):
        fn._hearth_serves = service
        return fn

    return mark


class AgentStats(msgspec.Struct):
    handled: int = 0
    handler_errors: int = 0
    duplicates: int = 0  # re-sent commands dropped
    restarts: int = 0
    rejected: dict[str, int] = msgspec.field(default_factory=dict)  # "reason key" -> guarded inputs dropped


class Agent:
    name: ClassVar[str] = ""
    publishes: ClassVar[tuple] = ()

    def __init__(self, bus: Bus, clock: Clock | None = None, config: Any = None):
        if not self.name:
            raise TypeError(f"{type(self).__name__} must set a class attribute 'name'")
        self.bus = bus
        self.clock: Clock = clock if clock is not None else WallClock()
        self.config = config if config is not None else self.default_config()
        self.log = structlog.get_logger(f"hearth.{self.name}").bind(agent=self.name)
        self.stats = AgentStats()
        self._seq: dict[str, int] = {}
        self._epoch = random.SystemRandom().getrandbits(31)
        self._replay: dict[str, ReplayGuard] = {}  # per handler (kept across its restarts): guarded inputs
        self._group: asyncio.TaskGroup | None = None  # held open by the runner while the agent runs

    def default_config(self) -> Any:
        cfg = getattr(type(self), "Config", None)
        return cfg() if cfg is not None else None

    def __init_subclass__(cls, **kw) -> None:
        super().__init_subclass__(**kw)
        for attr, value in vars(cls).items():
            mark = getattr(value, "_hearth_on", None)
            if mark is not None and not isinstance(mark[0], (Topic, str)):
                raise TypeError(f"{cls.__name__}.{attr}: @on takes a Topic or a key expression")
            if mark is not None:
                check_handler_annotation(cls, attr, value, Sample if mark[1] else mark[0].type, mark[0])

    # -- declared behaviour --------------------------------------------------------------------
    @classmethod
    def _marked(cls, mark: str) -> list[tuple[str, object]]:
        """(attribute, marked function) pairs, base classes first; an override replaces its base's."""
        found: dict[str, object] = {}
        for klass in reversed(cls.__mro__):
            for attr, value in vars(klass).items():
                if hasattr(value, mark):
                    found[attr] = value
                elif attr in found:
                    del found[attr]  # overridden by an unmarked attribute
        return list(found.items())

    @classmethod
    def handlers(cls) -> list[tuple[str, Topic | str, bool, int | None]]:
        return [(attr, *fn._hearth_on) for attr, fn in cls._marked("_hearth_on")]

    @classmethod
    def periodic(cls) -> list[tuple[str, float]]:
        return [(attr, fn._hearth_every) for attr, fn in cls._marked("_hearth_every")]

    @classmethod
    def services(cls) -> list[tuple[str, Service]]:
        return [(attr, fn._hearth_serves) for attr, fn in cls._marked("_hearth_serves")]

    def has_run(self) -> bool:
        return type(self).run is not Agent.run

    # -- lifecycle hooks ---------------------------------------------------------------------
    async def setup(self) -> None:
        """Called once before any handler runs."""

    async def run(self) -> None:
        """Optional long-running main, supervised and restarted with backoff if it dies."""

    async def teardown(self) -> None:
        """Called once on stop."""

    # -- background work -----------------------------------------------------------------------
    def spawn(self, coro, *, name: str | None = None) -> asyncio.Task:
        """Run ``coro`` in this agent's task group; returns its task (cancel or await it as usual).

        Stopping the agent cancels and awaits it. An exception in it is logged as ``agent.task_died``
        and ends only that task (a one-off coroutine cannot be restarted; a task that must come back
        belongs in ``run()``). Callable while the agent runs (handlers, ``run()``, periodic tasks)."""
        if self._group is None:
            coro.close()
            raise RuntimeError(f"{self.name}: spawn() needs the agent started by a runner and not stopping")
        what = name or getattr(coro, "__qualname__", "task")
        task = self._group.create_task(self._guarded(coro, what), name=f"{self.name}:{what}")
        # a task cancelled before it ever ran never entered ``coro``: close it, as a plain task would
        task.add_done_callback(lambda _: coro.close())
        return task

    async def _guarded(self, coro, what: str) -> Any:
        try:
            return await coro
        except asyncio.CancelledError:
            raise
        except Exception:
            log_failure(self.log, TASK_DIED, self.name, task=what, restart_in_s=None)
            return None

    async def run_in_thread(self, fn: Callable[..., T], /, *args, **kwargs) -> T:
        """``fn(*args, **kwargs)`` in a worker thread, so CPU-heavy work (a plan, a grid) or a blocking
        call does not hold up the agents sharing this loop. On the virtual clock time stands still
        while it runs and the result arrives deterministically (``VirtualTimeLoop``). ``fn`` must not
        touch the bus or the loop; hand it a snapshot of the state it needs."""
        return await asyncio.to_thread(fn, *args, **kwargs)

    def _attach(self, group: asyncio.TaskGroup) -> None:
        self._group = group

    def _detach(self) -> None:
        self._group = None

    # -- outputs -------------------------------------------------------------------------------
    def header(self, key: str) -> Header:
        seq = self._seq[key] = self._seq.get(key, 0) + 1
        return Header(stamp=self.clock.now(), source=self.name, seq=seq, epoch=self._epoch)

    def publish(self, topic: Topic, msg: Message) -> None:
        """Stamp the header (clock time, this agent, per-key sequence) and publish."""
        if self.publishes is not ANY and topic not in self.publishes:
            raise ValueError(f"{self.name} does not declare {topic} in publishes")
        self.bus.publish(topic, msgspec.structs.replace(msg, header=self.header(topic.key)))

    async def request(self, service: Service, req: Message, *, timeout: float = 2.0) -> Any:
        req = msgspec.structs.replace(req, header=self.header(service.key))
        return await self.bus.request(service, req, timeout=timeout)

    # -- dispatch (used by the runner) --------------------------------------------------------------
    async def _dispatch(self, fn: Callable, item: Any, key: str) -> None:
        try:
            await fn(item)
            self.stats.handled += 1
        except asyncio.CancelledError:
            raise
        except Exception:
            self.stats.handler_errors += 1
            seq = getattr(getattr(item, "header", None), "seq", None)
            log_failure(self.log, HANDLER_ERROR, self.name, key=key, seq=seq)

    def _refused(self, sample: Sample, guard: ReplayGuard) -> bool:
        """A guarded input without a usable header, seen before, or stale (``ReplayGuard``).

        Senders may re-send commands after an outage; each must still run exactly once, and a
        captured utterance played back later must not run again.
        """
        h = getattr(sample.msg, "header", None)
        reason = guard.check(sample.key, h)
        if reason is None:
            return False
        what = f"{reason} {sample.key}"
        self.stats.rejected[what] = self.stats.rejected.get(what, 0) + 1
        if reason == REPEAT:
            self.stats.duplicates += 1
        LIMITED_LOG.warning(f"agent.{reason}_dropped", sample.key, agent=self.name,
                            seq=getattr(h, "seq", None), source=getattr(h, "source", None))
        return True

    async def _consume(self, fn: Callable, sub, wants_sample: bool) -> None:
        bind_contextvars(agent=self.name, key=sub.expr)  # this task's context only
        guarded = sub.topic is not None and is_guarded(sub.topic)
        guard = self._replay.setdefault(getattr(fn, "__name__", repr(fn)), ReplayGuard())
        async for sample in sub:
            sample: Sample
            if not wants_sample and sample.msg is None:
                continue
            if guarded and self._refused(sample, guard):
                continue
            await self._dispatch(fn, sample if wants_sample else sample.msg, sample.key)
