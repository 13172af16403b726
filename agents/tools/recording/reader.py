"""Read a recording back, tolerating truncation and corruption.

The file is read record by record in file order (the order the recorder saw the messages, which
for one process is the causal order) rather than through the summary index, so a recording cut
short by a crash or damaged on disk still yields everything before the damage:

- a record whose length runs past the end of the file, or an unknown opcode (misaligned data),
  ends the scan — "truncated or corrupt at byte N". A chunk cut short (a recorder killed while
  writing it) is decompressed as far as its data goes and its complete records are kept;
- a chunk that fails its CRC or does not decompress is skipped (its length is known), the scan
  goes on with the next record. Channels and schemas are taken from the summary section first
  when the file has one (the writer repeats them there), so a lost chunk that declared a channel
  costs only its own messages; without a summary, later messages on such a channel are counted
  as orphans;
- a message that does not decode against its type is skipped and counted.

Each problem is kept in ``Recording.problems`` as a ``ReadProblem`` with its byte offset; opening
something that is not an MCAP file at all raises ``RecordingError``.
"""
from __future__ import annotations

import io
import os
import struct
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk

from bus_schemas._base import QoS
from bus_schemas.keys import topic_for_key
from agents.tools.recording import codec as codecs
from agents.tools.recording.schemas import UnknownTypeError, resolve_type
from agents.runtime.bus import encode
from agents.runtime.keyexpr import intersects

MAGIC = bytes((137, 77, 67, 65, 80, 48, 13, 10))
_KNOWN_OPCODES = {int(op) for op in Opcode}


class RecordingError(Exception):
    """The file cannot be read as a recording at all (missing, not MCAP)."""


@dataclass(frozen=True)
class ReadProblem:
    offset: int  # byte offset of the damaged record (0 when not tied to one)
    text: str

    def __str__(self) -> str:
        return f"byte {self.offset}: {self.text}" if self.offset else self.text


@dataclass(frozen=True)
class ChannelInfo:
    id: int
    key: str  # the full bus key (MCAP topic)
    message_encoding: str
    schema_name: str
    codec: str
    type: type | None  # the message Struct (None: unregistered key, or a type this build lacks)
    qos: QoS
    metadata: dict

    @property
    def home(self) -> str | None:
        parts = self.key.split("/")
        return parts[1] if len(parts) >= 3 and parts[0] == "hearth" else None

    @property
    def relative_key(self) -> str:
        parts = self.key.split("/")
        return "/".join(parts[2:]) if self.home is not None else self.key


def _channel_info(ch: Channel, schemas: dict[int, Schema]) -> ChannelInfo:
    schema = schemas.get(ch.schema_id)
    meta = dict(ch.metadata)
    codec = meta.get("hearth.codec") or (codecs.MSGPACK if ch.message_encoding == "msgpack" else codecs.JSON)
    tp = None
    name = meta.get("hearth.type")
    if name:
        try:
            tp = resolve_type(name)
        except UnknownTypeError:
            tp = None
    if tp is None and codec != codecs.MSGPACK:
        topic = topic_for_key(ch.topic)
        tp = topic.type if topic is not None else None
    try:
        qos = QoS(meta.get("hearth.qos", "event"))
    except ValueError:
        qos = QoS.EVENT
    return ChannelInfo(ch.id, ch.topic, ch.message_encoding, schema.name if schema else "", codec, tp, qos, meta)


@dataclass(frozen=True)
class RecordedMessage:
    channel: ChannelInfo
    log_time: int  # ns
    publish_time: int  # ns
    sequence: int
    data: bytes  # as stored in the file (JSON, or msgpack for unregistered keys)

    @property
    def key(self) -> str:
        return self.channel.key

    @property
    def time(self) -> float:
        """Log time in clock seconds."""
        return self.log_time / 1e9

    def decode(self):
        """The bus message (a Struct); ``codec.CodecError`` when it cannot be restored."""
        ch = self.channel
        if ch.codec == codecs.MSGPACK:
            raise codecs.CodecError(f"{ch.key}: unregistered key, no message type")
        if ch.type is None:
            raise codecs.CodecError(f"{ch.key}: message type {ch.metadata.get('hearth.type')!r} unknown to this build")
        return codecs.decode(ch.codec, ch.type, self.data)

    def payload(self) -> bytes:
        """The msgpack payload as it was on the bus."""
        if self.channel.codec == codecs.MSGPACK:
            return self.data
        return encode(self.decode())


def _read_file_record(opcode: int, body: bytes):
    stream = ReadDataStream(io.BytesIO(body))
    if opcode == Opcode.MESSAGE:
        return Message.read(stream, len(body))
    reader = {Opcode.HEADER: Header, Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel, Opcode.CHUNK: Chunk,
              Opcode.METADATA: Metadata, Opcode.FOOTER: Footer, Opcode.DATA_END: DataEnd}.get(opcode)
    return reader.read(stream) if reader is not None else None  # indexes, statistics: not needed


def _salvage_chunk(partial: bytes) -> list:
    """The complete Schema/Channel/Message records at the start of a truncated chunk record."""
    try:
        head = ReadDataStream(io.BytesIO(partial))
        for _ in range(3):
            head.read8()  # start time, end time, uncompressed size
        head.read4()  # crc: cannot be checked on part of the data
        compression = head.read_prefixed_string()
        head.read8()  # announced data length
        data = partial[head.count:]
        if compression == "zstd":
            import zstandard

            data = zstandard.ZstdDecompressor().decompressobj().decompress(data)
        elif compression == "lz4":
            import lz4.frame

            data = lz4.frame.LZ4FrameDecompressor().decompress(data)
        elif compression != "":
            return []
    except Exception:  # too little left to say anything
        return []
    out, pos = [], 0
    readers = {Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel}
    while pos + 9 <= len(data):
        opcode, length = struct.unpack_from("<BQ", data, pos)
        if pos + 9 + length > len(data) or (opcode != Opcode.MESSAGE and opcode not in readers):
            break
        body = data[pos + 9: pos + 9 + length]
        try:
            stream = ReadDataStream(io.BytesIO(body))
            out.append(Message.read(stream, length) if opcode == Opcode.MESSAGE else readers[opcode].read(stream))
        except Exception:
            break
        pos += 9 + length
    return out


class Recording:
    """A recording on disk. Iterate ``messages()``; afterwards ``problems`` and ``complete`` tell
    what was damaged and whether the file ended properly (footer)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        try:
            with open(self.path, "rb") as f:
                magic = f.read(len(MAGIC))
        except FileNotFoundError:
            raise RecordingError(f"{self.path}: no such file") from None
        except OSError as exc:
            raise RecordingError(f"{self.path}: cannot read ({exc.strerror or exc})") from None
        if magic != MAGIC:
            raise RecordingError(f"{self.path}: not an MCAP recording (bad magic)")
        self.problems: list[ReadProblem] = []
        self.complete = False
        self.metadata: dict[str, str] = {}
        self.channels: dict[int, ChannelInfo] = {}
        self.schemas: dict[int, Schema] = {}
        self.orphans = 0  # messages whose channel record was lost

    # -- records -----------------------------------------------------------------------------------
    def _records(self) -> Iterator[object]:
        """Schema, Channel, Message and Metadata records in file order, surviving damage."""
        size = os.path.getsize(self.path)
        with open(self.path, "rb") as f:
            f.seek(len(MAGIC))
            offset = len(MAGIC)
            while True:
                head = f.read(9)
                if not head:
                    self.problems.append(ReadProblem(offset, "file ends without a footer (truncated)"))
                    return
                if len(head) < 9:
                    self.problems.append(ReadProblem(offset, "truncated inside a record header"))
                    return
                opcode, length = struct.unpack("<BQ", head)
                if opcode not in _KNOWN_OPCODES:
                    self.problems.append(ReadProblem(offset, f"corrupt data (unknown record type 0x{opcode:02x}); "
                                                             "stopped reading here"))
                    return
                if offset + 9 + length > size:
                    salvaged = _salvage_chunk(f.read()) if opcode == Opcode.CHUNK else []
                    note = f"; recovered {len(salvaged)} records from its readable part" if salvaged else ""
                    self.problems.append(ReadProblem(offset, f"truncated {Opcode(opcode).name.lower()} record "
                                                             f"({length} bytes announced, {size - offset - 9} left)"
                                                             f"{note}"))
                    yield from salvaged
                    return
                body = f.read(length)
                try:
                    record = _read_file_record(opcode, body)
                    inner = breakup_chunk(record, validate_crc=True) if isinstance(record, Chunk) else None
                except Exception as exc:  # any damage inside one record: skip the record, keep reading
                    self.problems.append(ReadProblem(offset, f"damaged {Opcode(opcode).name.lower()} record skipped "
                                                             f"({type(exc).__name__}: {exc})"))
                    record = inner = None
                offset += 9 + length
                if isinstance(record, Footer):
                    self.complete = True
                    return
                if inner is not None:
                    yield from inner
                elif record is not None and not isinstance(record, Chunk):
                    yield record

    def messages(self, keys: Iterable[str] | None = None, *, exclude: Iterable[str] = ()) -> Iterator[RecordedMessage]:
        """Messages in file order; ``keys``/``exclude`` are key expressions, full or relative to
        the recorded home (``world/camera``, ``world/*``, ``hearth/home1/**``)."""
        self.problems, self.complete, self.orphans = [], False, 0
        self._preload_summary()
        keys = tuple(keys) if keys is not None else None
        exclude = tuple(exclude)
        wanted: dict[int, bool] = {}
        for rec in self._records():
            if isinstance(rec, Message):
                ch = self.channels.get(rec.channel_id)
                if ch is None:
                    self.orphans += 1
                    continue
                ok = wanted.get(ch.id)
                if ok is None:
                    ok = wanted[ch.id] = (keys is None or key_matches(ch, keys)) and not key_matches(ch, exclude)
                if ok:
                    yield RecordedMessage(ch, rec.log_time, rec.publish_time, rec.sequence, rec.data)
            elif isinstance(rec, Channel):
                self.channels[rec.id] = _channel_info(rec, self.schemas)
            elif isinstance(rec, Schema):
                self.schemas[rec.id] = rec
            elif isinstance(rec, Metadata) and rec.name == "hearth":
                self.metadata.update(rec.metadata)
        if self.orphans:
            self.problems.append(ReadProblem(0, f"{self.orphans} messages skipped: their channel was in a damaged part"))

    def _preload_summary(self) -> None:
        """Channels and schemas from the summary section, when the file ends properly."""
        if self.channels:
            return
        try:
            from mcap.reader import make_reader

            with open(self.path, "rb") as f:
                summary = make_reader(f).get_summary()
        except Exception:  # no footer, damaged summary: the scan finds what it can
            return
        if summary is None:
            return
        self.schemas.update(summary.schemas)
        for ch in summary.channels.values():
            self.channels[ch.id] = _channel_info(ch, self.schemas)

    def read_channels(self) -> dict[int, ChannelInfo]:
        """Scan the file for its channel table (no message is decoded)."""
        for _ in self.messages(keys=()):
            pass
        return self.channels

    def homes(self) -> list[str]:
        """The homes of the channels read so far (call ``read_channels`` first)."""
        return sorted({ch.home for ch in self.channels.values() if ch.home is not None})

    @property
    def start_time(self) -> float | None:
        """The recorder's clock time when it started (in-process recordings), if recorded."""
        try:
            return float(self.metadata["start_time"])
        except (KeyError, ValueError):
            return None


def key_matches(ch: ChannelInfo, exprs: tuple[str, ...]) -> bool:
    for e in exprs:
        target = ch.key if e.startswith("hearth/") or ch.home is None else ch.relative_key
        if intersects(e, target):
            return True
    return False


@dataclass
class ChannelSummary:
    key: str
    schema: str
    encoding: str
    codec: str
    count: int = 0
    bytes: int = 0
    first: float | None = None
    last: float | None = None


@dataclass
class RecordingInfo:
    path: str
    size_bytes: int
    complete: bool
    messages: int = 0
    start: float | None = None  # s, first log time
    end: float | None = None
    channels: list[ChannelSummary] = field(default_factory=list)
    schemas: list[str] = field(default_factory=list)
    metadata: dict = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)

    @property
    def duration(self) -> float:
        return 0.0 if self.start is None else self.end - self.start


def summarize(path: str | Path) -> RecordingInfo:
    """Scan the whole file (every chunk is read, so damage anywhere shows up)."""
    rec = Recording(path)
    per: dict[int, ChannelSummary] = {}
    info = RecordingInfo(str(rec.path), os.path.getsize(rec.path), False)
    for m in rec.messages():
        cs = per.get(m.channel.id)
        if cs is None:
            ch = m.channel
            cs = per[ch.id] = ChannelSummary(ch.key, ch.schema_name or "(none)", ch.message_encoding, ch.codec)
        t = m.time
        cs.count += 1
        cs.bytes += len(m.data)
        cs.first = t if cs.first is None else min(cs.first, t)
        cs.last = t if cs.last is None else max(cs.last, t)
        info.messages += 1
        info.start = t if info.start is None else min(info.start, t)
        info.end = t if info.end is None else max(info.end, t)
    info.complete = rec.complete
    info.channels = sorted(per.values(), key=lambda c: c.key)
    info.schemas = sorted({s.name for s in rec.schemas.values()})
    info.metadata = dict(rec.metadata)
    info.problems = [str(p) for p in rec.problems]
    return info
