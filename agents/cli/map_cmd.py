"""``hearth map check FILE`` / ``hearth map draw FILE --png OUT``: validate and draw a home map."""
from __future__ import annotations

import argparse
import json
import sys


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("map", help="validate and draw a map (DESIGN.md map format)")
    msub = p.add_subparsers(dest="map_command", required=True, metavar="ACTION")
    check = msub.add_parser("check", help="validate a map and summarise it")
    check.add_argument("file", help="map TOML file, or a shipped map name (home, apartment, lab)")
    check.add_argument("--json", action="store_true", help="print the summary as one JSON document")
    check.set_defaults(func=_check)
    draw = msub.add_parser("draw", help="draw a map to a PNG")
    draw.add_argument("file", help="map TOML file, or a shipped map name")
    draw.add_argument("--png", required=True, help="output PNG path")
    draw.add_argument("--scale", type=float, default=60.0, help="pixels per metre (default 60)")
    draw.set_defaults(func=_draw)


def _load(name: str):
    from world2d.layout import MapError, load_map

    try:
        return load_map(name)
    except MapError as exc:
        print(f"hearth map: {exc}", file=sys.stderr)
        return None


def summary(layout) -> dict:
    """Counts and ids per kind, and each room's doors (what a person checks after writing a map)."""
    from world2d import geometry

    return {
        "name": layout.map.name,
        "size": list(layout.map.size),
        "rooms": {r.id: {"names": list(r.names), "doors": [d.id for d in geometry.entrances(layout, r.id,
                                                                                        include_closed=True)]}
                  for r in layout.rooms},
        "doors": {d.id: {"rooms": list(d.rooms), "width": round(d.width, 3), "closed": d.closed}
                  for d in layout.doors},
        "furniture": {f.id: {"type": f.type, "room": f.room, "parent": f.parent} for f in layout.furniture},
        "objects": {o.id: {"type": o.type, "room": o.room, "on": o.on, "in": o.in_} for o in layout.objects},
        "people": {p.id: {"gender": p.gender, "room": p.room, **({"seated_on": p.seated_on} if p.seated_on else {})}
                   for p in layout.people},
        "robot": list(layout.robot.pose),
    }


def _check(args: argparse.Namespace) -> int:
    layout = _load(args.file)
    if layout is None:
        return 1
    doc = summary(layout)
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    out = sys.stdout
    w, h = layout.map.size
    print(f"{args.file}: map {layout.map.name!r} is valid ({w} x {h} m, grid {layout.map.resolution} m)", file=out)
    print(f"  rooms ({len(layout.rooms)}):", file=out)
    for rid, r in doc["rooms"].items():
        print(f"    {rid:<14} {', '.join(r['names'])}  [doors: {', '.join(r['doors']) or 'none'}]", file=out)
    print(f"  doors ({len(layout.doors)}):", file=out)
    for did, d in doc["doors"].items():
        state = " closed" if d["closed"] else ""
        print(f"    {did:<14} {d['rooms'][0]} <-> {d['rooms'][1]}  {d['width']:.2f} m{state}", file=out)
    print(f"  furniture ({len(layout.furniture)}):", file=out)
    for f in layout.furniture:
        inside = f" (in {f.parent})" if f.parent else ""
        print(f"    {f.id:<14} {f.type:<11} {f.room}{inside}", file=out)
    print(f"  objects ({len(layout.objects)}):", file=out)
    for o in layout.objects:
        where = f"on {o.on}" if o.on else f"in {o.in_}" if o.in_ else "on the floor"
        print(f"    {o.id:<14} {o.type:<11} {o.room}, {where}", file=out)
    print(f"  people ({len(layout.people)}): " + ", ".join(
        f"{p.id} ({p.gender}, {p.room}" + (f", seated on {p.seated_on})" if p.seated_on else ")") for p in layout.people),
          file=out)
    x, y, th = layout.robot.pose
    print(f"  robot at ({x}, {y}), heading {th} rad", file=out)
    return 0


def _draw(args: argparse.Namespace) -> int:
    layout = _load(args.file)
    if layout is None:
        return 1
    from world2d.draw import draw_layout, save_png

    try:
        path = save_png(draw_layout(layout, px_per_m=args.scale), args.png)
    except OSError as exc:
        print(f"hearth map: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {path}", file=sys.stderr)
    return 0
