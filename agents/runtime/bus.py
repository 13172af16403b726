"""One bus interface, two implementations (``MemoryBus`` and ``ZenohBus``).

Everything that is the same on both sides lives here: typed publish, decoding on the event loop
with a per-key drop counter, the subscription queue, and the value types of queries and
liveliness. Keys on the wire are ``hearth/{home}/{agent}/{topic}``; agents speak relative keys
(``Topic.key``) and the bus adds the home prefix.
"""
from __future__ import annotations

import abc
import asyncio
import collections
import random
import time
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar

import msgspec
import structlog

from bus_schemas._base import Header, Message, QoS, Service, Topic, alive_key, full_key, home_prefix
from bus_schemas.keys import SERVICE_REPLY_MAX_BYTES, is_guarded, max_bytes, topic_for_key
from agents.runtime.failures import QUERY_HANDLER_ERROR, log_failure
from agents.runtime.keyexpr import validate

log = structlog.get_logger("hearth.bus")
T = TypeVar("T")
LOG_INTERVAL_S = 10.0  # a flood of bad payloads on one key logs one line per this long

ENCODER = msgspec.msgpack.Encoder()
_DECODERS: dict[type, msgspec.msgpack.Decoder] = {}


def encode(msg: Message) -> bytes:
    return ENCODER.encode(msg)


def decoder_for(tp: type) -> msgspec.msgpack.Decoder:
    dec = _DECODERS.get(tp)
    if dec is None:
        dec = _DECODERS[tp] = msgspec.msgpack.Decoder(tp)
    return dec


class Rejected(Exception):
    """A payload that never reaches a handler: ``code`` is "oversize" or "decode_error"."""

    def __init__(self, code: str, detail: str):
        super().__init__(detail)
        self.code = code


def decode_checked(dec: msgspec.msgpack.Decoder, payload: bytes, limit: int) -> Any:
    """Decode one payload that a stranger may have sent: the size limit first (nothing is parsed
    beyond it), then any exception of the decoder — ``DecodeError``, and also ``RecursionError``
    on deeply nested input, ``MemoryError`` or whatever else — becomes ``Rejected``."""
    if len(payload) > limit:
        raise Rejected("oversize", f"{len(payload)} bytes exceeds the key's limit of {limit}")
    try:
        return dec.decode(payload)
    except Exception as exc:
        raise Rejected("decode_error", f"{type(exc).__name__}: {exc}"[:300]) from None


class LogLimiter:
    """Log an event at most once per key per ``interval_s``, saying how many were not logged."""

    def __init__(self, interval_s: float = LOG_INTERVAL_S):
        self.interval_s = interval_s
        self._last: dict[tuple[str, str], tuple[float, int]] = {}

    def warning(self, event: str, key: str, **fields) -> None:
        now = time.monotonic()
        last, suppressed = self._last.get((event, key), (-1e18, 0))
        if now - last < self.interval_s:
            self._last[(event, key)] = (last, suppressed + 1)
            return
        if len(self._last) > 4096:  # bounded, whatever keys a stranger invents
            self._last.clear()
        self._last[(event, key)] = (now, 0)
        log.warning(event, key=key, suppressed=suppressed, **fields)


LIMITED_LOG = LogLimiter()


class Sample:
    """One delivered message: its full key, raw payload and (when typed) the decoded message.

    A slotted class rather than a dataclass: one is built per delivery, on the hot path.
    """

    __slots__ = ("key", "payload", "msg")

    def __init__(self, key: str, payload: bytes, msg: Any = None):
        self.key, self.payload, self.msg = key, payload, msg

    def __repr__(self) -> str:
        return f"Sample({self.key!r}, {len(self.payload)} bytes, {self.msg!r})"


@dataclass(frozen=True)
class Reply:
    """One reply to a ``get``: a payload (decoded when the service is typed) or an error text."""

    key: str
    payload: bytes = b""
    msg: Any = None
    error: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None


@dataclass(frozen=True)
class LivelinessEvent:
    key: str
    agent: str  # the token's last chunk
    alive: bool


@dataclass
class BusStats:
    """Counters a bus keeps for inspection (``hearth operator watch``, the inspector)."""

    published: int = 0
    dropped: int = 0  # overflow of bounded (latest-value) subscriptions
    decode_errors: collections.Counter = field(default_factory=collections.Counter)  # per full key
    oversize: collections.Counter = field(default_factory=collections.Counter)  # per full key, never parsed

    def reject(self, key: str, exc: Rejected, size: int, kind: str = "sample") -> None:
        """Count one rejected payload under its key and log it (at most once per key per interval)."""
        counter = self.oversize if exc.code == "oversize" else self.decode_errors
        counter[key] += 1
        LIMITED_LOG.warning(f"bus.{exc.code}", key, error=str(exc), size=size, kind=kind, count=counter[key])


class Declaration:
    """Something declared on the bus (subscription, queryable, token) that can be undeclared."""

    def __init__(self, undeclare: Callable[[], None]):
        self._undeclare: Callable[[], None] | None = undeclare

    def undeclare(self) -> None:
        fn, self._undeclare = self._undeclare, None
        if fn is not None:
            fn()

    @property
    def declared(self) -> bool:
        return self._undeclare is not None

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.undeclare()


class Subscription(Generic[T]):
    """An async iterator over deliveries, fed on the event loop by the bus.

    Decoding happens here, on the loop: a payload larger than its key's limit is dropped unread
    (``BusStats.oversize``), one that fails to decode for any reason is dropped
    (``BusStats.decode_errors``); both are counted under their key, logged at most once per key
    per interval, and never reach the consumer. ``maxsize`` bounds the queue by dropping the
    oldest item (latest-value semantics for STATE). ``stalled_s()`` says how long the consumer
    has had work queued without taking any (a hung consumer).
    """

    def __init__(self, bus: "Bus", expr: str, topic: Topic | None, *, maxsize: int = 0,
                 raw: bool = False, convert: Callable[[Any], Any] | None = None,
                 sink: Callable[[str, bytes], None] | None = None):
        self.bus, self.expr, self.topic = bus, expr, topic
        self._raw = raw
        self._convert = convert
        self._decoder = decoder_for(topic.type) if topic is not None else None
        self._limit = max_bytes(topic.key) if topic is not None else 0
        self._sink = sink
        self._items: collections.deque = collections.deque()
        self._maxsize = maxsize
        self._waiter: asyncio.Future | None = None
        self._closed = False
        self.delivered = 0
        self.dropped = 0
        self.decode_errors = 0
        self.oversize = 0
        self.taken = 0  # items the consumer took off the queue (delivered or dropped as undecodable)
        self._progress: tuple[int, float] | None = None  # (taken, when first seen) while work is queued
        self._declaration: Declaration | None = None

    # -- fed by the bus, always on the loop thread ------------------------------------------
    def _push(self, item: Any) -> None:
        if self._closed:
            return
        if self._sink is not None:  # a tap: hand the raw delivery over at once, nothing queued
            self.delivered += 1
            try:
                self._sink(*item)
            except Exception:
                log.exception("bus.sink_failed", expr=self.expr)
            return
        if self._limit and len(item[1]) > self._limit:  # oversize: never queued, never parsed
            self._oversize(item[0], len(item[1]))
            return
        if self._maxsize and len(self._items) >= self._maxsize:
            self._items.popleft()
            self.dropped += 1
            self.bus.stats.dropped += 1
        self._items.append(item)
        w = self._waiter
        if w is not None and not w.done():
            w.set_result(None)

    def _oversize(self, key: str, size: int) -> None:
        """Count a payload over this key's limit (a transport may call this without copying it)."""
        if self._closed:
            return
        self.oversize += 1
        self.bus.stats.reject(key, Rejected("oversize", f"{size} bytes exceeds the key's limit of {self._limit}"), size)

    # -- consumer side ----------------------------------------------------------------------
    def _next_ready(self) -> T | None:
        items = self._items
        while items:
            self.taken += 1
            out = self._decode(items.popleft())
            if out is not None:
                self.delivered += 1
                return out
        return None

    def stalled_s(self, now: float | None = None) -> float:
        """Seconds the queue has held work while the consumer took nothing, as seen by whoever asks
        (the status reporter, about once a second): a hung consumer's lag grows, a busy one's stays 0.
        Measured between calls, so the hot path only counts."""
        now = time.monotonic() if now is None else now
        if not self._items:
            self._progress = None
            return 0.0
        if self._progress is None or self._progress[0] != self.taken:
            self._progress = (self.taken, now)
            return 0.0
        return now - self._progress[1]

    def _decode(self, item: Any) -> Any:
        if self._convert is not None:
            return self._convert(item)
        key, payload = item
        if self._raw:
            return Sample(key, payload)
        dec = self._decoder
        try:
            if dec is not None:  # typed: the size limit was checked when the payload was queued
                try:
                    msg = dec.decode(payload)
                except Exception as exc:  # DecodeError, RecursionError on deep nesting, anything else
                    raise Rejected("decode_error", f"{type(exc).__name__}: {exc}"[:300]) from None
            else:
                topic = topic_for_key(key, self.bus.home)
                if topic is None:
                    return Sample(key, payload)
                msg = decode_checked(decoder_for(topic.type), payload, max_bytes(topic.key))
        except Rejected as exc:
            if exc.code == "oversize":
                self.oversize += 1
            else:
                self.decode_errors += 1
            self.bus.stats.reject(key, exc, len(payload))
            return None
        return Sample(key, payload, msg)

    def receive_nowait(self) -> T | None:
        """The next item if one is queued, else None."""
        return self._next_ready()

    async def receive(self) -> T:
        while True:
            out = self._next_ready()
            if out is not None:
                return out
            if self._closed:
                raise StopAsyncIteration
            self._waiter = asyncio.get_running_loop().create_future()
            try:
                await self._waiter
            finally:
                self._waiter = None

    def __aiter__(self):
        return self

    async def __anext__(self) -> T:
        return await self.receive()

    def statistics(self) -> dict:
        """Queue depth and counters of this subscription (R8)."""
        return {"expr": self.expr, "depth": len(self._items), "delivered": self.delivered,
                "dropped": self.dropped, "decode_errors": self.decode_errors, "oversize": self.oversize,
                "stalled_s": round(self.stalled_s(), 3)}

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self._declaration is not None:
            self._declaration.undeclare()
        w = self._waiter
        if w is not None and not w.done():
            w.set_result(None)

    async def __aenter__(self):
        return self

    async def __aexit__(self, *exc) -> None:
        self.close()


QueryHandler = Callable[[Any], Awaitable[Any]]


class Bus(abc.ABC):
    """The operations every bus offers; agents receive one through their constructor."""

    def __init__(self, home: str):
        if "/" in home or "*" in home or not home:
            raise ValueError(f"home must be one key chunk, got {home!r}")
        self.home = home
        self.prefix = home_prefix(home)
        self.stats = BusStats()
        self._keys: dict = {}  # Topic/Service/relative key -> validated full key
        self._publishing: dict[Topic, tuple[str, bool]] = {}  # topic -> (full key, guarded)
        self._epoch = random.SystemRandom().getrandbits(31)
        self._seq: collections.Counter = collections.Counter()

    # -- keys ------------------------------------------------------------------------------------
    def key(self, rel: str | Topic | Service) -> str:
        """Full key for a relative key, a Topic or a Service (a full ``hearth/...`` key passes through)."""
        full = self._keys.get(rel)
        if full is None:
            text = rel.key if isinstance(rel, (Topic, Service)) else rel
            full = validate(text) if text.startswith("hearth/") else validate(full_key(self.home, text))
            if len(self._keys) < 10_000:
                self._keys[rel] = full
        return full

    def alive_key(self, agent: str) -> str:
        return alive_key(self.home, agent)

    # -- publish / subscribe ---------------------------------------------------------------------
    def publish(self, topic: Topic, msg: Message) -> None:
        """Encode and send; never blocks the loop for long (sync, as in zenoh)."""
        if not isinstance(msg, topic.type):
            raise TypeError(f"{topic} carries {topic.type.__name__}, not {type(msg).__name__}")
        entry = self._publishing.get(topic)
        if entry is None:
            entry = self._publishing[topic] = (self.key(topic), is_guarded(topic))
        if entry[1] and not msg.header.source:  # receivers drop guarded inputs without a header
            msg = msgspec.structs.replace(msg, header=self._header(topic.key))
        self.stats.published += 1
        self._put(entry[0], encode(msg), topic.qos)

    def _header(self, key: str) -> Header:
        """A header for a sender that is not an agent (a script, a test): this bus is its source."""
        self._seq[key] += 1
        return Header(stamp=time.monotonic(), source=f"bus-{self._epoch:x}", seq=self._seq[key], epoch=self._epoch)

    def publish_raw(self, key: str, payload: bytes, qos: QoS = QoS.EVENT) -> None:
        """Send bytes as they are (replay, fuzzing); receivers decode them like any payload."""
        self.stats.published += 1
        self._put(self.key(key), bytes(payload), qos)

    def subscribe(self, expr: Topic | str, *, maxsize: int | None = None, raw: bool = False,
                  sink: Callable[[str, bytes], None] | None = None) -> Subscription:
        """Subscribe to a topic (typed) or a key expression (decoded by the key's registered type).

        ``sink(key, payload)``: a tap (recorders) — called on the event loop for each delivery,
        undecoded, instead of queueing it for iteration.
        """
        topic = expr if isinstance(expr, Topic) else None
        if maxsize is None:
            maxsize = 16 if topic is not None and topic.qos is QoS.STATE else 0
        sub: Subscription = Subscription(self, self.key(expr), topic, maxsize=maxsize, raw=raw, sink=sink)
        sub._declaration = self._declare_subscriber(sub)
        return sub

    # -- request / reply -------------------------------------------------------------------------
    def declare_queryable(self, expr: Service | str, handler: QueryHandler) -> Declaration:
        """Serve ``get``s on ``expr``. The handler gets the decoded request (bytes for untyped keys)
        and returns a reply message (or bytes, or a list of them, or None for no reply).
        A handler exception becomes an error reply; a request that fails to decode is counted."""
        service = expr if isinstance(expr, Service) else None
        full = self.key(expr)

        async def answer(key: str, payload: bytes) -> list[tuple[str, bytes | None, str | None]]:
            if service is not None:
                try:
                    request = decode_checked(decoder_for(service.request), payload, max_bytes(service.key))
                except Rejected as exc:
                    self.stats.reject(key, exc, len(payload), kind="query")
                    return [(full, None, f"bad request: {exc}")]
            else:
                request = payload
            try:
                result = await handler(request)
            except Exception as exc:  # reported to the caller, the server keeps serving
                server = getattr(getattr(handler, "__self__", None), "name", "") or "?"
                log_failure(log, QUERY_HANDLER_ERROR, server, key=key)
                return [(full, None, f"{type(exc).__name__}: {exc}")]
            if result is None:
                return []
            results = result if isinstance(result, list) else [result]
            reply_key = key if "*" in full else full
            return [(reply_key, r if isinstance(r, bytes) else encode(r), None) for r in results]

        return self._declare_queryable(full, answer)

    async def get(self, expr: Service | str, request: Message | bytes = b"", *, timeout: float = 1.0) -> list[Reply]:
        """Ask every matching queryable; return the replies that arrive before ``timeout`` [s]."""
        service = expr if isinstance(expr, Service) else None
        if service is not None and not isinstance(request, service.request):
            raise TypeError(f"{service} takes {service.request.__name__}, not {type(request).__name__}")
        payload = request if isinstance(request, bytes) else encode(request)
        raw = await self._get(self.key(expr), payload, timeout)
        replies = []
        for key, body, error in raw:
            if error is not None or service is None:
                replies.append(Reply(key, body or b"", None, error))
                continue
            try:
                replies.append(Reply(key, body, decode_checked(decoder_for(service.reply), body,
                                                               SERVICE_REPLY_MAX_BYTES)))
            except Rejected as exc:
                self.stats.reject(key, exc, len(body), kind="reply")
                replies.append(Reply(key, body, None, f"bad reply: {exc}"))
        return replies

    async def request(self, service: Service, request: Message, *, timeout: float = 1.0) -> Any:
        """The first successful reply's message; ``TimeoutError`` when nobody answers in time."""
        replies = await self.get(service, request, timeout=timeout)
        for r in replies:
            if r.ok:
                return r.msg
        if replies:
            raise RuntimeError(f"{service.key}: {replies[0].error}")
        raise TimeoutError(f"no reply on {self.key(service)} within {timeout} s")

    # -- liveliness ------------------------------------------------------------------------------
    def declare_token(self, agent: str) -> Declaration:
        """Announce ``agent`` alive at ``hearth/{home}/alive/{agent}`` until undeclared or the process dies."""
        return self._declare_token(self.alive_key(agent))

    def watch_liveliness(self, expr: str = "*", *, history: bool = True) -> Subscription[LivelinessEvent]:
        """Events as agents' tokens appear (alive=True) and disappear (alive=False)."""
        full = self.key(f"alive/{expr}")
        sub: Subscription = Subscription(self, full, None, convert=lambda ev: ev)
        sub._declaration = self._declare_liveliness_subscriber(full, sub, history)
        return sub

    async def alive_agents(self, *, timeout: float = 1.0) -> list[str]:
        """Names of the agents whose tokens are live now."""
        keys = await self._liveliness_get(self.key("alive/*"), timeout)
        return sorted({k.rsplit("/", 1)[-1] for k in keys})

    # -- implementation hooks --------------------------------------------------------------------
    @abc.abstractmethod
    def _put(self, key: str, payload: bytes, qos: QoS) -> None: ...

    @abc.abstractmethod
    def _declare_subscriber(self, sub: Subscription) -> Declaration: ...

    @abc.abstractmethod
    def _declare_queryable(self, expr: str, answer) -> Declaration: ...

    @abc.abstractmethod
    async def _get(self, selector: str, payload: bytes, timeout: float) -> list[tuple[str, bytes | None, str | None]]: ...

    @abc.abstractmethod
    def _declare_token(self, key: str) -> Declaration: ...

    @abc.abstractmethod
    def _declare_liveliness_subscriber(self, expr: str, sub: Subscription, history: bool) -> Declaration: ...

    @abc.abstractmethod
    async def _liveliness_get(self, expr: str, timeout: float) -> list[str]: ...

    async def wait_for_matching(self, expr: Topic | str, *, timeout: float = 2.0) -> bool:
        """Wait until some subscriber matches ``expr`` (so a first message is not lost)."""
        return True

    @abc.abstractmethod
    async def close(self) -> None: ...

    async def __aenter__(self):
        return self

    async def __aexit__(self, *exc) -> None:
        await self.close()
