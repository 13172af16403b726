"""Helpers for deploy tests: the shared process helpers and where the deploy files are."""
from __future__ import annotations

from tests.support.processes import REPO, Children, free_port, pid_exists, wait_alive, wait_port  # noqa: F401

DEPLOY = REPO / "deploy"
