"""A seed run with the agents split over three OS processes talking Zenoh on loopback.

A = world + action (listens), B = grounding + dialogue, C = planning (both connect as clients);
this test process drives the script through ``agents.systems.scenario.run_script`` over its own
``ZenohBus`` with a ``WallClock`` of the same speed, and checks the same outcome as the in-process
run from a ``world/state`` message. A second test SIGKILLs the planning process mid-task.
"""
from __future__ import annotations

import asyncio

import pytest

from bus_schemas import dialogue as D
from bus_schemas import planning as P
from bus_schemas import world as W
from agents.tools.bench.home import AGENTS, Cluster, final_from_state, wait_alive
from agents.runtime.clock import WallClock
from agents.systems.scenario import run_script

from .conftest import check_outcome, scenario

pytestmark = [pytest.mark.zenoh, pytest.mark.slow]

SPEED = 8.0  # clock seconds per wall second in every process


async def _fresh_state(states, timeout_s: float = 10.0) -> W.WorldState:
    """The next world state published from now on (the world publishes at 10 Hz of clock time)."""
    while states.receive_nowait() is not None:
        pass
    return (await asyncio.wait_for(states.receive(), timeout_s)).msg


@pytest.mark.timeout(180)
async def test_table_9_4_run_3_across_three_processes():
    sc = scenario("t9_4_run3")
    cluster = Cluster(map=sc.map, speed=SPEED, start=sc.start, holding=sc.holding)
    bus = None
    try:
        cluster.start_all()
        bus = cluster.bus()
        seen = await wait_alive(bus, timeout_s=60)
        assert AGENTS <= seen
        states = bus.subscribe(W.WORLD_STATE)
        turns = await run_script(bus, WallClock(SPEED), sc.lines, task_timeout_s=120.0)
        final = final_from_state(await _fresh_state(states), turns)
        assert {p.poll() for p in cluster.procs.values()} == {None}  # nobody crashed
        check_outcome(sc, {"turns": turns, "final": final})
    finally:
        if bus is not None:
            await bus.close()
        cluster.close()


KILL_TASK_TIMEOUT_S = 10.0  # the script driver's bound on one task, wall seconds
_KILLED: list = []  # the kill run's observations, shared by the two tests below (plain data)


async def _kill_planner_mid_task(task_timeout_s: float = KILL_TASK_TIMEOUT_S):
    """Start 'Go to the room by the entryway', SIGKILL planning once the drive runs; return what was seen."""
    if _KILLED:
        return _KILLED[0]
    sc = scenario("t8_2_run1")
    cluster = Cluster(map=sc.map, speed=4.0)
    bus = None
    try:
        cluster.start_all()
        bus = cluster.bus()
        await wait_alive(bus, timeout_s=60)
        watch = bus.watch_liveliness("*", history=False)
        statuses = bus.subscribe(P.TASK_STATUS)
        states = bus.subscribe(W.WORLD_STATE)
        loop = asyncio.get_running_loop()
        driver = asyncio.ensure_future(run_script(bus, WallClock(4.0), sc.lines, task_timeout_s=task_timeout_s))

        async def running():
            async for s in statuses:
                if s.msg.status == "running":
                    return
        await asyncio.wait_for(running(), 30)
        cluster.kill("C")
        t_kill = loop.time()

        async def gone():
            async for ev in watch:
                if ev.agent == "planning" and not ev.alive:
                    return loop.time() - t_kill
        noticed_s = await asyncio.wait_for(gone(), 30)
        turns = await asyncio.wait_for(driver, task_timeout_s + 30)
        t_done = loop.time() - t_kill
        # the others keep running: alive, the world still ticks, dialogue still answers
        alive = await wait_alive(bus, ("world", "action", "grounding", "dialogue"), timeout_s=60)
        state = await _fresh_state(states)
        interps = bus.subscribe(D.INTERPRETATION)
        bus.publish(D.UTTERANCE, D.UtteranceEvent(text="Go to the kitchen", speaker="user"))
        answer = (await asyncio.wait_for(interps.receive(), 10)).msg
        procs = {k: p.poll() for k, p in cluster.procs.items()}
        _KILLED.append((turns, noticed_s, t_done, alive, state, answer, procs))
        return _KILLED[0]
    finally:
        if bus is not None:
            await bus.close()
        cluster.close()


@pytest.mark.timeout(180)
async def test_killing_the_planner_mid_task_leaves_the_others_running_and_the_task_failed():
    turns, noticed_s, t_done, alive, state, answer, procs = await _kill_planner_mid_task()
    assert noticed_s < 10.0  # from the closed link, not from zenoh's 10 s lease running out
    assert procs["A"] is None and procs["B"] is None and procs["C"] == -9
    assert set(alive) >= {"world", "action", "grounding", "dialogue"} and "planning" not in alive
    assert state.robot.room is not None  # the world still publishes
    assert answer.utterance == "Go to the kitchen" and answer.instructions  # dialogue still interprets
    (task,) = turns[0]["tasks"]
    assert task["status"] == "failed"  # bounded: the driver's task timeout at worst, never a hang
    assert t_done < KILL_TASK_TIMEOUT_S + 5.0


@pytest.mark.timeout(180)
async def test_a_dead_planner_is_reported_by_the_system_not_by_the_drivers_timeout():
    turns, *_ = await _kill_planner_mid_task()
    (task,) = turns[0]["tasks"]
    assert task["status"] == "failed" and task["reason"] != "no report before the timeout"
    assert any("plan" in s.lower() for s in turns[0]["said"][1:]), turns[0]["said"]
