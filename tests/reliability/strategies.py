"""Hypothesis strategies that produce bus payloads for any registered message type.

Four kinds, all msgpack unless said: random bytes (not msgpack at all, mostly); random msgpack
structures (any shape); a valid message of the key's type, drawn field by field from the type's
own ``msgspec.inspect`` description; and that valid message with one mutation — a required field
removed, a field of the wrong type, an unknown or foreign tag, an unknown extra field, or an
extreme value (NaN, ±inf, ±1e308, a 63-bit integer, a 2,000-character string).

Whether a payload decodes is decided by the key's own msgspec decoder, the same one the bus uses;
the tests count on the bus's counters matching that verdict exactly.
"""
from __future__ import annotations

import math

import msgspec
import msgspec.inspect as mi
from hypothesis import strategies as st

SMALL_TEXT = st.text(max_size=12)
JSONISH = st.recursive(
    st.none() | st.booleans() | st.integers(-(2**63), 2**64 - 1) | st.floats() | st.text(max_size=16)
    | st.binary(max_size=16),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12,
)
EXTREME_FLOATS = (math.nan, math.inf, -math.inf, 1e308, -1e308, -0.0, 5e-324)
EXTREME_INTS = (2**63 - 1, -(2**63), 2**64 - 1, -1, 0)
FOREIGN_TAGS = ("NoSuchMessage", "", "Ping", "WorldState", "VelocityCmd", "RecordEvent")


def _value(t: mi.Type, depth: int = 0) -> st.SearchStrategy:
    """A valid builtin value for one field type (small sizes so handlers stay cheap)."""
    if isinstance(t, mi.FloatType):
        return st.floats(-1e3, 1e3, allow_nan=False)
    if isinstance(t, mi.IntType):
        return st.integers(-1000, 1000)
    if isinstance(t, mi.StrType):
        return SMALL_TEXT
    if isinstance(t, (mi.BytesType, mi.ByteArrayType)):
        return st.binary(max_size=16)
    if isinstance(t, mi.BoolType):
        return st.booleans()
    if isinstance(t, mi.NoneType):
        return st.none()
    if isinstance(t, mi.LiteralType):
        return st.sampled_from(t.values)
    if isinstance(t, mi.UnionType):
        return st.one_of([_value(u, depth) for u in t.types])
    if isinstance(t, mi.TupleType):
        return st.tuples(*[_value(u, depth + 1) for u in t.item_types]).map(list)
    if isinstance(t, (mi.VarTupleType, mi.ListType, mi.SetType, mi.FrozenSetType)):
        return st.lists(_value(t.item_type, depth + 1), max_size=0 if depth > 2 else 3)
    if isinstance(t, (mi.DictType,)):
        return st.dictionaries(st.text(max_size=8), _value(t.value_type, depth + 1), max_size=3)
    if isinstance(t, mi.StructType):
        return struct_value(t)
    return JSONISH  # Any


def struct_value(t: mi.StructType) -> st.SearchStrategy[dict]:
    required = {f.encode_name: _value(f.type) for f in t.fields if f.required}
    optional = {f.encode_name: _value(f.type) for f in t.fields if not f.required and f.name != "header"}
    base = st.fixed_dictionaries(required, optional=optional)
    if t.tag_field is not None:
        base = base.map(lambda d: {t.tag_field: t.tag, **d})
    return base


def _wrong_value(t: mi.Type) -> st.SearchStrategy:
    """A value of some other kind than ``t`` (strings for numbers, maps for strings, ...)."""
    kinds = [st.text(max_size=8), st.integers(-5, 5), st.lists(st.integers(-9, 9), max_size=3),
             st.dictionaries(st.text(max_size=4), st.integers(-9, 9), max_size=2), st.none(), st.binary(max_size=4)]
    if isinstance(t, (mi.IntType, mi.FloatType)):
        kinds = [k for i, k in enumerate(kinds) if i != 1]
    elif isinstance(t, mi.StrType):
        kinds = kinds[1:]
    return st.one_of(kinds)


def _extreme(t: mi.Type) -> st.SearchStrategy:
    if isinstance(t, mi.FloatType):
        return st.sampled_from(EXTREME_FLOATS)
    if isinstance(t, mi.IntType):
        return st.sampled_from(EXTREME_INTS)
    if isinstance(t, mi.StrType):
        return st.sampled_from(("x" * 2000, "\x00\x01\x7f", "🏠" * 50, " "))
    if isinstance(t, mi.TupleType) and all(isinstance(u, mi.FloatType) for u in t.item_types):
        return st.sampled_from(EXTREME_FLOATS).map(lambda v: [v] * len(t.item_types))
    return _wrong_value(t)


@st.composite
def mutated(draw, t: mi.StructType) -> dict:
    msg = dict(draw(struct_value(t)))
    fields = [f for f in t.fields if f.name != "header"]
    kind = draw(st.sampled_from(["drop", "wrong", "tag", "extra", "extreme", "header"]))
    if kind == "drop" and any(f.required for f in fields):
        f = draw(st.sampled_from([f for f in fields if f.required]))
        msg.pop(f.encode_name, None)
    elif kind == "wrong" and fields:
        f = draw(st.sampled_from(fields))
        msg[f.encode_name] = draw(_wrong_value(f.type))
    elif kind == "tag":
        msg[t.tag_field or "type"] = draw(st.sampled_from(FOREIGN_TAGS) | st.integers(-9, 9))
    elif kind == "extra":
        msg[draw(st.text(min_size=1, max_size=8))] = draw(JSONISH)
    elif kind == "header":
        msg["header"] = draw(st.fixed_dictionaries({}, optional={
            "stamp": st.sampled_from(EXTREME_FLOATS) | st.text(max_size=3),
            "seq": st.sampled_from(EXTREME_INTS) | st.floats(), "source": SMALL_TEXT | st.integers(-9, 9),
            "epoch": st.sampled_from(EXTREME_INTS)}))
    elif fields:
        f = draw(st.sampled_from(fields))
        msg[f.encode_name] = draw(_extreme(f.type))
    return msg


def nested(depth: int) -> bytes:
    """A msgpack value nested ``depth`` arrays deep (1 KB holds ~1,000 levels; msgspec gives up, with RecursionError, somewhere near 1,000: the exact depth depends on the stack in use, so the fuzz stays well above it)."""
    return b"\x91" * depth + b"\xc0"


def _with_field(payload: bytes, name: str, raw_value: bytes) -> bytes:
    """The msgpack map ``payload`` with one more entry, ``name`` -> an already encoded value."""
    enc = msgspec.msgpack.encode
    d = msgspec.msgpack.decode(payload)
    n = len(d) + 1
    head = bytes([0x80 | n]) if n < 16 else b"\xde" + n.to_bytes(2, "big")
    return head + b"".join(enc(k) + enc(v) for k, v in d.items()) + enc(name) + raw_value


def payloads(tp: type, key: str | None = None) -> st.SearchStrategy[tuple[str, bytes]]:
    """(kind, payload) for one message type (``key``: the key it is sent on, for its size limit)."""
    from bus_schemas.keys import max_bytes

    t = mi.type_info(tp)
    enc = msgspec.msgpack.encode
    valid = struct_value(t).map(enc)
    limit = max_bytes(key) if key is not None else 64 * 1024
    return st.one_of(
        st.binary(max_size=64).map(lambda b: ("bytes", b)),
        JSONISH.map(lambda v: ("structure", enc(v))),
        valid.map(lambda b: ("valid", b)),
        mutated(t).map(lambda d: ("mutated", enc(d))),
        # a valid message with an unknown extra field nested deep enough to exhaust the C stack
        st.tuples(valid, st.sampled_from((3_000, 5_000, 50_000))).map(
            lambda v: ("nested", _with_field(v[0], "x", nested(v[1])))),
        # a valid message padded past the key's size limit by an unknown string field
        valid.map(lambda b: ("huge", _with_field(b, "pad", enc("x" * (limit + 1))))),
        # a valid message cut short
        st.tuples(valid, st.floats(0.0, 0.99)).map(lambda v: ("truncated", v[0][:int(len(v[0]) * v[1])])),
    )


def verdict(tp: type, key: str, payload: bytes) -> str:
    """The bus's verdict on one payload for ``key``: "ok", "oversize" or "decode_error"."""
    from agents.runtime.bus import Rejected, decode_checked
    from bus_schemas.keys import max_bytes

    try:
        decode_checked(msgspec.msgpack.Decoder(tp), payload, max_bytes(key))
    except Rejected as exc:
        return exc.code
    return "ok"


def decodes(tp: type, payload: bytes, key: str | None = None) -> bool:
    """Does the bus hand this payload to a handler (size within ``key``'s limit, decodes)?"""
    from bus_schemas.keys import DEFAULT_MAX_BYTES

    return verdict(tp, key, payload) == "ok" if key is not None else verdict_unlimited(tp, payload, DEFAULT_MAX_BYTES)


def verdict_unlimited(tp: type, payload: bytes, limit: int) -> bool:
    from agents.runtime.bus import Rejected, decode_checked

    try:
        decode_checked(msgspec.msgpack.Decoder(tp), payload, limit)
    except Rejected:
        return False
    return True
