"""Shared fixtures: buses (both implementations), unique homes, and a zenoh safety net."""
from __future__ import annotations

import itertools
import os
import uuid

import pytest

from tests.support.failures import _watch_agent_failures, agent_failures  # noqa: F401  (fixtures)

_homes = itertools.count()


@pytest.fixture
def home() -> str:
    """A key chunk unique to this test (and this run), so no two tests ever share keys."""
    return f"t{os.getpid()}x{next(_homes)}x{uuid.uuid4().hex[:6]}"


@pytest.fixture
def children():
    """Child processes (``tests.support.processes.Children``), killed and reaped after the test."""
    from tests.support.processes import Children

    c = Children()
    try:
        yield c
    finally:
        c.close()


def pytest_sessionfinish(session, exitstatus):
    """Close any zenoh session a failing test leaked, so pytest itself always exits."""
    try:
        from agents.runtime.zenoh_bus import close_all_sessions
    except Exception:
        return
    close_all_sessions()


# Property tests are deterministic in CI and on every machine: hypothesis draws its examples from a
# fixed seed per test (derandomize), so a run is repeatable; failures it ever found are kept as
# explicit @example regressions in the tests themselves.
from hypothesis import settings as _hyp_settings

_hyp_settings.register_profile("hearth", derandomize=True, deadline=None, print_blob=True)
_hyp_settings.load_profile("hearth")
