"""Replays from a client written against zenoh and msgpack only: a captured utterance sent again is
not executed twice, nor one without a header, nor one stamped far behind its sender's stream;
each is counted in the dialogue's system/status."""
from __future__ import annotations

import time

import msgpack
import pytest

from .wire import drain, wait_for

pytestmark = [pytest.mark.zenoh, pytest.mark.slow]


def heard(q, text: str, timeout: float):
    return wait_for(q, lambda m: m.get("type") == "Interpretation" and m.get("utterance") == text, timeout)[0]


def test_a_replayed_utterance_is_not_executed_twice(robot, client):
    endpoint, home, _ = robot
    interpretations = client.subscribe("dialogue/interpretation")
    instructions = client.subscribe("dialogue/instructions")
    statuses = client.subscribe("system/status")
    capture = client.utterance("go to the kitchen")
    client.put("dialogue/utterance", capture)
    first = heard(interpretations, "go to the kitchen", 60)
    assert first["instructions"], "the utterance is a command the robot carries out"
    for _ in range(3):  # the same bytes again: same (source, epoch, seq)
        client.put("dialogue/utterance", capture)
    # no header at all, and a fresh seq whose stamp lies 100 s behind this sender's stream
    client.put("dialogue/utterance", msgpack.packb({"type": "UtteranceEvent", "text": "go to the bathroom"}))
    client.put("dialogue/utterance", client.utterance("go to the hallway", stamp=time.monotonic() - 100.0))
    # a sentinel sent after all of them: once it is answered, the others would have been too
    client.put("dialogue/utterance", client.utterance("go to the bedroom"))
    heard(interpretations, "go to the bedroom", 10)
    said = [m["utterance"] for m in drain(interpretations)]
    assert "go to the kitchen" not in said and "go to the bathroom" not in said and "go to the hallway" not in said
    planned = [m for m in drain(instructions) if m.get("utterance") == "go to the kitchen"]
    assert len(planned) == 1, planned

    drain(statuses)
    status, _ = wait_for(statuses, lambda m: m.get("agent") == "dialogue", 15)
    key = f"hearth/{home}/dialogue/utterance"
    drops = status["drops"]
    assert drops.get(f"repeat {key}", 0) >= 3 and drops.get(f"unstamped {key}", 0) >= 1 \
        and drops.get(f"stale {key}", 0) >= 1, drops
