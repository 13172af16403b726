"""Recordings of older runs still read: moved types resolve by their old names, and messages recorded
before the turn protocol (an int ``turn``, no ``turn_id``) decode with an empty turn id."""
from __future__ import annotations

import msgspec

from bus_schemas import action, dialogue, planning
from agents.tools.recording.schemas import resolve_type


def test_body_commands_recorded_under_their_old_modules_resolve_to_the_action_schemas():
    assert resolve_type("bus_schemas.world.VelocityCmd") is action.VelocityCmd
    assert resolve_type("bus_schemas.world.ArmCmd") is action.ArmCmd
    assert resolve_type("bus_schemas.planning.ActionResult") is action.ActionResult
    assert resolve_type("bus_schemas.action.FaceCmd") is action.FaceCmd


def test_turn_messages_recorded_before_turn_ids_decode():
    old_status = msgspec.msgpack.encode({"type": "TaskStatus", "turn": 3, "index": 0, "status": "succeeded",
                                         "reason": None, "final": True})
    got = msgspec.msgpack.decode(old_status, type=planning.TaskStatus)
    assert (got.turn_id, got.index, got.status, got.cause, got.final) == ("", 0, "succeeded", "", True)
    old_reply = msgspec.msgpack.encode({"type": "SpokenReply", "turn": 3, "text": "Done.", "kind": "report"})
    assert msgspec.msgpack.decode(old_reply, type=dialogue.SpokenReply).turn_id == ""
