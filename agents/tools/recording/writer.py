"""Write bus traffic to an MCAP file: one channel per key, one JSON Schema per message type.

``BusWriter.write(key, payload, recv_time)`` takes what the bus delivered (full key, msgpack
payload) and appends one MCAP message:

- channel: topic = the full key, message encoding ``json`` (``msgpack`` for unregistered keys),
  metadata ``hearth.codec``, ``hearth.type``, ``hearth.qos``; registered when the key first appears;
- schema: written once per message type (``schemas.channel_schema``), encoding ``jsonschema``;
- times: log time = publish time = the message's ``header.stamp`` (clock seconds → ns). A message
  with an empty header (never stamped by an agent) and any unregistered key get the recorder's
  clock time at delivery instead, so they still sit at the right place on the time line;
- sequence: ``header.seq``.

A payload on a registered key that does not decode is dropped and counted, like on the bus.
Chunks are zstd-compressed and CRC-checked, so the reader can tell a damaged chunk from a good
one; the file is flushed after every chunk. The MCAP framing is the ``mcap`` library's own
``mcap.writer.Writer`` (its ~8 µs a message is small beside the JSON transcoding, and the threaded
recorder keeps both off the event loop).
"""
from __future__ import annotations

import collections
import io
import math
import time
from pathlib import Path
from typing import IO, Callable

import msgspec
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType, Writer

from bus_schemas._base import EMPTY_HEADER
from bus_schemas.keys import topic_for_key
from agents.tools.recording import codec as codecs
from agents.tools.recording.schemas import channel_schema, type_name
from agents.runtime.bus import decoder_for

PROFILE = ""  # no ROS profile: JSON + JSON Schema channels are self-describing
LIBRARY = "hearth-recorder/1"
METADATA_NAME = "hearth"
DEFAULT_CHUNK_BYTES = 256 * 1024  # what a killed recorder can lose at most (the open chunk)


_PLAIN_SECONDS = 1.8e10  # below this (and above 0), round(t * 1e9) fits a uint64 as it is


_MAX_NS = 2**64 - 1


def seconds_to_ns(t: float) -> int:
    """A stamp in MCAP's uint64 nanoseconds: 0 for no usable stamp, saturating far in the future
    (a huge finite stamp times 1e9 overflows to infinity, which no int can hold)."""
    if not math.isfinite(t) or t <= 0:
        return 0
    if t >= _MAX_NS / 1e9:
        return _MAX_NS
    return min(round(t * 1e9), _MAX_NS)


class _Channel:
    """One recorded key: its MCAP channel, how it is converted, and how many messages it holds."""

    __slots__ = ("id", "codec", "decoder", "encode", "count")

    def __init__(self, id: int, codec: str, decoder: msgspec.msgpack.Decoder | None,
                 encode: Callable[[object], bytes] | None):
        self.id, self.codec, self.decoder, self.encode = id, codec, decoder, encode
        self.count = 0


class WriterStats:
    """What a writer has recorded so far: ``messages``, ``bytes`` (message data before chunk
    compression), ``per_key`` (a Counter, built on access from the channels' counts) and
    ``decode_errors`` (per key)."""

    def __init__(self, channels: dict[str, _Channel] | None = None):
        self.messages = 0
        self.bytes = 0
        self.decode_errors: collections.Counter = collections.Counter()
        self._channels = channels if channels is not None else {}

    @property
    def per_key(self) -> collections.Counter:
        return collections.Counter({key: ch.count for key, ch in self._channels.items() if ch.count})

    def __repr__(self) -> str:
        return (f"WriterStats(messages={self.messages}, bytes={self.bytes}, per_key={dict(self.per_key)}, "
                f"decode_errors={dict(self.decode_errors)})")


class BusWriter:
    """Synchronous MCAP writer for bus samples; ``close()`` writes the summary and footer."""

    def __init__(self, output: str | Path | IO[bytes], *, metadata: dict[str, str] | None = None,
                 chunk_bytes: int = DEFAULT_CHUNK_BYTES, compression: CompressionType | None = None):
        if isinstance(output, (str, Path)):
            self.path: Path | None = Path(output)
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._stream: IO[bytes] = open(self.path, "wb")
            self._owns_stream = True
        else:
            self.path, self._stream, self._owns_stream = None, output, False
        self._mcap = Writer(self._stream, chunk_size=chunk_bytes,
                            compression=CompressionType.ZSTD if compression is None else CompressionType(compression))
        self._mcap.start(profile=PROFILE, library=LIBRARY)
        self._add_message = self._mcap.add_message
        meta = {"created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        meta.update(metadata or {})
        self._mcap.add_metadata(METADATA_NAME, {k: str(v) for k, v in meta.items()})
        self._channels: dict[str, _Channel] = {}
        self._schemas: dict[str, int] = {}
        self._flushed_at = self._tell()
        self.stats = WriterStats(self._channels)
        self._closed = False

    def _tell(self) -> int:
        try:
            return self._stream.tell()
        except (OSError, io.UnsupportedOperation):
            return 0

    def _channel(self, key: str) -> _Channel:
        ch = self._channels.get(key)
        if ch is not None:
            return ch
        topic = topic_for_key(key)
        if topic is None:
            cid = self._mcap.register_channel(key, MessageEncoding.MessagePack, 0, {"hearth.codec": codecs.MSGPACK})
            ch = _Channel(cid, codecs.MSGPACK, None, None)
        else:
            name, data = channel_schema(topic.type)
            sid = self._schemas.get(name)
            if sid is None:
                sid = self._schemas[name] = self._mcap.register_schema(name, SchemaEncoding.JSONSchema, data)
            codec = codecs.codec_for(topic.type)
            cid = self._mcap.register_channel(key, MessageEncoding.JSON, sid, {
                "hearth.codec": codec, "hearth.type": type_name(topic.type), "hearth.qos": topic.qos.value})
            ch = _Channel(cid, codec, decoder_for(topic.type), codecs.encoder(codec))
        self._channels[key] = ch
        return ch

    def write(self, key: str, payload: bytes, recv_time: float) -> bool:
        """Append one delivered sample; False when its payload does not decode (dropped, counted)."""
        ch = self._channels.get(key)
        if ch is None:  # a new key, or the writer is closed (close() lets go of the channels)
            if self._closed:
                raise ValueError("recording already closed")
            ch = self._channel(key)
        if ch.decoder is None:
            data, stamp_ns, seq = bytes(payload), seconds_to_ns(recv_time), 0
        else:
            try:
                msg = ch.decoder.decode(payload)
            except Exception:  # not only DecodeError: deep nesting raises RecursionError
                self.stats.decode_errors[key] += 1
                return False
            header = getattr(msg, "header", EMPTY_HEADER)
            seq = header.seq
            # stamped by an agent (any of source, stamp, seq set), else the time of delivery
            t = header.stamp if (header.source or header.stamp or seq) else recv_time
            stamp_ns = round(t * 1e9) if 0.0 < t < _PLAIN_SECONDS else seconds_to_ns(t)
            seq &= 0xFFFFFFFF
            data = ch.encode(msg)
        self._add_message(ch.id, stamp_ns, data, stamp_ns, seq)
        ch.count += 1
        stats = self.stats
        stats.messages += 1
        stats.bytes += len(data)
        return True

    def flush(self) -> None:
        """Push finished chunks to the OS (so a killed recorder loses at most the open chunk)."""
        pos = self._tell()
        if pos != self._flushed_at:
            self._stream.flush()
            self._flushed_at = pos

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._channels = {}  # the stats keep the recorded ones
        try:
            self._mcap.finish()
            self._stream.flush()
        finally:
            if self._owns_stream:
                self._stream.close()

    def __enter__(self) -> "BusWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
