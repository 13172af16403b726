"""The recorded form of a message gives back the exact bus payload (property tests)."""
from __future__ import annotations

import math

import msgspec
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bus_schemas._base import Header
from bus_schemas.dialogue import UtteranceEvent
from bus_schemas.system import Ping
from bus_schemas.world import CameraFrame, ObjectState, RobotState, WorldState
from agents.tools.recording import codec
from agents.tools.recording.writer import BusWriter
from agents.tools.recording.reader import Recording
from agents.runtime.bus import encode

headers = st.builds(Header, stamp=st.floats(0, 1e6, allow_nan=False), source=st.text(max_size=8),
                    seq=st.integers(0, 2**32 - 1))
finite = st.floats(allow_nan=False, allow_infinity=False)


@st.composite
def frames(draw):
    enc = draw(st.sampled_from(["mono8", "rgb8", "bgr8", "mono16", "png"]))
    w, h = draw(st.integers(1, 40)), draw(st.integers(1, 30))
    channels = {"mono8": 1, "rgb8": 3, "bgr8": 3, "mono16": 2}.get(enc, 1)
    size = w * h * channels
    if draw(st.booleans()):
        size = draw(st.integers(0, size + 5))  # a frame whose bytes do not match its size
    data = draw(st.binary(min_size=size, max_size=size))
    return CameraFrame(header=draw(headers), width=w, height=h, encoding=enc, data=data,
                       frame_seq=draw(st.integers(0, 2**31)))


@settings(max_examples=150, deadline=None)
@given(frames())
def test_camera_frames_restore_bit_exact(frame):
    data = codec.encode(codec.IMAGE, frame)
    back = codec.decode(codec.IMAGE, CameraFrame, data)
    assert encode(back) == encode(frame)
    fmt = msgspec.json.decode(data)["format"]
    raw_ok = frame.encoding in ("mono8", "rgb8", "bgr8") and len(frame.data) == frame.width * frame.height * (
        1 if frame.encoding == "mono8" else 3)
    assert fmt == ("png" if raw_ok or frame.encoding == "png" else "raw")


messages = st.one_of(
    st.builds(Ping, header=headers, n=st.integers(-2**63, 2**64 - 1), sent_ns=st.integers(0, 2**63),
              body=st.binary(max_size=64)),
    st.builds(UtteranceEvent, header=headers, text=st.text(), speaker=st.text(max_size=10)),
    st.builds(WorldState, header=headers, map_name=st.text(max_size=10), sim_time=finite,
              robot=st.builds(RobotState, pose=st.tuples(finite, finite, finite), room=st.none() | st.text(max_size=5)),
              objects=st.lists(st.builds(ObjectState, id=st.text(min_size=1, max_size=4),
                                         position=st.tuples(finite, finite), in_=st.none() | st.just("F-sink")),
                               max_size=3).map(tuple)),
)


@settings(max_examples=200, deadline=None)
@given(messages)
def test_json_form_reencodes_to_the_same_msgpack(msg):
    back = codec.decode(codec.JSON, type(msg), codec.encode(codec.JSON, msg))
    assert encode(back) == encode(msg)


def test_non_finite_numbers_are_reported_not_silently_changed(tmp_path, home):
    """JSON has no NaN: such a message is written as null and reported on read, never altered."""
    path = tmp_path / "nan.mcap"
    key = f"hearth/{home}/world/state"
    good = WorldState(header=Header(stamp=1.0, source="t", seq=1), map_name="m", robot=RobotState(pose=(0.0, 0.0, 0.0)))
    bad = msgspec.structs.replace(good, sim_time=math.nan, header=Header(stamp=2.0, source="t", seq=2))
    with BusWriter(path) as w:
        assert w.write(key, encode(good), 0.0) and w.write(key, encode(bad), 0.0)
    msgs = list(Recording(path).messages())
    assert msgs[0].payload() == encode(good)
    with pytest.raises(codec.CodecError, match="does not decode as WorldState"):
        msgs[1].payload()


def test_int_in_a_float_field_comes_back_as_the_message_the_receiver_saw(tmp_path, home):
    """msgspec does not convert on construction: an int in a float field is packed as an int, and
    every receiver decodes it to a float. The recording keeps what receivers see (equal messages)."""
    path = tmp_path / "ints.mcap"
    msg = WorldState(header=Header(stamp=1.0, source="t", seq=1), map_name="m", robot=RobotState(pose=(1, 2, 0)))
    with BusWriter(path) as w:
        w.write(f"hearth/{home}/world/state", encode(msg), 0.0)
    (m,) = Recording(path).messages()
    seen = msgspec.msgpack.decode(encode(msg), type=WorldState)
    assert m.decode() == seen and m.decode().robot.pose == (1.0, 2.0, 0.0)


@settings(max_examples=60, deadline=None)
@given(stamps=st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(1.7e10, 1.9e10),
                                 st.sampled_from([0.0, -0.0, 5e-10, 1.5e-9, 1.8e10, 2**64 / 1e9, 1.8e299, 1.7976931348623157e308])), min_size=1, max_size=8),
       recv=st.floats(0, 1e6, allow_nan=False))
def test_log_and_publish_times_are_the_stamp_in_ns_or_the_delivery_time(tmp_path_factory, stamps, recv):
    import io

    from mcap.reader import make_reader

    from agents.tools.recording.writer import seconds_to_ns

    buf = io.BytesIO()
    w = BusWriter(buf)
    key = "hearth/h/system/ping"
    for n, t in enumerate(stamps):
        w.write(key, encode(Ping(n=n, header=Header(stamp=t, source="s", seq=n + 1))), recv)
    w.write(key, encode(Ping(n=99)), recv)  # never stamped: the delivery time
    w.close()
    got = [(m.log_time, m.publish_time, m.sequence) for _, _, m in
           make_reader(io.BytesIO(buf.getvalue())).iter_messages(log_time_order=False)]
    want = [(seconds_to_ns(t), seconds_to_ns(t), n + 1) for n, t in enumerate(stamps)]
    assert got == want + [(seconds_to_ns(recv), seconds_to_ns(recv), 0)]
    with pytest.raises(ValueError, match="closed"):
        w.write(key, encode(Ping(n=1)), recv)


def test_a_deeply_nested_payload_is_counted_as_a_decode_error_not_raised(tmp_path, home):
    """An unknown field nested 1,000 deep makes msgspec raise RecursionError, not DecodeError: the
    writer still drops and counts that one sample and records the next."""
    from bus_schemas.dialogue import UTTERANCE

    key = f"hearth/{home}/{UTTERANCE.key}"
    good = encode(UtteranceEvent(text="go to the kitchen"))
    fields = msgspec.msgpack.decode(good)
    body = b"".join(msgspec.msgpack.encode(k) + msgspec.msgpack.encode(v) for k, v in fields.items())
    nested = bytes([0x80 | (len(fields) + 1)]) + body + msgspec.msgpack.encode("extra") + b"\x91" * 1000 + b"\xc0"
    with pytest.raises(RecursionError):
        msgspec.msgpack.Decoder(UtteranceEvent).decode(nested)
    with BusWriter(tmp_path / "nested.mcap") as w:
        assert w.write(key, nested, 1.0) is False
        assert w.write(key, good, 2.0) is True
    assert w.stats.decode_errors == {key: 1} and w.stats.messages == 1
    deep_json = b'{"type": "UtteranceEvent", "text": "x", "extra": ' + b"[" * 1000 + b"]" * 1000 + b"}"
    with pytest.raises(codec.CodecError):
        codec.decode(codec.JSON, UtteranceEvent, deep_json)
