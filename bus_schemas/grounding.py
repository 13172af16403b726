"""Grounding queries: "which things in the home does this noun phrase name?" (DESIGN.md agent table).

The ``grounding`` agent answers ``grounding/ground`` from the map ``world`` serves and the latest
``world/state``: every candidate entity of the phrase, ranked, with the value of each spatial
relation the phrase states (seed-spatial §6, §7.2.2, Table 7.1). The dialogue grounds the same
way in process, from the scene it keeps; this service is for everyone else (operator tools,
other front ends, tests).
"""
from __future__ import annotations

import msgspec

from bus_schemas._base import Message, Service


class GroundRequest(Message, frozen=True):
    text: str  # one noun phrase, e.g. "the cup by the sink"
    request_id: str = ""
    robot_pose: tuple[float, float, float] | None = None  # m, m, rad; else where world says the robot is
    speaker_position: tuple[float, float] | None = None  # m; where the speaker ("me") is, else where world says


class FieldScore(msgspec.Struct, frozen=True, kw_only=True):
    ssr: str  # the static relation, e.g. "near", "on", "in"
    reference: tuple[str, ...]  # the entity ids it is relative to
    value: float  # the relation's field at the candidate, 0..1


class GroundCandidate(msgspec.Struct, frozen=True, kw_only=True):
    id: str
    name: str  # how the map names it
    kind: str  # room | static | mobile | person
    score: float  # product of the field values (1.0 when the phrase states no relation)
    fields: tuple[FieldScore, ...] = ()


class GroundReply(Message, frozen=True):
    text: str
    request_id: str = ""
    candidates: tuple[GroundCandidate, ...] = ()  # best first
    best: str | None = None  # the one entity the phrase names, when it names exactly one
    flags: tuple[str, ...] = ()  # no_ground | low_probable_ground | multiple_ground | ...
    map_name: str = ""
    map_revision: str = ""  # the map the answer was grounded in
    error: str = ""  # why nothing was grounded (no map yet, not a noun phrase); one sentence


GROUND = Service("grounding", "ground", GroundRequest, GroundReply,
                 "candidate entities of a noun phrase, with field scores")
