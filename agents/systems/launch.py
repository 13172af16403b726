"""Run agents in this process over Zenoh (``hearth agent run``) until SIGINT/SIGTERM."""
from __future__ import annotations

import argparse
import asyncio
import json
from collections.abc import Sequence

import msgspec
import structlog

from agents.systems.registry import agent_class
from agents.runtime.clock import WallClock
from agents.runtime.runner import Runner, install_signal_handlers

log = structlog.get_logger("hearth.launch")
LOOPBACK_HOSTS = ("localhost", "::1", "[::1]")


def add_zenoh_arguments(p: argparse.ArgumentParser) -> None:
    """The connection options every networked command shares."""
    p.add_argument("--home", default="home1", help="home namespace (key prefix hearth/HOME)")
    p.add_argument("--connect", action="append", default=[], metavar="ENDPOINT", help="e.g. tcp/127.0.0.1:7447")
    p.add_argument("--listen", action="append", default=[], metavar="ENDPOINT", help="e.g. tcp/127.0.0.1:7447")
    p.add_argument("--mode", choices=("peer", "client", "router"), default=None,
                   help="zenoh mode (default: the config file's, else peer)")
    p.add_argument("--zenoh-config", metavar="FILE", help="a zenoh JSON5 config file (TLS, access control, ...)")
    p.add_argument("--insecure-public", action="store_true",
                   help="allow listening without TLS on an address other machines reach (a trusted lab only)")


def public_plaintext(endpoints) -> list[str]:
    """The endpoints that would listen without TLS on an address other hosts can reach."""
    out = []
    for ep in endpoints:
        proto, _, rest = ep.partition("/")
        host = rest.split("#", 1)[0].split("?", 1)[0].rpartition(":")[0].strip("[]")
        if proto in ("tls", "quic", "unixsock-stream"):
            continue
        if host.startswith("127.") or host in LOOPBACK_HOSTS:
            continue
        out.append(ep)
    return out


class InsecureListen(ValueError):
    """Listening on all interfaces without TLS was asked for without saying so explicitly."""


def check_listen(endpoints, insecure_public: bool) -> None:
    exposed = public_plaintext(endpoints)
    if exposed and not insecure_public:
        raise InsecureListen(
            f"refusing to listen on {', '.join(exposed)} without TLS: anyone on the network could drive the "
            "robot. Listen on 127.0.0.1, use the secured layout (deploy/layouts/secure.toml), or pass "
            "--insecure-public (layout: [bus] insecure_public = true) on a network you fully trust")


STATUS_PERIOD_S = 1.0  # each agent's system/status report (hearth up and hearth operator agents read it)


def agent_config(name: str, cls, data):
    """``data`` (JSON-shaped, from ``--config`` or a layout table) as agent ``cls``'s ``Config``; None
    for no data. ValueError if the agent takes no configuration, ``msgspec.ValidationError`` if
    the data does not fit its Config."""
    if not data:
        return None
    cfg_type = getattr(cls, "Config", None)
    if cfg_type is None:
        raise ValueError(f"agent {name!r} takes no configuration")
    return msgspec.convert(data, cfg_type)


def build_agent(name: str, bus, clock, config_json: str | None = None):
    cls = agent_class(name)
    return cls(bus, clock, agent_config(name, cls, json.loads(config_json) if config_json else None))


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
                      configs: dict[str, str] | None = None, stop: asyncio.Event | None = None,
                      insecure_public: bool = False) -> None:
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    cfg = zenoh_config(mode=mode, listen=listen, connect=connect, config_file=zenoh_config_file)
    try:
        endpoints = json.loads(cfg.get_json("listen/endpoints"))
    except Exception:  # noqa: BLE001 - no such key in this config
        endpoints = []
    if isinstance(endpoints, dict):  # per-mode endpoints
        endpoints = [e for v in endpoints.values() for e in v]
    check_listen(endpoints, insecure_public)
    stop = stop or asyncio.Event()
    install_signal_handlers(stop)
    stop_with_supervisor(stop)
    clock = WallClock(speed)
    bus = ZenohBus(home, cfg)
    try:
        agents = [build_agent(n, bus, clock, (configs or {}).get(n)) for n in names]
        async with Runner(bus, clock, status_period_s=STATUS_PERIOD_S) as runner:
            await runner.start(*agents)
            log.info("agents.started", agents=list(names), home=home, listen=list(listen), connect=list(connect))
            await stop.wait()
    finally:
        await bus.close()
