"""Truncated and corrupt recordings: a clear error, and whatever is readable is read and replayed."""
from __future__ import annotations

import struct

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mcap.opcode import Opcode

from agents.cli import main as hearth
from agents.tools.recording import CodecError, Recording, RecordingError, summarize
from agents.tools.recording.compare import compare_replay

SMALL_CHUNKS = 16 * 1024  # many chunks, so damage costs only part of the file


def _chunk_offsets(data: bytes) -> list[tuple[int, int]]:
    """(offset, length) of every top-level Chunk record."""
    out, off = [], 8
    while off + 9 <= len(data):
        opcode, length = struct.unpack_from("<BQ", data, off)
        if opcode == Opcode.CHUNK:
            out.append((off, length))
        if opcode == Opcode.FOOTER:
            break
        off += 9 + length
    return out


@pytest.fixture
def chunked(make_scenario):
    sc = make_scenario("chunked.mcap", chunk_bytes=SMALL_CHUNKS)
    full = [(m.key, m.payload()) for m in Recording(sc.path).messages()]
    return sc, full


def test_truncated_file_yields_a_prefix_and_says_so(chunked, tmp_path):
    sc, full = chunked
    data = sc.path.read_bytes()
    chunks = _chunk_offsets(data)
    assert len(chunks) >= 5
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: chunks[3][0] + chunks[3][1] // 2])  # in the middle of the 4th chunk
    rec = Recording(cut)
    got = [(m.key, m.payload()) for m in rec.messages()]
    assert 0 < len(got) < len(full)
    assert got == full[: len(got)]  # every readable message, exactly as recorded
    assert not rec.complete
    assert len(rec.problems) == 1 and "truncated chunk record" in str(rec.problems[0])
    assert rec.problems[0].offset == chunks[3][0]


def test_corrupt_chunk_is_skipped_and_reading_goes_on(chunked, tmp_path):
    sc, full = chunked
    data = bytearray(sc.path.read_bytes())
    off, length = _chunk_offsets(bytes(data))[2]
    data[off + 9 + length // 2] ^= 0xFF  # one flipped byte inside the compressed data
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    rec = Recording(bad)
    got = [(m.key, m.payload()) for m in rec.messages()]
    assert rec.complete  # the footer is intact
    assert [p.offset for p in rec.problems] == [off]
    assert "damaged chunk record skipped" in str(rec.problems[0])
    assert 0 < len(got) < len(full)
    lost = [m for m in full if m not in got]
    assert got == [m for m in full if m not in lost]  # order kept, nothing invented
    assert got[-1] == full[-1]  # the chunks after the damage were read


def test_garbage_and_missing_files_are_clear_errors(tmp_path):
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"this is not a recording")
    with pytest.raises(RecordingError, match="not an MCAP recording"):
        Recording(junk)
    with pytest.raises(RecordingError, match="no such file"):
        Recording(tmp_path / "absent.mcap")
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    with pytest.raises(RecordingError, match="not an MCAP recording"):
        summarize(empty)


def test_cli_info_and_replay_on_damaged_file_give_clear_errors(chunked, tmp_path, capsys):
    sc, full = chunked
    data = sc.path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    assert hearth(["record", "info", str(sc.path)]) == 0
    out = capsys.readouterr().out
    assert "complete" in out and "world/camera" in out and "foxglove.CompressedImage" in out

    assert hearth(["record", "info", str(cut), "--json"]) == 1
    captured = capsys.readouterr()
    import json

    doc = json.loads(captured.out)
    assert doc["complete"] is False and 0 < doc["messages"] < len(full) and doc["problems"]
    assert "is damaged" in captured.err and "Traceback" not in captured.err

    # compare on the damaged file still runs on what is readable
    code = hearth(["replay", str(cut), "--compare", "system/pong", "--json"])
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["replay_problems"] and "is damaged" in captured.err and "Traceback" not in captured.err
    assert code in (0, 1)
    report = compare_replay(cut, "system/pong")
    assert report.recorded > 0 and report.identical == report.recorded
    # a readable ping whose recorded pong was cut off is answered again: at most one extra
    assert report.replayed - report.recorded in (0, 1) and code == (0 if report.ok else 1)

    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"\x00" * 100)
    assert hearth(["replay", str(junk)]) == 2
    err = capsys.readouterr().err
    assert "not an MCAP recording" in err and "Traceback" not in err


def test_a_chunk_cut_short_gives_up_its_complete_messages(make_scenario, tmp_path):
    """A recorder killed mid-chunk: the readable start of that chunk is decompressed and kept."""
    sc = make_scenario("big.mcap", chunk_bytes=1 << 20)  # the whole scenario in one chunk
    full = [(m.key, m.payload()) for m in Recording(sc.path).messages()]
    data = sc.path.read_bytes()
    (off, length), = _chunk_offsets(data)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: off + 9 + int(length * 0.6)])
    rec = Recording(cut)
    got = [(m.key, m.payload()) for m in rec.messages()]
    assert len(full) // 3 < len(got) < len(full)
    assert got == full[: len(got)]
    assert "recovered" in str(rec.problems[0]) and not rec.complete


def _subsequence(sub: list, full: list) -> bool:
    it = iter(full)
    return all(any(x == y for y in it) for x in sub)


@given(st.data())
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_any_cut_or_flipped_byte_never_crashes_and_never_invents(chunked, tmp_path, data):
    """Property: whatever the damage, reading raises only RecordingError (bad magic), and every
    message it yields is either a recorded one (in recorded order) or fails to decode cleanly."""
    sc, full = chunked
    blob = bytearray(sc.path.read_bytes())
    if data.draw(st.booleans(), label="cut"):
        blob = blob[: data.draw(st.integers(0, len(blob)), label="at")]
    else:
        i = data.draw(st.integers(0, len(blob) - 1), label="byte")
        blob[i] ^= data.draw(st.integers(1, 255), label="mask")
    path = tmp_path / "damaged.mcap"
    path.write_bytes(bytes(blob))
    try:
        rec = Recording(path)
    except RecordingError:
        return
    got = []
    for m in rec.messages():
        try:
            got.append((m.key, m.payload()))
        except CodecError:
            continue
    assert _subsequence(got, full)
    if len(got) < len(full):
        assert rec.problems or not rec.complete


def test_channels_declared_in_a_lost_chunk_come_from_the_summary(chunked, tmp_path):
    sc, full = chunked
    data = bytearray(sc.path.read_bytes())
    chunks = _chunk_offsets(bytes(data))
    off, length = chunks[0]  # the chunk that declares the first channels
    data[off + 9 + length - 5] ^= 0x55
    complete = tmp_path / "first-chunk-bad.mcap"
    complete.write_bytes(bytes(data))
    rec = Recording(complete)
    got = [(m.key, m.payload()) for m in rec.messages()]
    assert rec.orphans == 0 and 0 < len(got) < len(full)
    assert got == full[len(full) - len(got):]  # only the first chunk's own messages are lost
    # without a summary (the file is also cut short) those channels' later messages are orphans
    cut = tmp_path / "first-chunk-bad-and-cut.mcap"
    cut.write_bytes(bytes(data[: chunks[-1][0]]))
    rec = Recording(cut)
    got_cut = [m.key for m in rec.messages()]
    assert rec.orphans > 0 and any("their channel was in a damaged part" in str(p) for p in rec.problems)
    assert len(got_cut) < len(got)
