"""``agents.systems.coach_run``: whole coaching sessions in one process on the virtual clock.

Ranges for the ``typical`` simulated older adult are Table 6.3's older adults (n = 33): Workout
2.18 s (SD 0.54) to completion and 5.07 s (0.58) per exercise, Sequence 5.95 s (1.26) per gesture,
Memory maximum 3.26 (1.31), 103.6 (27.3) exercises; the bounds below are about ±2 SD, narrower
where the simulation's own spread is smaller.
"""
from __future__ import annotations

import time

import pytest

from bus_schemas import world as W
from agents.systems.coach_run import CoachOptions, CoachRunError, play_coach, run_coach
from agents.runtime.clock import run_virtual
from agents.runtime.memory_bus import MemoryBus
from skills.coach import phrases as P


@pytest.mark.slow
def test_a_short_session_through_camera_and_perception_drives_the_physical_bandit(data):
    doc = run_coach(CoachOptions(user="Alice", minutes=2.5, seed=1, data=data, perception="camera", camera_hz=5.0))
    pipe, m = doc["pipeline"], doc["measures"]
    assert doc["perception"] == "camera" and doc["camera_hz"] == 5.0 and doc["embodiment"] == "physical"
    assert pipe["camera_frames"] == pytest.approx(5.0 * doc["sim_seconds"], rel=0.05), "5 frames per clock second"
    # recognition overlaps the next frame: the last one may still be on its thread as the session ends
    assert pipe["perception_frames"] + pipe["perception_in_flight"] == pipe["camera_frames"]
    assert pipe["perception_bad_frames"] == 0
    assert m["workout"]["completed"] >= 10 and m["workout"]["failures"] == 0
    assert 1.5 <= m["workout"]["time_to_completion_s"] <= 4.0, "seen through the camera, near Table 6.3's 2.18 s"
    assert 3.5 <= m["workout"]["seconds_per_exercise"] <= 8.0
    assert pipe["demonstrations"] >= 10
    assert pipe["demonstrations_reached_on_body"] >= 0.9 * pipe["demonstrations"], "shown on the Bandit's joints"
    assert pipe["body_commands"] > pipe["demonstrations"] and pipe["robot_view_frames"] == 0
    assert doc["summary_stored"] and not doc["records_refused"]


@pytest.mark.slow
def test_the_virtual_embodiment_renders_frames_and_the_physical_body_stays_still(data):
    async def main(clock):
        bus = MemoryBus("coachvirt")
        states = bus.subscribe(W.WORLD_STATE, maxsize=0)
        try:
            doc = await play_coach(bus, clock, CoachOptions(user="Vera", minutes=2.5, seed=1, data=data, virtual=True,
                                                            perception="direct"))
        finally:
            await bus.close()
        arms = []
        while (s := states._next_ready()) is not None:
            arms += [s.msg.robot.left_arm.shoulder_deg, s.msg.robot.right_arm.shoulder_deg]
        return doc, arms

    doc, arms = run_virtual(main)
    pipe = doc["pipeline"]
    assert doc["embodiment"] == "virtual" and doc["perception"] == "direct"
    assert pipe["robot_view_frames"] > 2 * pipe["demonstrations"] > 0, "frames while each gesture is shown"
    assert pipe["body_commands"] == 0 and pipe["demonstrations_reached_on_body"] is None
    assert arms and max(arms) == 0.0, "the physical Bandit never moved"
    assert doc["measures"]["session"]["total_exercises"] >= 10


@pytest.mark.slow
def test_a_full_twenty_minute_session_runs_in_under_thirty_seconds_near_table_6_3(data):
    t0, cpu0 = time.perf_counter(), time.process_time()
    doc = run_coach(CoachOptions(user="Al", minutes=20.0, seed=1, data=data))
    wall, cpu = time.perf_counter() - t0, time.process_time() - cpu0
    assert wall < 30.0, f"20 virtual minutes took {wall:.1f} s of wall time ({cpu:.1f} s CPU)"
    assert cpu < 15.0, f"20 virtual minutes cost {cpu:.1f} s of CPU (about 3 s on one idle core)"
    assert doc["perception"] == "direct", "auto picks direct perception for a long session"
    m = doc["measures"]
    assert 1150.0 <= doc["sim_seconds"] <= 1210.0
    assert 1.5 <= m["workout"]["time_to_completion_s"] <= 3.3
    assert 4.0 <= m["workout"]["seconds_per_exercise"] <= 7.0
    assert 4.5 <= m["sequence"]["time_to_completion_s"] <= 8.5
    assert 3 <= m["sequence"]["sequences"] <= 8
    assert 2 <= m["memory"]["max_score"] <= 6
    assert 5.0 <= m["memory"]["time_per_attempt_s"] <= 12.0
    assert 75 <= m["session"]["total_exercises"] <= 140
    assert m["workout"]["failures"] <= 2 and m["session"]["breaks_taken"] <= 3
    assert m["imitation"]["active_s"] > 60.0 and m["session"]["games_played"] >= 6
    assert doc["summary_stored"] and not doc["records_refused"]
    assert doc["speech"]["exact_repeat_fraction"] <= 0.15 and doc["speech"]["utterances"] >= 100
    assert doc["safety"] == {"check_ins": 0, "alerts": 0, "first_check_in_after_s": None, "alert_reasons": []}


def test_a_second_session_greets_the_user_from_the_first(data):
    first = run_coach(CoachOptions(user="Alice", minutes=2.0, seed=4, data=data, perception="direct"))
    second = run_coach(CoachOptions(user="Alice", minutes=2.0, seed=5, data=data, perception="direct"))
    assert first["greeting"] in [g.format(name="Alice") for g in P.GREETING_FIRST]
    assert second["greeting"] in [g.format(name="Alice") for g in P.GREETING_RETURN]
    assert first["session"] != second["session"] and first["database"] == second["database"]

    from agents.database.store import Store

    with Store.open(first["database"]) as store:
        sessions = store.progress("Alice").sessions
    assert [s.index for s in sessions] == [1, 2] and all(s.ended_at for s in sessions)


def test_the_same_seed_gives_the_same_session(tmp_path):
    a = run_coach(CoachOptions(user="Di", minutes=2.0, seed=2, data=str(tmp_path / "a"), perception="direct"))
    b = run_coach(CoachOptions(user="Di", minutes=2.0, seed=2, data=str(tmp_path / "b"), perception="direct"))
    assert a["measures"] == b["measures"] and a["greeting"] == b["greeting"]


def test_bad_options_are_refused_with_messages():
    with pytest.raises(CoachRunError, match="minutes"):
        CoachOptions(user="A", minutes=0.5)
    with pytest.raises(CoachRunError, match="profile"):
        CoachOptions(user="A", profile="athlete")
    with pytest.raises(CoachRunError, match="perception"):
        CoachOptions(user="A", perception="xray")
    with pytest.raises(CoachRunError, match="camera_hz"):
        CoachOptions(user="A", camera_hz=100.0)
    with pytest.raises(CoachRunError, match="user"):
        CoachOptions(user="  ")
    assert CoachOptions(user="A", minutes=3).perception_mode == "camera"
    assert CoachOptions(user="A", minutes=20).perception_mode == "direct"
    assert CoachOptions(user="A", camera_hz=3.0).effective_camera_hz == pytest.approx(20.0 / 7)
    assert CoachOptions(user="A", choice=True).selection == "user_choice"


def test_record_writes_the_whole_session_to_an_mcap_file(tmp_path):
    from agents.tools.recording.reader import Recording

    path = tmp_path / "session.mcap"
    doc = run_coach(CoachOptions(user="Rae", minutes=2.0, seed=1, data=str(tmp_path), perception="direct",
                                 record=str(path)))
    rec = Recording(path)
    msgs = [m for m in rec.messages() if m.channel.relative_key in ("coach/gesture", "coach/session")]
    assert not rec.problems
    shown = [m.decode() for m in msgs if m.channel.relative_key == "coach/gesture"]
    assert sum(1 for g in shown if g.kind == "demonstrate") == doc["pipeline"]["demonstrations"] > 0
    ended = [m.decode() for m in msgs if m.channel.relative_key == "coach/session" and m.decode().kind == "ended"]
    assert [e.session for e in ended] == [doc["session"]]
