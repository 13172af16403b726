"""Planning + action + world on the in-memory bus in a home with a seated user (tests/world2d/maps/exec_flat.toml):
hand-over to a seated person, put back to the very spot, put down says where, sequences that stop
at a failed step and report what was done."""
from __future__ import annotations

import math
from pathlib import Path

from bus_schemas import planning as P
from bus_schemas.dialogue import Instruction
from agents.action import ActionAgent
from agents.planning import PlanningAgent, PlanningConfig
from agents.runtime.clock import run_virtual
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus
from agents.world import WorldAgent, WorldAgentConfig

FLAT = str(Path(__file__).parents[1] / "world2d" / "maps" / "exec_flat.toml")


def execute(*sequences, start=None, holding=None, timeout_s=600.0):
    """Run instruction sequences (one turn each, in order); the final statuses per turn and the world."""
    async def main(clock):
        async with Harness(MemoryBus("home-exec"), clock) as h:
            world = WorldAgent(h.bus, clock, WorldAgentConfig(map=FLAT, start=start, holding=holding))
            await h.start(world, ActionAgent(h.bus, clock),  # both take the map from world
                          PlanningAgent(h.bus, clock, PlanningConfig(field_images=False)))
            out = []
            for turn, instructions in enumerate(sequences):
                h.publish(P.INSTRUCTIONS, P.InstructionSequence(turn_id=f"t{turn}", utterance="test",
                                                                instructions=tuple(instructions)))
                out.append([await h.wait_for(P.TASK_STATUS, lambda m, i=i, t=f"t{turn}": m.turn_id == t and m.index == i
                                             and m.final, timeout_s=timeout_s) for i in range(len(instructions))])
            return out, world.world.snapshot()

    return run_virtual(main)


def pick(obj, text=""):
    return Instruction(command="object_action", action="pick_up", figure=obj, text=text or f"pick up the {obj}")


def test_bring_me_the_remote_hands_it_over_at_the_armchair():
    ins = Instruction(command="object_retrieval", dsr="to", figure="R1", reference=("user",), recipient="user")
    ((st,),), snap = execute([ins])
    assert st.status == "succeeded", st.reason
    assert snap.object("R1").held_by == "user"
    user = (0.7, 0.7)
    assert math.dist(snap.robot.pose[:2], user) <= 1.2
    assert not (0.3 <= snap.robot.pose[0] <= 1.1 and 0.3 <= snap.robot.pose[1] <= 1.1)  # not in the armchair


def test_put_it_back_returns_the_remote_to_its_spot_on_the_couch_and_says_so():
    go = Instruction(command="robot_movement", dsr="to", ssr="in", reference=("kitchen",), text="go to the kitchen")
    back = Instruction(command="object_movement", dsr="to", ssr="on", figure="R1", reference=("F-couch",),
                       put_back=True)  # the typed flag, not the words, makes it a put-back
    (picked, went, (st,)), snap = execute([pick("R1")], [go], [back])
    assert picked[0].status == went[0].status == "succeeded"
    assert st.status == "succeeded", st.reason
    assert "back where it was" in st.reason and "couch" in st.reason
    remote = snap.object("R1")
    assert remote.on == "F-couch" and math.dist(remote.position, (2.5, 0.5)) <= 0.05


def test_words_alone_do_not_make_a_put_back_the_flag_does():
    """The planner reads ``Instruction.put_back``; an instruction saying "back" without it is an
    ordinary put on the couch, not a return to the remote's old spot."""
    go = Instruction(command="robot_movement", dsr="to", ssr="in", reference=("kitchen",), text="go to the kitchen")
    on_couch = Instruction(command="object_movement", dsr="to", ssr="on", figure="R1", reference=("F-couch",),
                           text="put it back")
    (_, _, (st,)), snap = execute([pick("R1")], [go], [on_couch])
    assert st.status == "succeeded", st.reason
    assert "back where it was" not in (st.reason or "") and snap.object("R1").on == "F-couch"


def test_put_it_down_reports_where_it_went():
    down = Instruction(command="object_action", action="put_down", figure="N1", text="put it down")
    ((st,),), snap = execute([down], start=(4.0, 3.0, 0.0), holding="N1")
    assert st.status == "succeeded", st.reason
    paper = snap.object("N1")
    assert not paper.held and math.dist(paper.position, (4.0, 3.0)) <= 0.9
    where = "on the floor in front of me" if paper.on is None else "on the"
    assert st.reason.startswith("I put the newspaper") and where in st.reason, st.reason


def test_a_sequence_stops_at_the_failed_step_naming_it_and_what_was_done():
    take = Instruction(command="object_movement", dsr="from", ssr=None, figure="P1", reference=("F-ktable",),
                       text="take the plate off the table")
    onto_armchair = Instruction(command="object_movement", dsr="to", ssr="on", figure="P1",
                                reference=("F-armchair",), text="set it on the armchair")
    then_go = Instruction(command="robot_movement", dsr="to", ssr="in", reference=("study",), text="go to the study")
    ((s1, s2, s3),), snap = execute([take, onto_armchair, then_go], start=(7.3, 3.5, 0.0))
    assert s1.status == "succeeded", s1.reason
    assert s2.status == "failed"
    assert s2.reason.startswith('I stopped at step 2 of 3 ("set it on the armchair")'), s2.reason
    assert 'I had done "take the plate off the table"' in s2.reason and "holding the plate" in s2.reason
    assert s3.status == "failed" and "step 2" in s3.reason
    assert snap.robot.holding == "P1"  # taken off the table and kept for the next step, not set down between
    assert snap.robot.room == "kitchen"  # the third step never ran


def test_touching_the_furniture_on_arrival_still_lets_the_arm_work():
    """A drive that the bumper stops within a hand's breadth of a manipulation spot counts as arrived."""
    from bus_schemas import world as W

    agent = PlanningAgent(MemoryBus("touch"), None, PlanningConfig(field_images=False))
    drive = P.PlanStep(kind="drive", path=((2.0, 1.5), (2.5, 1.3)), goal=(2.5, 1.3, -1.57))
    pick_step = P.PlanStep(kind="pick", object_id="R1")
    agent._state = W.WorldState(map_name="exec_flat", robot=W.RobotState(pose=(2.45, 1.36, -1.5)))
    assert agent._arrived_touching(drive, (pick_step,))
    assert not agent._arrived_touching(drive, ())  # a drive that ends the plan must really arrive
    assert not agent._arrived_touching(drive, (P.PlanStep(kind="drive", path=(), goal=(3, 3, 0)),))
    agent._state = W.WorldState(map_name="exec_flat", robot=W.RobotState(pose=(2.0, 1.5, -1.5)))
    assert not agent._arrived_touching(drive, (pick_step,))  # half a metre short: replan
