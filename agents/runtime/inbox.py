"""Several subscriptions merged into one queue in arrival order, for clients that wait on a conversation
(the operator tools, ``hearth home``, tests) rather than handle each key in an agent."""
from __future__ import annotations

import asyncio
from collections.abc import Sequence

import structlog

from bus_schemas._base import Topic
from agents.runtime.bus import Bus, Sample
from agents.runtime.tasks import TaskSet

log = structlog.get_logger("hearth.inbox")


class Inbox:
    """Several subscriptions merged into one queue in arrival order (``async with``)."""

    def __init__(self, bus: Bus, exprs: Sequence[Topic | str]):
        self.bus, self.exprs = bus, tuple(exprs)
        self._queue: asyncio.Queue[Sample] = asyncio.Queue()
        self._subs: list = []
        self._pumps = TaskSet()

    async def _pump(self, sub) -> None:
        while True:  # one bad delivery must not end the stream (the bus drops undecodable ones itself)
            try:
                sample = await sub.receive()
            except StopAsyncIteration:
                return
            except Exception:
                log.exception("inbox.receive_failed", expr=sub.expr)
                continue
            self._queue.put_nowait(sample)

    async def __aenter__(self) -> Inbox:
        for expr in self.exprs:
            sub = self.bus.subscribe(expr, maxsize=0)
            self._subs.append(sub)
            self._pumps.start(self._pump(sub), name=f"inbox:{expr}")
        await asyncio.sleep(0)  # park every pump on its subscription, so they wake in arrival order
        return self

    async def get(self, deadline: float) -> Sample | None:
        """The next sample, or None once the loop time passes ``deadline``."""
        remaining = deadline - asyncio.get_running_loop().time()
        if remaining <= 0:
            return None
        if not self._queue.empty():
            return self._queue.get_nowait()
        if deadline == float("inf"):
            return await self._queue.get()
        try:
            return await asyncio.wait_for(self._queue.get(), remaining)
        except TimeoutError:
            return None

    def statistics(self) -> list[dict]:
        return [s.statistics() for s in self._subs]

    async def __aexit__(self, *exc) -> None:
        for sub in self._subs:
            sub.close()
        await self._pumps.close()
