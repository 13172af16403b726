"""Record → read back with the plain ``mcap`` reader (not our code) → schemas, payloads, times."""
from __future__ import annotations

import base64
import json

import cv2
import msgspec
import numpy as np
from mcap.reader import make_reader

from bus_schemas.keys import topic_for_key
from bus_schemas.world import CameraFrame
from agents.tools.recording import Recording, summarize
from agents.tools.recording.schemas import IMAGE_SCHEMA_NAME, RecordedImage, resolve_type
from agents.runtime.bus import decoder_for


def _plain_read(path):
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        msgs = [(s, c, m) for s, c, m in reader.iter_messages(log_time_order=False)]
    return summary, msgs


def test_every_message_validates_against_its_channel_schema(scenario, json_validator):
    summary, msgs = _plain_read(scenario.path)
    registered = [(k, p) for k, p in scenario.published if topic_for_key(k) is not None]
    assert len(msgs) == len(registered) + len(scenario.pongs) + 1  # + the unregistered key
    checked = 0
    for schema, channel, message in msgs:
        if channel.topic == scenario.unregistered_key:
            assert channel.message_encoding == "msgpack" and schema is None
            assert msgspec.msgpack.decode(message.data) == {"note": "unregistered"}
            continue
        assert channel.message_encoding == "json"
        assert schema.encoding == "jsonschema"
        doc = json.loads(schema.data)
        instance = json.loads(message.data)
        assert json_validator(instance, doc) == [], (channel.topic, instance)
        # and the Struct the schema names (or the image record) decodes the very bytes
        tp = RecordedImage if schema.name == IMAGE_SCHEMA_NAME else resolve_type(schema.name)
        msgspec.json.decode(message.data, type=tp)
        checked += 1
    assert checked == len(registered) + len(scenario.pongs)


def test_schema_is_written_once_per_type(scenario):
    summary, _ = _plain_read(scenario.path)
    names = [s.name for s in summary.schemas.values()]
    assert len(names) == len(set(names))
    # ping and pong share the Ping type: two channels, one schema
    by_topic = {c.topic: c for c in summary.channels.values()}
    ping = by_topic[f"hearth/{scenario.home}/system/ping"]
    pong = by_topic[f"hearth/{scenario.home}/system/pong"]
    assert ping.schema_id == pong.schema_id
    assert summary.schemas[ping.schema_id].name == "bus_schemas.system.Ping"
    assert summary.schemas[by_topic[f"hearth/{scenario.home}/world/camera"].schema_id].name == IMAGE_SCHEMA_NAME


def test_log_time_is_the_header_stamp_and_payloads_come_back_bit_exact(scenario):
    rec = Recording(scenario.path)
    got = [(m.key, m.payload(), m.log_time, m.sequence) for m in rec.messages()]
    assert rec.complete and rec.problems == []
    pong_key = f"hearth/{scenario.home}/system/pong"
    ours = [g for g in got if g[0] != pong_key]
    assert [(k, p) for k, p, _, _ in ours] == scenario.published  # same order, same bytes
    for key, payload, log_time, sequence in ours:
        topic = topic_for_key(key)
        if topic is None:
            continue
        msg = decoder_for(topic.type).decode(payload)
        assert log_time == round(msg.header.stamp * 1e9)
        assert sequence == msg.header.seq
    pongs = [decoder_for(topic_for_key(pong_key).type).decode(p) for k, p, _, _ in got if k == pong_key]
    assert pongs == scenario.pongs and len(pongs) == 10


def test_undecodable_payload_is_dropped_and_counted(scenario):
    assert scenario.stats.decode_errors == {scenario.bad_key: 1}


def test_writer_counts_match_the_file_after_it_is_closed(scenario):
    import collections

    _, msgs = _plain_read(scenario.path)
    in_file = collections.Counter(c.topic for _, c, _ in msgs)
    assert scenario.stats.per_key == in_file and scenario.stats.messages == len(msgs)
    assert scenario.stats.bytes == sum(len(m.data) for _, _, m in msgs)


def test_camera_frames_are_png_images_foxglove_can_show_and_restore_bit_exact(scenario):
    _, msgs = _plain_read(scenario.path)
    frames = [(c, m) for _, c, m in msgs if c.topic.endswith("/world/camera")]
    originals = [msgspec.msgpack.decode(p, type=CameraFrame) for k, p in scenario.published if k.endswith("/world/camera")]
    assert len(frames) == len(originals) == 41
    raw_total = png_total = 0
    for (channel, message), orig in zip(frames, originals):
        doc = json.loads(message.data)
        assert doc["format"] == "png" and doc["frame_id"] == "camera"
        assert doc["timestamp"]["sec"] * 10**9 + doc["timestamp"]["nsec"] == round(orig.header.stamp * 1e9)
        png = base64.b64decode(doc["data"])
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
        pixels = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_UNCHANGED)
        if orig.encoding == "mono8":
            assert pixels.tobytes() == orig.data  # lossless
            raw_total += len(orig.data)
            png_total += len(png)
        else:
            assert png == orig.data  # already PNG: stored as it came
    # compressed, not a JSON array of pixels (≈ 3.5 bytes per pixel): PNG beats the raw bytes
    assert png_total < 0.9 * raw_total
    assert sum(len(m.data) for _, m in frames) < 2 * raw_total
    rec = Recording(scenario.path)
    restored = [m.payload() for m in rec.messages(keys=["world/camera"])]
    assert restored == [p for k, p in scenario.published if k.endswith("/world/camera")]


def test_info_summarises_channels_counts_and_time_range(scenario):
    info = summarize(scenario.path)
    counts = {c.key.split("/", 2)[2]: c.count for c in info.channels}
    assert counts == {"dialogue/utterance": 1, "dialogue/interpretation": 1, "world/laser": 1,
                      "scratch/notes": 1, "world/state": 20, "world/camera": 41, "system/ping": 10,
                      "system/pong": 10}
    assert info.complete and info.problems == []
    assert info.messages == sum(counts.values())
    assert info.start == 0.0 and abs(info.end - 2.0) < 1e-9
    assert info.metadata["home"] == scenario.home and info.metadata["clock"] == "virtual"
    assert "foxglove.CompressedImage" in info.schemas and "bus_schemas.world.WorldState" in info.schemas
