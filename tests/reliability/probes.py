"""One probe per agent of the live system: a message it must still answer (for the decode fuzz)."""
from __future__ import annotations

import asyncio
import itertools
import math
import random

import cv2

from bus_schemas import action as A
from bus_schemas import coach as C
from bus_schemas import database as DB
from bus_schemas import dialogue as D
from bus_schemas import planning as P
from bus_schemas import speech as SP
from bus_schemas import system
from bus_schemas import world as W
from bus_schemas._base import Header
from bus_schemas.dialogue import Instruction
from bus_schemas.grounding import GROUND, GroundRequest
from bus_schemas.perception import ARM_POSE, ArmAngles
from agents.runtime.turns import mint_turn_id

from .conftest import next_matching

SOURCE = "reliability-probe"
_EPOCH = random.SystemRandom().getrandbits(31)
_seq = itertools.count(1)
_frame: bytes | None = None


def stamped(msg, clock):
    import msgspec

    return msgspec.structs.replace(msg, header=Header(stamp=clock.now(), source=SOURCE, seq=next(_seq), epoch=_EPOCH))


def camera_png() -> tuple[int, int, bytes]:
    global _frame
    from world2d.camera import UserCamera

    frame = UserCamera(seed=0).render(ArmAngles(90.0, 0.0), ArmAngles(45.0, 0.0), present=True)
    ok, png = cv2.imencode(".png", frame.image)
    h, w = frame.image.shape
    return w, h, png.tobytes()


async def probe_all(system_) -> dict[str, object]:
    """Ask every agent something it must answer; return what answered (raises TimeoutError if one is mute)."""
    bus, clock, n = system_.bus, system_.clock, next(_seq)
    subs = {t: bus.subscribe(t, maxsize=0) for t in (
        system.PONG, D.INTERPRETATION, P.TASK_STATUS, A.RESULT, W.GRIPPER_RESULT, W.WORLD_STATE,
        DB.RECORD_RESULT, SP.SPEECH_STATE, C.SESSION, SP.SAY, ARM_POSE, W.USER_ARMS)}
    out: dict[str, object] = {}
    try:
        def pub(topic, msg):
            bus.publish(topic, stamped(msg, clock))

        pub(system.PING, system.Ping(n=n))
        out["echo"] = await next_matching(subs[system.PONG], lambda m: m.n == n, 5)
        text = "go to the kitchen"
        said = mint_turn_id("probe")
        pub(D.UTTERANCE, D.UtteranceEvent(text=text, turn_id=said))
        out["dialogue"] = await next_matching(subs[D.INTERPRETATION], lambda m: m.turn_id == said, 30)
        turn = mint_turn_id("probe")
        pub(P.INSTRUCTIONS, P.InstructionSequence(turn_id=turn, utterance=text, instructions=(
            Instruction(command="robot_movement", dsr="to", reference=("kitchen",)),)))
        out["planning"] = await next_matching(subs[P.TASK_STATUS], lambda m: m.turn_id == turn, 10)
        pub(P.CANCEL, P.CancelRequest(turn_id=turn, reason="probe"))
        # wait for the task's end, so its own action request cannot supersede the action probe below
        await next_matching(subs[P.TASK_STATUS], lambda m: m.turn_id == turn and m.final, 30)
        rid = f"probe-{n}"
        pub(P.ACTION_REQUEST, P.ActionRequest(request_id=rid, step=P.PlanStep(kind="drive")))
        out["action"] = await next_matching(subs[A.RESULT], lambda m: m.request_id == rid, 10)
        pub(A.GRIPPER, A.GripperCmd(request_id=rid, action="probe"))
        out["world"] = await next_matching(subs[W.GRIPPER_RESULT], lambda m: m.request_id == rid, 10)
        state = await next_matching(subs[W.WORLD_STATE], lambda m: m.header.source == "world", 5)
        out["world_state"] = state
        reply = await bus.request(GROUND, stamped(GroundRequest(text="the kitchen", request_id=rid), clock), timeout=5)
        out["grounding"] = reply
        out["world_map"] = await bus.request(W.MAP, stamped(W.MapRequest(request_id=rid), clock), timeout=5)
        pub(DB.RECORD, DB.RecordEvent(session=f"no-such-session-{n}", kind="exercise", t_s=0.0))
        out["database"] = await next_matching(subs[DB.RECORD_RESULT], lambda m: m.session == f"no-such-session-{n}", 10)
        out["database_history"] = await bus.request(DB.HISTORY, stamped(DB.HistoryRequest(request_id=rid, user="Probe"),
                                                                          clock), timeout=5)
        uid = 10**9 + n
        pub(SP.SAY, SP.SayRequest(utterance_id=uid, text="Hello."))
        out["speech"] = await next_matching(subs[SP.SPEECH_STATE], lambda m: m.utterance_id == uid, 120)
        w, h, png = camera_png()
        pub(W.CAMERA, W.CameraFrame(width=w, height=h, encoding="png", data=png, frame_seq=uid))
        out["perception"] = await next_matching(
            subs[ARM_POSE], lambda m: m.header.source == "perception" and m.frame_seq == uid, 10)
        out["user_sim"] = await next_matching(subs[W.USER_ARMS], lambda m: m.header.source == "user_sim", 5)
        # the coach: an idle coach answers a session request with a session start; a busy one (an
        # earlier probe's session, or a fuzzed request that was valid) keeps talking
        coach = system_.agents["coach"]
        if coach.session is None or coach.session.done:
            pub(C.START_SESSION, C.StartSessionCmd(user="Probe", minutes=1.0))

        async def coach_speaks():
            while True:
                for key in (C.SESSION, SP.SAY):
                    s = subs[key].receive_nowait()
                    if s is not None and s.msg is not None and s.msg.header.source == "coach":
                        return s.msg
                await clock.sleep(0.05)
        out["coach"] = await asyncio.wait_for(coach_speaks(), 30)
    finally:
        for s in subs.values():
            while s.receive_nowait() is not None:
                pass
            s.close()
    return out


def finite_pose(state: W.WorldState) -> bool:
    return all(math.isfinite(v) for v in state.robot.pose)
