"""The bus over Eclipse Zenoh: one session per process, callbacks bridged into asyncio.

Rules from the ecosystem probe (spec/ecosystem.md §2) that this module enforces:
- isolated config by default: multicast scouting off, explicit endpoints; gossip on so that
  peers that only know a hub still reach each other (a star of peers with gossip off delivers
  nothing between the spokes);
- BLOCK congestion control for events and commands (the default DROP loses messages on
  loopback), DROP only for high-rate STATE streams;
- a zenoh callback does one thing: ``loop.call_soon_threadsafe`` onto the event loop;
- every declaration and the session are closed on every path (a live callback subscriber
  makes the interpreter hang at exit).
This is the only module that imports zenoh.
"""
from __future__ import annotations

import asyncio
import json
import weakref
from collections.abc import Sequence

import structlog
import zenoh

from bus_schemas._base import QoS
from agents.runtime.bus import Bus, Declaration, LivelinessEvent, Subscription

log = structlog.get_logger("hearth.zenoh")
MSGPACK = zenoh.Encoding("application/msgpack")
_OPEN: "weakref.WeakSet[ZenohBus]" = weakref.WeakSet()


def zenoh_config(*, mode: str | None = None, listen: Sequence[str] = (), connect: Sequence[str] = (),
                 gossip: bool = True, config_file: str | None = None,
                 connect_timeout_ms: int | None = None) -> zenoh.Config:
    """An isolated zenoh config: explicit endpoints, no multicast scouting.

    ``mode`` defaults to the config file's (else "peer"); an explicit ``mode`` overrides the file.
    ``connect_timeout_ms``: how long a client waits for its router before giving up (a person at a
    console wants to hear why within seconds, an agent may wait for a router that is starting).
    """
    cfg = zenoh.Config.from_file(config_file) if config_file else zenoh.Config()
    if mode is not None or not config_file:
        cfg.insert_json5("mode", json.dumps(mode or "peer"))
    cfg.insert_json5("scouting/multicast/enabled", "false")
    if mode != "client" and not config_file:
        cfg.insert_json5("scouting/gossip/enabled", "true" if gossip else "false")
    if listen or not config_file:
        cfg.insert_json5("listen/endpoints", json.dumps(list(listen)))
    if connect or not config_file:
        cfg.insert_json5("connect/endpoints", json.dumps(list(connect)))
    if connect_timeout_ms is not None:
        cfg.insert_json5("connect/timeout_ms", str(int(connect_timeout_ms)))
    return cfg


def enable_zenoh_log(default_filter: str) -> None:
    """Turn zenoh's own (Rust) log on with ``default_filter``, or ``RUST_LOG`` when set; it writes
    to file descriptor 1 (the router's audit trail reads it there)."""
    zenoh.init_log_from_env_or(default_filter)


class ConnectRefused(zenoh.ZError):
    """A client session that could not start, with the reason a probe of the endpoint found."""


def open_session(config: zenoh.Config) -> zenoh.Session:
    """``zenoh.open``; a client that cannot connect raises ``ConnectRefused`` saying why (no
    router there, TLS expected or not, certificate not trusted, login refused), not only "Timeout!"."""
    try:
        return zenoh.open(config)
    except zenoh.ZError as exc:
        try:
            mode = json.loads(config.get_json("mode"))
        except Exception:
            mode = None
        if mode != "client":
            raise
        from agents.runtime.refusal import explain, settings_from

        reason = explain(settings_from(config.get_json))
        original = str(exc).split(" at /", 1)[0].strip()
        raise ConnectRefused(f"{reason} [{original}]") from None


class ZenohBus(Bus):
    """Use as ``async with ZenohBus(home, zenoh_config(...)) as bus``; ``close()`` is idempotent."""

    def __init__(self, home: str = "home1", config: zenoh.Config | None = None):
        super().__init__(home)
        self.session = open_session(config if config is not None else zenoh_config())
        self._loop: asyncio.AbstractEventLoop | None = None
        self._publishers: dict[str, zenoh.Publisher] = {}
        self._declared: list = []  # zenoh entities to undeclare on close
        self._closed = False
        _OPEN.add(self)

    def _loop_now(self) -> asyncio.AbstractEventLoop:
        if self._loop is None:
            self._loop = asyncio.get_running_loop()
        return self._loop

    def _to_loop(self, fn, *args) -> None:
        """Hop from a zenoh thread onto the event loop; silently drop during shutdown."""
        loop = self._loop
        if loop is None or self._closed:
            return
        try:
            loop.call_soon_threadsafe(fn, *args)
        except RuntimeError:  # loop already closed
            pass

    def _track(self, entity) -> Declaration:
        self._declared.append(entity)

        def undeclare() -> None:
            if entity in self._declared:
                self._declared.remove(entity)
                try:
                    entity.undeclare()
                except zenoh.ZError:
                    pass

        return Declaration(undeclare)

    # -- publish -----------------------------------------------------------------------------
    def _publisher(self, key: str, qos: QoS) -> zenoh.Publisher:
        pub = self._publishers.get(key)
        if pub is None:
            cc = zenoh.CongestionControl.DROP if qos is QoS.STATE else zenoh.CongestionControl.BLOCK
            pub = self.session.declare_publisher(key, encoding=MSGPACK, congestion_control=cc)
            self._publishers[key] = pub
        return pub

    def _put(self, key: str, payload: bytes, qos: QoS) -> None:
        if self._closed:
            raise RuntimeError("bus closed")
        self._publisher(key, qos).put(payload)

    async def wait_for_matching(self, expr, *, timeout: float = 2.0) -> bool:
        """Poll the publisher's matching status until a subscriber (local or remote) matches."""
        from bus_schemas._base import Topic

        qos = expr.qos if isinstance(expr, Topic) else QoS.EVENT
        pub = self._publisher(self.key(expr), qos)
        loop = asyncio.get_running_loop()
        deadline = loop.time() + timeout
        while not pub.matching_status.matching:
            if loop.time() > deadline:
                return False
            await asyncio.sleep(0.005)
        return True

    # -- subscribe ---------------------------------------------------------------------------
    def _declare_subscriber(self, sub: Subscription) -> Declaration:
        self._loop_now()
        push, limit = sub._push, sub._limit

        def on_sample(sample: zenoh.Sample) -> None:  # zenoh thread
            if sample.kind == zenoh.SampleKind.PUT:
                payload = sample.payload
                if limit and len(payload) > limit:  # oversize: counted on the loop, never copied
                    self._to_loop(sub._oversize, str(sample.key_expr), len(payload))
                    return
                self._to_loop(push, (str(sample.key_expr), payload.to_bytes()))

        return self._track(self.session.declare_subscriber(sub.expr, on_sample))

    # -- queries -----------------------------------------------------------------------------
    def _declare_queryable(self, expr: str, answer) -> Declaration:
        loop = self._loop_now()

        async def serve(query: zenoh.Query) -> None:
            try:
                payload = query.payload.to_bytes() if query.payload is not None else b""
                for key, body, error in await answer(str(query.key_expr), payload):
                    if error is None:
                        query.reply(key, body, encoding=MSGPACK)
                    else:
                        query.reply_err(error.encode())
            except Exception:
                log.exception("zenoh.query_failed", key=expr)
            finally:
                query.drop()  # tells the asker this replier is done

        def on_query(query: zenoh.Query) -> None:  # zenoh thread
            if self._closed:
                return
            try:
                asyncio.run_coroutine_threadsafe(serve(query), loop)
            except RuntimeError:
                pass

        return self._track(self.session.declare_queryable(expr, on_query))

    async def _get(self, selector: str, payload: bytes, timeout: float):
        loop = self._loop_now()
        done = loop.create_future()
        replies: list[tuple[str, bytes | None, str | None]] = []

        def on_reply(reply: zenoh.Reply) -> None:  # zenoh thread; list.append is atomic
            if reply.ok is not None:
                replies.append((str(reply.ok.key_expr), reply.ok.payload.to_bytes(), None))
            else:
                text = reply.err.payload.to_bytes().decode(errors="replace")
                if text != "Timeout":  # zenoh's own marker for "some replier did not finish in time"
                    replies.append(("", None, text))

        def on_done() -> None:
            self._to_loop(lambda: done.done() or done.set_result(None))

        self.session.get(selector, zenoh.handlers.Callback(on_reply, on_done), payload=payload,
                         encoding=MSGPACK, timeout=timeout)
        try:
            await asyncio.wait_for(done, timeout + 1.0)
        except TimeoutError:
            pass
        return list(replies)

    # -- liveliness --------------------------------------------------------------------------
    def _declare_token(self, key: str) -> Declaration:
        return self._track(self.session.liveliness().declare_token(key))

    def _declare_liveliness_subscriber(self, expr: str, sub: Subscription, history: bool) -> Declaration:
        self._loop_now()
        push = sub._push

        def on_sample(sample: zenoh.Sample) -> None:
            key = str(sample.key_expr)
            ev = LivelinessEvent(key, key.rsplit("/", 1)[-1], sample.kind == zenoh.SampleKind.PUT)
            self._to_loop(push, ev)

        return self._track(self.session.liveliness().declare_subscriber(expr, on_sample, history=history))

    async def _liveliness_get(self, expr: str, timeout: float) -> list[str]:
        loop = self._loop_now()
        done = loop.create_future()
        keys: list[str] = []

        def on_reply(reply: zenoh.Reply) -> None:
            if reply.ok is not None:
                keys.append(str(reply.ok.key_expr))

        def on_done() -> None:
            self._to_loop(lambda: done.done() or done.set_result(None))

        self.session.liveliness().get(expr, zenoh.handlers.Callback(on_reply, on_done), timeout=timeout)
        try:
            await asyncio.wait_for(done, timeout + 1.0)
        except TimeoutError:
            pass
        return sorted(set(keys))

    # -- shutdown ----------------------------------------------------------------------------
    def close_now(self) -> None:
        """Undeclare everything and close the session (safe from any path, any number of times)."""
        if self._closed:
            return
        self._closed = True
        for entity in reversed(self._declared):
            try:
                entity.undeclare()
            except zenoh.ZError:
                pass
        self._declared.clear()
        for pub in self._publishers.values():
            try:
                pub.undeclare()
            except zenoh.ZError:
                pass
        self._publishers.clear()
        try:
            self.session.close()
        except zenoh.ZError:
            pass

    async def close(self) -> None:
        self.close_now()


def close_all_sessions() -> None:
    """Last-resort safety net (tests, CLI exit): close every ZenohBus still open."""
    for bus in list(_OPEN):
        bus.close_now()
