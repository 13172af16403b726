"""``world`` owns the map: it serves it with a revision, other agents build their scene from it, a
map loaded into world reaches planning and dialogue, and agents that start before world wait for it."""
from __future__ import annotations

import asyncio

import msgspec
import pytest
import structlog

from bus_schemas import dialogue as D
from bus_schemas import planning as P
from bus_schemas import world as W
from bus_schemas.keys import MAP_MAX_BYTES, SERVICE_REPLY_MAX_BYTES, max_bytes
from agents.action import ActionAgent
from agents.dialogue import DialogueAgent
from agents.planning import PlanningAgent, PlanningConfig
from agents.runtime.bus import encode
from agents.runtime.clock import run_virtual
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus
from agents.world import WorldAgent, WorldAgentConfig, map_revision
from world2d.layout import MAPS_DIR, read_map_text


def test_every_shipped_map_fits_the_map_keys():
    biggest = max(MAPS_DIR.glob("*.toml"), key=lambda p: p.stat().st_size)
    text = biggest.read_text()
    load = encode(W.LoadMapRequest(toml=text, request_id="x" * 32))
    served = encode(W.WorldMap(name=biggest.stem, revision=map_revision(text), toml=text))
    assert max_bytes(W.LOAD_MAP.key) == MAP_MAX_BYTES and len(load) < MAP_MAX_BYTES // 4
    assert len(served) < SERVICE_REPLY_MAX_BYTES // 4


def test_the_revision_is_the_maps_text_not_a_counter():
    home, _ = read_map_text("home")
    lab, _ = read_map_text("lab")
    assert map_revision(home) == map_revision(home) != map_revision(lab)


def test_world_serves_its_map_and_names_the_revision_on_every_state():
    async def main(clock):
        async with Harness(MemoryBus("wm-serve"), clock) as h:
            await h.start(WorldAgent(h.bus, clock, WorldAgentConfig(map="lab")))
            served = await h.bus.request(W.MAP, W.MapRequest())
            states = [await h.wait_for(W.WORLD_STATE, timeout_s=5.0, after=i) for i in range(3)]
            return served, states

    served, states = run_virtual(main)
    assert served.name == "lab" and served.toml == read_map_text("lab")[0]
    assert {s.map_revision for s in states} == {served.revision}


def _say(h, text):
    h.publish(D.UTTERANCE, D.UtteranceEvent(text=text))


def _home_system(h, clock, map_name="home"):
    world = WorldAgent(h.bus, clock, WorldAgentConfig(map=map_name))
    return world, [world, DialogueAgent(h.bus, clock), PlanningAgent(h.bus, clock, PlanningConfig(field_images=False)),
                   ActionAgent(h.bus, clock)]


def test_a_map_loaded_into_world_is_the_one_planning_plans_and_dialogue_grounds_on():
    lab_text, _ = read_map_text("lab")

    async def main(clock):
        async with Harness(MemoryBus("wm-load"), clock) as h:
            world, agents = _home_system(h, clock, "home")
            await h.start(*agents)
            _say(h, "go to the pen")  # the home has no pen
            before = await h.wait_for(D.INTERPRETATION, timeout_s=30.0)
            reply = await h.bus.request(W.LOAD_MAP, W.LoadMapRequest(toml=lab_text))
            _say(h, "go to the pen")  # the lab's enclosure
            after = await h.wait_for(D.INTERPRETATION, lambda m: m.utterance == "go to the pen", timeout_s=30.0,
                                     after=1)
            status = await h.wait_for(P.TASK_STATUS, lambda m: m.turn_id == after.turn_id and m.final, timeout_s=600.0)
            return before, reply, after, status, world.world.snapshot()

    before, reply, after, status, snap = run_virtual(main)
    assert not any("pen" in i.reference for i in before.instructions)
    assert reply.ok and reply.name == "lab" and reply.revision == map_revision(lab_text)
    assert [(i.command, i.reference) for i in after.instructions] == [("robot_movement", ("pen",))]
    assert status.status == "succeeded", status.reason
    assert snap.robot.room == "pen"


def test_a_broken_map_is_refused_with_the_entry_and_the_old_one_stays():
    broken = read_map_text("lab")[0].replace('id = "pen"', 'id = "lab"')  # two rooms with one id

    async def main(clock):
        async with Harness(MemoryBus("wm-bad"), clock) as h:
            await h.start(WorldAgent(h.bus, clock, WorldAgentConfig(map="home")))
            old = await h.bus.request(W.MAP, W.MapRequest())
            reply = await h.bus.request(W.LOAD_MAP, W.LoadMapRequest(toml=broken))
            return old, reply, await h.bus.request(W.MAP, W.MapRequest())

    old, reply, now = run_virtual(main)
    assert not reply.ok and "lab" in reply.error and reply.revision == old.revision
    assert now == old


def test_agents_that_start_before_world_wait_for_it_and_say_so():
    async def main(clock):
        async with Harness(MemoryBus("wm-late"), clock) as h:
            world, agents = _home_system(h, clock)
            with structlog.testing.capture_logs() as logs:
                await h.start(*agents[1:])  # everyone but world
                _say(h, "go to the kitchen")
                early = await h.wait_for(D.INTERPRETATION, timeout_s=30.0)
                await h.start(world)
                await h.wait_for(W.WORLD_STATE, timeout_s=5.0)
                _say(h, "go to the kitchen")
                late = await h.wait_for(D.INTERPRETATION, timeout_s=30.0, after=1)
                status = await h.wait_for(P.TASK_STATUS, lambda m: m.turn_id == late.turn_id and m.final, timeout_s=600.0)
            return early, late, status, logs

    early, late, status, logs = run_virtual(main)
    assert early.instructions == () and "can't see the house" in early.reply
    assert late.instructions and status.status == "succeeded", status.reason
    waiting = {e["agent"] for e in logs if e["event"] == "world_map.waiting"}
    loaded = {e["agent"] for e in logs if e["event"] == "world_map.loaded"}
    assert {"dialogue", "planning"} <= waiting and {"dialogue", "planning", "action"} <= loaded
    assert not [e for e in logs if e["event"] in ("agent.handler_error", "agent.task_died")]


def test_no_agent_but_world_reads_a_map_file():
    """The map fields are gone from every other agent's config; nothing in agents/ but world loads one."""
    from pathlib import Path

    from agents.systems.registry import AGENTS, agent_class

    for name in AGENTS:
        cfg = getattr(agent_class(name), "Config", None)
        fields = {f.name for f in msgspec.structs.fields(cfg)} if cfg is not None else set()
        assert ("map" in fields) == (name == "world"), name
    root = Path(__file__).resolve().parents[2] / "agents"
    readers = sorted(str(p.relative_to(root)) for p in root.rglob("*.py") if p.parent.name != "cli"
                     and "tools" not in p.parts and "systems" not in p.parts
                     and any(w in p.read_text() for w in ("load_map(", "read_map_text(")))
    assert readers == ["world.py"]


@pytest.mark.zenoh
async def test_over_zenoh_agents_started_before_world_take_its_map_and_a_new_one(home):
    """Two sessions: dialogue, planning and action start first and wait; world joins later on the
    other session; a map loaded into it reaches them and they ground and plan on it."""
    from agents.runtime.ports import free_port
    from agents.runtime.runner import Runner
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    port = free_port()
    brain = ZenohBus(home, zenoh_config(listen=[f"tcp/127.0.0.1:{port}"]))
    body = ZenohBus(home, zenoh_config(connect=[f"tcp/127.0.0.1:{port}"]))
    lab_text, _ = read_map_text("lab")
    interps, plans = brain.subscribe(D.INTERPRETATION), brain.subscribe(P.PLAN)

    async def next_of(sub, pred, timeout=60.0):
        async def scan():
            while not pred(msg := (await sub.receive()).msg):
                pass
            return msg
        return await asyncio.wait_for(scan(), timeout)

    try:
        async with Runner(brain) as thinkers, Runner(body) as physics:
            dialogue = DialogueAgent(brain)
            planning = PlanningAgent(brain, None, PlanningConfig(field_images=False))
            await thinkers.start(dialogue, planning, ActionAgent(brain))
            await physics.start(WorldAgent(body, None, WorldAgentConfig(map="home")))
            reply = await body.request(W.LOAD_MAP, W.LoadMapRequest(toml=lab_text), timeout=10.0)
            assert reply.ok
            for _ in range(600):  # each agent takes the new map on a state tick
                if dialogue.world_map.revision == planning.world_map.revision == reply.revision:
                    break
                await asyncio.sleep(0.05)
            assert dialogue.world_map.revision == planning.world_map.revision == reply.revision
            brain.publish(D.UTTERANCE, D.UtteranceEvent(text="go to the pen", speaker="user"))
            interp = await next_of(interps, lambda m: m.utterance == "go to the pen")
            plan = await next_of(plans, lambda m: m.turn_id == interp.turn_id)
            brain.publish(P.CANCEL, P.CancelRequest(reason="test over"))
    finally:
        interps.close()
        plans.close()
        await body.close()
        await brain.close()
    assert [i.reference for i in interp.instructions] == [("pen",)]
    assert plan.instruction.reference == ("pen",) and plan.steps


def test_instructions_sent_while_world_is_away_fail_with_a_plain_sentence():
    """No world, no map: every step of the sequence is reported failed (cause ``cannot_plan``) with a
    sentence to say, and the planner itself keeps running (no handler error, which fails the test)."""
    go = D.Instruction(command="robot_movement", dsr="to", ssr="in", reference=("kitchen",))

    async def main(clock):
        async with Harness(MemoryBus("wm-nomap"), clock) as h:
            await h.start(PlanningAgent(h.bus, clock, PlanningConfig(field_images=False, world_timeout_s=2.0)))
            h.publish(P.INSTRUCTIONS, P.InstructionSequence(turn_id="t-away", utterance="go to the kitchen",
                                                            instructions=(go, go)))
            return [await h.wait_for(P.TASK_STATUS, lambda m, i=i: m.turn_id == "t-away" and m.final and m.index == i,
                                     timeout_s=60.0) for i in range(2)]

    statuses = run_virtual(main)
    assert [(s.index, s.status, s.cause) for s in statuses] == [(0, "failed", "cannot_plan"), (1, "failed", "cannot_plan")]
    assert all("layout of the house" in s.reason for s in statuses)
