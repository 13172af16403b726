"""Fail a test in which an in-process agent logged ``agent.handler_error``, ``agent.task_died`` or
``bus.query_handler_error``.

The runtime keeps agents serving through a bug, so a test's outcome can look right while a handler
raised on the way. Every test is watched (``agents.runtime.failures``); one that provokes failures on
purpose says so with ``@pytest.mark.agent_errors_expected``, or requests the ``agent_failures``
fixture to see (and assert on) them itself. Agents in child processes are out of reach: their
failures are in those processes' logs.
"""
from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager

import pytest

from agents.runtime.failures import Failure, watch_failures

MARK = "agent_errors_expected"


class FailureLog:
    """The failures heard while watching, from any thread; ``expected`` silences the check."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.failures: list[Failure] = []
        self.expected = False

    def __call__(self, failure: Failure) -> None:
        with self._lock:
            self.failures.append(failure)

    def events(self) -> list[str]:
        with self._lock:
            return [f.event for f in self.failures]


@contextmanager
def no_unexpected_failures(expected: bool = False) -> Iterator[FailureLog]:
    """Watch agent failures in the block; at its end fail (``pytest.fail``) if any came unexpected."""
    log = FailureLog()
    log.expected = expected
    with watch_failures(log):
        yield log
    if log.failures and not log.expected:
        shown = "\n".join(f"  {f.describe()}" for f in log.failures[:10])
        more = len(log.failures) - 10
        pytest.fail(f"agents failed during the test (mark it @pytest.mark.{MARK} if it provokes this):\n"
                    f"{shown}" + (f"\n  … and {more} more" if more > 0 else "")
                    + f"\n\nthe first one:\n{log.failures[0].traceback}", pytrace=False)


@pytest.fixture(autouse=True)
def _watch_agent_failures(request) -> Iterator[FailureLog]:
    with no_unexpected_failures(request.node.get_closest_marker(MARK) is not None) as log:
        yield log


@pytest.fixture
def agent_failures(_watch_agent_failures: FailureLog) -> FailureLog:
    """The agent failures of this test, for a test that provokes them and checks what it got."""
    _watch_agent_failures.expected = True
    return _watch_agent_failures
