"""JSON Schemas for recorded channels, generated from the msgspec Structs of ``bus_schemas``.

Each message type is described once in a recording: schema name = the Struct's dotted Python path
(``bus_schemas.world.WorldState``), encoding ``jsonschema``, data = ``msgspec.json.schema(T)``
rearranged so the message's own object is the root (``$defs`` kept for nested types and
references). Foxglove and the ``mcap`` tools read such channels without our code.

Camera frames are the exception: they are recorded in the shape of Foxglove's
``foxglove.CompressedImage`` (``timestamp``, ``frame_id``, ``format``, base64 ``data``) so viewers
show them as images, plus one extra field ``frame`` holding the original ``CameraFrame`` with its
pixel bytes emptied, from which replay restores the message exactly (see ``codec``).
"""
from __future__ import annotations

import functools
import importlib
import json
from typing import Annotated

import msgspec

from bus_schemas.world import CameraFrame

JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
IMAGE_SCHEMA_NAME = "foxglove.CompressedImage"
TRUSTED_MODULE_PREFIXES = ("bus_schemas.", "agents.tools.recording.")  # types a recording may name


class Time(msgspec.Struct, frozen=True, kw_only=True):
    """Foxglove's time: whole seconds and nanoseconds (``foxglove.Time``)."""

    sec: Annotated[int, msgspec.Meta(ge=0)]
    nsec: Annotated[int, msgspec.Meta(ge=0, le=999_999_999)]


class RecordedImage(msgspec.Struct, frozen=True, kw_only=True):
    """A camera frame as recorded: ``foxglove.CompressedImage`` fields plus the original frame.

    ``data`` holds the image compressed losslessly (``format`` "png"), or the frame's bytes as they
    were when they cannot be shown as an image (``format`` "raw"). ``frame`` is the original
    ``CameraFrame`` with ``data`` emptied.
    """

    timestamp: Time
    frame_id: str
    format: str
    data: bytes
    frame: CameraFrame


def type_name(tp: type) -> str:
    """The name a recording uses for a message type: its module and qualified class name."""
    return f"{tp.__module__}.{tp.__qualname__}"


# Types that moved to another bus_schemas module: older recordings name them by their old path.
MOVED_TYPES = {f"bus_schemas.{old}.{name}": f"bus_schemas.action.{name}" for old, name in (
    ("world", "VelocityCmd"), ("world", "GripperCmd"), ("world", "ArmCmd"), ("world", "FaceCmd"),
    ("planning", "ActionResult"))}


class UnknownTypeError(LookupError):
    """A recording names a message type this build does not have (or may not import)."""


def resolve_type(name: str) -> type:
    """The Struct a schema name refers to. Only ``bus_schemas`` (and this package) are imported:
    a recording is data and must never make us import arbitrary modules."""
    module, _, cls = MOVED_TYPES.get(name, name).rpartition(".")
    if not module or not (module + ".").startswith(TRUSTED_MODULE_PREFIXES):
        raise UnknownTypeError(f"type {name!r} is outside bus_schemas")
    try:
        tp = getattr(importlib.import_module(module), cls)
    except (ImportError, AttributeError) as exc:
        raise UnknownTypeError(f"type {name!r} is not known to this version of Hearth ({exc})") from exc
    if not (isinstance(tp, type) and issubclass(tp, msgspec.Struct)):
        raise UnknownTypeError(f"{name!r} is not a message type")
    return tp


def is_image_type(tp: type) -> bool:
    return isinstance(tp, type) and issubclass(tp, CameraFrame)


@functools.lru_cache(maxsize=None)
def json_schema(tp: type) -> dict:
    """JSON Schema (2020-12) of one Struct, with the Struct's object at the root."""
    raw = msgspec.json.schema(tp)
    defs = raw.get("$defs", {})
    ref = raw.get("$ref", "")
    root_name = ref.rsplit("/", 1)[-1] if ref.startswith("#/$defs/") else None
    if root_name is None or root_name not in defs:
        return {"$schema": JSON_SCHEMA_DIALECT, **raw}
    root = dict(defs[root_name])
    return {"$schema": JSON_SCHEMA_DIALECT, **root, "$defs": defs}


def channel_schema(tp: type) -> tuple[str, bytes]:
    """``(schema name, schema bytes)`` for a channel carrying ``tp``."""
    if is_image_type(tp):
        return IMAGE_SCHEMA_NAME, schema_bytes(RecordedImage)
    return type_name(tp), schema_bytes(tp)


@functools.lru_cache(maxsize=None)
def schema_bytes(tp: type) -> bytes:
    return json.dumps(json_schema(tp), sort_keys=False, separators=(",", ":")).encode()
