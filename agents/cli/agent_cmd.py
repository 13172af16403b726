"""``hearth agent run NAME … --connect/--listen ENDPOINT``: agents in their own OS process over Zenoh."""
from __future__ import annotations

import argparse
import asyncio
import sys

from agents.systems.launch import add_zenoh_arguments


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("agent", help="run agents in this process over Zenoh")
    asub = p.add_subparsers(dest="agent_command", required=True)
    run = asub.add_parser("run", help="run one or more agents until SIGINT/SIGTERM")
    run.add_argument("names", nargs="*", metavar="NAME", help="agents to run (none: just a router/peer)")
    add_zenoh_arguments(run)
    run.add_argument("--speed", type=float, default=1.0, help="clock speed factor (wall time × speed)")
    run.add_argument("--config", action="append", default=[], metavar="NAME=JSON",
                     help="agent configuration as JSON, e.g. planning='{\"resolution_m\": 0.05}'")
    run.set_defaults(func=_run)
    lst = asub.add_parser("list", help="list the agents this build knows")
    lst.set_defaults(func=_list)


def _list(args) -> int:
    from agents.systems.registry import AGENTS, UnknownAgent, agent_class

    for name in sorted(AGENTS):
        try:
            agent_class(name)
            state = "available"
        except UnknownAgent:
            state = "not built"
        print(f"{name:<12} {state}")
    return 0


def _run(args) -> int:
    from agents.systems.registry import UnknownAgent
    from agents.systems.launch import run_process

    configs = {}
    for item in args.config:
        name, _, js = item.partition("=")
        configs[name] = js
    try:
        asyncio.run(run_process(args.names, home=args.home, mode=args.mode, listen=args.listen,
                                connect=args.connect, zenoh_config_file=args.zenoh_config,
                                speed=args.speed, configs=configs,
                                insecure_public=getattr(args, "insecure_public", False)))
    except (UnknownAgent, ValueError) as exc:
        print(f"hearth agent run: {exc}", file=sys.stderr)
        return 2
    return 0
