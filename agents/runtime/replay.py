"""Replay protection for the inputs that make the robot act (commands, utterances, button presses).

Each such sample must carry a ``Header`` naming its sender (``source``), the sender instance
(``epoch``, random per process) and its place in that instance's stream (``seq`` ≥ 1). A sample is
dropped when it has no usable header, when its (source, epoch, seq) is not newer than the last one
taken from that stream (a duplicate, or a replayed capture), or when its stamp lies more than the
window behind the newest stamp seen on that stream (an old capture given a fresh ``seq``). Stamps
are the sender's own clock (processes do not share one), so the window is measured per stream.
Memory is bounded: the streams first seen longest ago are forgotten first.
"""
from __future__ import annotations

import math

from bus_schemas._base import Header
from bus_schemas.keys import REPLAY_WINDOW_S

UNSTAMPED, REPEAT, STALE = "unstamped", "repeat", "stale"


class ReplayGuard:
    def __init__(self, window_s: float = REPLAY_WINDOW_S, max_streams: int = 4096):
        self.window_s = window_s
        self.max_streams = max_streams
        self._streams: dict[tuple, tuple[int, float]] = {}  # insertion order = first seen

    def check(self, key: str, header: object) -> str | None:
        """None to accept the sample (and remember it), else why it is dropped."""
        if not isinstance(header, Header):
            return UNSTAMPED
        source, seq, stamp = header.source, header.seq, header.stamp
        if not source or seq <= 0 or not math.isfinite(stamp):
            return UNSTAMPED
        stream = (key, source, header.epoch)
        last = self._streams.get(stream)
        if last is not None:
            last_seq, newest = last
            if seq <= last_seq:
                return REPEAT
            if stamp < newest - self.window_s:
                return STALE
            self._streams[stream] = (seq, stamp if stamp > newest else newest)
            return None
        self._streams[stream] = (seq, stamp)
        if len(self._streams) > self.max_streams:
            del self._streams[next(iter(self._streams))]
        return None
