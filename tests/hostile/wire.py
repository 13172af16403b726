"""A client no one in the project wrote: bare zenoh-python and msgpack, and what docs/bus.md says.

Nothing here imports Hearth's bus, its message classes or its registry: keys, types, size limits
and who listens come from the generated ``docs/bus.md`` table, as they would for a client in
another language; payloads are msgpack maps built by hand.
"""
from __future__ import annotations

import json
import os
import queue
import random
import re
import time
from dataclasses import dataclass
from pathlib import Path

import msgpack
import zenoh

DOCS = Path(__file__).resolve().parents[2] / "docs" / "bus.md"
BLOCK = zenoh.CongestionControl.BLOCK  # zenoh's default (DROP) loses samples on a busy link


@dataclass(frozen=True)
class DocKey:
    key: str  # relative to hearth/{home}/
    type: str
    qos: str
    max_bytes: int
    listeners: tuple[str, ...]


def documented_keys() -> list[DocKey]:
    """The topics table of docs/bus.md."""
    rows = []
    for line in DOCS.read_text().splitlines():
        m = re.match(r"\| `([^`]+)` \| `([^`]+)` \| [^|]* \| ([a-z]+)[^|]* \| (\d+) \| [^|]* \| ([^|]*) \|", line)
        if m:
            listeners = tuple(x.strip() for x in m[5].split(",") if x.strip() not in ("", "—"))
            rows.append(DocKey(m[1], m[2], m[3], int(m[4]), listeners))
    assert rows, "docs/bus.md has no topics table"
    return rows


def client_config(endpoint: str, config_file: str | None = None, timeout_ms: int = 5000) -> zenoh.Config:
    cfg = zenoh.Config.from_file(config_file) if config_file else zenoh.Config()
    cfg.insert_json5("mode", '"client"')
    cfg.insert_json5("connect/endpoints", json.dumps([endpoint]))
    cfg.insert_json5("connect/timeout_ms", str(timeout_ms))
    cfg.insert_json5("scouting/multicast/enabled", "false")
    return cfg


class Client:
    """One zenoh session with a few conveniences; always ``close()`` it (a live session hangs exit)."""

    def __init__(self, endpoint: str, home: str, config_file: str | None = None, source: str = "stranger"):
        self.home = home
        self.session = zenoh.open(client_config(endpoint, config_file))
        self.source = source
        self.epoch = random.SystemRandom().getrandbits(31)
        self._seq = 0
        self._subs: list = []

    def key(self, rel: str) -> str:
        return f"hearth/{self.home}/{rel}"

    def put(self, key: str, payload: bytes) -> None:
        """Put on a full key (``hearth/...``) or one relative to the home."""
        full = key if key.startswith("hearth/") else self.key(key)
        self.session.put(full, payload, congestion_control=BLOCK)

    def header(self, *, seq: int | None = None, stamp: float | None = None) -> dict:
        if seq is None:
            self._seq += 1
            seq = self._seq
        return {"stamp": time.monotonic() if stamp is None else stamp, "source": self.source, "seq": seq,
                "epoch": self.epoch}

    def utterance(self, text: str, **header) -> bytes:
        return msgpack.packb({"type": "UtteranceEvent", "text": text, "speaker": "user", "header": self.header(**header)})

    def subscribe(self, key: str) -> "queue.Queue[tuple[str, bytes]]":
        q: queue.Queue = queue.Queue()
        full = key if key.startswith("hearth/") else self.key(key)

        def on_sample(sample: zenoh.Sample) -> None:
            q.put((str(sample.key_expr), sample.payload.to_bytes()))

        self._subs.append(self.session.declare_subscriber(full, on_sample))
        return q

    def alive(self, timeout: float = 2.0) -> set[str]:
        names = set()
        for reply in self.session.liveliness().get(self.key("alive/*"), timeout=timeout):
            if reply.ok is not None:
                names.add(str(reply.ok.key_expr).rsplit("/", 1)[-1])
        return names

    def get(self, key: str, payload: bytes = b"", timeout: float = 2.0) -> list:
        full = key if key.startswith("hearth/") else self.key(key)
        out = []
        for reply in self.session.get(full, payload=payload, timeout=timeout):
            out.append(("ok", reply.ok.payload.to_bytes()) if reply.ok is not None
                       else ("err", reply.err.payload.to_bytes()))
        return out

    def close(self) -> None:
        for s in self._subs:
            try:
                s.undeclare()
            except zenoh.ZError:
                pass
        self._subs.clear()
        self.session.close()


def decoded(item: tuple[str, bytes]) -> dict | None:
    try:
        value = msgpack.unpackb(item[1], raw=False, strict_map_key=False)
    except Exception:  # noqa: BLE001 - a foreign or broken payload
        return None
    return value if isinstance(value, dict) else None


def wait_for(q: queue.Queue, match, timeout: float) -> tuple[dict, float]:
    """The first decoded message in ``q`` for which ``match(msg)`` holds, and when it arrived."""
    deadline = time.monotonic() + timeout
    while True:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            raise TimeoutError("no matching message")
        try:
            item = q.get(timeout=remaining)
        except queue.Empty:
            raise TimeoutError("no matching message") from None
        msg = decoded(item)
        if msg is not None and match(msg):
            return msg, time.monotonic()


def drain(q: queue.Queue) -> list[dict]:
    out = []
    while True:
        try:
            item = q.get_nowait()
        except queue.Empty:
            return out
        msg = decoded(item)
        if msg is not None:
            out.append(msg)


# -- hostile payloads --------------------------------------------------------------------------------
def nested(depth: int) -> bytes:
    """A msgpack value ``depth`` arrays deep."""
    return b"\x91" * depth + b"\xc0"


def with_extra(fields: dict, name: str, raw: bytes) -> bytes:
    """A msgpack map of ``fields`` plus one entry whose value is already-encoded ``raw``."""
    n = len(fields) + 1
    head = bytes([0x80 | n]) if n < 16 else b"\xde" + n.to_bytes(2, "big")
    return head + b"".join(msgpack.packb(k) + msgpack.packb(v) for k, v in fields.items()) + msgpack.packb(name) + raw


def burst(doc: DocKey, client: Client, rng: random.Random) -> list[bytes]:
    """Nested, huge and malformed payloads for one key."""
    base = {"type": doc.type, "header": client.header()}
    if doc.key == "dialogue/utterance":
        base["text"] = "go to the kitchen"
    out = [with_extra(base, "x", nested(d)) for d in (1_000, 3_000, 5_000, 20_000)]  # RecursionError in msgspec
    out.append(nested(50_000))
    out.append(msgpack.packb({**base, "pad": "x" * (doc.max_bytes + 1)}))  # just over the key's limit
    out.append(msgpack.packb({**base, "pad": "x" * (2 * 1024 * 1024)}))  # 2 MB
    good = msgpack.packb(base)
    out += [good[:i] for i in range(1, len(good), max(1, len(good) // 8))]  # truncated
    out += [os.urandom(rng.randint(1, 300)) for _ in range(10)]  # not msgpack, mostly
    out += [msgpack.packb(v) for v in (None, 1, -1, 2**63 - 1, "text", [1, 2, 3], {"type": 7}, {"type": "NoSuch"},
                                       {**base, "header": "nope"}, {**base, "header": {"seq": "x"}},
                                       {"type": doc.type, "text": 5, "header": client.header()},
                                       {k: [k] * 50 for k in map(str, range(40))})]
    return out
