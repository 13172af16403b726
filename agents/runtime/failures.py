"""Failures an agent survives — a handler raised, a task died — logged and told to whoever watches.

The runtime keeps an agent serving through a bug (it logs ``agent.handler_error``,
``agent.task_died`` or ``bus.query_handler_error`` and goes on), so an outcome can still look right
while something failed. A watcher (the test suite's, see tests/support/failures.py) hears every such
failure whatever the logging set-up is, also while a test captures structlog output itself.
"""
from __future__ import annotations

import sys
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

HANDLER_ERROR = "agent.handler_error"
TASK_DIED = "agent.task_died"
QUERY_HANDLER_ERROR = "bus.query_handler_error"  # a queryable's handler raised (the caller got an error reply)


@dataclass(frozen=True)
class Failure:
    event: str  # HANDLER_ERROR, TASK_DIED or QUERY_HANDLER_ERROR
    agent: str
    context: dict = field(default_factory=dict)  # key and seq of the message, or the task
    error: str = ""  # the exception, one line
    traceback: str = ""

    def describe(self) -> str:
        where = " ".join(f"{k}={v}" for k, v in self.context.items() if v is not None)
        return f"{self.event} in {self.agent} ({where}): {self.error}"


_watchers: list[Callable[[Failure], None]] = []


def log_failure(log, event: str, agent: str, **context) -> None:
    """Log ``event`` with the exception being handled and tell the watchers (call inside ``except``)."""
    log.exception(event, agent=agent, **context)
    exc = sys.exc_info()[1]
    failure = Failure(event=event, agent=agent, context=context,
                      error="" if exc is None else f"{type(exc).__name__}: {exc}",
                      traceback="" if exc is None else "".join(traceback.format_exception(exc)))
    for watcher in list(_watchers):
        watcher(failure)


@contextmanager
def watch_failures(watcher: Callable[[Failure], None]) -> Iterator[None]:
    """Call ``watcher`` with every agent failure logged while the block runs (any thread, any loop)."""
    _watchers.append(watcher)
    try:
        yield
    finally:
        _watchers.remove(watcher)
