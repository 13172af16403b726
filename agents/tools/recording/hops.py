"""How many bus messages one utterance costs: counted from a recording, per key.

``count_hops(messages, queries)`` splits a run at each ``dialogue/utterance`` and counts, per
utterance, every message up to the next utterance (``run_script`` sends the next line only after
the turn's last task status and a quiet half second, so that window holds what the utterance
caused and nothing of the next). Periodic traffic (``world/state`` ticks, laser, clock, camera,
agent status — every STATE topic but the ones an utterance triggers) is counted apart.

Recordings hold published messages only, not queries; a query costs two messages (request and
reply), so ``measure_home`` taps the bus's queries beside the recording and counts each as
``<service key> (query)`` = 2.
"""
from __future__ import annotations

import collections
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from bus_schemas._base import QoS
from bus_schemas.keys import topic_for_key

UTTERANCE_KEY = "dialogue/utterance"


def is_periodic(key: str) -> bool:
    """A relative key whose traffic runs whether or not anyone speaks."""
    topic = topic_for_key(key)
    return topic is not None and topic.qos is QoS.STATE


@dataclass
class UtteranceHops:
    utterance: str
    by_key: collections.Counter = field(default_factory=collections.Counter)  # caused messages
    periodic: collections.Counter = field(default_factory=collections.Counter)  # ticks in the same window

    @property
    def total(self) -> int:
        return sum(self.by_key.values())

    def to_json(self) -> dict:
        return {"utterance": self.utterance, "total": self.total, "by_key": dict(sorted(self.by_key.items())),
                "periodic_total": sum(self.periodic.values()), "periodic": dict(sorted(self.periodic.items()))}


def count_hops(messages: Iterable[tuple[str, object]], queries: Iterable[tuple[int, str]] = ()
               ) -> list[UtteranceHops]:
    """Per utterance, the messages from it up to the next one.

    ``messages``: (relative key, decoded message or None) in bus order; ``queries``: (number of
    messages published before the query, service key) of each request sent, so a query belongs to
    the utterance window it was sent in.
    """
    out: list[UtteranceHops] = []
    starts: list[int] = []
    for i, (key, msg) in enumerate(messages):
        if key == UTTERANCE_KEY:
            out.append(UtteranceHops(utterance=getattr(msg, "text", "")))
            starts.append(i)
        if not out:
            continue
        (out[-1].periodic if is_periodic(key) else out[-1].by_key)[key] += 1
    for before, key in queries:
        k = max((k for k, s in enumerate(starts) if s < before), default=None)
        if k is not None:
            out[k].by_key[f"{key} (query)"] += 2  # request + reply
    return out


def recording_messages(path: str | Path) -> list[tuple[str, object]]:
    """(relative key, message) of a recording in file order (bus order, for one process)."""
    from agents.tools.recording.reader import Recording

    rows = []
    for m in Recording(path).messages():
        try:
            msg = m.decode()
        except Exception:
            msg = None
        rows.append((m.channel.relative_key, msg))
    return rows


def measure_home(lines: Sequence[str], opts=None, *, settle_states: int = 5) -> list[UtteranceHops]:
    """Run ``hearth home`` in memory on ``lines`` with a recording and a query tap; count per utterance.

    The script starts once ``settle_states`` world states have gone by: on the virtual clock that
    is after every agent's start-up work (fetching the map, preparing the planning grid), so the
    first utterance is not charged for it."""
    from dataclasses import replace

    from bus_schemas import world as W
    from agents.runtime.clock import run_virtual
    from agents.runtime.memory_bus import MemoryBus
    from agents.runtime.runner import Runner
    from agents.systems.home import HomeOptions, home_agents
    from agents.systems.scenario import run_script
    from agents.tools.recording import record_bus

    opts = opts or HomeOptions()
    with tempfile.TemporaryDirectory() as tmp:
        path = str(Path(tmp) / "hops.mcap")
        queries: list[tuple[int, str]] = []

        async def main(clock):
            bus = MemoryBus(opts.home)
            inner = bus._get

            async def tapped(selector: str, payload: bytes, timeout: float):
                queries.append((bus.stats.published, selector.removeprefix(bus.prefix + "/")))
                return await inner(selector, payload, timeout)

            bus._get = tapped  # count queries: a recording holds published messages only
            try:
                async with record_bus(bus, path, clock), Runner(bus, clock) as runner:
                    await runner.start(*home_agents(bus, clock, replace(opts, record=None)))
                    states = bus.subscribe(W.WORLD_STATE)
                    for _ in range(settle_states):
                        await states.receive()
                    states.close()
                    await run_script(bus, clock, lines)
            finally:
                await bus.close()

        run_virtual(main)
        return count_hops(recording_messages(path), queries)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m agents.tools.recording.hops "go to the kitchen" "take the cup to the dining table"``:
    one JSON document with each utterance's counts (``--map NAME`` picks the map)."""
    import argparse
    import json

    from agents.systems.home import HomeOptions

    p = argparse.ArgumentParser(prog="python -m agents.tools.recording.hops", description=main.__doc__)
    p.add_argument("lines", nargs="+", metavar="UTTERANCE")
    p.add_argument("--map", default="home")
    args = p.parse_args(argv)
    from agents.runtime.logging import configure_logging

    configure_logging("warning")  # stdout holds the JSON document only
    doc = [h.to_json() for h in measure_home(args.lines, HomeOptions(map=args.map))]
    print(json.dumps({"map": args.map, "utterances": doc}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
