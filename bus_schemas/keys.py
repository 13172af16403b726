"""The registry binding every key pattern ``hearth/{home}/{agent}/{topic}`` to exactly one type.

Each domain module declares its ``Topic`` constants beside its Structs; this module gathers
them, checks that no key is declared twice, and lets a decoder find the type of any key.
To add a domain, append its module name to ``DOMAIN_MODULES``.
"""
from __future__ import annotations

import importlib

from bus_schemas._base import Service, Topic, full_key, home_prefix

DOMAIN_MODULES: tuple[str, ...] = (
    "system", "world", "perception", "coach", "speech", "database", "dialogue", "grounding",
    "planning", "action",
)


class RegistryError(ValueError):
    pass


def _collect() -> tuple[dict[str, Topic], dict[str, Service]]:
    registry: dict[str, Topic] = {}
    services: dict[str, Service] = {}
    for name in DOMAIN_MODULES:
        try:
            module = importlib.import_module(f"bus_schemas.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"bus_schemas.{name}":
                continue
            raise
        for value in vars(module).values():
            if isinstance(value, Topic):
                other = registry.get(value.key)
                if other is not None and other is not value:
                    raise RegistryError(f"key {value.key!r} declared twice: {other} and {value}")
                registry[value.key] = value
            elif isinstance(value, Service):
                other = services.get(value.key)
                if (other is not None and other is not value) or value.key in registry:
                    raise RegistryError(f"service key {value.key!r} declared twice")
                services[value.key] = value
    return registry, services


REGISTRY, SERVICES = _collect()


def topic_for_key(key: str, home: str | None = None) -> Topic | None:
    """The topic a concrete key belongs to (full ``hearth/{home}/...`` or relative)."""
    parts = key.split("/")
    if len(parts) >= 4 and parts[0] == "hearth":
        if home is not None and parts[1] != home:
            return None
        rel = "/".join(parts[2:])
    else:
        rel = key
    return REGISTRY.get(rel)


def all_topics() -> list[Topic]:
    return sorted(REGISTRY.values(), key=lambda t: t.key)


# -- size limits ---------------------------------------------------------------------------------
# The largest payload (msgpack bytes) each key accepts; a larger one is dropped unread and counted.
# One line per key, so a key added elsewhere merges as one line; a key not listed gets the default.
KB = 1024
DEFAULT_MAX_BYTES = 64 * KB
UTTERANCE_TEXT_MAX_CHARS = 4 * KB  # an utterance's text; checked before any per-word work
FRAME_MAX_PIXELS = 640 * 480  # the largest camera frame any agent sends (mono8, one byte a pixel)
FRAME_MAX_BYTES = FRAME_MAX_PIXELS + 4 * KB  # the raw pixels (PNG is smaller) plus the envelope
MAP_MAX_BYTES = 256 * KB  # a map's TOML text: the largest shipped map (flat) is under 10 KB
MAX_BYTES: dict[str, int] = {
    "action/robot_view": FRAME_MAX_BYTES,
    "coach/button": 1 * KB,
    "dialogue/utterance": UTTERANCE_TEXT_MAX_CHARS + 1 * KB,
    "planning/plan": 512 * KB,
    "planning/action_request": 256 * KB,
    "system/ping": 64 * KB,
    "system/pong": 64 * KB,
    "world/camera": FRAME_MAX_BYTES,
    "database/history": 4 * KB,  # service requests
    "database/progress": 4 * KB,
    "grounding/ground": 8 * KB,  # a noun phrase and two poses
    "world/map": 1 * KB,
    "world/load_map": MAP_MAX_BYTES,
}
SERVICE_REPLY_MAX_BYTES = 4 * KB * KB  # replies come from the home's own agents (a map fits many times)

# -- replay protection -----------------------------------------------------------------------------
# Inputs that make the robot act carry a Header; a repeated (source, epoch, seq), or a stamp older
# than ``REPLAY_WINDOW_S`` behind the newest seen from the same sender, is dropped and counted.
# Every COMMAND key is guarded; these EVENT keys are too:
GUARDED_EVENTS: frozenset[str] = frozenset({"dialogue/utterance", "coach/button"})
REPLAY_WINDOW_S = 30.0


def max_bytes(key: str) -> int:
    """The size limit of a relative key (a topic's or a service's request)."""
    return MAX_BYTES.get(key, DEFAULT_MAX_BYTES)


def is_guarded(topic: Topic) -> bool:
    """Does ``topic`` require a header and drop replays?"""
    from bus_schemas._base import QoS

    return topic.qos is QoS.COMMAND or topic.key in GUARDED_EVENTS


__all__ = ["DEFAULT_MAX_BYTES", "DOMAIN_MODULES", "GUARDED_EVENTS", "MAX_BYTES", "REGISTRY", "REPLAY_WINDOW_S",
           "RegistryError", "SERVICES", "Service", "Topic", "all_topics", "full_key", "home_prefix", "is_guarded",
           "max_bytes", "topic_for_key"]
