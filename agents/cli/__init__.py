"""The ``hearth`` command line (DESIGN.md "Public command line").

Each subcommand lives in its own module under ``agents/cli/`` and exposes
``register(subparsers)``, which adds its parser and sets ``func(args) -> int``.
"""
from __future__ import annotations

import argparse
import importlib
import sys

# Module names under agents.cli, in the order `hearth --help` lists them.
COMMAND_MODULES: tuple[str, ...] = (
    "demo_cmd",
    "coach_cmd",
    "home_cmd",
    "interpret_cmd",
    "agent_cmd",
    "operator_cmd",
    "up_cmd",
    "record_cmd",
    "bench_cmd",
    "eval_cmd",
    "map_cmd",
    "schema_cmd",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hearth", description="Hearth: an exercise coach and a household "
                                     "helper robot for older adults, as agents over Zenoh.")
    parser.add_argument("--log-json", action="store_true", help="log JSON lines to stderr")
    parser.add_argument("--log-level", default="warning", choices=("debug", "info", "warning", "error"),
                        help="log level (default: warning)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"agents.cli.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    from agents.runtime.logging import configure_logging

    parser = build_parser()
    args = parser.parse_args(argv)
    configure_logging(level=args.log_level, json_logs=args.log_json)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
