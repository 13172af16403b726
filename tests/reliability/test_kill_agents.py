"""SIGKILL an agent process mid-task, with Zenoh across processes under the supervisor of
``hearth up``.

Layout (``agents.tools.deploy.supervisor.Supervisor``, run in this test's loop): a router process
that also hosts ``world`` and ``grounding``, and one process each for ``action``, ``planning``
and ``dialogue``, all clients of the router, clocks at ×8. This test's own Zenoh client says
utterances and watches task statuses and liveliness.

1. ``action`` is killed while it drives a task: liveliness reports it within a second, the
   supervisor restarts it, the dialogue (which watches the executors' tokens) cancels, planning
   ends the task within 2 s — long before its step timeout — the user is told, and the next
   utterance's task succeeds.
2. ``planning`` is killed while it supervises a task: liveliness reports it within a second, the
   supervisor restarts it, the dialogue tells the user the plan was lost, and the next
   utterance's task succeeds.
Every wait is bounded; the supervisor stops every process in ``finally``.
"""
from __future__ import annotations

import asyncio
import os
import signal

import pytest

from bus_schemas import dialogue as D
from bus_schemas import planning as P
from agents.tools.deploy.layout import load_layout
from agents.tools.deploy.supervisor import Supervisor
from agents.runtime.turns import mint_turn_id
from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

from .conftest import DEPLOY, free_port, unique_home

pytestmark = [pytest.mark.zenoh, pytest.mark.slow]
SPEED = 8.0
STEP_TIMEOUT_S = 40.0  # clock seconds (5 s wall): planning's own bound on one action result
LAYOUT = """
[layout]
name = "kill-test"
[bus]
listen = ["tcp/127.0.0.1:{port}"]
connect = ["tcp/127.0.0.1:{port}"]
router_config = "{deploy}/zenoh/router.json5"
client_config = "{deploy}/zenoh/client.json5"
[supervisor]
backoff_initial_s = 0.1
backoff_max_s = 1.0
stop_timeout_s = 2.0
[[process]]
name = "router"
router = true
agents = ["world", "grounding"]
speed = {speed}
[[process]]
name = "action"
agents = ["action"]
speed = {speed}
[[process]]
name = "planning"
agents = ["planning"]
speed = {speed}
config = {{ planning = {{ step_timeout_s = {step} }} }}
[[process]]
name = "dialogue"
agents = ["dialogue"]
speed = {speed}
"""
AGENTS = {"world", "grounding", "action", "planning", "dialogue"}
OBSERVED: dict = {}  # the one cluster run's observations, read by the tests below


class Driver:
    """Says utterances and follows their tasks over the test's own Zenoh client."""

    def __init__(self, bus: ZenohBus):
        self.bus = bus
        self.interps = bus.subscribe(D.INTERPRETATION)
        self.statuses = bus.subscribe(P.TASK_STATUS)
        self.replies = bus.subscribe(D.REPLY)
        self.watch = bus.watch_liveliness("*")
        self.finals: dict[str, P.TaskStatus] = {}
        self.final_at: dict[str, float] = {}  # loop time each final status arrived
        self.said: list[str] = []
        self.running: set[str] = set()
        self._changed = asyncio.Event()
        self._pumps = [asyncio.ensure_future(self._pump_status()), asyncio.ensure_future(self._pump_replies())]

    async def _pump_status(self) -> None:
        async for s in self.statuses:
            m = s.msg
            if m.status == "running":
                self.running.add(m.turn_id)
            if m.final and m.turn_id not in self.finals:
                self.finals[m.turn_id] = m
                self.final_at[m.turn_id] = asyncio.get_running_loop().time()
            self._changed.set()

    async def _pump_replies(self) -> None:
        async for s in self.replies:
            self.said.append(s.msg.text)

    async def until(self, cond, timeout: float) -> None:
        async def loop():
            while not cond():
                self._changed.clear()
                await self._changed.wait()
        await asyncio.wait_for(loop(), timeout)

    async def say(self, text: str) -> str:
        """Publish an utterance; return its turn id once the dialogue has interpreted it."""
        turn_id = mint_turn_id("test")
        self.bus.publish(D.UTTERANCE, D.UtteranceEvent(text=text, turn_id=turn_id))
        while True:
            m = (await asyncio.wait_for(self.interps.receive(), 30)).msg
            if m.turn_id == turn_id:
                assert m.instructions, m
                return m.turn_id

    async def liveliness(self, agent: str, alive: bool, timeout: float) -> None:
        async def loop():
            async for ev in self.watch:
                if ev.agent == agent and ev.alive is alive:
                    return
        await asyncio.wait_for(loop(), timeout)

    async def close(self) -> None:
        for p in self._pumps:
            p.cancel()
        await asyncio.gather(*self._pumps, return_exceptions=True)


async def _kill_mid_task(driver: Driver, sup: Supervisor, process: str, events: asyncio.Queue, text: str,
                         then: str) -> dict:
    loop = asyncio.get_running_loop()
    turn = await driver.say(text)
    await driver.until(lambda: turn in driver.running, 30)
    n_said = len(driver.said)
    pid = next(ev["pid"] for ev in reversed(sup.events) if ev["event"] == "started" and ev["process"] == process)
    while not events.empty():  # only events after the kill count below
        events.get_nowait()
    os.kill(pid, signal.SIGKILL)
    t_kill = loop.time()
    await driver.liveliness(process, False, 5)
    noticed_s = loop.time() - t_kill

    async def restarted():
        while True:
            ev = await events.get()
            if ev["event"] == "started" and ev["process"] == process:
                return ev
    again = await asyncio.wait_for(restarted(), 10)
    await driver.liveliness(process, True, 20)
    back_s = loop.time() - t_kill
    try:
        await driver.until(lambda: turn in driver.finals, 3.0)  # a dead planner sends none
    except TimeoutError:
        pass
    final = driver.finals.get(turn)
    final_s = driver.final_at[turn] - t_kill if final is not None else None
    try:  # the spoken report of the loss, if one comes
        await driver.until(lambda: len(driver.said) > n_said, 2.0)
    except TimeoutError:
        pass
    reports = [t for t in driver.said[n_said:]]
    # the system serves again: the next task is planned, driven and done
    turn2 = await driver.say(then)
    await driver.until(lambda: turn2 in driver.finals, 60)
    return {"noticed_s": noticed_s, "restart": again, "back_s": back_s, "final": final, "final_s": final_s,
            "next": driver.finals[turn2], "old_pid": pid,
            "reports": reports, "next_path": driver.finals[turn2].path}


async def _run_cluster(tmp_path) -> dict:
    if OBSERVED:
        return OBSERVED
    port = free_port()
    layout_file = tmp_path / "kill.toml"
    layout_file.write_text(LAYOUT.format(port=port, deploy=DEPLOY, speed=SPEED, step=STEP_TIMEOUT_S))
    home = unique_home("kill")
    events: asyncio.Queue = asyncio.Queue()
    sup = Supervisor(load_layout(layout_file), home=home, on_event=events.put_nowait)
    stop = asyncio.Event()
    runner = asyncio.ensure_future(sup.run(stop))
    bus = driver = None
    try:
        while True:
            ev = await asyncio.wait_for(events.get(), 30)
            if ev["event"] == "router_ready":
                break
        bus = ZenohBus(home, zenoh_config(mode="client", connect=[f"tcp/127.0.0.1:{port}"],
                                          config_file=str(DEPLOY / "zenoh" / "client.json5")))
        driver = Driver(bus)
        seen: set[str] = set()

        async def all_alive():
            async for ev in driver.watch:
                seen.add(ev.agent) if ev.alive else seen.discard(ev.agent)
                if AGENTS <= seen:
                    return
        await asyncio.wait_for(all_alive(), 60)
        OBSERVED["action"] = await _kill_mid_task(driver, sup, "action", events, "Go to the kitchen",
                                                  then="Go to the bedroom")
        OBSERVED["planning"] = await _kill_mid_task(driver, sup, "planning", events, "Go to the kitchen",
                                                    then="Go to the dining room")
        OBSERVED["said"] = list(driver.said)
        return OBSERVED
    finally:
        if driver is not None:
            await driver.close()
        if bus is not None:
            await bus.close()
        stop.set()
        rc = await asyncio.wait_for(runner, 15)
        OBSERVED.setdefault("supervisor_rc", rc)


@pytest.mark.timeout(150)
async def test_a_killed_action_agent_is_seen_restarted_its_task_ends_and_the_next_task_succeeds(tmp_path):
    r = (await _run_cluster(tmp_path))["action"]
    print(f"action killed: noticed after {r['noticed_s'] * 1000:.0f} ms, serving again after {r['back_s']:.2f} s, "
          f"task {r['final'].status if r['final'] else None} after {r['final_s']} s; said {r['reports']}")
    assert r["noticed_s"] < 1.0
    assert r["restart"]["pid"] != r["old_pid"] and r["restart"]["restarts"] >= 1
    # the dialogue watches the executors' liveliness: it cancels, planning ends the task, the user is told
    assert r["final"] is not None and r["final"].status in ("canceled", "failed")
    assert r["final_s"] < 2.0, "ended by liveliness, long before planning's step timeout"
    assert any("can't move" in t for t in r["reports"]), r["reports"]
    assert r["next"].status == "succeeded" and len(r["next_path"]) >= 2, "the restarted body drove a path"


@pytest.mark.timeout(150)
async def test_a_killed_planning_agent_is_seen_restarted_the_user_is_told_and_the_next_task_succeeds(tmp_path):
    r = (await _run_cluster(tmp_path))["planning"]
    print(f"planning killed: noticed after {r['noticed_s'] * 1000:.0f} ms, serving again after {r['back_s']:.2f} s;"
          f" said {r['reports']}")
    assert r["noticed_s"] < 1.0
    assert r["restart"]["pid"] != r["old_pid"]
    assert any("lost my plan" in t for t in r["reports"]), r["reports"]
    assert r["next"].status == "succeeded" and len(r["next_path"]) >= 2, "the restarted planner drove a path"
