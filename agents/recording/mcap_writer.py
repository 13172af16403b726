"""A chunked MCAP writer with a lean message path: the layout of ``mcap.writer.Writer``, byte for byte.

Why not ``mcap.writer.Writer`` itself: it costs ~8 µs of pure Python per message (a ``Message``
dataclass, four ``struct.pack`` calls and two seeks into a ``BytesIO``, index and statistics
updates), and compresses every chunk with zstd at level 3. On the home scenario that was most of
the recorder's overhead. Here a message is one ``struct.pack`` of its 31-byte record head plus
the data, appended to a list, and one index extend; statistics, chunk time ranges and the
message indexes (one ``struct.pack`` per channel) are computed per chunk, not per message. Chunks are compressed with a reused zstd compressor at level
1 by default, which on our JSON traffic is 2-3x faster than level 3 and as small (measured on
the home scenario: 1.2 against 2.8 µs per message, 616 against 620 kB).

Everything but the message and message index records is framed by the library's own record
classes (``mcap.records``: Header, Schema, Channel, Metadata, Chunk, ChunkIndex, DataEnd,
Statistics, SummaryOffset, Footer), in the order ``mcap.writer.Writer`` writes them with its
defaults (chunked, every index, schemas and channels repeated in the summary, statistics, summary
offsets, chunk and summary CRCs; no data-section CRC). ``tests/recording/test_mcap_writer.py``
checks that for the same calls the file is byte-identical to the library's (zstd level 3 or no
compression) and that the official reader reads it with CRC validation.
"""
from __future__ import annotations

import struct
import zlib
from typing import IO

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (Channel, Chunk, ChunkIndex, DataEnd, Footer, Header, Metadata,
                          MetadataIndex, Schema, Statistics, SummaryOffset)

MAGIC = b"\x89MCAP0\r\n"
ZSTD, LZ4, NONE = "zstd", "lz4", ""
_MESSAGE_HEAD = struct.Struct("<BQHIQQ")  # opcode, record length, channel, sequence, log time, publish time
_OP_MESSAGE, _OP_MESSAGE_INDEX = int(Opcode.MESSAGE), int(Opcode.MESSAGE_INDEX)  # plain ints: no enum lookups
_MESSAGE_FIXED = 2 + 4 + 8 + 8  # record length of a message without its data
_INDEX_HEAD = struct.Struct("<BQHI")  # opcode, record length, channel, records length (bytes)
_FOOTER_HEAD = struct.Struct("<BQQQ")


def _compressor(compression: str, zstd_level: int):
    if compression == ZSTD:
        import zstandard

        return zstandard.ZstdCompressor(level=zstd_level).compress
    if compression == LZ4:
        import lz4.frame

        return lz4.frame.compress
    if compression == NONE:
        return None
    raise ValueError(f"unsupported chunk compression {compression!r}")


class McapWriter:
    """``start``, ``add_metadata``, ``register_schema``, ``register_channel``, ``add_message``,
    ``finish``: the calls of ``mcap.writer.Writer`` (same ids, same records). ``finish`` does not
    close the stream."""

    def __init__(self, stream: IO[bytes], *, chunk_size: int = 1024 * 1024, compression: str = ZSTD,
                 zstd_level: int = 1):
        self._stream = stream
        self._chunk_size = chunk_size
        self._compression = compression
        self._compress = _compressor(compression, zstd_level)
        self._schemas: dict[int, Schema] = {}
        self._channels: dict[int, Channel] = {}
        self._metadata_indexes: list[MetadataIndex] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._counts: dict[int, int] = {}  # messages per channel, whole file, in first-message order
        self._metadata_count = 0
        self._start_time = self._end_time = None  # over all chunks
        # the open chunk: its records as byte strings, their total size, per-channel (log time, offset)
        self._parts: list[bytes] = []
        self._size = 0
        self._index: dict[int, list[int]] = {}  # per channel: log time, offset, log time, offset, …
        self._finished = False

    # -- records outside chunks ------------------------------------------------------------------
    def _write_record(self, record) -> int:
        """Write one record straight to the stream; its length."""
        b = RecordBuilder()
        record.write(b)
        data = b.end()
        self._stream.write(data)
        return len(data)

    def start(self, profile: str = "", library: str = "") -> None:
        self._stream.write(MAGIC)
        self._write_record(Header(profile=profile, library=library))

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        offset = self._stream.tell()
        self._metadata_count += 1
        length = self._write_record(Metadata(name=name, metadata=data))
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=length, name=name))

    # -- records inside chunks -------------------------------------------------------------------
    def _chunk_record(self, record) -> None:
        b = RecordBuilder()
        record.write(b)
        data = b.end()
        self._parts.append(data)
        self._size += len(data)
        if self._size > self._chunk_size:
            self._finalize_chunk()

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        schema_id = len(self._schemas) + 1
        schema = self._schemas[schema_id] = Schema(id=schema_id, data=data, encoding=encoding, name=name)
        self._chunk_record(schema)
        return schema_id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str] | None = None) -> int:
        channel_id = len(self._channels) + 1
        channel = self._channels[channel_id] = Channel(id=channel_id, topic=topic, message_encoding=message_encoding,
                                                       schema_id=schema_id, metadata=dict(metadata or {}))
        self._chunk_record(channel)
        return channel_id

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int = 0) -> None:
        """Append one message to the open chunk (``sequence`` is a uint32, times uint64 ns)."""
        size = self._size
        parts = self._parts
        parts.append(_MESSAGE_HEAD.pack(_OP_MESSAGE, _MESSAGE_FIXED + len(data), channel_id, sequence,
                                        log_time, publish_time))
        parts.append(data)
        index = self._index.get(channel_id)
        if index is None:
            index = self._index[channel_id] = []
        index += (log_time, size)
        self._size = size = size + 9 + _MESSAGE_FIXED + len(data)
        if size > self._chunk_size:
            self._finalize_chunk()

    def _finalize_chunk(self) -> None:
        if not self._index:  # schemas and channels only: they stay for the next chunk
            return
        data = b"".join(self._parts)
        compressed = self._compress(data) if self._compress is not None else data
        start = min(min(idx[0::2]) for idx in self._index.values())
        end = max(max(idx[0::2]) for idx in self._index.values())
        self._start_time = start if self._start_time is None else min(start, self._start_time)
        self._end_time = end if self._end_time is None else max(end, self._end_time)
        for cid, idx in self._index.items():
            self._counts[cid] = self._counts.get(cid, 0) + len(idx) // 2
        chunk_start = self._stream.tell()
        chunk_length = self._write_record(Chunk(
            compression=self._compression, data=compressed, message_start_time=start, message_end_time=end,
            uncompressed_crc=zlib.crc32(data), uncompressed_size=len(data)))
        index_start = chunk_start + chunk_length
        offsets, records, index_length = {}, [], 0
        for cid, idx in self._index.items():  # MessageIndex records, packed in one call each
            offsets[cid] = index_start + index_length
            records.append(_INDEX_HEAD.pack(_OP_MESSAGE_INDEX, 2 + 4 + 8 * len(idx), cid, 8 * len(idx)))
            records.append(struct.pack(f"<{len(idx)}Q", *idx))
            index_length += _INDEX_HEAD.size + 8 * len(idx)
        self._stream.write(b"".join(records))
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=start, message_end_time=end, chunk_start_offset=chunk_start,
            chunk_length=chunk_length, message_index_offsets=offsets, message_index_length=index_length,
            compression=self._compression, compressed_size=len(compressed), uncompressed_size=len(data)))
        self._parts, self._size, self._index = [], 0, {}

    # -- the end ---------------------------------------------------------------------------------
    def finish(self) -> None:
        """Last chunk, data end, summary (schemas, channels, statistics, indexes, offsets), footer."""
        if self._finished:
            return
        self._finished = True
        self._finalize_chunk()
        self._write_record(DataEnd(data_section_crc=0))
        summary_start = self._stream.tell()
        b = RecordBuilder()
        offsets = []

        def group(opcode: Opcode, records) -> None:
            begin = b.count
            for r in records:
                r.write(b)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + begin,
                                         group_length=b.count - begin))

        messages = sum(self._counts.values())
        stats = Statistics(
            message_count=messages, schema_count=len(self._schemas), channel_count=len(self._channels),
            attachment_count=0, metadata_count=self._metadata_count, chunk_count=len(self._chunk_indexes),
            message_start_time=self._start_time if messages else 0,
            message_end_time=self._end_time if messages else 0,
            channel_message_counts=dict(self._counts))  # in the order of each channel's first message
        group(Opcode.SCHEMA, self._schemas.values())
        group(Opcode.CHANNEL, self._channels.values())
        group(Opcode.STATISTICS, [stats])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.ATTACHMENT_INDEX, [])
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        summary_offset_start = summary_start + b.count
        for off in offsets:
            off.write(b)
        summary = b.end()
        crc = zlib.crc32(_FOOTER_HEAD.pack(Opcode.FOOTER, 8 + 8 + 4, summary_start, summary_offset_start),
                         zlib.crc32(summary))
        self._stream.write(summary)
        self._write_record(Footer(summary_start=summary_start, summary_offset_start=summary_offset_start,
                                  summary_crc=crc))
        self._stream.write(MAGIC)
