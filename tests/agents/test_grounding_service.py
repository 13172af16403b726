"""``grounding/ground`` answers a noun phrase with its candidate entities and their field scores,
grounded in the map world serves and where world says things are — on the in-memory bus and over Zenoh."""
from __future__ import annotations

import pytest

from bus_schemas import grounding as G
from bus_schemas import world as W
from agents.grounding import GroundingAgent
from agents.runtime.clock import run_virtual
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus
from agents.runtime.runner import Runner
from agents.world import WorldAgent, WorldAgentConfig
from world2d.layout import read_map_text


def ask(*requests, map_name="home", load=None):
    async def main(clock):
        async with Harness(MemoryBus("ground"), clock) as h:
            await h.start(WorldAgent(h.bus, clock, WorldAgentConfig(map=map_name)), GroundingAgent(h.bus, clock))
            await h.wait_for(W.WORLD_STATE, timeout_s=5.0)
            out = [await h.bus.request(G.GROUND, r) for r in requests]
            if load is not None:
                assert (await h.bus.request(W.LOAD_MAP, W.LoadMapRequest(toml=read_map_text(load)[0]))).ok
                await h.wait_for(W.WORLD_STATE, lambda s: s.map_name == load, timeout_s=5.0)
                out += [await h.bus.request(G.GROUND, r) for r in requests]
            return out

    return run_virtual(main)


def test_a_relation_picks_the_cup_by_the_kitchen_sink_and_says_how_well_each_fits():
    (r,) = ask(G.GroundRequest(text="the cup by the sink", request_id="q1"))
    assert r.request_id == "q1" and r.best == "C1" and r.flags == () and r.map_name == "home"
    assert [c.id for c in r.candidates] == ["C1", "C2"]
    c1, c2 = r.candidates
    assert c1.score > 0.5 > 1e-6 > c2.score  # C1 stands by the kitchen sink, C2 is in another room
    assert {f.reference for f in c1.fields} == {("F-ksink",), ("F-bsink",)}  # "the sink": both sinks tried
    assert all(f.ssr == "near" for f in c1.fields) and c1.score == max(f.value for f in c1.fields)
    assert (c1.name, c1.kind) == ("cup", "mobile")


def test_an_ambiguous_phrase_lists_every_candidate_and_flags_it():
    (r,) = ask(G.GroundRequest(text="the book"))
    assert r.best is None and "multiple_ground" in r.flags
    assert sorted(c.id for c in r.candidates) == ["BK1", "BK2"] and all(c.fields == () for c in r.candidates)


def test_words_that_name_nothing_get_a_flag_and_a_sentence_not_an_error_reply():
    unknown, sentence = ask(G.GroundRequest(text="the xylophone"), G.GroundRequest(text="go to the kitchen now"))
    assert unknown.candidates == () and "no_ground" in unknown.flags and unknown.error == ""
    assert sentence.candidates == () and "name of a thing" in sentence.error


def test_the_speakers_position_given_with_the_query_is_where_me_is():
    near_couch = (4.5, 3.3)  # beside the couch, far from the kitchen
    default, moved = ask(G.GroundRequest(text="the cup near me"),
                         G.GroundRequest(text="the cup near me", speaker_position=near_couch))
    by_id = {c.id: c.score for c in moved.candidates}
    assert {c.id: c.score for c in default.candidates} != by_id
    assert [f.reference for f in moved.candidates[0].fields] == [("user",)]


def test_after_world_loads_another_map_grounding_answers_in_it():
    before, after = ask(G.GroundRequest(text="the whiteboard"), load="lab")
    assert before.map_name == "home" and before.candidates == ()
    assert after.map_name == "lab" and after.best == "F-whiteboard"


@pytest.mark.zenoh
async def test_grounding_over_zenoh(home):
    from agents.runtime.ports import free_port
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    port = free_port()
    served = ZenohBus(home, zenoh_config(listen=[f"tcp/127.0.0.1:{port}"]))
    asker = ZenohBus(home, zenoh_config(connect=[f"tcp/127.0.0.1:{port}"]))
    try:
        async with Runner(served) as runner:
            await runner.start(WorldAgent(served, None, WorldAgentConfig(map="home")), GroundingAgent(served))
            state = asker.subscribe(W.WORLD_STATE)
            await state.receive()  # world's states reach the other session: the route is up
            reply = await asker.request(G.GROUND, G.GroundRequest(text="the cup by the sink"), timeout=10.0)
            state.close()
        assert reply.best == "C1" and reply.candidates[0].fields
    finally:
        await asker.close()
        await served.close()
