"""``hearth up LAYOUT``: start a layout's processes, watch them, restart the dead, stop them all cleanly.

Human-readable progress goes to stderr; with ``--json`` every supervisor event is also one JSON
object per line on stdout (like ``interpret``): started, exited, restarting, agent_alive,
agent_lost, liveliness_timeout, router_ready, stopping, stopped. ``--check`` validates the layout
and reports agents that cannot be loaded, without starting anything.
"""
from __future__ import annotations

import argparse
import asyncio
import json
import sys


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("up", help="start a process layout (deploy/layouts/*.toml) and supervise it")
    p.add_argument("layout", metavar="LAYOUT", help="a layout file, or the name of one in deploy/layouts")
    p.add_argument("--home", help="home namespace (default: the layout's)")
    p.add_argument("--host", help="start only the processes placed on this host (default: all)")
    p.add_argument("--check", action="store_true", help="validate the layout and report agent availability, then exit")
    p.add_argument("--json", action="store_true", help="print supervisor events as JSON lines on stdout")
    p.set_defaults(func=_up)


def _resolve(name: str):
    from pathlib import Path

    path = Path(name)
    if path.exists() or path.suffix == ".toml" or "/" in name:
        return path
    from agents.tools.deploy.secrets import DeployFilesMissing, deploy_dir

    try:
        return deploy_dir() / "layouts" / f"{name}.toml"
    except DeployFilesMissing:
        return path


def _human(ev: dict) -> str:
    rest = " ".join(f"{k}={v}" for k, v in ev.items() if k not in ("event", "t"))
    return f"hearth up: {ev['t']:8.3f}s {ev['event']:<19} {rest}"


def _up(args) -> int:
    from agents.tools.deploy.layout import LayoutError, load_layout
    from agents.tools.deploy.supervisor import Supervisor

    try:
        layout = load_layout(_resolve(args.layout))
    except LayoutError as exc:
        print(f"hearth up: {exc}", file=sys.stderr)
        return 2
    procs = layout.selected(args.host)
    if not procs:
        hosts = sorted({p.host for p in layout.processes})
        print(f"hearth up: layout {layout.name!r} places no process on host {args.host!r}; hosts: {', '.join(hosts)}",
              file=sys.stderr)
        return 2
    used = {a for p in procs for a in p.agents}
    missing = {a: why for a, why in layout.unavailable_agents().items() if a in used}
    for agent, why in sorted(missing.items()):
        where = next(p.name for p in procs if agent in p.agents)
        print(f"hearth up: process {where!r}: {why}", file=sys.stderr)
    if args.check:
        report = {"layout": layout.name, "home": args.home or layout.home, "mode": layout.mode,
                  "processes": [{"name": p.name, "host": p.host, "router": p.router, "agents": list(p.agents),
                                 "unavailable": [a for a in p.agents if a in missing],
                                 "command": layout.command(p, home=args.home)} for p in procs]}
        if args.json:
            print(json.dumps(report))
        else:
            for p in report["processes"]:
                print(f"{p['name']:<14} host={p['host']:<8} agents={','.join(p['agents']) or '-'}"
                      + (f"  UNAVAILABLE: {','.join(p['unavailable'])}" if p["unavailable"] else ""),
                      file=sys.stderr)
        return 2 if missing else 0
    if missing:
        print("hearth up: refusing to start: the layout names agents that cannot be loaded", file=sys.stderr)
        return 2

    def on_event(ev: dict) -> None:
        print(_human(ev), file=sys.stderr, flush=True)
        if args.json:
            print(json.dumps(ev), flush=True)

    async def main() -> int:
        from agents.runtime.runner import install_signal_handlers

        stop = asyncio.Event()
        install_signal_handlers(stop)
        sup = Supervisor(layout, home=args.home, log_level=args.log_level, on_event=on_event, processes=procs)
        return await sup.run(stop)

    return asyncio.run(main())
