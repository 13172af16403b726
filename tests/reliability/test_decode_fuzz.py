"""Every typed key a real agent listens to, fuzzed on the live system.

The system is every real agent (world, grounding, dialogue, planning, action, coach, speech,
database, perception, user_sim, echo, and the inspector, which decodes every key by the registry)
on one ``MemoryBus`` with the virtual clock. Each hypothesis example sends a batch of payloads — random bytes, random msgpack, valid messages drawn from the
key's own type, and valid messages with one mutation (missing field, wrong type, unknown tag,
NaN/inf/huge values) — to subscribed keys and to the queryables, then asserts what survived:

* no agent task died (``AgentStats.restarts`` unchanged) and every agent answers its probe;
* the bus dropped exactly the undecodable payloads: per key, ``bus.stats.decode_errors`` grew by
  (undecodable payloads sent) × (subscriptions on the key), each subscription counted each once,
  and no bounded queue overflowed (so nothing else went missing);
* decodable but bad messages that a handler rejects are counted in ``AgentStats.handler_errors``,
  one logged ``agent.handler_error`` (with the key) per count, and never raised.
"""
from __future__ import annotations

import asyncio
import collections
import math

import pytest
import structlog
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bus_schemas import action as A
from bus_schemas import world as W
from bus_schemas.keys import REGISTRY, SERVICES
from agents.runtime.agent import Agent
from agents.runtime.keyexpr import intersects

from .probes import finite_pose, probe_all, stamped
from .strategies import decodes, payloads


def _typed_inputs() -> set[str]:
    """Keys some real agent subscribes to with its own type (the inspector takes the rest by "**")."""
    from agents.systems.registry import agent_class

    from .conftest import ALL_AGENTS

    return {expr.key for name in ALL_AGENTS for _, expr, _, _ in agent_class(name).handlers()
            if not isinstance(expr, str)}


TOPICS = [REGISTRY[k] for k in sorted(REGISTRY)]  # every message type on the bus
SERVED = [SERVICES[k] for k in sorted(SERVICES)]
SERVED_KEYS = {s.key for s in SERVED}
TARGETS = [("topic", t) for t in TOPICS] + [("service", s) for s in SERVED]


def test_the_fuzz_covers_every_registered_type_and_every_typed_input_of_every_agent():
    assert {t.key for t in TOPICS} == set(REGISTRY) >= _typed_inputs()
    assert _typed_inputs() >= {"action/drive", "world/state", "dialogue/utterance", "perception/arm_pose",
                               "database/record", "speech/say", "coach/button", "world/camera"}
    assert {s.key for s in SERVED} == {"grounding/ground", "world/map", "world/load_map", "database/history", "database/progress"}


def _target_payload(target):
    kind, t = target
    tp = t.type if kind == "topic" else t.request
    return st.tuples(st.just(target), payloads(tp, t.key))


BATCH = st.lists(st.sampled_from(TARGETS).flatmap(_target_payload), min_size=10, max_size=50)


def _rejected(bus, key: str) -> int:
    """Payloads the bus dropped on ``key`` before any handler: undecodable or over the size limit."""
    return bus.stats.decode_errors[key] + bus.stats.oversize[key]


def _subs_on(system_, key: str) -> list:
    return [s for s in system_.runner._subs if intersects(s.expr, key)]


async def _settle(system_, key: str, limit_s: float = 30.0) -> None:
    """Let every agent subscription on ``key`` take (and so decode) all it was sent."""
    subs = _subs_on(system_, key)
    t_end = system_.clock.now() + limit_s
    while any(s.statistics()["depth"] for s in subs):
        assert system_.clock.now() < t_end, f"{key}: a subscriber stopped taking messages"
        await system_.clock.sleep(0.01)


async def _fuzz(system_, batch) -> dict:
    bus, runner = system_.bus, system_.runner
    agents: dict[str, Agent] = system_.agents
    full = {t.key: bus.key(t) for _, t in TARGETS}
    subs_of = {k: _subs_on(system_, full[k]) for k in full}
    before = {
        "bus": {k: _rejected(bus, full[k]) for k in full},
        "sub": {id(s): (s.decode_errors + s.oversize, s.dropped) for s in runner._subs},
        "handler_errors": {n: a.stats.handler_errors for n, a in agents.items()},
        "restarts": {n: a.stats.restarts for n, a in agents.items()},
    }
    bad: collections.Counter = collections.Counter()
    kinds: collections.Counter = collections.Counter()
    with structlog.testing.capture_logs() as logs:
        for (kind, t), (pkind, payload) in batch:
            tp = t.type if kind == "topic" else t.request
            ok = decodes(tp, payload, t.key)
            if ok and t.key == "coach/start_session":
                # a well-formed start request is no fuzz: it runs a session of up to three hours on the
                # shared system, and the tests after this one could not start theirs
                continue
            bad[t.key] += not ok
            kinds[pkind, ok] += 1
            if kind == "topic":
                bus.publish_raw(t.key, payload, t.qos)
                await _settle(system_, full[t.key])
            else:
                replies = await bus.get(t.key, payload, timeout=5.0)
                if not ok:  # an undecodable request gets an error reply, not silence
                    assert replies and not replies[0].ok and "bad request" in replies[0].error
        answers = await probe_all(system_)
    handler_logs = [e for e in logs if e["event"] == "agent.handler_error"]
    return {"bad": bad, "kinds": kinds, "before": before, "subs_of": subs_of, "full": full,
            "answers": answers, "handler_logs": handler_logs,
            "bus_after": {k: _rejected(bus, full[k]) for k in full},
            "handler_errors": {n: a.stats.handler_errors for n, a in agents.items()},
            "restarts": {n: a.stats.restarts for n, a in agents.items()}}


@pytest.mark.agent_errors_expected  # hostile input: handlers reject it by raising, counted
@pytest.mark.slow  # seconds, not milliseconds: among the slowest tests of the quick selection
@settings(max_examples=12, deadline=None, suppress_health_check=list(HealthCheck))
@given(batch=BATCH)
def test_fuzzed_payloads_on_every_key_leave_every_agent_answering_and_are_counted(live, batch):
    r = live.call(lambda s: _fuzz(s, batch))
    before = r["before"]
    assert r["restarts"] == before["restarts"], "an agent task died and was restarted"
    for key, subs in r["subs_of"].items():
        n_bad = r["bad"][key]
        if key in SERVED_KEYS:
            assert r["bus_after"][key] - before["bus"][key] == n_bad, key
            continue
        assert subs, f"nobody subscribes to {key}"
        assert r["bus_after"][key] - before["bus"][key] == n_bad * len(subs), key
        for s in subs:
            errors0, dropped0 = before["sub"][id(s)]
            assert s.dropped == dropped0, (key, s.statistics())
            if s.topic is not None:  # a typed subscription: only this key's payloads
                assert s.decode_errors + s.oversize - errors0 == n_bad, (key, s.statistics())
    for s in {id(s): s for subs in r["subs_of"].values() for s in subs if s.topic is None}.values():
        matched = sum(r["bad"][k] for k, subs in r["subs_of"].items() if s in subs and k not in SERVED_KEYS)
        assert s.decode_errors + s.oversize - before["sub"][id(s)][0] == matched, s.statistics()  # "**"
    grew = {n: r["handler_errors"][n] - before["handler_errors"][n] for n in r["handler_errors"]}
    logged = collections.Counter(e["agent"] for e in r["handler_logs"])
    assert {n: g for n, g in grew.items() if g} == dict(logged), "each handler error is logged once"
    assert all(e.get("key") for e in r["handler_logs"])
    assert live.agents["inspector"].stats.restarts == 0
    assert set(r["answers"]) >= {"echo", "dialogue", "planning", "action", "world", "grounding", "database",
                                 "speech", "perception", "user_sim", "coach"}
    assert finite_pose(r["answers"]["world_state"])


async def _nan_drive(system_) -> tuple[int, int, list, W.WorldState]:
    world = system_.agents["world"]
    n0 = world.stats.handler_errors
    with structlog.testing.capture_logs() as logs:
        for v, w in ((math.nan, 0.0), (0.0, math.inf), (-math.inf, math.nan)):
            system_.bus.publish(A.DRIVE, stamped(A.VelocityCmd(v=v, omega=w), system_.clock))
        await _settle(system_, system_.bus.key(A.DRIVE))
        await system_.clock.sleep(0.5)
    states = system_.bus.subscribe(W.WORLD_STATE, maxsize=0)
    try:
        state = (await asyncio.wait_for(states.receive(), 5)).msg
    finally:
        states.close()
    return n0, world.stats.handler_errors, [e for e in logs if e["event"] == "agent.handler_error"], state


@pytest.mark.agent_errors_expected  # hostile input: handlers reject it by raising, counted
def test_nan_velocities_are_handler_errors_counted_and_logged_and_the_robot_stays_put(live):
    n0, n1, logs, state = live.call(_nan_drive)
    assert n1 - n0 == 3
    assert len(logs) == 3 and {e["key"] for e in logs} == {live.bus.key(A.DRIVE)}
    assert finite_pose(state)


async def _nan_arms_mid_session(system_) -> dict:
    from bus_schemas import coach as C
    from bus_schemas import perception as PER
    from bus_schemas import speech as SP
    from bus_schemas.perception import ArmAngles

    from .conftest import next_matching

    bus, clock, coach = system_.bus, system_.clock, system_.agents["coach"]
    sessions, says = bus.subscribe(C.SESSION, maxsize=0), bus.subscribe(SP.SAY, maxsize=0)
    try:
        bus.publish(C.START_SESSION, stamped(C.StartSessionCmd(user="Nancy", minutes=1.0, seed=5), clock))
        started = await next_matching(sessions, lambda m: m.kind == "started" and m.user == "Nancy", 120)
        await clock.sleep(5.0)
        errors0 = coach.stats.handler_errors
        for bad in (ArmAngles(math.nan, 0.0), ArmAngles(10.0, math.inf)):
            bus.publish(PER.ARM_POSE, stamped(PER.UserArmState(present=True, left=bad, right=ArmAngles(0.0, 0.0)),
                                              clock))
        await clock.sleep(1.0)
        errors = coach.stats.handler_errors - errors0
        ended = await next_matching(sessions, lambda m: m.kind == "ended" and m.session == started.session, 300)
        said_after = []
        while (s := says.receive_nowait()) is not None:
            said_after.append(s.msg.text)
        return {"errors": errors, "ended": ended, "said": said_after, "restarts": coach.stats.restarts}
    finally:
        sessions.close()
        says.close()


@pytest.mark.agent_errors_expected  # hostile input: handlers reject it by raising, counted
def test_a_nan_arm_pose_mid_session_is_a_handler_error_and_the_session_goes_on(live):
    """One NaN arm angle must not end the running session silently (``Observation`` would raise
    inside ``run_session``): ``CoachAgent.on_arm_pose`` reports it as a handler error and goes on."""
    r = live.call(_nan_arms_mid_session, timeout=120)
    assert r["errors"] == 2 and r["restarts"] == 0
    assert r["ended"].summary, "the session ran to its farewell and sent its summary"
    assert r["said"], "the coach kept talking after the bad messages"


async def _foreign_world_model(system_) -> list:
    import msgspec

    from bus_schemas import dialogue as D

    from .conftest import next_matching

    bus, clock = system_.bus, system_.clock
    replies = bus.subscribe(D.INTERPRETATION, maxsize=0)
    try:
        answers = []
        for holding in ("", "no-such-object"):
            state = {"type": "WorldState", "map_name": "", "robot": {"pose": [1.0, 1.0, 0.0], "holding": holding}}
            bus.publish_raw(W.WORLD_STATE.key, msgspec.msgpack.encode(state), W.WORLD_STATE.qos)
            text = f"go to the kitchen {holding}"
            bus.publish(D.UTTERANCE, stamped(D.UtteranceEvent(text=text), clock))
            answers.append(await next_matching(replies, lambda m, t=text: m.utterance == t, 30))
        return answers
    finally:
        replies.close()


def test_a_world_model_that_does_not_fit_the_map_still_gets_the_user_an_answer(live):
    """A world state holding an object the map does not have must not make the dialogue's utterance
    handler raise and leave the user with no answer: ``DialogueAgent.on_utterance`` says it cannot
    see the house."""
    for answer in live.call(_foreign_world_model):
        assert answer.reply


async def _superseded_before_it_started(system_) -> list:
    from bus_schemas import planning as P

    bus, clock = system_.bus, system_.clock
    results = bus.subscribe(A.RESULT, maxsize=0)
    try:
        bus.publish(P.ACTION_REQUEST, stamped(P.ActionRequest(request_id="first", step=P.PlanStep(
            kind="turn", goal=(0.0, 0.0, 3.0))), clock))
        bus.publish(P.ACTION_REQUEST, stamped(P.ActionRequest(request_id="second", step=P.PlanStep(kind="drive")),
                                              clock))
        await clock.sleep(2.0)
        got = []
        while (s := results.receive_nowait()) is not None:
            got.append(s.msg.request_id)
        return got
    finally:
        results.close()


def test_every_action_request_gets_a_result_even_when_superseded_at_once(live):
    # exactly one result each; the planner's own requests (a task an earlier test's utterance
    # started in the shared system) are not this test's
    got = live.call(_superseded_before_it_started)
    assert sorted(r for r in got if r in ("first", "second")) == ["first", "second"]
