"""A fresh store in a temporary folder, with a fixed wall clock for session dates."""
from __future__ import annotations

from datetime import datetime, timezone

import pytest

from agents.database.store import Store

DAY1 = datetime(2026, 12, 1, 10, 0, tzinfo=timezone.utc)


@pytest.fixture
def store(tmp_path):
    with Store.open(tmp_path / "hearth.sqlite3", now=lambda: DAY1) as s:
        yield s
