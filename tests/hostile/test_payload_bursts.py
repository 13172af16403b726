"""Bursts of deeply nested, huge and malformed payloads on every key an agent listens to, from a
client written against zenoh and msgpack only: afterwards valid utterances are still answered
within 1 s, no agent restarted, and every agent's system/status counts what it dropped."""
from __future__ import annotations

import random
import time

import pytest

from .conftest import AGENTS
from .wire import burst, documented_keys, drain, wait_for

pytestmark = [pytest.mark.zenoh, pytest.mark.slow]
ANSWER_S = 1.0


def ask(client, interpretations, text: str, timeout: float) -> float:
    """Say ``text``; seconds until the dialogue's interpretation of it arrives."""
    t0 = time.monotonic()
    client.put("dialogue/utterance", client.utterance(text))
    _, t1 = wait_for(interpretations, lambda m: m.get("type") == "Interpretation" and m.get("utterance") == text,
                     timeout)
    return t1 - t0


def latest_status(statuses, agents: set[str], timeout: float = 15.0) -> dict[str, dict]:
    """Each agent's next system/status report (those already queued are stale)."""
    drain(statuses)
    got: dict[str, dict] = {}
    deadline = time.monotonic() + timeout
    while not agents <= set(got):
        msg, _ = wait_for(statuses, lambda m: m.get("type") == "AgentStatus", max(0.1, deadline - time.monotonic()))
        got[msg["agent"]] = msg
    return got


def test_every_input_key_takes_bursts_and_utterances_are_still_answered_within_a_second(robot, client):
    endpoint, home, procs = robot
    interpretations = client.subscribe("dialogue/interpretation")
    statuses = client.subscribe("system/status")
    ask(client, interpretations, "go to the kitchen", timeout=60)  # the first one loads the scene
    warm = ask(client, interpretations, "go to the bedroom", timeout=10)

    inputs = [d for d in documented_keys() if d.listeners]
    assert {"dialogue/utterance", "world/camera", "action/drive", "coach/button", "speech/say",
            "planning/action_request", "world/state", "database/record"} <= {d.key for d in inputs}
    rng = random.Random(18)
    sent = 0
    for doc in inputs:
        for payload in burst(doc, client, rng):
            client.put(doc.key, payload)
            sent += 1
    client.put("dialogue/utterance", client.utterance("x" * (10 * 1024 * 1024)))  # one 10 MB utterance
    latencies = [ask(client, interpretations, text, timeout=10)
                 for text in ("go to the living room", "go to the kitchen", "go to the hallway")]
    print(f"{sent} hostile payloads on {len(inputs)} keys; answer before {warm:.3f} s, after "
          + ", ".join(f"{x:.3f}" for x in latencies) + " s")
    assert max(latencies) <= ANSWER_S, latencies

    assert all(p.poll() is None for p in procs.procs.values()), "a process died"
    reports = latest_status(statuses, AGENTS)
    assert all(r["restarts"] == 0 for r in reports.values()), {a: r["restarts"] for a, r in reports.items()}
    utt = f"hearth/{home}/dialogue/utterance"
    drops = reports["dialogue"]["drops"]
    assert drops.get(f"oversize {utt}", 0) >= 3 and drops.get(f"decode_error {utt}", 0) >= 20, drops
    camera = reports["perception"]["drops"]
    assert camera.get(f"oversize hearth/{home}/world/camera", 0) >= 2, camera
    for doc in inputs:  # every listener of every key counted the burst it could not use
        for agent in set(doc.listeners) & AGENTS:  # the agents this system runs
            counted = sum(n for what, n in reports[agent]["drops"].items() if what.endswith(f"/{doc.key}"))
            assert counted >= 10, (agent, doc.key, reports[agent]["drops"])
    drain(interpretations)
