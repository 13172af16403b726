"""``hearth home --map FILE --script FILE [--start x,y,heading] [--holding ID] [--json]``.

Runs the household robot in one process on the virtual clock (world, grounding, dialogue,
planning, action; optionally inspector and recorder): each script line is one user utterance,
the transcript goes to stderr, and ``--json`` prints ``{"turns": [...], "final": {...}}``.
Exits non-zero only on a real error (bad map, bad script), never because a task failed.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def parse_pose(text: str | None) -> tuple[float, float, float] | None:
    if text is None:
        return None
    parts = [p for p in text.replace(" ", "").split(",") if p]
    if len(parts) != 3:
        raise ValueError(f"--start wants x,y,heading (metres, metres, radians), got {text!r}")
    return tuple(float(p) for p in parts)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("home", help="run home instructions from a script (one utterance per line)")
    p.add_argument("--map", help="map name (home, apartment, lab) or TOML file "
                   "(default: the script's '# map:' header, else home)")
    p.add_argument("--script", required=True, help="file with one utterance per line ('-' for stdin)")
    p.add_argument("--start", help="robot pose x,y,heading (else the map's)")
    p.add_argument("--holding", help="an object already in the gripper")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    p.add_argument("--rerun-save", metavar="FILE", help="write a rerun recording")
    p.add_argument("--rerun-connect", metavar="ADDR", help="stream to a running rerun viewer, "
                   "e.g. rerun+http://127.0.0.1:9876/proxy")
    p.add_argument("--record", metavar="FILE.mcap", help="record the bus to MCAP")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from agents.systems.home import HomeOptions, run_home
    from agents.systems.scenario import read_script
    from world2d.layout import MapError, load_map

    from world2d.scenarios import ScenarioError, read_options

    try:
        text = sys.stdin.read() if args.script == "-" else Path(args.script).read_text()
        header = read_options(text, source=args.script)  # '# map:', '# start:', '# holding:' lines
        args.map = args.map or header["map"]
        start = parse_pose(args.start) if args.start else header["start"]
        args.holding = args.holding or header["holding"]
        load_map(args.map)
    except (ValueError, MapError, OSError, ScenarioError) as exc:
        print(f"hearth home: {exc}", file=sys.stderr)
        return 2
    lines = read_script(text)
    if not lines:
        print("hearth home: the script has no utterances", file=sys.stderr)
        return 2
    opts = HomeOptions(map=args.map, start=start, holding=args.holding, seed=args.seed,
                       rerun_save=args.rerun_save, rerun_connect=args.rerun_connect, record=args.record)
    try:
        doc = run_home(lines, opts, say=lambda s: print(s, file=sys.stderr))
    except ValueError as exc:  # e.g. --holding names an unknown object
        print(f"hearth home: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(doc, indent=1))
    return 0
