"""``hearth interpret --map FILE "utterance" … [--start x,y,heading] [--holding ID]``.

Language understanding only: one JSON object per utterance on stdout (DESIGN.md "Interpretation
vocabulary"); consecutive utterances share the discourse (references, pending clarification).
With no utterance arguments, lines are read from stdin (blank lines and ``#`` comments skipped).
"""
from __future__ import annotations

import argparse
import json
import sys

from agents.systems.scenario import interpretation_json


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("interpret", help="interpret utterances (JSON lines out, one per utterance)")
    p.add_argument("utterances", nargs="*", help="utterances in order (else one per stdin line)")
    p.add_argument("--map", default="home", help="map name (home, apartment, lab) or TOML file")
    p.add_argument("--start", help="robot pose x,y,heading (else the map's)")
    p.add_argument("--holding", help="an object already in the gripper")
    p.add_argument("--json", action="store_true", help="accepted for symmetry; output is always JSON lines")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from agents.cli.home_cmd import parse_pose
    from dialogue import Dialogue, load_model
    from dialogue.scene_kb import SceneKnowledgeBase
    from world2d.layout import MapError, load_map

    try:
        start = parse_pose(args.start)
        kb = SceneKnowledgeBase.from_layout(load_map(args.map), robot_pose=start, holding=args.holding)
    except (ValueError, KeyError, MapError) as exc:
        print(f"hearth interpret: {exc}", file=sys.stderr)
        return 2
    dialogue = Dialogue(kb, load_model())
    lines = args.utterances or [ln.strip() for ln in sys.stdin if ln.strip() and not ln.lstrip().startswith("#")]
    for text in lines:
        interp = dialogue.interpret(text)
        print(json.dumps(interpretation_json(interp)), flush=True)
        print(f"> {text}\n< {interp.reply}", file=sys.stderr)
    return 0
