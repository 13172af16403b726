"""Republish a recording onto a bus, with its original timing or faster.

Messages go out in file order (the order the recorder saw them). Each is due at
``start + (t − origin) / speed`` on the given clock, where ``t`` is its log time, ``start`` the
clock's time when replay begins and ``origin`` the first message's time (or the one given). Due
times never go backwards: a message stamped earlier than its predecessor (clocks of different
processes) goes out right after it, so the time line follows the most advanced clock. With
``as_fast_as_possible`` nothing waits, but the loop still gets a turn after every message so the
receivers keep pace. On a virtual clock "original timing" costs no wall time at all.

Keys are published as recorded (full keys), or moved to another home with ``home=``. A message
that cannot be restored is skipped and counted; damage in the file is reported in the stats.

Agents run each command once per (key, sender, ``header.epoch``, ``seq``): replaying the same
recording twice into one running agent would have the second replay's commands dropped as
repeats. ``new_epochs=True`` gives every recorded sender a fresh random epoch for this replay
(the payloads are then re-encoded, no longer the recorded bytes).
"""
from __future__ import annotations

import asyncio
import collections
import random
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import msgspec
import structlog

from agents.tools.recording.codec import CodecError
from agents.tools.recording.reader import ReadProblem, RecordedMessage, Recording
from agents.runtime.bus import Bus, encode
from agents.runtime.clock import Clock, WallClock

log = structlog.get_logger("hearth.replay")


@dataclass
class ReplayStats:
    published: int = 0
    skipped: int = 0  # could not be restored (counted per key in ``undecodable``)
    per_key: collections.Counter = field(default_factory=collections.Counter)
    undecodable: collections.Counter = field(default_factory=collections.Counter)
    problems: list[ReadProblem] = field(default_factory=list)
    complete: bool = True  # the file ended properly
    first: float | None = None  # s, recorded time of the first message replayed
    last: float | None = None


def _with_new_epoch(m: RecordedMessage, epochs: dict[str, int], rng: random.Random) -> bytes:
    if m.channel.type is None:
        return m.payload()
    msg = m.decode()
    h = getattr(msg, "header", None)
    if h is None or not h.source:
        return encode(msg)
    epoch = epochs.get(h.source)
    if epoch is None:
        epoch = epochs[h.source] = rng.getrandbits(31)
    return encode(msgspec.structs.replace(msg, header=msgspec.structs.replace(h, epoch=epoch)))


def retarget(key: str, home: str | None) -> str:
    """``hearth/{recorded}/rest`` → ``hearth/{home}/rest`` (unchanged when home is None)."""
    if home is None:
        return key
    parts = key.split("/", 2)
    if len(parts) == 3 and parts[0] == "hearth":
        return f"hearth/{home}/{parts[2]}"
    return key


async def replay(bus: Bus, recording: Recording | str | Path, *, clock: Clock | None = None, speed: float = 1.0,
                 as_fast_as_possible: bool = False, keys: Iterable[str] | None = None, exclude: Iterable[str] = (),
                 home: str | None = None, origin: float | None = None, new_epochs: bool = False,
                 on_publish: Callable[[RecordedMessage, str], None] | None = None) -> ReplayStats:
    """Publish the recording's messages on ``bus``; returns what was sent and what was not."""
    if speed <= 0:
        raise ValueError("speed must be positive")
    rec = recording if isinstance(recording, Recording) else Recording(recording)
    clock = clock if clock is not None else WallClock()
    stats = ReplayStats()
    start = clock.now()
    due = start
    epochs: dict[str, int] = {}
    rng = random.SystemRandom()
    for m in rec.messages(keys, exclude=exclude):
        try:
            payload = m.payload() if not new_epochs else _with_new_epoch(m, epochs, rng)
        except CodecError as exc:
            stats.skipped += 1
            if not stats.undecodable[m.key]:
                log.warning("replay.undecodable", key=m.key, error=str(exc))
            stats.undecodable[m.key] += 1
            continue
        t = m.time
        if stats.first is None:
            stats.first = t
            if origin is None:
                origin = t
        stats.last = t
        if as_fast_as_possible:
            await asyncio.sleep(0)
        else:
            due = max(due, start + (t - origin) / speed)
            wait = due - clock.now()
            if wait > 0:
                await clock.sleep(wait)
            else:
                await asyncio.sleep(0)
        key = retarget(m.key, home)
        bus.publish_raw(key, payload, m.channel.qos)
        stats.published += 1
        stats.per_key[key] += 1
        if on_publish is not None:
            on_publish(m, key)
    stats.problems = list(rec.problems)
    stats.complete = rec.complete
    return stats
