"""Safety first: a user who stops moving is checked on, not corrected; an unanswered check-in
raises an alert; absence pauses; an unanswered break offer is a break."""
from __future__ import annotations

import re

from bus_schemas.perception import ArmAngles
from skills.coach import Alert, Button, CoachConfig, Say, Segment, Session, simulate_session
from skills.coach import phrases as P
from skills.coach.session import CHECK_IN_AFTER_S, CHECK_IN_ANSWER_S
from world2d.user_model import ScriptedUser, SimulatedUser, parse_user_events

KEEP_GOING = re.compile(r"keep going|keep it going|don't stop|keep those arms", re.I)


def _frozen_in_workout(kit, seed=3):
    """A Workout session whose user stops dead right after the first demonstration."""
    d = kit.Driver(kit.game_session("workout", seed=seed))
    d.run_until(kit.is_demo("workout"))
    d.pose(ArmAngles(20.0, 10.0), ArmAngles(20.0, 10.0))  # she moved once, then nothing
    t_moved = d.t
    d.run_for(0.2)
    return d, t_moved


def test_a_frozen_user_is_asked_whether_she_is_all_right_after_twenty_seconds(kit):
    d, t0 = _frozen_in_workout(kit)
    check = d.run_until(kit.is_say("check_in"), 40.0)
    assert check.text == "Are you all right? Press Yes if you're fine, or Break to rest."
    t_check = next(t for t, a in d.trace if a is check)
    assert CHECK_IN_AFTER_S <= t_check - t0 <= CHECK_IN_AFTER_S + 3.0
    before = d.says(t0)[:-1]
    assert not any(s.category == "praise" for s in before), "no praise to someone not moving"
    assert len([s for s in before if s.category == "correction"]) <= 2, "her one attempt: at most two corrections"
    assert not any(KEEP_GOING.search(s.text) for s in before), "no 'keep going' to someone not moving"
    assert len([s for s in before if s.category == "prompt"]) <= 2, "gentle prompts, then the check-in"
    assert d.records("check_in") and d.records("exercise")[-1].data["outcome"] == "interrupted"


def test_no_answer_to_the_check_in_pauses_and_raises_an_alert_then_movement_resumes(kit):
    d, t0 = _frozen_in_workout(kit)
    d.run_until(kit.is_say("check_in"), 40.0)
    d.quiet()
    t_asked = d.t
    alert = d.run_until(lambda a: isinstance(a, Alert), 30.0)
    assert alert.reason == "no_response" and alert.still_s >= CHECK_IN_AFTER_S + CHECK_IN_ANSWER_S - 1.0
    assert CHECK_IN_ANSWER_S - 0.5 <= d.t - t_asked <= CHECK_IN_ANSWER_S + 1.0
    assert d.records("alert")[-1].data["reason"] == "no_response"
    assert d.session.phase == "alert"
    d.run_for(120.0)
    assert not d.demos(alert.t), "the game stays paused while she does not respond"
    assert not [s for s in d.says(alert.t) if s.category in ("praise", "correction", "prompt")]
    d.pose(ArmAngles(60.0, 10.0), ArmAngles(20.0, 10.0))  # she moves again
    back = d.run_until(kit.is_say("check_in"), 5.0)
    assert back.text in P.ALERT_RESUMED
    assert d.run_until(kit.is_demo("workout"), 15.0), "the game resumes"


def test_yes_to_the_check_in_resumes_and_break_gives_a_rest_until_yes(kit):
    d, _ = _frozen_in_workout(kit)
    d.run_until(kit.is_say("check_in"), 40.0)
    d.quiet()
    d.press(Button.YES)
    ok = d.run_until(kit.is_say("check_in"), 2.0)
    assert ok.text in P.CHECK_IN_OK
    assert d.run_until(kit.is_demo("workout"), 10.0)
    assert not d.records("alert")
    assert d.records("check_in_answer")[-1].data["answer"] == "yes"

    d.run_until(kit.is_say("check_in"), 40.0)  # still frozen: asked again
    d.quiet()
    d.press(Button.BREAK)
    start = d.run_until(kit.is_say("break_start"), 2.0)
    assert "Press Yes" in start.text or "press Yes" in start.text
    d.run_for(45.0)
    assert not d.says(d.t - 45.0, "break_end"), "resting until she says she is ready"
    d.press(Button.YES)
    d.run_until(kit.is_say("break_end"), 3.0)
    assert d.records("break")[-1].data["requested_by"] == "check_in" and not d.records("alert")


def test_an_absent_user_pauses_the_game_without_a_check_in(kit):
    d = kit.Driver(kit.game_session("workout"), fidget=True)
    d.run_until(kit.is_demo("workout"))
    t0 = d.t
    d.pose(None, None)
    d.run_for(60.0)
    assert d.session.phase == "paused"
    assert d.says(t0, "presence") and not d.says(t0, "check_in") and not d.records("alert")
    assert not d.demos(t0 + 5.0)
    d.pose(ArmAngles(0.0, 0.0), ArmAngles(0.0, 0.0))
    assert d.run_until(kit.is_demo("workout"), 15.0), "she is back: the game goes on"
    assert d.records("break")[-1].data["requested_by"] == "presence"


def test_an_unanswered_break_offer_means_a_break(kit):
    cfg = CoachConfig(user_name="Alice", schedule=(Segment("imitation", 60, True), Segment("workout", 60)),
                      session_minutes=4)
    d = kit.Driver(Session(cfg, None, rng=1), fidget=True)
    d.run_until(kit.is_say("break_offer"), 100)
    d.quiet()
    start = d.run_until(kit.is_say("break_start"), 15)
    assert start.text in P.BREAK_UNANSWERED
    d.run_until(kit.is_say("break_end"), 40)
    offer = d.records("break_offer")[-1].data
    assert offer == {"accepted": False, "answered": False}
    assert d.records("break")[-1].data["requested_by"] == "unanswered"
    assert not d.says(category="break_end") or all("keep going" not in s.text for s in d.says(category="break_end"))


def test_user_events_drive_a_whole_session_frozen_absent_and_a_break_press():
    events = parse_user_events("freeze@300-660,absent@700-760,press:break@900")
    user = ScriptedUser(SimulatedUser("typical", seed=5), events)
    res = simulate_session(CoachConfig(user_name="Alice"), user, seed=5)
    safety = res.measures["safety"]
    assert safety["check_ins"] >= 1 and safety["alerts"] == 1
    # 20 s of stillness once a response is expected (she may freeze while the robot is still showing)
    assert 300.0 < safety["first_check_in_s"] <= 300.0 + CHECK_IN_AFTER_S + 15.0
    alerts = [(t, a) for t, a in res.trace if isinstance(a, Alert)]
    assert len(alerts) == 1 and alerts[0][0] < 660.0
    said = [(t, a) for t, a in res.trace if isinstance(a, Say)]
    frozen = [a for t, a in said if 300.0 + 3.0 <= t < 660.0]
    assert not [a for a in frozen if a.category in ("praise", "correction") or KEEP_GOING.search(a.text)]
    breaks = [r for r in res.records if r.kind == "break"]
    assert any(r.data["requested_by"] == "presence" and 700.0 <= r.t <= 780.0 for r in breaks)
    assert any(r.data["requested_by"] == "button" and 900.0 <= r.t <= 1200.0 for r in breaks)


def test_bad_user_events_are_refused_with_the_offending_item():
    import pytest

    from skills.coach import CoachError
    for bad in ("freeze@300", "jump@1-2", "press:teleport@3", "absent@60-30", "freeze@a-b"):
        with pytest.raises(CoachError, match="bad user event"):
            parse_user_events(bad)
