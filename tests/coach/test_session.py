"""Session flow: greeting and continuity, breaks (offers, yes/no, button), selection modes, bad input."""
from __future__ import annotations

import math
from dataclasses import replace

import pytest

from bus_schemas.perception import ArmAngles
from skills.coach import (Button, CoachConfig, CoachError, History, Observation, Record, RestArms, Say,
                          Segment, Session, SessionEnded, simulate_session)
from skills.coach import phrases as P
from world2d.user_model import PROFILES, SimulatedUser


def _first_says(d, n):
    d.run_for(0.2)
    return [s.text for s in d.says()][:n]


# ------------------------------------------------------------------- greeting and continuity
def test_a_returning_user_gets_a_continuity_greeting_and_short_reintroductions(kit, alice_history):
    cfg = CoachConfig(user_name="Alice", schedule=(Segment("workout", 70), Segment("sequence", 70)))
    d = kit.Driver(Session(cfg, alice_history, rng=2), fidget=True)
    greeting, fact = _first_says(d, 2)
    assert greeting in [g.format(name="Alice") for g in P.GREETING_RETURN]
    # "last time" is the last session (best 2 there), not the best ever (4)
    assert fact in [f.format(v=2) for f in P.LAST_TIME_FACTS["memory_max"]]
    intro = d.run_until(kit.is_say("game_intro"))
    assert intro.game == "workout" and intro.text in P.INTRO_SHORT["workout"], "known game: a reminder"
    intro = d.run_until(kit.is_say("game_intro"), 200)
    assert intro.game == "sequence" and intro.text == P.INTRO_FULL["sequence"], "new game: all the rules"


def test_the_seed_greeting_is_one_of_the_continuity_lines():
    assert "It's nice to see you again, {name}; last time was fun." in P.GREETING_RETURN


def test_a_first_session_greets_by_name_and_explains_every_game(kit):
    cfg = CoachConfig(user_name="Alice", schedule=(Segment("workout", 70),))
    d = kit.Driver(Session(cfg, None, rng=2))
    greeting = _first_says(d, 1)[0]
    assert "Alice" in greeting and greeting in [g.format(name="Alice") for g in P.GREETING_FIRST]
    assert d.run_until(kit.is_say("game_intro")).text == P.INTRO_FULL["workout"]


def test_the_plain_condition_has_no_name_no_continuity_no_praise(alice_history):
    cfg = CoachConfig(user_name="Alice", relational=False, session_minutes=6)
    res = simulate_session(cfg, SimulatedUser("typical", seed=1), history=alice_history, seed=1)
    says = [a for _, a in res.trace if isinstance(a, Say)]
    assert says[0].text in P.GREETING_PLAIN
    assert not any("Alice" in s.text for s in says)
    assert not any(s.category == "praise" for s in says)
    assert not any(s.text in P.IMITATION_COMMENT for s in says), "no humor"
    assert says[-1].text in P.FAREWELL_PLAIN


def test_the_relational_farewell_names_the_user_and_the_next_session(alice_history):
    cfg = CoachConfig(user_name="Alice", session_minutes=4, schedule=(Segment("workout", 150),),
                      next_session="Thursday")
    res = simulate_session(cfg, SimulatedUser("typical", seed=1), history=alice_history, seed=4)
    says = [a for _, a in res.trace if isinstance(a, Say)]
    assert says[-1].category == "farewell" and "Alice" in says[-1].text and "Thursday" in says[-1].text
    assert "Tuesday" not in says[-1].text, "the next session, not the one the last session planned"
    praise = [s for s in says if s.category == "praise"]
    successes = [r for r in res.records if r.kind == "exercise" and r.data["outcome"] == "success"]
    assert 4 <= len(praise) < len(successes) and len({p.text for p in praise}) == len(praise)
    assert isinstance(res.trace[-1][1], SessionEnded)


def test_history_name_wins_and_bad_history_is_refused():
    s = Session(CoachConfig(), History("Bob"))
    assert s.config.user_name == "Bob"
    with pytest.raises(CoachError, match="user_name"):
        History("  ")
    with pytest.raises(CoachError, match="unknown games"):
        History("Bob", games_played=frozenset({"chess"}))


# ------------------------------------------------------------------- breaks
def _accepting(p: float) -> SimulatedUser:
    return SimulatedUser(replace(PROFILES["typical"], p_accept_break=p, accept_between_users=0.0,
                                 break_request_per_min=0.0), seed=3)


@pytest.mark.parametrize("accept", [0.0, 1.0])
def test_three_break_offers_five_to_six_minutes_apart_confirmed_yes_or_no(accept):
    res = simulate_session(CoachConfig(user_name="Alice"), _accepting(accept), seed=7)
    offers = [r for r in res.records if r.kind == "break_offer"]
    breaks = [r for r in res.records if r.kind == "break"]
    assert len(offers) == 3
    times = [offers[0].t] + [b.t - a.t for a, b in zip(offers, offers[1:])]
    assert all(260.0 <= g <= 400.0 for g in times), times  # 5–6 min, give or take a game finishing its round
    assert all(r.data["accepted"] is bool(accept) for r in offers)
    assert len(breaks) == (3 if accept else 0)
    assert all(math.isclose(b.data["duration_s"], 30.0, abs_tol=0.06) for b in breaks)
    assert res.measures["session"]["breaks_taken"] == len(breaks)


def test_yes_takes_a_thirty_second_break_and_no_goes_on(kit):
    cfg = CoachConfig(user_name="Alice", schedule=(Segment("imitation", 60, True), Segment("workout", 60, True),
                                                    Segment("imitation", 60)), session_minutes=6)
    d = kit.Driver(Session(cfg, None, rng=1), fidget=True)
    d.run_until(kit.is_say("break_offer"), 100)
    d.quiet()
    d.press(Button.YES)
    start = d.run_until(kit.is_say("break_start"), 2)
    t0 = d.t
    end = d.run_until(kit.is_say("break_end"), 40)
    assert 30.0 <= d.t - t0 <= 35.0 and start and end  # 30 s of rest after the opening words
    d.run_until(kit.is_say("break_offer"), 120)
    d.quiet()
    d.press(Button.NO)
    d.run_for(1.0)
    assert [r.data["accepted"] for r in d.records("break_offer")] == [True, False]
    assert len(d.records("break")) == 1


def test_the_break_button_works_in_the_middle_of_an_exercise_and_rests_until_yes(kit):
    d = kit.Driver(kit.game_session("workout"))
    d.run_until(kit.is_demo("workout"))
    d.run_for(0.5)
    d.press(Button.BREAK)
    out = d.run_for(0.1)
    assert any(isinstance(a, RestArms) for a in out)
    start = next(a for a in out if isinstance(a, Say) and a.category == "break_start")
    assert "press Yes when you're ready" in start.text or "Press Yes when you" in start.text
    assert d.records("exercise")[-1].data["outcome"] == "interrupted"
    d.press(Button.BREAK)  # pressed again during the break: still resting
    d.run_for(90.0)
    assert not d.says(d.t - 90.0, "break_end"), "a requested break lasts until she is ready"
    assert d.says(d.t - 90.0, "break_start"), "a gentle reminder that Yes ends it"
    d.press(Button.YES)
    d.run_until(kit.is_say("break_end"), 5)
    resume = d.run_until(kit.is_say("game_intro"), 10)
    title = "the Workout game"
    assert resume.text in [r.format(title=title, title_cap="The Workout game") for r in P.GAME_RESUME]
    d.run_until(kit.is_demo("workout"), 10)
    assert [r.data["requested_by"] for r in d.records("break")] == ["button"]
    assert d.records("break")[-1].data["duration_s"] >= 80.0


def test_the_break_button_works_during_the_greeting(kit):
    d = kit.Driver(kit.game_session("workout"))
    d.step()
    d.press(Button.BREAK)
    d.run_until(kit.is_say("break_start"), 1)
    d.run_for(30.0)  # the greeting finishes first, then the rest lasts until Yes
    d.press(Button.YES)
    d.run_until(kit.is_say("break_end"), 5)
    assert d.records("break")[-1].data["duration_s"] >= 10.0
    assert d.run_until(kit.is_demo("workout"), 30)


# ------------------------------------------------------------------- selection modes
def test_fixed_cycle_plays_workout_imitation_memory_in_turn():
    cfg = CoachConfig(user_name="Alice", game_selection="fixed_cycle", games=("workout", "imitation", "memory"),
                      session_minutes=10)
    res = simulate_session(cfg, SimulatedUser("typical", seed=2), seed=2)
    games = [r.data["game"] for r in res.records if r.kind == "game_start"]
    assert len(games) >= 5 and games == [("workout", "imitation", "memory")[i % 3] for i in range(len(games))]


def test_random_mode_changes_game_at_every_interval():
    cfg = CoachConfig(user_name="Alice", game_selection="random", session_minutes=10)
    res = simulate_session(cfg, SimulatedUser("typical", seed=2), seed=5)
    starts = [r for r in res.records if r.kind == "game_start"]
    games = [r.data["game"] for r in starts]
    assert len(games) >= 4 and all(a != b for a, b in zip(games, games[1:]))
    assert all(r.data["chosen_by"] == "random" for r in starts)


def test_user_choice_plays_the_game_picked_with_yes_and_continues_on_no(kit):
    cfg = CoachConfig(user_name="Alice", game_selection="user_choice", games=("workout", "imitation", "memory"),
                      session_minutes=8)
    d = kit.Driver(Session(cfg, None, rng=4), fidget=True)
    offer = d.run_until(lambda a: isinstance(a, Say) and a.category == "choice_offer" and a.game == "imitation")
    d.quiet()
    d.press(Button.YES)
    d.run_for(0.5)
    first = d.records("game_start")[-1].data
    assert first["game"] == "imitation" and first["chosen_by"] == "user"
    d.run_until(kit.is_say("choice_question"), 200)
    d.quiet()
    t_no = d.t
    d.press(Button.NO)
    d.run_for(5.0)
    again = d.records("game_start")[-1].data
    assert len(d.records("game_start")) == 2 and again["game"] == "imitation"
    assert again["intro"] == "none" and not d.says(t_no, "game_intro") and not d.says(t_no, "transition")
    d.run_until(kit.is_say("choice_question"), 200)
    d.quiet()
    d.press(Button.YES)
    offer = d.run_until(lambda a: isinstance(a, Say) and a.category == "choice_offer" and a.game == "memory", 30)
    d.quiet()
    d.press(Button.YES)
    d.run_for(0.5)
    assert d.records("game_start")[-1].data["game"] == "memory" and offer


# ------------------------------------------------------------------- bad input
def test_bad_observations_and_times_are_refused_with_the_reason():
    with pytest.raises(CoachError, match="non-finite"):
        Observation(left=ArmAngles(float("nan"), 0))
    with pytest.raises(CoachError, match="buttons"):
        Observation(buttons=("maybe",))
    with pytest.raises(CoachError, match="ArmAngles"):
        Observation(left=(90, 0))
    s = Session(CoachConfig())
    s.step(5.0, Observation())
    with pytest.raises(CoachError, match="non-decreasing"):
        s.step(4.0, Observation())
    with pytest.raises(CoachError, match="Observation"):
        s.step(6.0, {"left": None})
    assert s.next_wakeup(5.0) <= 5.0 + s.tick_s


def test_string_buttons_are_accepted():
    assert Observation(buttons=("yes", "attempt")).buttons == (Button.YES, Button.ATTEMPT)


def test_no_user_in_view_draws_a_request_to_sit_in_front(kit):
    d = kit.Driver(kit.game_session("workout"))
    d.run_until(kit.is_demo("workout"))
    d.pose(None, None)
    say = d.run_until(kit.is_say("presence"), 15)
    from skills.coach.session import PRESENCE_WAIT

    assert say.text in PRESENCE_WAIT  # "I can't see you. Please sit in front of me; I'll wait." or a variant
    # the game paused: the exercise on show was interrupted, not scored as a failure
    assert [r.data["outcome"] for r in d.records("exercise")] in ([], ["interrupted"])


def test_a_gesture_does_not_fail_while_the_user_is_out_of_view(kit):
    d = kit.Driver(kit.game_session("workout"))
    demo = d.run_until(kit.is_demo("workout"))
    d.pose(None, None)
    d.run_for(40.0)  # longer than the 30-s failure timeout: the game pauses instead
    assert [r.data["outcome"] for r in d.records("exercise")] in ([], ["interrupted"])
    d.pose(*kit.pose_of(kit.gesture(demo.gesture)))  # back in view
    again = d.run_until(kit.is_demo("workout"), 10.0)  # the game resumes with a demonstration
    d.pose(*kit.pose_of(kit.gesture(again.gesture)))
    rec = d.run_until(lambda a: isinstance(a, Record) and a.kind == "exercise"
                      and a.data["outcome"] != "interrupted", 5.0)
    assert rec.data["outcome"] == "success"


def test_next_wakeup_is_always_in_the_future_so_an_agent_never_spins(kit):
    d = kit.Driver(kit.game_session("workout"))
    d.run_until(kit.is_demo("workout"))
    d.press(Button.BREAK)
    for _ in range(900):  # through the break and beyond
        now = d.t
        d.step()
        assert now < d.session.next_wakeup(now) <= now + d.session.tick_s
