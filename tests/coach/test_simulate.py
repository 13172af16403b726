"""Full simulated sessions with the simulated older adult: Table 6.3 ranges, speed, determinism."""
from __future__ import annotations

import time

import pytest

from bus_schemas.perception import ArmAngles
from skills.coach import Button, CoachConfig, Demonstrate, Record, Say, compute_measures, gesture, simulate_session
from skills.coach.gestures import matches
from world2d.user_model import PROFILES, SimulatedUser, profile


@pytest.fixture(scope="module")
def typical_session():
    t0 = time.perf_counter()
    res = simulate_session(CoachConfig(user_name="Alice"), SimulatedUser("typical", seed=11), seed=11)
    return res, time.perf_counter() - t0


def test_a_twenty_minute_session_runs_fast_and_lands_near_table_6_3(typical_session):
    res, wall = typical_session
    m = res.measures
    assert wall < 10.0
    assert 1150.0 <= m["session"]["duration_s"] <= 1205.0
    w, s, mem, im, ses = m["workout"], m["sequence"], m["memory"], m["imitation"], m["session"]
    assert 1.1 <= w["time_to_completion_s"] <= 3.5  # Table 6.3: 2.18 (0.54)
    assert 3.0 <= w["seconds_per_exercise"] <= 8.0  # 5.07
    assert w["feedback_pct"] <= 20.0 and w["failures"] <= 2 and w["prompts"] <= 2  # 5.2 %, 0, 0
    assert 2.5 <= s["time_to_completion_s"] <= 10.0  # 5.95 (1.26)
    assert 2 <= s["sequences"] <= 10 and 8 <= s["pairs"] <= 31  # 5.0 (1.41), 15.1 (4.06)
    assert s["pairs"] >= 3 * s["sequences"]
    assert 0.0 < s["feedback_pct"] <= 50.0  # 22.3 % (11.8)
    assert 2 <= mem["max_score"] <= 6  # 3.26 (1.31)
    assert 2.5 <= mem["time_per_attempt_s"] <= 16.0  # 7.64 (4.03): one person, within about 2.5 SD
    assert im["prompts"] <= 4  # 0.64
    assert 60 <= ses["total_exercises"] <= 160  # 103.59 (27.3)
    assert ses["breaks_offered"] == 3 and ses["breaks_taken"] <= 4  # 1.08


def test_every_game_is_played_in_its_share(typical_session):
    res, _ = typical_session
    m = res.measures
    total = sum(m[g]["active_s"] for g in ("workout", "sequence", "memory", "imitation"))
    for g in ("workout", "sequence", "memory"):
        assert 0.18 <= m[g]["active_s"] / 1200.0 <= 0.34, g
    assert 0.07 <= m["imitation"]["active_s"] / 1200.0 <= 0.2
    assert total / 1200.0 >= 0.80  # rests the user asks for last until she presses Yes


def test_the_same_seed_gives_the_same_session_and_another_seed_another():
    cfg = CoachConfig(user_name="Alice", session_minutes=5)
    a = simulate_session(cfg, SimulatedUser("typical", seed=3), seed=3)
    b = simulate_session(cfg, SimulatedUser("typical", seed=3), seed=3)
    c = simulate_session(cfg, SimulatedUser("typical", seed=4), seed=4)
    assert a.digest() == b.digest() and a.measures == b.measures
    assert a.digest() != c.digest()


def test_measures_can_be_recomputed_from_the_records(typical_session):
    res, _ = typical_session
    assert {**compute_measures(res.records), "speech": res.measures["speech"]} == res.measures
    kinds = {r.kind for r in res.records}
    assert {"session_start", "game_start", "game_end", "exercise", "feedback", "memory_attempt",
            "memory_round", "break_offer", "sequence_pair", "session_end"} <= kinds


def test_profiles_order_as_named():
    cfg = CoachConfig(user_name="Alice", session_minutes=8)
    ct = {}
    for name in ("frail", "typical", "fit"):
        res = simulate_session(cfg, SimulatedUser(name, seed=9), seed=9)
        ct[name] = res.measures["session"]["total_exercises"]
    assert ct["frail"] < ct["typical"] < ct["fit"]


def test_measures_follow_their_definitions_on_handmade_records():
    R = Record
    recs = [
        R("session_start", 0.0, {}),
        R("game_start", 1.0, {"game": "workout"}),
        R("exercise", 5.0, {"game": "workout", "completion_s": 2.0, "outcome": "success", "feedback": 0}),
        R("exercise", 12.0, {"game": "workout", "completion_s": 4.0, "outcome": "success", "feedback": 2}),
        R("exercise", 40.0, {"game": "workout", "completion_s": 30.0, "outcome": "fail", "feedback": 5}),
        R("exercise", 41.0, {"game": "workout", "completion_s": 0.5, "outcome": "interrupted", "feedback": 0}),
        R("feedback", 6.0, {"game": "workout", "category": "prompt"}),
        R("game_end", 21.0, {"game": "workout", "active_s": 20.0}),
        R("memory_attempt", 50.0, {"interval_s": 6.0, "correct": True}),
        R("memory_attempt", 58.0, {"interval_s": 8.0, "correct": False}),
        R("memory_round", 58.0, {"score": 3}),
        R("memory_round", 70.0, {"score": 1}),
        R("break", 90.0, {"requested_by": "button"}),
        R("session_end", 100.0, {}),
    ]
    m = compute_measures(recs)
    assert m["workout"]["time_to_completion_s"] == 3.0
    assert m["workout"]["seconds_per_exercise"] == 10.0
    assert m["workout"]["failures"] == 1 and m["workout"]["gestures_given"] == 3
    assert m["workout"]["feedback_pct"] == pytest.approx(66.67)
    assert m["workout"]["prompts"] == 1
    assert m["memory"]["max_score"] == 3 and m["memory"]["time_per_attempt_s"] == 7.0
    assert m["session"]["total_exercises"] == 2 + 0 + 1
    assert m["session"]["breaks_taken"] == 1 and m["session"]["duration_s"] == 100.0


# ------------------------------------------------------------------- the simulated older adult
def _demo(name: str, duration: float = 1.2) -> Demonstrate:
    g = gesture(name)
    a = lambda p: p.angles if p else None  # noqa: E731
    return Demonstrate(g.name, a(g.left), a(g.right), ArmAngles(0, 0), ArmAngles(0, 0), duration, "workout")


def test_the_user_reacts_after_a_delay_at_a_limited_speed_and_reaches_the_pose():
    prof = PROFILES["typical"]
    u = SimulatedUser(prof, seed=1)
    dt = 0.05
    u.observe(_demo("L:up/R:up"), 0.0)
    first_move, last = None, (0.0, 0.0)
    for i in range(1, 200):
        left, right, _ = u.step(i * dt, dt)
        step = max(abs(left.shoulder_deg - last[0]), abs(right.shoulder_deg - last[1]))
        assert step <= prof.speed_dps * dt + 1e-6
        if first_move is None and step > 0:
            first_move = i * dt
        last = (left.shoulder_deg, right.shoulder_deg)
    assert first_move is not None and first_move >= 1.2 + 0.1, "watches the demonstration, then reacts"
    left, right, _ = u.step(10.0, dt)
    assert matches(gesture("L:up/R:up"), left, right), "within tolerance of the demonstrated pose"


def test_the_user_answers_break_offers_by_policy():
    from dataclasses import replace
    say = Say("Would you like to take a short break? Press Yes or No.", "break_offer", 1)
    for p, want in ((1.0, Button.YES), (0.0, Button.NO)):
        u = SimulatedUser(replace(PROFILES["typical"], p_accept_break=p, accept_between_users=0.0), seed=2)
        u.observe(say, 0.0)
        pressed = [b for i in range(1, 200) for b in u.step(i * 0.05, 0.05)[2]]
        assert pressed == [want]


def test_the_user_model_is_deterministic_and_profiles_are_checked():
    def run(seed):
        u = SimulatedUser("frail", seed=seed)
        u.observe(_demo("L:out/R:goalpost"), 0.0)
        return [u.step(i * 0.05, 0.05) for i in range(1, 100)]
    assert run(5) == run(5) and run(5) != run(6)
    with pytest.raises(Exception, match="unknown user profile"):
        profile("athlete")


def test_games_change_every_one_to_two_and_a_half_minutes(typical_session):
    res, _ = typical_session
    starts = [r for r in res.records if r.kind == "game_start"]
    ends = [r for r in res.records if r.kind == "game_end"]
    durations = [e.data["active_s"] for e in ends]  # play time, without a break taken inside the game
    assert len(durations) >= 9
    assert all(45.0 <= d <= 175.0 for d in durations[:-1]), durations  # the last one ends with the session
    imitation = [e.data["active_s"] for s, e in zip(starts, ends) if s.data["game"] == "imitation"]
    assert imitation and all(d <= 105.0 for d in imitation)


# The population tests (Table 6.3 means, spread, individual sessions) are in test_population.py.


def test_praise_comes_on_a_schedule_not_after_every_success():
    res = simulate_session(CoachConfig(user_name="Alice"), SimulatedUser("typical", seed=4), seed=4)
    praise = [a for _, a in res.trace if isinstance(a, Say) and a.category == "praise"]
    successes = [r for r in res.records if r.kind == "exercise" and r.data["outcome"] == "success"]
    assert 0.2 * len(successes) <= len(praise) <= 0.6 * len(successes)
    named = [p for p in praise if "Alice" in p.text]
    assert 1 <= len(named) <= len(praise) // 2, "her name now and then"


def test_a_frail_user_gets_more_time_before_a_correction():
    def paces(profile_name, seed):
        res = simulate_session(CoachConfig(user_name="Alice", session_minutes=8), SimulatedUser(profile_name, seed=seed),
                               seed=seed)
        return [r.data["pace"] for r in res.records if r.kind == "exercise" and "pace" in r.data]

    frail, typical = paces("frail", 3), paces("typical", 3)
    later = lambda xs: sorted(xs[len(xs) // 2:])[len(xs[len(xs) // 2:]) // 2]  # noqa: E731
    assert later(frail) >= 1.4 * later(typical), (later(frail), later(typical))


def test_the_simulated_user_picks_games_in_the_choice_condition():
    cfg = CoachConfig(user_name="Al", game_selection="user_choice", games=("workout", "imitation", "memory"),
                      session_minutes=10)
    res = simulate_session(cfg, SimulatedUser("typical", seed=1), seed=1)
    choices = [r.data for r in res.records if r.kind == "choice"]
    assert len(choices) >= 4 and all(c["by"] in ("user", "continue") for c in choices)
    assert {c["game"] for c in choices} <= {"workout", "imitation", "memory"}
