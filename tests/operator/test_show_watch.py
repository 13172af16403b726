"""Watch lines and JSON (bulky fields summarised), the choice of keys, and watch's stop conditions."""
from __future__ import annotations

import asyncio
import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bus_schemas import dialogue as D
from bus_schemas import world as W
from bus_schemas._base import Header
from bus_schemas.keys import REGISTRY
from agents.tools.operator import OperatorError, default_keys, watch, watch_keys
from agents.tools.operator.show import sample_json, sample_line, value_text
from agents.runtime.bus import Sample, encode
from agents.runtime.memory_bus import MemoryBus

HOME = "h1"
WALL = 1_700_000_000.25  # a fixed wall time; lines show it as local HH:MM:SS.mmm


def sample(topic, msg) -> Sample:
    return Sample(f"hearth/{HOME}/{topic.key}", encode(msg), msg)


def body(line: str) -> str:
    """A watch line without its time column."""
    return line.split(" ", 1)[1]


def test_a_reply_line_has_key_type_sender_stamp_and_fields():
    msg = D.SpokenReply(header=Header(stamp=2.5, source="dialogue", seq=3), turn_id="t1",
                        text="Okay, I'll go.")
    line = sample_line(sample(D.REPLY, msg), HOME, WALL)
    assert body(line) == """dialogue/reply SpokenReply [dialogue t=2.5] text="Okay, I'll go." kind='reply' turn_id='t1'"""
    assert len(line.split(" ", 1)[0]) == len("HH:MM:SS.mmm")


def test_camera_frames_and_laser_scans_are_summarised_not_dumped():
    frame = W.CameraFrame(width=320, height=240, encoding="mono8", data=bytes(320 * 240), frame_seq=12)
    assert body(sample_line(sample(W.CAMERA, frame), HOME, WALL)).endswith("320x240 mono8 frame #12 <76800 B>")
    ranges = np.full(360, 8.0, dtype="<f4")
    ranges[90] = 0.5  # beam 90 of 1° steps from -180°: bearing -90°
    scan = W.LaserScan(pose=(1.0, 2.0, math.pi / 2), angle_min=-math.pi, angle_increment=math.pi / 180,
                       range_max=8.0, ranges=ranges.tobytes())
    text = body(sample_line(sample(W.LASER, scan), HOME, WALL))
    assert text.endswith("360 beams from (1, 2, 90°), 1 returns, nearest 0.5 m at -90°")
    assert len(text) < 200


def test_world_state_and_interpretation_summaries():
    ws = W.WorldState(map_name="home", sim_time=3.25,
                      robot=W.RobotState(pose=(1.0, 2.0, 0.0), room="kitchen", holding="C1"),
                      objects=(W.ObjectState(id="C1", position=(1.0, 2.0)),))
    assert body(sample_line(sample(W.WORLD_STATE, ws), HOME, WALL)).endswith(
        "sim_time=3.25 robot (1, 2, 0°) in kitchen holding C1; 1 objects, 0 people")
    ins = D.Instruction(command="object_movement", dsr="to", ssr="on", figure="C2", reference=("F-dtable",),
                        constraints=(D.Constraint(polarity="avoid", dsr="through", reference=("kitchen",)),),
                        probability=0.93)
    i = D.Interpretation(utterance="take the cup to the dining table", instructions=(ins,), turn=4)
    assert body(sample_line(sample(D.INTERPRETATION, i), HOME, WALL)).endswith(
        "turn=4 'take the cup to the dining table' [object_movement C2 to/on F-dtable avoid through kitchen p=0.93]")


def test_values_are_cut_and_counted():
    assert value_text("x" * 130) == repr("x" * 120 + "…(+10)")
    assert value_text(tuple(range(10))) == "[10 items]"
    assert value_text((1.23456, 2.0)) == "(1.235, 2)"
    assert value_text(b"\x00" * 5) == "<5 B>"
    assert value_text({f"k{i}": i for i in range(9)}) == "{9 entries}"


@given(st.text())
def test_a_watch_line_is_always_one_line(text):
    line = sample_line(sample(D.UTTERANCE, D.UtteranceEvent(text=text)), HOME, WALL)
    assert "\n" not in line and "\r" not in line


def test_json_lines_keep_fields_and_replace_bytes_by_their_size():
    frame = W.CameraFrame(width=2, height=2, encoding="mono8", data=b"\x01\x02\x03\x04")
    doc = sample_json(sample(W.CAMERA, frame), HOME, WALL)
    assert doc["key"] == "world/camera" and doc["type"] == "CameraFrame" and doc["time"] == WALL
    assert doc["msg"]["data"] == {"bytes": 4} and doc["msg"]["width"] == 2
    json.dumps(doc)  # plain JSON
    raw = Sample(f"hearth/{HOME}/custom/thing", b"abc", None)
    assert sample_json(raw, HOME, WALL) == {"time": WALL, "key": "custom/thing", "type": None, "bytes": 3}
    assert body(sample_line(raw, HOME, WALL)) == "custom/thing (unregistered key) <3 B>"


def test_default_keys_leave_out_the_high_rate_streams():
    keys = default_keys()
    for k in ("world/laser", "world/camera", "world/state", "world/clock", "action/drive", "user_sim/arms"):
        assert k not in keys
    for k in ("dialogue/utterance", "dialogue/reply", "coach/button", "speech/say", "speech/state",
              "planning/status", "database/record"):
        assert k in keys
    assert set(keys) < set(REGISTRY)


def test_watch_keys_accept_domains_full_keys_and_reject_bad_ones():
    assert watch_keys(["dialogue", "planning/*", "hearth/h1/world/laser", "dialogue"], home="h1") == [
        "dialogue/**", "planning/*", "world/laser"]
    assert watch_keys([], everything=True) == ["**"]
    with pytest.raises(OperatorError, match="outside home 'h1'"):
        watch_keys(["hearth/h2/world/laser"], home="h1")
    with pytest.raises(OperatorError, match="invalid key expression 'a//b'"):
        watch_keys(["a//b"], home="h1")


async def test_watch_follows_default_keys_until_the_count(home):
    bus = MemoryBus(home)
    seen = []
    try:
        ready = asyncio.Event()
        task = asyncio.ensure_future(watch(bus, default_keys(), lambda s, w: seen.append(s.key), count=2,
                                           on_ready=ready.set))
        await ready.wait()
        bus.publish(W.CLOCK, W.Clock(sim_time=1.0))  # high rate: not watched by default
        bus.publish(D.UTTERANCE, D.UtteranceEvent(text="hello"))
        bus.publish(D.REPLY, D.SpokenReply(turn_id="t1", text="Hi."))
        bus.publish(D.REPLY, D.SpokenReply(turn_id="t2", text="Not counted."))
        summary = await asyncio.wait_for(task, 2)
    finally:
        await bus.close()
    assert summary.messages == 2 and summary.reason == "count"
    assert seen == [f"hearth/{home}/dialogue/utterance", f"hearth/{home}/dialogue/reply"]


async def test_watch_stops_on_duration_or_stop_and_counts_undecodable_payloads(home):
    bus = MemoryBus(home)
    try:
        loop = asyncio.get_running_loop()
        t0 = loop.time()
        ready = asyncio.Event()
        task = asyncio.ensure_future(watch(bus, ["dialogue/**"], lambda s, w: None, duration_s=0.2, on_ready=ready.set))
        await ready.wait()
        bus.publish_raw("dialogue/reply", b"\xc1 not msgpack")
        summary = await asyncio.wait_for(task, 2)
        assert summary.reason == "duration" and summary.messages == 0 and summary.undecodable == 1
        assert 0.2 <= loop.time() - t0 < 1.0
        stop = asyncio.Event()
        task = asyncio.ensure_future(watch(bus, ["**"], lambda s, w: None, stop=stop))
        stop.set()
        assert (await asyncio.wait_for(task, 2)).reason == "stopped"
        with pytest.raises(OperatorError, match="--count must be positive"):
            await watch(bus, ["**"], lambda s, w: None, count=0)
    finally:
        await bus.close()
