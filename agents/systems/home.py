"""The household service robot as one system in one process (seed ch. 7-9; DESIGN.md ``hearth home``).

``run_home`` starts world, grounding, dialogue, planning and action on an in-memory bus with the
virtual clock (only world reads the map; the others take it from world), plays a script through ``agents.systems.scenario.run_script``, and returns the DESIGN.md
document ``{"turns": [...], "final": {...}}``.
"""
from __future__ import annotations

import contextlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from agents.runtime.clock import run_virtual
from agents.runtime.memory_bus import MemoryBus
from agents.runtime.runner import Runner


@dataclass(frozen=True)
class HomeOptions:
    map: str = "home"
    start: tuple[float, float, float] | None = None
    holding: str | None = None
    seed: int = 0
    home: str = "home1"
    rerun_save: str | None = None
    rerun_connect: str | None = None
    record: str | None = None


def home_agents(bus, clock, opts: HomeOptions) -> list:
    from agents.action import ActionAgent
    from agents.dialogue import DialogueAgent
    from agents.grounding import GroundingAgent
    from agents.planning import PlanningAgent
    from agents.world import WorldAgent, WorldAgentConfig

    agents = [
        WorldAgent(bus, clock, WorldAgentConfig(map=opts.map, start=opts.start, holding=opts.holding, seed=opts.seed)),
        GroundingAgent(bus, clock),
        DialogueAgent(bus, clock),
        PlanningAgent(bus, clock),
        ActionAgent(bus, clock),
    ]
    if opts.rerun_save or opts.rerun_connect:
        from agents.inspector import InspectorAgent, InspectorConfig

        agents.append(InspectorAgent(bus, clock, InspectorConfig(save=opts.rerun_save, connect=opts.rerun_connect)))
    return agents


def final_document(world_agent, turns: list[dict]) -> dict:
    final = world_agent.world.final_state()
    final["tasks"] = [t for turn in turns for t in turn["tasks"]]
    return {"turns": turns, "final": final}


async def play(bus, clock, lines: Sequence[str], opts: HomeOptions, say: Callable[[str], None]) -> dict:
    from agents.systems.scenario import run_script

    agents = home_agents(bus, clock, opts)
    async with contextlib.AsyncExitStack() as stack:
        if opts.record:
            from agents.tools.recording import record_bus

            await stack.enter_async_context(record_bus(bus, opts.record, clock))
        runner = await stack.enter_async_context(Runner(bus, clock))
        await runner.start(*agents)
        turns = await run_script(bus, clock, lines, say=say)
        return final_document(agents[0], turns)


def run_home(lines: Sequence[str], opts: HomeOptions = HomeOptions(), *, say: Callable[[str], None] = lambda s: None) -> dict:
    async def main(clock):
        bus = MemoryBus(opts.home)
        try:
            return await play(bus, clock, lines, opts, say)
        finally:
            await bus.close()

    return run_virtual(main)
