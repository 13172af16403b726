"""``hearth operator …``: remote operator tools over Zenoh (say, press, watch, agents, history, ground, console).

Every command connects as a Zenoh client (the default here unless ``--mode`` or the config file
says otherwise: the system's router, or the peer it reaches, routes everything for it) to
``--connect tcp/HOST:PORT`` or the endpoints of ``--zenoh-config FILE`` (without either,
``tcp/127.0.0.1:7447``), does its work within ``--timeout`` seconds and exits 0, or prints one
line saying why nothing answered and exits 1 (2 for bad arguments).
"""
from __future__ import annotations

import argparse
import asyncio
import signal
import sys

from agents.systems.launch import add_zenoh_arguments

DEFAULT_CONNECT = "tcp/127.0.0.1:7447"
CONSOLE_HELP = "an interactive prompt running all of the above on one connection"


def register(sub: argparse._SubParsersAction) -> None:
    from agents.tools.operator import commands

    p = sub.add_parser("operator", help="remote operator tools over Zenoh: say, press, watch, agents, history",
                       description=__doc__.splitlines()[0])
    osub = p.add_subparsers(dest="operator_command", required=True, metavar="COMMAND")
    for name in (*commands.HELP, "console"):
        text = commands.HELP.get(name, CONSOLE_HELP)
        sp = osub.add_parser(name, help=text, description=text)
        if name == "console":
            sp.add_argument("--timeout", type=float, default=commands.DEFAULT_TIMEOUT_S, metavar="S",
                            help="default --timeout of the console's commands")
        else:
            commands.add_arguments(name, sp)
            commands.add_common(sp)
        add_zenoh_arguments(sp)
        sp.set_defaults(func=_main, mode=None)  # None: client, unless the config file names a mode


CONNECT_TIMEOUT_MS = 3000  # a person waits this long to hear why the router cannot be reached


def _fail(args, message: str, status: int = 1) -> int:
    print(f"hearth operator {args.operator_command}: {message}", file=sys.stderr)
    return status


def _where(args) -> str:
    parts = list(args.connect or ([] if args.zenoh_config else [DEFAULT_CONNECT]))
    if args.zenoh_config:
        parts.append(f"config {args.zenoh_config}")
    return ", ".join(parts)


def _main(args) -> int:
    try:
        return asyncio.run(_session(args))
    except KeyboardInterrupt:
        return 130


async def _session(args) -> int:
    from agents.tools.operator.client import OperatorError
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    connect = args.connect or ([] if args.zenoh_config else [DEFAULT_CONNECT])
    # a leaf: a client of the system's router or peer, unless --mode or the config file says otherwise
    mode = args.mode or (None if args.zenoh_config else "client")
    try:
        bus = ZenohBus(args.home, zenoh_config(listen=args.listen, connect=connect, config_file=args.zenoh_config,
                                               connect_timeout_ms=CONNECT_TIMEOUT_MS, **({"mode": mode} if mode else {})))
    except ValueError as exc:
        return _fail(args, str(exc), 2)
    except Exception as exc:  # zenoh's ZError: unreachable router in client mode, unreadable config
        reason = str(exc).split("  at /", 1)[0].strip()  # zenoh appends the Rust source location
        return _fail(args, f"cannot open a Zenoh session ({_where(args)}): {reason}")
    try:
        return await _command(bus, args)
    except OperatorError as exc:
        return _fail(args, f"{exc} [{_where(args)}]")
    finally:
        await bus.close()


async def _command(bus, args) -> int:
    from agents.tools.operator import commands
    from agents.tools.operator.console import Console, stdin_lines

    loop = asyncio.get_running_loop()
    if args.operator_command == "console":
        console = Console(bus, stdin_lines(loop), sys.stdout, sys.stderr, timeout=args.timeout,
                          interactive=sys.stdin.isatty())
        with _on_sigint(loop, console.interrupt):
            return await console.run()
    stop = asyncio.Event()
    with _on_sigint(loop, stop.set if args.operator_command == "watch" else None):
        return await commands.execute(bus, args, sys.stdout, sys.stderr, stop=stop)


class _on_sigint:
    """Ctrl-C calls ``handler`` (stop a watch, interrupt the console) instead of killing the loop."""

    def __init__(self, loop: asyncio.AbstractEventLoop, handler):
        self.loop, self.handler, self.installed = loop, handler, False

    def __enter__(self):
        if self.handler is not None:
            try:
                self.loop.add_signal_handler(signal.SIGINT, self.handler)
                self.installed = True
            except (NotImplementedError, RuntimeError, ValueError):  # not the main thread, or no signals
                pass
        return self

    def __exit__(self, *exc) -> None:
        if self.installed:
            self.loop.remove_signal_handler(signal.SIGINT)
