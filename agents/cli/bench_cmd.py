"""``hearth bench NAME [--json]``: each benchmark runs ours and its baseline in one run (DESIGN.md).

A benchmark is a module ``agents.tools.bench.NAME`` with ``add_arguments(parser)`` (optional) and
``run(args) -> list[dict]``; each dict is one result row of the DESIGN.md benchmark format.
"""
from __future__ import annotations

import argparse
import importlib
import json
import platform
import sys

from agents.tools.bench.rows import cpu_name

BENCHMARKS = ("bus", "sim", "plan", "nlu", "vision", "home", "record", "load")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="benchmarks, each against its baseline in the same run")
    bsub = p.add_subparsers(dest="bench", required=True, metavar="NAME")
    for name in BENCHMARKS:
        mod = importlib.import_module(f"agents.tools.bench.{name}")
        bp = bsub.add_parser(name, help=(mod.__doc__ or name).strip().splitlines()[0].replace("%", "%%"))
        bp.add_argument("--json", action="store_true", help="print one JSON document on stdout")
        if hasattr(mod, "add_arguments"):
            mod.add_arguments(bp)
        bp.set_defaults(func=lambda args, mod=mod, name=name: _run(name, mod, args))


def _run(name: str, mod, args) -> int:
    rows = mod.run(args)
    doc = {"bench": name, "python": platform.python_version(), "cpu": cpu_name(), "results": rows}
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        for r in rows:
            base = "—" if r["baseline"] is None else f"{r['baseline']:.4g}"
            ratio = "—" if r["ratio"] is None else f"{r['ratio']:.3g}"
            met = {True: "met", False: "MISSED", None: ""}[r["met"]]
            print(f"{r['name']:<32} {r['metric']:<14} ours {r['ours']:<10.4g} {r['baseline_name']} {base:<10}"
                  f" ratio {ratio:<8} {met}", file=sys.stderr if args.json else sys.stdout)
    return 0
