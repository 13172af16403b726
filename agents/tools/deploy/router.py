"""The Zenoh router as a plain Python process: ``python -m agents.tools.deploy.router --listen ENDPOINT``.

Why a Python process and not the ``zenohd`` binary: eclipse-zenoh's wheel already contains the
whole router (a session opened with ``mode: "router"`` routes for its clients, applies TLS,
authentication and access control), so a robot needs nothing beyond ``pip install``, the router
is supervised, logged and shut down exactly like the agents, and it may host agents itself
(``hearth agent run NAME… --mode router --listen …``). What it lacks compared with ``zenohd`` is
the plugin system (REST, storages), which Hearth does not use.

This module runs a router with no agents (``hearth agent run`` requires at least one name); it
serves until SIGINT/SIGTERM and exits 0, or exits 2 with a message when the config is unusable.
It logs every message its access control denies and every login it refuses, with identity and
key (``agents.tools.deploy.audit``).
"""
from __future__ import annotations

import argparse
import asyncio
import sys


def main(argv: list[str] | None = None) -> int:
    from agents.systems.launch import add_zenoh_arguments
    from agents.systems.launch import run_process
    from agents.runtime.logging import configure_logging

    p = argparse.ArgumentParser(prog="python -m agents.tools.deploy.router", description=__doc__.splitlines()[0])
    add_zenoh_arguments(p)
    p.add_argument("--log-level", default="warning")
    p.add_argument("--log-json", action="store_true")
    p.add_argument("--no-audit", action="store_true",
                   help="do not log denied messages and refused logins (router.denied, router.login_refused)")
    p.set_defaults(mode="router")
    args = p.parse_args(argv)
    configure_logging(level=args.log_level, json_logs=args.log_json)
    if args.mode != "router":
        p.error("this entry point only runs routers (--mode router)")
    if not args.no_audit:
        from agents.tools.deploy import audit

        audit.start()
    try:
        asyncio.run(run_process([], home=args.home, mode="router", listen=args.listen,
                                connect=args.connect, zenoh_config_file=args.zenoh_config,
                                insecure_public=args.insecure_public))
    except Exception as exc:  # zenoh.ZError: bad endpoint, unreadable certificate, port in use
        print(f"hearth router: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
