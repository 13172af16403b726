"""The coach side of the action agent: the physical Bandit (world joints) or the on-screen one (frames)."""
from __future__ import annotations

import numpy as np
import pytest

from bus_schemas import action as A
from bus_schemas import coach as C
from bus_schemas import speech as SP
from bus_schemas import world as W
from bus_schemas.perception import ArmAngles
from agents.action import ActionAgent, ActionConfig
from agents.coach import gesture_cmd
from agents.runtime.clock import run_virtual
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus
from agents.world import WorldAgent, WorldAgentConfig
from skills.coach import Demonstrate

# the user's left arm up: the mirroring robot raises its RIGHT arm
DEMO = gesture_cmd(Demonstrate("L:up/R:any", ArmAngles(180, 0), None, ArmAngles(0, 0), ArmAngles(180, 0), 1.2,
                               "workout", None))


def run(embodiment: str, home: str):
    async def main(clock):
        async with Harness(MemoryBus(home), clock) as h:
            world = WorldAgent(h.bus, clock, WorldAgentConfig(map="apartment"))
            action = ActionAgent(h.bus, clock, ActionConfig(embodiment=embodiment))
            await h.start(world, action)
            h.publish(C.GESTURE, DEMO)
            h.publish(C.EXPRESSION, C.ExpressionCmd(expression="happy"))
            h.publish(SP.MOUTH, SP.MouthCmd(open=True, utterance_id=1))
            await clock.sleep(3.0)
            return h.outputs, dict(world.world.torso.position), action

    return run_virtual(main)


def test_physical_demonstrations_drive_the_bandit_joints_in_the_world(home):
    out, joints, action = run("physical", home)
    assert out[A.ARMS.key][0].right == ArmAngles(180, 0) and out[A.ARMS.key][0].left == ArmAngles(0, 0)
    assert joints["right_shoulder"] == pytest.approx(180.0) and joints["left_shoulder"] == pytest.approx(0.0)
    assert joints["eyebrows"] == pytest.approx(1.0) and joints["mouth"] == pytest.approx(1.0)
    states = out[W.WORLD_STATE.key]
    moving = [s.robot.right_arm.shoulder_deg for s in states if 0 < s.robot.right_arm.shoulder_deg < 180]
    assert moving, "the arm travels at its joint speed limit, not in one jump"
    assert A.ROBOT_VIEW.key not in out and action.view_frames == 0


def test_the_virtual_embodiment_draws_frames_and_leaves_the_physical_body_still(home):
    out, joints, action = run("virtual", home)
    assert A.ARMS.key not in out and A.FACE.key not in out
    assert all(v == pytest.approx(0.0) for k, v in joints.items() if not k.endswith("gripper"))
    frames = out[A.ROBOT_VIEW.key]
    assert len(frames) == action.view_frames >= 10, "redrawn while the arm moves"
    assert len(frames) < 3.0 * 10, "and not when nothing changes"
    last = np.frombuffer(frames[-1].data, np.uint8).reshape(frames[-1].height, frames[-1].width)
    first = np.frombuffer(frames[0].data, np.uint8).reshape(frames[0].height, frames[0].width)
    top = slice(0, frames[-1].height // 3)
    left_half = slice(0, frames[-1].width // 2)  # the robot's right arm is on the image left
    assert (last[top, left_half] < 120).sum() > (first[top, left_half] < 120).sum() + 100, "the arm is up"
    assert action._torso.position["right_shoulder"] == pytest.approx(180.0), "virtual joints reached the target"


def test_an_unknown_embodiment_is_refused():
    with pytest.raises(ValueError, match="embodiment"):
        ActionAgent(MemoryBus("x"), None, ActionConfig(embodiment="hologram"))
