"""Shared helpers for the coach end-to-end tests (``agents.systems.coach_run``, ``hearth coach``)."""
from __future__ import annotations

import pytest


@pytest.fixture
def data(tmp_path, monkeypatch):
    """A fresh data folder; $HEARTH_DATA points at it too, so nothing lands in the user's home."""
    folder = tmp_path / "data"
    monkeypatch.setenv("HEARTH_DATA", str(folder))
    return str(folder)
