"""Run agents in this process over Zenoh (``hearth agent run``) until SIGINT/SIGTERM."""
from __future__ import annotations

import asyncio
import json
from collections.abc import Sequence

import msgspec
import structlog

from agents.registry import agent_class
from agents.runtime.clock import WallClock
from agents.runtime.runner import Runner, install_signal_handlers

log = structlog.get_logger("hearth.launch")
STATUS_PERIOD_S = 1.0  # each agent's system/status report (hearth up and hearth operator agents read it)


def build_agent(name: str, bus, clock, config_json: str | None = None):
    cls = agent_class(name)
    config = None
    cfg_type = getattr(cls, "Config", None)
    if config_json:
        if cfg_type is None:
            raise ValueError(f"agent {name!r} takes no configuration")
        config = msgspec.convert(json.loads(config_json), cfg_type)
    return cls(bus, clock, config)


def stop_with_supervisor(stop: asyncio.Event) -> None:
    """Under ``hearth up`` (env ``HEARTH_SUPERVISOR_PID``), get SIGTERM when the supervisor dies,
    even by SIGKILL, so no agent process outlives it (Linux ``PR_SET_PDEATHSIG``)."""
    import os
    import signal

    want = os.environ.get("HEARTH_SUPERVISOR_PID")
    if not want or not want.isdigit():
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return  # not Linux: systemd's cgroup (or the operator) has to reap us
    if os.getppid() != int(want):  # the supervisor died before prctl took effect
        stop.set()


async def run_process(names: Sequence[str], *, home: str, mode: str | None = None, listen: Sequence[str] = (),
                      connect: Sequence[str] = (), zenoh_config_file: str | None = None, speed: float = 1.0,
                      configs: dict[str, str] | None = None, stop: asyncio.Event | None = None) -> None:
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    stop = stop or asyncio.Event()
    install_signal_handlers(stop)
    stop_with_supervisor(stop)
    clock = WallClock(speed)
    bus = ZenohBus(home, zenoh_config(mode=mode, listen=listen, connect=connect, config_file=zenoh_config_file))
    try:
        agents = [build_agent(n, bus, clock, (configs or {}).get(n)) for n in names]
        async with Runner(bus, clock, status_period_s=STATUS_PERIOD_S) as runner:
            await runner.start(*agents)
            log.info("agents.started", agents=list(names), home=home, listen=list(listen), connect=list(connect))
            await stop.wait()
    finally:
        await bus.close()
