"""What each coach record must carry, checked before anything touches the database.

Kinds and fields follow ``skills.coach.types.RECORD_KINDS`` (the coach's ``Record`` actions).
Fields not listed are allowed and kept verbatim in the ``events`` table, so the coach may add
detail without a schema change; listed fields must have the listed type.
"""
from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any


class StoreError(ValueError):
    """Bad input to the store: an unknown kind, a missing or mistyped field, a closed session."""


class DatabaseDamagedError(StoreError):
    """SQLite reports the database file as malformed (a damaged page): nothing can be trusted."""


class UnknownUserError(StoreError, LookupError):
    """No user of that name in the database."""


class UnknownSessionError(StoreError, LookupError):
    """No session with that id in the database."""


# type names: str, int, float (int or float, finite), bool, count (int >= 0; a bool counts as 0/1)
_Spec = dict[str, tuple[str, bool]]  # field -> (type, required)
SPECS: dict[str, _Spec] = {
    "game_start": {"game": ("str", True), "planned_s": ("float", False), "chosen_by": ("str", False),
                   "first_time": ("bool", False)},
    "game_end": {"game": ("str", True), "active_s": ("float", False)},
    "exercise": {"game": ("str", True), "gesture": ("str", True), "position": ("int", False),
                 "t_start": ("float", False), "completion_s": ("float", False), "outcome": ("str", True),
                 "feedback": ("count", False), "prompts": ("count", False)},
    "feedback": {"game": ("str", False), "category": ("str", True), "text": ("str", True)},
    "sequence_pair": {"rep": ("int", False)},
    "sequence_done": {"gestures": ("int", False)},
    "memory_attempt": {"position": ("int", False), "correct": ("bool", True), "interval_s": ("float", False),
                       "gesture": ("str", False), "shown": ("int", False)},
    "memory_round": {"shown": ("int", False), "score": ("int", True), "helped": ("count", False)},
    "high_score": {"game": ("str", True), "score": ("int", True), "previous": ("int", False)},
    "break_offer": {"accepted": ("bool", True)},
    "break": {"requested_by": ("str", False), "duration_s": ("float", False)},
    "choice": {"game": ("str", False), "by": ("str", False)},
    "check_in": {"still_s": ("float", False), "game": ("str", False)},
    "check_in_answer": {"answer": ("str", True), "after_s": ("float", False)},
    "alert": {"reason": ("str", True), "still_s": ("float", False)},
    "session_end": {"exercises": ("count", False), "breaks": ("count", False), "next_session": ("str", False)},
}
RECORD_KINDS: frozenset[str] = frozenset(SPECS) | {"session_start"}


def _type_ok(kind: str, value: Any) -> bool:
    if kind == "str":
        return isinstance(value, str)
    if kind == "bool":
        return isinstance(value, bool)
    if kind == "int":
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "count":
        return isinstance(value, int) and value >= 0
    if kind == "float":
        return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    raise AssertionError(kind)


def check_time(t_s: Any, what: str = "t_s") -> float:
    """A finite, non-negative session time in seconds."""
    if isinstance(t_s, bool) or not isinstance(t_s, (int, float)) or not math.isfinite(t_s) or t_s < 0:
        raise StoreError(f"{what} must be a finite number of seconds >= 0, got {t_s!r}")
    return float(t_s)


def check_record(kind: Any, data: Any) -> dict[str, Any]:
    """Validate one record and return its data as a plain dict (raises ``StoreError``)."""
    if kind == "session_start":
        raise StoreError("session_start is not a record: call start_session(user, ...) instead")
    if not isinstance(kind, str) or kind not in SPECS:
        raise StoreError(f"unknown record kind {kind!r}; known: {sorted(SPECS)}")
    if not isinstance(data, Mapping):
        raise StoreError(f"{kind} record data must be a mapping, got {type(data).__name__}")
    out = dict(data)
    for key in out:
        if not isinstance(key, str):
            raise StoreError(f"{kind} record has a non-string field name {key!r}")
    for name, (typ, required) in SPECS[kind].items():
        value = out.get(name)
        if value is None:
            if required:
                raise StoreError(f"{kind} record needs field {name!r} ({typ})")
            continue
        if not _type_ok(typ, value):
            raise StoreError(f"{kind} record field {name!r} must be {typ}, got {value!r}")
    to_json(out, f"{kind} record")
    return out


def to_json(value: Any, what: str) -> str:
    """Strict JSON (no NaN, no objects) with a clear error."""
    try:
        return json.dumps(value, allow_nan=False, sort_keys=True, separators=(",", ":"))
    except (TypeError, ValueError) as exc:
        raise StoreError(f"{what} is not storable as JSON: {exc}") from None
