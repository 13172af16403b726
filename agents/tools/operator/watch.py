"""``watch``: follow the bus live, by default everything except the high-rate streams.

High-rate streams are the periodic snapshots (``QoS.STATE``: laser, camera, world state, clock,
the simulated user's arms, arm poses from perception) and the base velocity commands; they are
shown only when asked for by key. Only the chosen keys are subscribed, so a remote operator does
not pull camera frames over the network just to drop them.
"""
from __future__ import annotations

import asyncio
import time

import structlog
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from bus_schemas._base import QoS, Topic
from bus_schemas.keys import REGISTRY
from agents.runtime.inbox import Inbox
from agents.tools.operator.client import OperatorError
from agents.runtime.bus import Bus, Sample
from agents.runtime.keyexpr import KeyExprError, validate
from agents.runtime.tasks import TaskSet

log = structlog.get_logger("hearth.operator")
HIGH_RATE_COMMANDS = frozenset({"action/drive"})  # sent at the control rate (20 Hz) while driving
ON_CHANGE_STATE = frozenset({"speech/state"})  # STATE topics sent only when they change


def is_high_rate(topic: Topic) -> bool:
    return topic.key in HIGH_RATE_COMMANDS or (topic.qos is QoS.STATE and topic.key not in ON_CHANGE_STATE)


def default_keys() -> list[str]:
    """Every registered key except the high-rate streams."""
    return sorted(t.key for t in REGISTRY.values() if not is_high_rate(t))


def watch_keys(keys: Sequence[str] = (), *, everything: bool = False, home: str | None = None) -> list[str]:
    """The key expressions to subscribe, relative to the home.

    ``keys`` are key expressions (``dialogue/reply``, ``planning/*``, ``**``); a bare domain such
    as ``dialogue`` means ``dialogue/**``; a full ``hearth/{home}/…`` key is made relative.
    No keys: ``default_keys()``; ``everything``: ``**`` (unregistered keys included).
    """
    if everything:
        return ["**"]
    if not keys:
        return default_keys()
    out = []
    prefix = f"hearth/{home}/" if home else None
    for k in keys:
        k = k.strip()
        if prefix and k.startswith(prefix):
            k = k[len(prefix):]
        elif k.startswith("hearth/"):
            raise OperatorError(f"key {k!r} is outside home {home!r}; give keys relative to the home")
        if k and "/" not in k and "*" not in k:
            k = f"{k}/**"
        try:
            out.append(validate(k))
        except KeyExprError as exc:
            raise OperatorError(str(exc)) from None
    return list(dict.fromkeys(out))


@dataclass
class WatchSummary:
    messages: int = 0
    undecodable: int = 0  # payloads dropped because they did not decode as their key's type
    oversize: int = 0  # payloads dropped unread because they exceed their key's size limit
    unprintable: int = 0  # decoded messages that could not be shown
    reason: str = ""  # "count", "duration", "stopped"


async def watch(bus: Bus, exprs: Sequence[str], emit: Callable[[Sample, float], None], *,
                count: int | None = None, duration_s: float | None = None,
                stop: asyncio.Event | None = None, on_ready: Callable[[], None] | None = None) -> WatchSummary:
    """Call ``emit(sample, wall_time)`` for each message until ``count`` messages, ``duration_s``
    seconds, or ``stop`` is set (whichever comes first; with none of them, until cancelled).
    ``on_ready()`` is called once every key is subscribed."""
    if count is not None and count <= 0:
        raise OperatorError(f"--count must be positive, got {count}")
    if duration_s is not None and duration_s <= 0:
        raise OperatorError(f"--duration must be positive, got {duration_s:g}")
    summary = WatchSummary()
    loop = asyncio.get_running_loop()
    end = loop.time() + duration_s if duration_s is not None else float("inf")
    async with TaskSet() as tasks, Inbox(bus, exprs) as inbox:
        stopper = tasks.start(stop.wait()) if stop is not None else None
        if on_ready is not None:
            on_ready()
        try:
            while True:
                if count is not None and summary.messages >= count:
                    summary.reason = "count"
                    break
                getter = tasks.start(inbox.get(end))
                waits = {getter} | ({stopper} if stopper is not None else set())
                done, _ = await asyncio.wait(waits, return_when=asyncio.FIRST_COMPLETED)
                if getter not in done:
                    getter.cancel()
                    await asyncio.gather(getter, return_exceptions=True)
                    summary.reason = "stopped"
                    break
                sample = getter.result()
                if sample is None:
                    summary.reason = "duration"
                    break
                summary.messages += 1
                try:
                    emit(sample, time.time())
                except (ValueError, TypeError, OverflowError, RecursionError) as exc:  # a message we cannot show
                    summary.unprintable += 1
                    log.warning("operator.unprintable", key=sample.key, error=f"{type(exc).__name__}: {exc}"[:200])
        finally:
            stats = inbox.statistics()
            summary.undecodable = sum(s["decode_errors"] for s in stats)
            summary.oversize = sum(s["oversize"] for s in stats)
    return summary
