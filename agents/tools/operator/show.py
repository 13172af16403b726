"""Readable one-line and JSON renderings of bus messages, for ``hearth operator watch`` and friends.

A line is ``HH:MM:SS.mmm key Type [source t=stamp] field=value …``. Bulky fields are summarised,
never dumped: bytes become their size, long sequences their length, long text is cut, and the
types that are bulky by nature (camera frames, laser scans, world snapshots, plans) get a summary
written for people. The JSON form keeps every field except raw bytes (replaced by their size).
"""
from __future__ import annotations

import datetime as _dt
import math
from collections.abc import Callable
from typing import Any

import msgspec
import numpy as np

from agents.runtime.bus import Sample

MAX_TEXT = 120  # characters of a string field shown before it is cut
MAX_ITEMS = 6  # sequence items shown before a sequence is summarised by its length


def relative_key(key: str, home: str) -> str:
    """``hearth/{home}/dialogue/reply`` → ``dialogue/reply`` (other keys unchanged)."""
    prefix = f"hearth/{home}/"
    return key[len(prefix):] if key.startswith(prefix) else key


def clock_text(wall: float) -> str:
    """Local wall-clock time of day, milliseconds, for the first column of a watch line."""
    return _dt.datetime.fromtimestamp(wall).strftime("%H:%M:%S.%f")[:-3]


# -- values ----------------------------------------------------------------------------------------
def _num(v: float) -> str:
    if not math.isfinite(v):
        return str(v)
    text = f"{v:.3f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def value_text(v: Any, depth: int = 0) -> str:
    """One field value, compact: numbers to 3 decimals, bytes by size, long things by length."""
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, float):
        return _num(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return repr(v if len(v) <= MAX_TEXT else v[:MAX_TEXT] + f"…(+{len(v) - MAX_TEXT})")
    if isinstance(v, (bytes, bytearray, memoryview)):
        return f"<{len(v)} B>"
    if isinstance(v, (tuple, list)):
        if len(v) > MAX_ITEMS or depth >= 2:
            return f"[{len(v)} items]"
        return "(" + ", ".join(value_text(x, depth + 1) for x in v) + ")"
    if isinstance(v, dict):
        if len(v) > MAX_ITEMS or depth >= 2:
            return f"{{{len(v)} entries}}"
        return "{" + ", ".join(f"{k}: {value_text(x, depth + 1)}" for k, x in v.items()) + "}"
    if isinstance(v, msgspec.Struct):
        if depth >= 2:
            return type(v).__name__
        return f"{type(v).__name__}({fields_text(v, depth + 1)})"
    return repr(v)


def _shown(v: Any) -> bool:
    """Fields left out of a line: absent (None) and empty values."""
    return not (v is None or (isinstance(v, (str, bytes, tuple, list, dict)) and len(v) == 0))


def fields_text(msg: msgspec.Struct, depth: int = 0) -> str:
    parts = []
    for f in msgspec.structs.fields(msg):
        if f.name == "header":
            continue
        v = getattr(msg, f.name)
        if _shown(v):
            parts.append(f"{f.encode_name}={value_text(v, depth)}")
    return " ".join(parts)


# -- summaries of the bulky types -------------------------------------------------------------------
def _pose(p) -> str:
    return f"({_num(p[0])}, {_num(p[1])}, {_num(math.degrees(p[2]))}°)"


def _camera(m) -> str:
    return f"{m.width}x{m.height} {m.encoding} frame #{m.frame_seq} <{len(m.data)} B>"


def _laser(m) -> str:
    ranges = np.frombuffer(m.ranges, dtype="<f4") if len(m.ranges) % 4 == 0 else np.empty(0, "<f4")
    if ranges.size == 0:
        return f"0 beams <{len(m.ranges)} B>"
    hits = ranges < m.range_max
    i = int(np.argmin(ranges))
    bearing = math.degrees(m.angle_min + i * m.angle_increment)
    return (f"{ranges.size} beams from {_pose(m.pose)}, {int(hits.sum())} returns, "
            f"nearest {_num(float(ranges[i]))} m at {_num(bearing)}°")


def _world(m) -> str:
    r = m.robot
    where = f" in {r.room}" if r.room else ""
    held = f" holding {r.holding}" if r.holding else ""
    return (f"sim_time={_num(m.sim_time)} robot {_pose(r.pose)}{where}{held}; "
            f"{len(m.objects)} objects, {len(m.people)} people")


def instruction_text(ins) -> str:
    """``robot_movement to/at kitchen p=0.85`` (plus constraints, recipient, action when present)."""
    rel = "/".join(x for x in (ins.dsr, ins.ssr) if x) or "-"
    ref = ",".join(ins.reference) or "-"
    head = f"{ins.command}{'(' + ins.action + ')' if ins.action else ''} {ins.figure} {rel} {ref}"
    extra = [f"→{ins.recipient}" if ins.recipient else "", f"alter={ins.alteration}" if ins.alteration else ""]
    extra += [f"{c.polarity} {c.dsr or c.ssr or ''} {','.join(c.reference) or 'any'}".replace("  ", " ")
              for c in ins.constraints]
    return " ".join([head, *[e for e in extra if e], f"p={_num(ins.probability)}"])


def _interpretation(m) -> str:
    parts = [f"turn={m.turn_id or m.turn} {value_text(m.utterance)}"]
    parts += [f"[{instruction_text(i)}]" for i in m.instructions]
    if m.clarification is not None:
        c = m.clarification
        parts.append(f"asks({c.kind}) {value_text(c.text)} candidates={','.join(c.candidates) or '-'}")
    if m.reply:
        parts.append(f"reply={value_text(m.reply)}")
    return " ".join(parts)


def _plan(m) -> str:
    steps = []
    for s in m.steps:
        what = s.object_id or s.person_id or s.target or ""
        steps.append(f"{s.kind}" + (f"({len(s.path)} pts)" if s.path else "") + (f" {what}" if what else ""))
    text = f"turn={m.turn_id} #{m.index} attempt={m.attempt} [{instruction_text(m.instruction)}] steps: {', '.join(steps)}"
    if m.summary:
        text += f" {value_text(m.summary)}"
    return text + (f" field <{len(m.field_png)} B png>" if m.field_png else "")


def _instructions(m) -> str:
    return f"turn={m.turn_id} {value_text(m.utterance)} " + " ".join(f"[{instruction_text(i)}]" for i in m.instructions)


def _action_request(m) -> str:
    s = m.step
    return f"{m.request_id[:8]} {s.kind}" + (f" {len(s.path)} pts" if s.path else "") + (
        f" {s.object_id}" if s.object_id else "")


SUMMARIES: dict[str, Callable[[Any], str]] = {
    "CameraFrame": _camera, "LaserScan": _laser, "WorldState": _world, "Interpretation": _interpretation,
    "TaskPlan": _plan, "ActionRequest": _action_request, "InstructionSequence": _instructions,
}


def message_text(msg: Any) -> str:
    """The readable body of one message (no key, no time)."""
    if not isinstance(msg, msgspec.Struct):
        return value_text(msg)
    summary = SUMMARIES.get(type(msg).__name__)
    return summary(msg) if summary is not None else fields_text(msg)


def sample_line(sample: Sample, home: str, wall: float) -> str:
    """One watch line: time, key, type, sender and clock stamp, the important fields."""
    key = relative_key(sample.key, home)
    msg = sample.msg
    if msg is None:
        return f"{clock_text(wall)} {key} (unregistered key) <{len(sample.payload)} B>"
    header = getattr(msg, "header", None)
    origin = f"[{header.source or '?'} t={_num(header.stamp)}]" if header is not None else ""
    return f"{clock_text(wall)} {key} {type(msg).__name__} {origin} {message_text(msg)}".rstrip()


# -- JSON ---------------------------------------------------------------------------------------------
def _without_bytes(v: Any) -> Any:
    if isinstance(v, (bytes, bytearray, memoryview)):
        return {"bytes": len(v)}
    if isinstance(v, dict):
        return {k: _without_bytes(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_without_bytes(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    return v


def to_json(msg: Any) -> Any:
    """Plain JSON data for a message: every field (with the header), raw bytes as ``{"bytes": n}``."""
    return _without_bytes(msgspec.to_builtins(msg, builtin_types=(bytes, bytearray, memoryview)))


def sample_json(sample: Sample, home: str, wall: float) -> dict:
    """One watch JSON line: wall time (s since the epoch), key, type name and the message."""
    key = relative_key(sample.key, home)
    if sample.msg is None:
        return {"time": round(wall, 3), "key": key, "type": None, "bytes": len(sample.payload)}
    return {"time": round(wall, 3), "key": key, "type": type(sample.msg).__name__, "msg": to_json(sample.msg)}
