"""The coach agent on the in-memory bus and virtual clock, with speech, the database and a simulated user."""
from __future__ import annotations

import pytest

from bus_schemas import coach as C
from bus_schemas import database as D
from bus_schemas import speech as SP
from agents.coach import CoachAgent, CoachAgentConfig
from skills.coach.messages import to_action
from agents.database import DatabaseAgent, DatabaseConfig
from agents.runtime.clock import run_virtual
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus
from agents.speech import SpeechAgent, SpeechConfig
from skills.coach import phrases as P
from agents.user_sim import UserSimAgent, UserSimConfig


def UserStub(bus, clock, seed: int = 0) -> UserSimAgent:
    """The simulated older adult with perception skipped: her arm states straight to the coach."""
    return UserSimAgent(bus, clock, UserSimConfig(perception="direct", seed=seed))


def _two_sessions(tmp_path):
    async def main(clock):
        async with Harness(MemoryBus("coachtest"), clock) as h:
            coach = CoachAgent(h.bus, clock, CoachAgentConfig(user="Alice", minutes=3.0, seed=2, autostart=True))
            await h.start(SpeechAgent(h.bus, clock, SpeechConfig(engine="estimate")),
                          DatabaseAgent(h.bus, clock, DatabaseConfig(data_dir=str(tmp_path))),
                          UserStub(h.bus, clock, seed=2), coach)
            first = await h.wait_for(C.SESSION, lambda m: m.kind == "ended", timeout_s=400)
            n_say = len(h.outputs[SP.SAY.key])
            h.publish(C.START_SESSION, C.StartSessionCmd(user="Alice", minutes=3.0, seed=3))
            second = await h.wait_for(C.SESSION, lambda m: m.kind == "ended" and m.session != first.session,
                                      timeout_s=400)
            return h.outputs, first, second, n_say, clock.now()

    return run_virtual(main)


@pytest.mark.slow
def test_two_sessions_over_the_bus_store_records_and_the_second_greeting_uses_the_first(tmp_path):
    out, first, second, n_say, t_end = _two_sessions(tmp_path)
    assert 120.0 <= first.t_s <= 185.0 and 120.0 <= second.t_s <= 185.0, "3-minute sessions, virtual clock"
    assert t_end >= first.t_s + second.t_s
    results = out[D.RECORD_RESULT.key]
    assert results and all(r.stored for r in results), [r.reason for r in results if not r.stored][:3]
    kinds = {r.kind for r in out[D.RECORD.key]}
    assert {"session_start", "game_start", "exercise", "feedback", "summary", "session_end"} <= kinds
    says = out[SP.SAY.key]
    ids = [s.utterance_id for s in says]
    assert ids == sorted(ids) and len(set(ids)) == len(ids), "ids never reused across sessions"
    first_greeting, second_greeting = says[0].text, says[n_say].text
    assert first_greeting in [g.format(name="Alice") for g in P.GREETING_FIRST]
    assert second_greeting in [g.format(name="Alice") for g in P.GREETING_RETURN]
    assert first.summary["session"]["total_exercises"] > 5
    gestures = out[C.GESTURE.key]
    assert any(g.kind == "demonstrate" and g.gesture for g in gestures)
    assert {e.kind for e in out[C.SESSION.key]} >= {"started", "game_start", "game_end", "ended"}


def test_a_bad_start_request_is_refused_and_the_coach_keeps_serving(tmp_path):
    async def main(clock):
        async with Harness(MemoryBus("coachbad"), clock) as h:
            coach = CoachAgent(h.bus, clock, CoachAgentConfig(user="Bob", autostart=False))
            await h.start(SpeechAgent(h.bus, clock, SpeechConfig(engine="estimate")), coach)
            h.publish(C.START_SESSION, C.StartSessionCmd(user="Bob", minutes=2.0, game_selection="chaos"))
            h.publish(C.START_SESSION, C.StartSessionCmd(user="Bob", minutes=2.0, seed=1))
            ended = await h.wait_for(C.SESSION, lambda m: m.kind == "ended", timeout_s=300)
            return ended, coach.stats.restarts

    ended, restarts = run_virtual(main)
    assert ended.user == "Bob" and restarts == 0


def test_the_agent_config_is_checked():
    with pytest.raises(ValueError, match="condition"):
        CoachAgentConfig(condition="friendly")
    with pytest.raises(ValueError, match="game_selection"):
        CoachAgentConfig(game_selection="chaos")


def test_the_break_button_over_the_bus_pauses_the_session(tmp_path):
    async def main(clock):
        async with Harness(MemoryBus("coachbreak"), clock) as h:
            coach = CoachAgent(h.bus, clock, CoachAgentConfig(user="Cy", minutes=2.0, seed=4, autostart=True))
            await h.start(SpeechAgent(h.bus, clock, SpeechConfig(engine="estimate")), UserStub(h.bus, clock, 4), coach)
            await clock.sleep(40.0)
            h.publish(C.BUTTON, C.ButtonEvent(button="break"))
            brk = await h.wait_for(C.SESSION, lambda m: m.kind == "break", timeout_s=120)
            ended = await h.wait_for(C.SESSION, lambda m: m.kind == "ended", timeout_s=300)
            return brk, ended

    brk, ended = run_virtual(main)
    assert 60.0 <= brk.t_s <= 120.0, "a rest after the press at 40 s, until the user pressed Yes (20-60 s)"
    assert ended.summary["session"]["break_button"] == 1


@pytest.mark.slow
def test_a_full_twenty_minute_session_over_the_bus_is_fast_and_plausible(tmp_path):
    import time

    async def main(clock):
        async with Harness(MemoryBus("coachfull"), clock) as h:
            await h.start(SpeechAgent(h.bus, clock, SpeechConfig(engine="estimate")),
                          DatabaseAgent(h.bus, clock, DatabaseConfig(data_dir=str(tmp_path))),
                          UserStub(h.bus, clock, seed=1),
                          CoachAgent(h.bus, clock, CoachAgentConfig(user="Al", minutes=20.0, seed=1, autostart=True)))
            ended = await h.wait_for(C.SESSION, lambda m: m.kind == "ended", timeout_s=1500)
            return ended, h.outputs[D.RECORD_RESULT.key]

    t0 = time.perf_counter()
    ended, results = run_virtual(main)
    assert time.perf_counter() - t0 < 30.0
    m = ended.summary
    assert 1150.0 <= ended.t_s <= 1210.0
    assert 1.1 <= m["workout"]["time_to_completion_s"] <= 4.0 and 3.0 <= m["workout"]["seconds_per_exercise"] <= 8.0
    assert 60 <= m["session"]["total_exercises"] <= 160 and 2 <= m["memory"]["max_score"] <= 7
    assert results and all(r.stored for r in results)


def test_gesture_and_face_commands_map_onto_the_body():
    from agents.action.coach_body import arm_cmd, face_cmd
    from skills.coach.messages import gesture_cmd
    from skills.coach import Demonstrate
    from bus_schemas.perception import ArmAngles as A

    d = Demonstrate("L:up/R:any", A(180, 0), None, A(0, 0), A(180, 0), 1.2, "workout", None)
    cmd = arm_cmd(gesture_cmd(d))
    assert cmd.right == A(180, 0) and cmd.left == A(0, 0) and cmd.duration_s == 1.2  # mirrored
    assert to_action(gesture_cmd(d)) == d
    assert face_cmd(C.ExpressionCmd(expression="happy")).eyebrows == 1.0


def test_a_frozen_user_raises_a_coach_alert_that_operator_watch_coach_shows(tmp_path):
    import asyncio

    from agents.tools.operator.show import sample_line
    from agents.tools.operator.watch import watch, watch_keys

    async def main(clock):
        bus = MemoryBus("coachalert")
        async with Harness(bus, clock) as h:
            lines: list[str] = []
            stop = asyncio.Event()
            follower = asyncio.create_task(watch(bus, watch_keys(["coach"], home="coachalert"),
                                                 lambda s, wall: lines.append(sample_line(s, "coachalert", wall)),
                                                 stop=stop))
            user = UserSimAgent(h.bus, clock, UserSimConfig(perception="direct", seed=2, events="freeze@40-400"))
            coach = CoachAgent(h.bus, clock, CoachAgentConfig(user="Gil", minutes=4.0, seed=2))
            await h.start(SpeechAgent(h.bus, clock, SpeechConfig(engine="estimate")), user, coach)
            await clock.sleep(5.0)
            assert not h.outputs[C.SESSION.key], "no session until someone asks for one"
            h.publish(C.START_SESSION, C.StartSessionCmd(user="Gil", minutes=4.0, seed=2))
            alert = await h.wait_for(C.ALERT, lambda m: True, timeout_s=300)
            await h.wait_for(C.SESSION, lambda m: m.kind == "ended", timeout_s=400)
            stop.set()
            await follower
            return alert, lines, coach

    alert, lines, coach = run_virtual(main)
    assert alert.user == "Gil" and alert.reason == "no_response" and alert.session
    assert 40.0 + 20.0 <= alert.t_s <= 40.0 + 20.0 + 15.0 + 20.0 and alert.still_s >= 34.0
    assert alert.time.endswith("+00:00"), "wall-clock time of the alert"
    shown = [ln for ln in lines if "coach/alert" in ln]
    assert len(shown) == 1 and "AlertEvent" in shown[0] and "no_response" in shown[0] and "Gil" in shown[0]
    assert [(a.session, a.reason, a.t_s) for a in coach.alerts] == [(alert.session, alert.reason, alert.t_s)]


def test_the_coach_agent_waits_to_be_asked_by_default_and_the_deploy_layouts_keep_it_so():
    from pathlib import Path

    from agents.tools.deploy.layout import load_layout

    assert CoachAgentConfig().autostart is False
    assert CoachAgentConfig().seed is None, "a drawn seed per session unless one is given"
    layouts = sorted(Path(__file__).resolve().parents[2].joinpath("deploy", "layouts").glob("*.toml"))
    assert layouts
    for path in layouts:
        layout = load_layout(path, check_files=False)
        coach = [p for p in layout.processes if "coach" in p.agents]
        assert coach, path
        assert not coach[0].config.get("coach", {}).get("autostart", False), f"{path.name} starts a session by itself"
