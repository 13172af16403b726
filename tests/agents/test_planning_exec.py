"""Planning + action + world on the in-memory bus: instructions planned, executed, reported."""
from __future__ import annotations

import math

from bus_schemas import planning as P
from bus_schemas.dialogue import Instruction
from agents.action import ActionAgent
from agents.planning import PlanningAgent
from agents.runtime.clock import run_virtual
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus
from agents.world import WorldAgent, WorldAgentConfig


def execute(instructions, *, start=None, timeout_s=600.0):
    async def main(clock):
        async with Harness(MemoryBus("plan"), clock) as h:
            world = WorldAgent(h.bus, clock, WorldAgentConfig(map="home", start=start))
            await h.start(world, ActionAgent(h.bus, clock), PlanningAgent(h.bus, clock))
            h.publish(P.INSTRUCTIONS, P.InstructionSequence(turn_id="t0", utterance="test", instructions=tuple(instructions)))
            finals = []
            for i in range(len(instructions)):
                finals.append(await h.wait_for(P.TASK_STATUS, lambda m, i=i: m.index == i and m.final,
                                               timeout_s=timeout_s))
            plans = list(h.outputs[P.PLAN.key])
            return finals, plans, world.world.snapshot()

    return run_virtual(main)


def test_go_to_the_kitchen_ends_at_the_planned_goal():
    ins = Instruction(command="robot_movement", dsr="to", ssr="in", reference=("kitchen",))
    (st,), plans, snap = execute([ins])
    assert st.status == "succeeded", st.reason
    goal = plans[-1].steps[-1].goal
    assert math.dist(snap.robot.pose[:2], goal[:2]) < 0.2
    assert snap.robot.room == "kitchen"


def test_take_the_cup_to_the_dining_room_puts_it_on_the_table():
    ins = Instruction(command="object_movement", dsr="to", ssr="in", figure="C1", reference=("dining_room",))
    (st,), plans, snap = execute([ins])
    assert st.status == "succeeded", st.reason
    cup = snap.object("C1")
    assert cup.room == "dining_room" and cup.on == "F-dtable" and not cup.held


def test_unplannable_instruction_fails_with_a_reason_and_skips_the_rest():
    bad = Instruction(command="object_movement", dsr="to", ssr="on", figure="F-bed", reference=("kitchen",))
    ok = Instruction(command="robot_movement", dsr="to", ssr="in", reference=("kitchen",))
    (s1, s2), _, _ = execute([bad, ok])
    assert s1.status == "failed" and "bed" in s1.reason
    assert s2.status == "failed" and "did not do this" in s2.reason
