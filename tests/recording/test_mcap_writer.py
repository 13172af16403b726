"""Our MCAP writer against the library's: the same calls give the same file, and the official reader reads it."""
from __future__ import annotations

import io
import random

import pytest
from mcap.reader import NonSeekingReader, SeekingReader, make_reader
from mcap.writer import CompressionType, Writer

from agents.recording.mcap_writer import LZ4, NONE, ZSTD, McapWriter


def _calls(seed: int, n: int = 600):
    """A deterministic mix of metadata, schemas, channels (some registered mid-file, one schemaless,
    one without messages) and messages with unordered times, sequences and sizes (empty too)."""
    rng = random.Random(seed)
    calls = [("add_metadata", ("hearth", {"home": "h1", "created_utc": "x"})),
             ("register_schema", ("a.A", "jsonschema", b'{"type":"object"}')),
             ("register_channel", ("hearth/h1/a/x", "json", 1, {"hearth.codec": "json"})),
             ("register_channel", ("hearth/h1/raw", "msgpack", 0, {})),
             ("register_channel", ("hearth/h1/silent", "json", 1, {"k": "v"}))]
    channels, schemas = 3, 1
    t = 1_000_000_000
    for i in range(n):
        if i in (50, 300):
            schemas += 1
            calls.append(("register_schema", (f"b.B{schemas}", "jsonschema", b"{}" * rng.randrange(1, 50))))
            channels += 1
            calls.append(("register_channel", (f"hearth/h1/b/{channels}", "json", schemas, {"n": str(i)})))
        t += rng.randrange(-2_000_000, 30_000_000)  # mostly forward, sometimes back
        cid = rng.choice([c for c in range(1, channels + 1) if c != 3])
        data = rng.randbytes(rng.choice([0, 3, 80, 700, 4000]))
        calls.append(("add_message", (cid, t, data, t + rng.randrange(0, 1000), rng.randrange(0, 2**32))))
    return calls


def _write(writer_cls, calls, **kw) -> bytes:
    buf = io.BytesIO()
    w = writer_cls(buf, **kw)
    w.start(profile="", library="test/1")
    for name, args in calls:
        getattr(w, name)(*args)
    w.finish()
    return buf.getvalue()


LIBRARY_COMPRESSION = {NONE: CompressionType.NONE, LZ4: CompressionType.LZ4, ZSTD: CompressionType.ZSTD}


@pytest.mark.parametrize("compression", [NONE, LZ4, ZSTD])
@pytest.mark.parametrize("chunk_size", [1, 4096, 64 * 1024, 16 << 20])
def test_same_bytes_as_the_library_writer(compression, chunk_size):
    calls = _calls(seed=chunk_size)
    ours = _write(McapWriter, calls, chunk_size=chunk_size, compression=compression, zstd_level=3)
    theirs = _write(Writer, calls, chunk_size=chunk_size, compression=LIBRARY_COMPRESSION[compression],
                    enable_crcs=True)
    assert ours == theirs


def test_no_messages_same_bytes_as_the_library_writer():
    calls = [c for c in _calls(seed=1, n=0)]
    assert _write(McapWriter, calls, compression=NONE) == _write(Writer, calls, compression=CompressionType.NONE)


@pytest.mark.parametrize("reader_cls", [SeekingReader, NonSeekingReader])
def test_official_reader_reads_every_message_with_crcs(reader_cls):
    calls = _calls(seed=7, n=2000)
    data = _write(McapWriter, calls, chunk_size=32 * 1024)  # defaults: zstd level 1
    reader = reader_cls(io.BytesIO(data), validate_crcs=True)
    got = [(c.id, m.log_time, m.data, m.publish_time, m.sequence)
           for _, c, m in reader.iter_messages(log_time_order=False)]
    sent = [args for name, args in calls if name == "add_message"]
    assert got == [tuple(a) for a in sent]
    summary = make_reader(io.BytesIO(data), validate_crcs=True).get_summary()
    assert summary.statistics.message_count == len(sent)
    assert summary.statistics.chunk_count == len(summary.chunk_indexes) > 10
    assert {c.topic for c in summary.channels.values()} >= {"hearth/h1/silent", "hearth/h1/raw"}
    assert all(ci.compression == "zstd" for ci in summary.chunk_indexes)


def test_unknown_compression_is_refused():
    with pytest.raises(ValueError):
        McapWriter(io.BytesIO(), compression="brotli")
