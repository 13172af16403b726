"""Child processes and liveliness waits shared by the tests that run agents in real OS processes.

Every wait here is on a condition (a port accepting, a liveliness token appearing) with a
generous timeout, never a fixed pause: the suite must pass on a loaded two-core machine.
"""
from __future__ import annotations

import asyncio
import os
import signal
import subprocess
import sys
from collections.abc import Iterable
from pathlib import Path

from agents.runtime.ports import free_port, wait_listening

__all__ = ["REPO", "Children", "free_port", "pid_exists", "wait_all_alive", "wait_alive", "wait_port"]

REPO = Path(__file__).resolve().parents[2]


def pid_exists(pid: int) -> bool:
    """True while ``pid`` is a live (non-zombie) process."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


class Children:
    """Spawned Python processes, SIGKILLed and reaped in ``close`` whatever happened."""

    def __init__(self):
        self.procs: list[subprocess.Popen] = []

    def spawn(self, *args: str, stdout=subprocess.DEVNULL, stderr=None, group: bool = False,
              env: dict | None = None) -> subprocess.Popen:
        """``python ARGS`` from the repository root (``group``: in a session of its own)."""
        proc = subprocess.Popen([sys.executable, *args], stdin=subprocess.DEVNULL, stdout=stdout, stderr=stderr,
                                env={**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})}, cwd=REPO,
                                start_new_session=group)
        self.procs.append(proc)
        return proc

    def router(self, listen: str, config: str | Path | None = None, home: str = "h") -> subprocess.Popen:
        args = ["-m", "agents.tools.deploy.router", "--home", home, "--listen", listen]
        if config is not None:
            args += ["--zenoh-config", str(config)]
        return self.spawn(*args)

    def close(self) -> None:
        for p in self.procs:
            if p.poll() is None:
                try:
                    os.kill(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                pass
            for stream in (p.stdout, p.stderr):
                if stream is not None:
                    stream.close()


async def wait_port(port: int, timeout: float = 15.0, proc: subprocess.Popen | None = None) -> None:
    """Wait until something accepts TCP connections on 127.0.0.1:port (fail early if ``proc`` exits)."""
    await wait_listening(port, timeout, proc)


async def wait_alive(watch, agent: str, alive: bool, timeout: float):
    """The next liveliness event of ``watch`` that says ``agent`` is (or is no longer) alive."""
    async def loop():
        async for ev in watch:
            if ev.agent == agent and ev.alive is alive:
                return ev
    return await asyncio.wait_for(loop(), timeout)


async def wait_all_alive(watch, agents: Iterable[str], timeout: float) -> set[str]:
    """Until every one of ``agents`` has been seen alive on ``watch`` (and not lost since)."""
    wanted, seen = set(agents), set()

    async def loop():
        async for ev in watch:
            (seen.add if ev.alive else seen.discard)(ev.agent)
            if wanted <= seen:
                return
    await asyncio.wait_for(loop(), timeout)
    return seen
