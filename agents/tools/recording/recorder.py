"""Record a live bus into an MCAP file, in process: ``async with record_bus(bus, path, clock): ...``.

The recorder taps the home (``**`` by default, or the key expressions given) with raw
subscriptions. By default it writes on the event loop: the tap's sink collects each delivery with
its time, and every ``WRITE_BATCH`` of them (the rest on stop) are decoded, turned into JSON and
framed in one go (~5-10 µs a small message, most of it msgspec's decode and JSON encode; in a
batch the writer's code stays warm, which took a third off its time in the home scenario). With ``threaded=True`` the loop only moves ``(key, payload)`` batches into a bounded
queue and a writer thread does that work (OpenCV and zstd release the GIL, so PNG-compressing raw
camera frames runs beside the loop); when the thread falls behind by ``max_pending_bytes`` of
payload the loop waits for it: a recording never silently loses messages. With the in-memory bus,
declare the recorder before starting the agents (the context manager does so on entry) and every
message from then on is recorded.

On a virtual clock the thread does not disturb "idle" detection: it never touches the loop.
What is recorded is published messages; queries (request/reply) and liveliness tokens are not.
"""
from __future__ import annotations

import asyncio
import json
import queue
import threading
from collections.abc import Sequence
from pathlib import Path

import structlog

from agents.tools.recording.writer import DEFAULT_CHUNK_BYTES, BusWriter, WriterStats
from agents.runtime.bus import Bus, Subscription
from agents.runtime.clock import Clock, WallClock, is_virtual
from agents.runtime.keyexpr import intersects
from agents.runtime.tasks import TaskSet

log = structlog.get_logger("hearth.recorder")
WRITE_BATCH = 64  # deliveries collected on the loop before they are written (all of them on stop)
_STOP = object()


class RecordingWriteError(OSError):
    """The writer thread failed (disk full, permission): the recording is incomplete."""


class _WriterThread(threading.Thread):
    def __init__(self, writer: BusWriter, max_pending_bytes: int):
        super().__init__(name="hearth-recorder", daemon=True)
        self.writer = writer
        self.queue: queue.Queue = queue.Queue()
        self.error: BaseException | None = None
        self._limit = max_pending_bytes
        self._pending = 0  # payload bytes queued, not yet written
        self._room = threading.Condition()

    def submit(self, recv_time: float, batch: list[tuple[str, bytes]]) -> None:
        """Queue a batch (loop thread); waits while the writer is ``max_pending_bytes`` behind."""
        size = sum(len(p) for _, p in batch)
        with self._room:
            while self._pending and self._pending + size > self._limit and self.error is None and self.is_alive():
                self._room.wait(0.1)
            self._pending += size
        self.queue.put((recv_time, batch, size))

    def _done(self, size: int) -> None:
        with self._room:
            self._pending -= size
            self._room.notify_all()

    def run(self) -> None:
        w = self.writer
        try:
            while True:
                item = self.queue.get()
                if item is _STOP:
                    break
                recv_time, batch, size = item
                try:
                    if self.error is None:  # after a failure: drain, so the loop never waits on a dead writer
                        for key, payload in batch:
                            w.write(key, payload, recv_time)
                        w.flush()
                except BaseException as exc:  # reported by Recorder.stop()
                    self.error = exc
                    _log_quietly("recorder.write_failed", path=str(w.path), error=f"{type(exc).__name__}: {exc}")
                finally:
                    self._done(size)
        finally:
            try:
                w.close()
            except BaseException as exc:
                self.error = self.error or exc


def _log_quietly(event: str, **kw) -> None:
    """Log from the writer thread; a logging failure (a closed stream) must not kill the thread."""
    try:
        log.error(event, **kw)
    except Exception:
        pass


class Recorder:
    """Records every message matching ``exprs`` on ``bus`` into ``path`` (MCAP).

    ``exprs`` are key expressions relative to the bus's home (``"**"``, ``"world/*"``) or full
    (``"hearth/**"``); keys matching one of ``exclude`` are left out (``exclude=["world/camera"]``
    records a coaching session without its frames).

    ``threaded``: by default the recorder writes on the event loop. A small message costs a few µs
    either way, and a writer thread competing for the GIL with the loop cost more than it saved
    (home scenario: +20 % CPU threaded, +4 % on the loop; ``hearth bench record``). A thread
    pays off only for raw camera frames, whose PNG compression releases the GIL: the coach passes
    ``threaded=True``.
    """

    def __init__(self, bus: Bus, path: str | Path, exprs: Sequence[str] = ("**",), *,
                 exclude: Sequence[str] = (), clock: Clock | None = None, metadata: dict[str, str] | None = None,
                 threaded: bool = False, max_pending_bytes: int = 64 << 20, chunk_bytes: int = DEFAULT_CHUNK_BYTES):
        if not exprs:
            raise ValueError("Recorder needs at least one key expression")
        self.bus, self.path = bus, Path(path)
        self.exprs = tuple(exprs)
        self.exclude = tuple(bus.key(e) for e in exclude)
        self.clock = clock if clock is not None else WallClock()
        self._metadata = dict(metadata or {})
        self._threaded = threaded
        self._write_error: OSError | None = None
        self._max_pending = max_pending_bytes
        self._chunk_bytes = chunk_bytes
        self._subs: list[Subscription] = []
        self._tasks = TaskSet()
        self._writer: BusWriter | None = None
        self._thread: _WriterThread | None = None
        self._skip_cache: dict[tuple[int, str], bool] = {}
        self._pending: list[tuple[str, bytes, float]] = []  # on the loop: deliveries not yet written
        self.stats: WriterStats | None = None
        self.received = 0  # samples handed to the writer so far (the writer's own counts lag behind)
        self.started = self.stopped = False

    @property
    def subscribed(self) -> list[str]:
        """The full key expressions being recorded."""
        return [s.expr for s in self._subs]

    # -- lifecycle -------------------------------------------------------------------------------
    async def start(self) -> "Recorder":
        if self.started:
            raise RuntimeError("recorder already started")
        loop = asyncio.get_running_loop()
        meta = {"home": self.bus.home, "exprs": json.dumps([self.bus.key(e) for e in self.exprs]),
                "exclude": json.dumps(list(self.exclude)),
                "clock": "virtual" if is_virtual(loop) else "wall", "start_time": repr(self.clock.now())}
        meta.update(self._metadata)
        self._writer = BusWriter(self.path, metadata=meta, chunk_bytes=self._chunk_bytes)
        self.stats = self._writer.stats
        if self._threaded:
            self._thread = _WriterThread(self._writer, self._max_pending)
            self._thread.start()
        for i, expr in enumerate(self.exprs):
            if self._threaded:
                sub = self.bus.subscribe(expr, raw=True, maxsize=0)
                self._tasks.start(self._pump(i, sub), name=f"recorder:{sub.expr}")
            else:  # written as it is delivered: no queue, no task to wake per message
                sink = self._write_one if i == 0 and not self.exclude else \
                    lambda key, payload, i=i: self._hand_over(i, [(key, payload)])
                sub = self.bus.subscribe(expr, raw=True, maxsize=0, sink=sink)
            self._subs.append(sub)
        self.started = True
        log.info("recorder.started", path=str(self.path), exprs=[s.expr for s in self._subs])
        return self

    async def stop(self) -> WriterStats:
        """Record what is still queued, finish the file (summary, footer) and return the counts."""
        if not self.started or self.stopped:
            return self.stats
        self.stopped = True
        for i, sub in enumerate(self._subs):
            sub.close()
            self._hand_over(i, self._drain(sub))
        await self._tasks.close()
        if self._thread is not None:
            self._thread.queue.put(_STOP)
            await asyncio.get_running_loop().run_in_executor(None, self._thread.join)
            error = self._thread.error
        else:
            self._write_pending()
            error = self._write_error
            try:
                self._writer.close()
            except OSError as exc:
                error = error or exc
        if error is not None:
            raise RecordingWriteError(f"recording {self.path} is incomplete: {error}") from error
        log.info("recorder.stopped", path=str(self.path), messages=self.stats.messages)
        return self.stats

    async def __aenter__(self) -> "Recorder":
        return await self.start()

    async def __aexit__(self, *exc) -> None:
        await self.stop()

    # -- the loop side ---------------------------------------------------------------------------
    @staticmethod
    def _drain(sub: Subscription) -> list[tuple[str, bytes]]:
        batch = []
        while (s := sub.receive_nowait()) is not None:
            batch.append((s.key, s.payload))
        return batch

    def _hand_over(self, index: int, batch: list[tuple[str, bytes]]) -> None:
        if index or self.exclude:
            batch = [kp for kp in batch if not self._skip(index, kp[0])]
        if not batch:
            return
        self.received += len(batch)
        now = self.clock.now()
        if self._thread is not None:
            if self._thread.error is None:
                self._thread.submit(now, batch)
        else:
            self._pending.extend((key, payload, now) for key, payload in batch)
            self._write_pending()

    def _write_one(self, key: str, payload: bytes) -> None:
        """The tap's sink when nothing is excluded: collect the delivery with its time; every
        ``WRITE_BATCH`` of them are written in one go (the writer's code and data stay warm in the
        CPU's caches for the batch instead of going cold between deliveries)."""
        self.received += 1
        pending = self._pending
        pending.append((key, payload, self.clock.now()))
        if len(pending) >= WRITE_BATCH:
            self._write_pending()

    def _write_pending(self) -> None:
        batch, self._pending = self._pending, []
        if self._write_error is None:
            write = self._writer.write
            try:
                for key, payload, t in batch:
                    write(key, payload, t)
            except OSError as exc:  # a full disk: stop writing, say so when the recording stops
                self._write_error = exc
                _log_quietly("recorder.write_failed", path=str(self.path), error=str(exc))

    def _skip(self, index: int, key: str) -> bool:
        """Excluded, or also matched by an earlier expression (whose subscription records it)."""
        hit = self._skip_cache.get((index, key))
        if hit is None:
            hit = any(intersects(e, key) for e in self.exclude) or \
                any(intersects(s.expr, key) for s in self._subs[:index])
            if len(self._skip_cache) < 100_000:
                self._skip_cache[(index, key)] = hit
        return hit

    async def _pump(self, index: int, sub: Subscription) -> None:
        while True:
            try:
                first = await sub.receive()
            except StopAsyncIteration:
                return
            if self._thread is not None:
                await asyncio.sleep(0)  # let this loop turn's other publishers add to the thread's batch
            batch = [(first.key, first.payload)]
            batch.extend(self._drain(sub))
            self._hand_over(index, batch)


def record_bus(bus: Bus, path: str | Path, clock: Clock | None = None, exprs: Sequence[str] = ("**",),
               **kw) -> Recorder:
    """The one-call API: ``async with record_bus(bus, path, clock): <start and run agents>``.

    Enter it before the agents start (the in-memory bus delivers synchronously: what is
    published before the recorder subscribes is not recorded); on exit the file is complete.
    ``kw``: ``exclude``, ``metadata``, ``threaded``, ``max_pending_bytes``, ``chunk_bytes``."""
    return Recorder(bus, path, exprs, clock=clock, **kw)
