"""``hearth schema export DIR`` / ``hearth schema doc``: the wire, for clients in other languages.

``export`` writes one JSON Schema (2020-12) per message type, named by its dotted Python path
(``bus_schemas.dialogue.UtteranceEvent.json``, the recorder's own schemas), and ``index.json``
mapping every key to its type's schema, QoS, size limit and whether it is guarded (header
required, replays dropped). ``doc`` regenerates ``docs/bus.md``.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("schema", help="JSON Schemas of every bus message type, and docs/bus.md")
    ssub = p.add_subparsers(dest="schema_command", required=True)
    exp = ssub.add_parser("export", help="write one JSON Schema per message type (and index.json) to DIR")
    exp.add_argument("directory", metavar="DIR")
    exp.set_defaults(func=_export)
    doc = ssub.add_parser("doc", help="write docs/bus.md (or PATH) from bus_schemas and the access control")
    doc.add_argument("path", nargs="?", metavar="PATH")
    doc.set_defaults(func=_doc)


def export(directory: str | Path) -> dict:
    """Write the schemas and the index; returns the index."""
    from agents.tools.recording.schemas import json_schema, type_name
    from bus_schemas import keys

    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    types: dict[str, type] = {}
    index = {"keys": {}, "services": {}, "key_format": "hearth/{home}/{key}", "encoding": "application/msgpack"}
    for t in keys.all_topics():
        types[type_name(t.type)] = t.type
        index["keys"][t.key] = {"schema": f"{type_name(t.type)}.json", "qos": t.qos.value,
                                "max_bytes": keys.max_bytes(t.key), "guarded": keys.is_guarded(t), "doc": t.doc}
    for k, s in sorted(keys.SERVICES.items()):
        types[type_name(s.request)] = s.request
        types[type_name(s.reply)] = s.reply
        index["services"][k] = {"request": f"{type_name(s.request)}.json", "reply": f"{type_name(s.reply)}.json",
                                "max_request_bytes": keys.max_bytes(k), "doc": s.doc}
    for name, tp in sorted(types.items()):
        (out / f"{name}.json").write_text(json.dumps(json_schema(tp), indent=2) + "\n")
    (out / "index.json").write_text(json.dumps(index, indent=2) + "\n")
    return index


def _export(args) -> int:
    try:
        index = export(args.directory)
    except OSError as exc:
        print(f"hearth schema export: cannot write to {args.directory}: {exc}", file=sys.stderr)
        return 1
    n = len({v["schema"] for v in index["keys"].values()} | {v[k] for v in index["services"].values()
                                                               for k in ("request", "reply")})
    print(f"wrote {n} schemas and index.json ({len(index['keys'])} keys, {len(index['services'])} services) "
          f"to {args.directory}", file=sys.stderr)
    return 0


def _doc(args) -> int:
    from agents.tools.deploy.bus_doc import main

    return main([args.path] if args.path else [])
