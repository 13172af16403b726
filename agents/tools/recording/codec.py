"""Bus payloads (msgpack) ⇄ recorded MCAP messages (JSON), losslessly.

Codecs, named in each channel's metadata (``hearth.codec``):

- ``json``: the message as msgspec JSON; ``msgspec.json.decode(data, type=T)`` gives back the very
  Struct, whose msgpack encoding is the original payload. bytes fields are base64.
- ``image``: a ``CameraFrame`` as ``RecordedImage`` (``foxglove.CompressedImage`` shape). Raw
  pixel encodings (``mono8``, ``rgb8``, ``bgr8``) are compressed to PNG — lossless, so the pixels
  and the payload come back bit-exact; ``png`` frames are stored as they are; anything else
  (or a frame whose size does not match its bytes) is kept verbatim with ``format`` "raw".
- ``msgpack``: a key no schema registers; the payload itself, schemaless.

"Losslessly" means the restored message equals what every receiver decoded; the payload bytes are
identical too whenever the publisher's fields held their declared types (msgspec does not
convert on construction, so an int put in a float field is packed as an int, and comes back as
the float receivers decoded it to).

JSON has no NaN or infinity: msgspec writes them as ``null`` and such a message does not decode
back (the reader reports it). Messages on the bus carry finite numbers by convention.
"""
from __future__ import annotations

import math

import cv2
import msgspec
import numpy as np

from agents.tools.recording.schemas import RecordedImage, Time, is_image_type

JSON, IMAGE, MSGPACK = "json", "image", "msgpack"
_CHANNELS = {"mono8": 1, "rgb8": 3, "bgr8": 3}
# Camera frames carry sensor noise, which LZ77 matching cannot exploit: Huffman-only deflate after
# the SUB filter is 2-3x faster than OpenCV's default and smaller on such frames (measured on
# world2d's 640x480 frames: ~5.5 ms and 203 kB against ~16 ms and 212 kB), still lossless.
_PNG_PARAMS = [cv2.IMWRITE_PNG_COMPRESSION, 1, cv2.IMWRITE_PNG_STRATEGY, cv2.IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY]
if hasattr(cv2, "IMWRITE_PNG_FILTER"):  # OpenCV >= 4.10
    _PNG_PARAMS += [cv2.IMWRITE_PNG_FILTER, cv2.IMWRITE_PNG_FILTER_SUB]
_JSON = msgspec.json.Encoder()
_JSON_DECODERS: dict[type, msgspec.json.Decoder] = {}


class CodecError(ValueError):
    """A recorded message that cannot be turned back into its bus message."""


def codec_for(tp: type | None) -> str:
    if tp is None:
        return MSGPACK
    return IMAGE if is_image_type(tp) else JSON


def _json_decoder(tp: type) -> msgspec.json.Decoder:
    dec = _JSON_DECODERS.get(tp)
    if dec is None:
        dec = _JSON_DECODERS[tp] = msgspec.json.Decoder(tp)
    return dec


def stamp_time(stamp: float) -> Time:
    if not math.isfinite(stamp) or stamp < 0:
        stamp = 0.0
    ns = round(stamp * 1e9)
    return Time(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


# -- encode ----------------------------------------------------------------------------------------
def encode_image(frame) -> bytes:
    """A CameraFrame as RecordedImage JSON (PNG-compressed pixels where they are raw)."""
    fmt, data = "raw", frame.data
    channels = _CHANNELS.get(frame.encoding)
    if frame.encoding == "png":
        fmt = "png"
    elif channels is not None and frame.width > 0 and frame.height > 0 \
            and len(frame.data) == frame.width * frame.height * channels:
        pixels = np.frombuffer(frame.data, np.uint8).reshape(
            (frame.height, frame.width) if channels == 1 else (frame.height, frame.width, channels))
        if frame.encoding == "rgb8":
            pixels = pixels[:, :, ::-1]  # PNG viewers expect RGB; OpenCV writes from BGR
        ok, buf = cv2.imencode(".png", pixels, _PNG_PARAMS)
        if ok:
            fmt, data = "png", buf.tobytes()
    header = frame.header
    return _JSON.encode(RecordedImage(timestamp=stamp_time(header.stamp), frame_id="camera", format=fmt,
                                      data=data, frame=msgspec.structs.replace(frame, data=b"")))


def encode(codec: str, msg) -> bytes:
    """The recorded bytes of one decoded message under ``codec`` (not for ``msgpack``)."""
    return encoder(codec)(msg)


def encoder(codec: str):
    """``encode(codec, ·)`` as one callable, for a writer to keep per channel (``json``, ``image``)."""
    return encode_image if codec == IMAGE else _JSON.encode


# -- decode ----------------------------------------------------------------------------------------
def decode_image(data: bytes):
    """The original CameraFrame from RecordedImage JSON."""
    try:
        img = _json_decoder(RecordedImage).decode(data)
    except Exception as exc:  # not only DecodeError: deep nesting raises RecursionError
        raise CodecError(f"not a recorded camera frame: {exc}") from exc
    frame = img.frame
    channels = _CHANNELS.get(frame.encoding)
    if img.format != "png" or channels is None:
        return msgspec.structs.replace(frame, data=img.data)
    pixels = cv2.imdecode(np.frombuffer(img.data, np.uint8), cv2.IMREAD_UNCHANGED)
    expected = (frame.height, frame.width) if channels == 1 else (frame.height, frame.width, channels)
    if pixels is None or pixels.shape != expected or pixels.dtype != np.uint8:
        got = None if pixels is None else pixels.shape
        raise CodecError(f"camera frame PNG decodes to {got}, expected {expected}")
    if frame.encoding == "rgb8":
        pixels = pixels[:, :, ::-1]
    return msgspec.structs.replace(frame, data=np.ascontiguousarray(pixels).tobytes())


def decode(codec: str, tp: type, data: bytes):
    """The bus message of one recorded message (``json`` and ``image`` codecs)."""
    if codec == IMAGE:
        return decode_image(data)
    if codec != JSON:
        raise CodecError(f"codec {codec!r} does not decode to a message type")
    try:
        return _json_decoder(tp).decode(data)
    except Exception as exc:  # not only DecodeError: deep nesting raises RecursionError
        raise CodecError(f"does not decode as {tp.__name__}: {exc}") from exc
