"""The system under attack: a real router and the robot's agents in their own processes, as
``hearth up single-host`` starts them (router · body · brain · coach), on a unique home and port."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from agents.runtime.ports import free_port, stop_processes, wait_listening_blocking

from .wire import Client

REPO = Path(__file__).resolve().parents[2]
DEPLOY = REPO / "deploy"
PROCESSES = {
    "body": ["world", "action"],
    "brain": ["dialogue", "grounding", "planning"],
    "coach": ["coach", "speech", "database", "perception"],
}
AGENTS = {a for names in PROCESSES.values() for a in names}


class Processes:
    """Spawned processes, each with its stderr in a file; SIGKILLed and reaped on ``close``."""

    def __init__(self, logs: Path):
        self.logs = logs
        self.procs: dict[str, subprocess.Popen] = {}

    def spawn(self, name: str, *args: str) -> subprocess.Popen:
        err = open(self.logs / f"{name}.log", "wb")
        proc = subprocess.Popen([sys.executable, *args], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                stderr=err, cwd=REPO, env={**os.environ, "PYTHONUNBUFFERED": "1"})
        err.close()
        self.procs[name] = proc
        return proc

    def log(self, name: str) -> str:
        return (self.logs / f"{name}.log").read_text(errors="replace")

    def close(self) -> None:
        stop_processes(self.procs.values())


def wait_alive(client: Client, names: set[str], timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while True:
        alive = client.alive(timeout=1.0)
        if names <= alive:
            return
        if time.monotonic() > deadline:
            raise TimeoutError(f"agents not alive after {timeout} s: {sorted(names - alive)}")
        time.sleep(0.2)


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    """(endpoint, home, processes) of a running single-host system."""
    tmp = tmp_path_factory.mktemp("hostile")
    home = f"hostile{os.getpid()}x{uuid.uuid4().hex[:6]}"
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    procs = Processes(tmp)
    configs = {"coach": {"autostart": False}, "speech": {"engine": "estimate"}, "database": {"data_dir": str(tmp)}}
    try:
        router = procs.spawn("router", "-m", "agents.tools.deploy.router", "--home", home, "--listen", endpoint,
                             "--zenoh-config", str(DEPLOY / "zenoh" / "router.json5"))
        wait_listening_blocking(port, proc=router)
        for name, agents in PROCESSES.items():
            extra = [x for a in agents if a in configs for x in ("--config", f"{a}={json.dumps(configs[a])}")]
            procs.spawn(name, "-m", "agents", "--log-level", "warning", "agent", "run", *agents, "--home", home,
                        "--mode", "client", "--connect", endpoint,
                        "--zenoh-config", str(DEPLOY / "zenoh" / "client.json5"), *extra)
        watcher = Client(endpoint, home)
        try:
            wait_alive(watcher, AGENTS)
        finally:
            watcher.close()
        yield endpoint, home, procs
    finally:
        procs.close()


@pytest.fixture
def client(robot):
    endpoint, home, _ = robot
    c = Client(endpoint, home, source=f"hostile-{uuid.uuid4().hex[:6]}")
    try:
        yield c
    finally:
        c.close()
