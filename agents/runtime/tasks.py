"""Tasks a tool or a system assembly owns outside any agent: pumps, watchers, stoppers.

Agents start background work with ``Agent.spawn`` (their task group, held by the runner). Code that
is not an agent — the operator tools, the recorder, the process supervisor, ``hearth home``'s
script — still must not leave tasks loose: a ``TaskSet`` starts them and, on ``close()`` or on
leaving ``async with``, cancels every one still running and awaits them all, so none outlives its
owner. A task's own result or exception goes to whoever awaits it, as with any task.
"""
from __future__ import annotations

import asyncio
from collections.abc import Coroutine
from typing import Any


class TaskSet:
    def __init__(self) -> None:
        self._tasks: set[asyncio.Task] = set()
        self._closed = False

    def start(self, coro: Coroutine, *, name: str | None = None) -> asyncio.Task:
        """Run ``coro`` as a task owned by this set."""
        if self._closed:
            coro.close()
            raise RuntimeError("the task set is closed")
        task = asyncio.get_running_loop().create_task(coro, name=name)
        self._tasks.add(task)
        task.add_done_callback(self._done)
        return task

    def _done(self, task: asyncio.Task) -> None:
        self._tasks.discard(task)
        if not task.cancelled():
            task.exception()  # the owner may not await it: an exception is not "never retrieved"

    def __len__(self) -> int:
        return len(self._tasks)

    async def close(self, timeout: float | None = None) -> None:
        """Cancel every task still running and wait until all have ended (at most ``timeout``
        seconds, for a task that ignores cancellation). Idempotent."""
        self._closed = True
        tasks = list(self._tasks)
        for t in tasks:
            t.cancel()
        if tasks:
            await asyncio.wait(tasks, timeout=timeout)

    async def __aenter__(self) -> "TaskSet":
        return self

    async def __aexit__(self, *exc: Any) -> None:
        await self.close()
