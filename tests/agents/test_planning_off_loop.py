"""Planning computes off the event loop: dialogue interprets an utterance while a plan is computed.

The plan is made slow honestly: the planner's search is held in its worker thread until the test has
seen the second utterance interpreted. Were the plan computed on the loop the agents share, the loop
would be stuck in it and no interpretation could arrive before the plan is released.
"""
from __future__ import annotations

import asyncio
import threading

from bus_schemas import dialogue as D
from bus_schemas import planning as P
from agents.runtime.clock import run_virtual
from agents.runtime.memory_bus import MemoryBus
from agents.runtime.runner import Runner
from agents.systems.home import HomeOptions, home_agents

HOLD_S = 60.0  # the longest the first plan is held: far above the interpretation's time on a loaded box


class HeldPlanner:
    """Wraps the planner's search: the first call waits in its thread until ``release()``."""

    def __init__(self, real, loop: asyncio.AbstractEventLoop):
        self.real, self.loop = real, loop
        self.entered = asyncio.Event()  # set on the loop when the first search started
        self._release = threading.Event()
        self.held_to_the_end = False  # the search waited HOLD_S without being released
        self.calls = 0

    def __call__(self, *args, **kw):
        self.calls += 1
        if self.calls == 1:
            assert threading.current_thread() is not threading.main_thread(), "the plan runs on the loop's thread"
            self.loop.call_soon_threadsafe(self.entered.set)
            self.held_to_the_end = not self._release.wait(HOLD_S)
        return self.real(*args, **kw)

    def release(self) -> None:
        self._release.set()


async def _interpreted_while_planning(clock, monkeypatch) -> dict:
    import agents.planning as planning

    held = HeldPlanner(planning.plan_instruction, asyncio.get_running_loop())
    monkeypatch.setattr(planning, "plan_instruction", held)
    bus = MemoryBus("offloop")
    interps, plans = bus.subscribe(D.INTERPRETATION), bus.subscribe(P.PLAN)
    try:
        async with Runner(bus, clock) as runner:
            await runner.start(*home_agents(bus, clock, HomeOptions(home="offloop")))
            bus.publish(D.UTTERANCE, D.UtteranceEvent(text="go to the kitchen"))
            await asyncio.wait_for(held.entered.wait(), 60)
            t_entered = clock.now()
            bus.publish(D.UTTERANCE, D.UtteranceEvent(text="go to the bedroom"))
            while (got := await asyncio.wait_for(interps.receive(), 60)).msg.utterance != "go to the bedroom":
                pass
            t_interpreted = clock.now()
            planned_before = plans.receive_nowait()  # what planning had published by then
            held.release()
            first = await asyncio.wait_for(plans.receive(), 60)
            t_planned = clock.now()
        return {"second": got.msg, "planned_before": planned_before, "first_plan": first.msg,
                "held_to_the_end": held.held_to_the_end, "times": (t_entered, t_interpreted, t_planned)}
    finally:
        held.release()
        await bus.close()


async def test_dialogue_interprets_an_utterance_while_a_plan_is_computed(monkeypatch):
    from agents.runtime.clock import WallClock

    r = await _interpreted_while_planning(WallClock(), monkeypatch)
    assert r["second"].instructions and r["second"].instructions[0].reference  # understood, not an error reply
    assert r["planned_before"] is None  # the first plan was still being computed
    assert r["first_plan"].instruction.text == "go to the kitchen" and r["first_plan"].steps
    assert not r["held_to_the_end"]


def test_on_the_virtual_clock_too_and_time_stands_still_while_the_plan_computes(monkeypatch):
    r = run_virtual(lambda clock: _interpreted_while_planning(clock, monkeypatch))
    assert r["planned_before"] is None and r["second"].instructions
    assert r["first_plan"].instruction.text == "go to the kitchen" and not r["held_to_the_end"]
    t_entered, t_interpreted, t_planned = r["times"]
    # the world ticks on its own timer, yet no simulated time passed while the search was held
    assert t_entered == t_interpreted == t_planned


def test_a_home_run_with_plans_computed_in_threads_is_the_same_twice():
    from agents.systems.home import run_home

    lines = ["go to the kitchen", "go to the bedroom and then go to the living room"]
    a, b = run_home(lines), run_home(lines)
    assert [t["status"] for t in a["final"]["tasks"]][:2] == ["succeeded"] * 2  # (the shoes block the third)
    assert a == b  # plans, times and the final world: the threads' timing does not show
