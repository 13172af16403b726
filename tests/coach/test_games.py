"""Each game's rules on scripted arm states (seed-coach §4.1–4.4; Fasola §4.3)."""
from __future__ import annotations

import re

from bus_schemas.perception import ArmAngles
from skills.coach import Button, CoachConfig, Demonstrate, MirrorUser, Record, Say, Segment, gesture, simulate_session
from skills.coach import phrases as P
from skills.coach.gestures import MEMORY_POOL, same_target
from world2d.user_model import SimulatedUser


def _exercise(a) -> bool:
    return isinstance(a, Record) and a.kind == "exercise"


def _wrong_pose(g):
    """Each constrained arm 60° off its target (lowered if high, raised if low)."""
    out, verbs = [], {}
    for side, pose in (("left", g.left), ("right", g.right)):
        if pose is None:
            out.append(ArmAngles(0.0, 0.0))
            continue
        s = pose.shoulder_deg - 60 if pose.shoulder_deg >= 60 else pose.shoulder_deg + 60
        verbs[side] = "raise" if pose.shoulder_deg > s else "lower"
        out.append(ArmAngles(s, pose.elbow_deg))
    return out, verbs


# ------------------------------------------------------------------- Workout
def _praise_text(text: str) -> bool:
    """A line from one of the praise banks, with or without the user's name."""
    plain = re.sub(r", [A-Z][a-z]+([!.])$", r"\1", text)
    return plain in P.PRAISE + P.PRAISE_EFFORT + P.PRAISE_IMPROVED + P.PRAISE_BOTH + P.PRAISE_STEADY


def test_workout_success_is_praised_on_a_varied_schedule_not_every_time(kit):
    d = kit.Driver(kit.game_session("workout", seconds=140.0))
    first = d.run_until(kit.is_demo("workout"))
    demo, praised, successes = first, 0, 0
    for _ in range(14):
        d.pose(*kit.pose_of(gesture(demo.gesture)))
        t_pose = d.t
        rec = d.run_until(_exercise, 3.0)
        assert rec.data["outcome"] == "success" and rec.data["feedback"] == 0
        assert d.t - t_pose < 0.5, "done after a short dwell"
        successes += 1
        nxt = d.run_until(kit.is_demo("workout"), 10.0)
        assert nxt.gesture != demo.gesture
        said = [a for t, a in d.trace if isinstance(a, Say) and a.category == "praise" and t >= t_pose]
        for p in said:
            assert _praise_text(p.text), p.text
            assert praise_t(d, nxt) - praise_t(d, p) >= 0.8, "the next demonstration waits for the praise"
        praised += len(said)
        d.pose(kit.REST, kit.REST)
        demo = nxt
    assert 3 <= praised <= successes - 4, f"{praised} praises for {successes} successes"


def praise_t(d, say):
    return next(t for t, a in d.trace if a is say)


def test_workout_wrong_pose_draws_a_correction_naming_arm_and_direction(kit):
    d = kit.Driver(kit.game_session("workout", seed=11))
    demo = d.run_until(kit.is_demo("workout"))
    g = gesture(demo.gesture)
    (wl, wr), verbs = _wrong_pose(g)
    d.pose(wl, wr)
    c = d.run_until(kit.is_say("correction"), 8.0)
    words = {"raise": ("raise", "lift"), "lower": ("lower", "bring down")}
    text = c.text.lower()
    if len(verbs) == 2 and len(set(verbs.values())) == 1:
        assert any(f"{w} both arms" in text for w in words[next(iter(verbs.values()))]), text
    else:
        for side, verb in verbs.items():
            assert any(f"{w} your {side} arm" in text for w in words[verb]), text
    d.pose(*kit.pose_of(g))
    rec = d.run_until(_exercise, 5.0)
    assert rec.data["outcome"] == "success" and rec.data["feedback"] >= 1


def test_workout_wrong_arm_is_corrected_by_arm(kit):
    # Find a one-arm demonstration, then answer it with the other arm.
    d = kit.Driver(kit.game_session("workout", seed=5))
    while True:
        demo = d.run_until(kit.is_demo("workout"))
        g = gesture(demo.gesture)
        if not g.two_arm and (g.left or g.right).shoulder_deg >= 90:
            break
        d.pose(*kit.pose_of(g))
        d.run_until(_exercise, 3.0)
        d.pose(kit.REST, kit.REST)
    side, other = ("left", "right") if g.left is not None else ("right", "left")
    pose = (g.left or g.right).angles
    d.pose(*((ArmAngles(0, 0), pose) if side == "left" else (pose, ArmAngles(0, 0))))  # wrong arm up
    c = d.run_until(kit.is_say("correction"), 8.0)
    assert f"raise your {side} arm" in c.text.lower() or f"lift your {side} arm" in c.text.lower()


def test_workout_no_movement_draws_a_prompt_not_a_correction(kit):
    d = kit.Driver(kit.game_session("workout"))
    demo = d.run_until(kit.is_demo("workout"))
    t0 = d.t
    prompt = d.run_until(kit.is_say("prompt"), 10.0)
    assert prompt.text in P.PROMPT_MOVE
    assert 5.5 <= d.t - t0 <= 8.5
    assert not d.says(t0, "correction")


def test_workout_corrects_twice_then_shows_again_then_gives_up_with_empathy(kit):
    d = kit.Driver(kit.game_session("workout"))
    demo = d.run_until(kit.is_demo("workout"))
    t0 = d.t
    (wl, wr), _ = _wrong_pose(gesture(demo.gesture))
    wiggle = ArmAngles(wl.shoulder_deg + 8.0, wl.elbow_deg)  # moving, but never right
    while True:  # a user who keeps trying, wrongly: no check-in, corrections then a re-demonstration
        d.pose(wiggle if int(d.t) % 6 < 3 else wl, wr)
        done = [a for a in d.step() if _exercise(a)]
        if done:
            rec = done[0]
            break
        assert d.t - t0 < 60.0
    assert rec.data["outcome"] == "fail" and rec.data["feedback"] == 3
    assert len(d.says(t0, "correction")) == 2, "at most two corrections per gesture"
    assert len(d.says(t0, "redemo")) == 1 and [a for a in d.demos(t0) if a.gesture == demo.gesture]
    assert not d.says(t0, "check_in"), "a moving user is not asked whether she is all right"
    emp = d.says(t0, "empathy")[-1]
    assert any(emp.text.endswith(w) for w in P.WORKOUT_FAILED)
    assert d.run_until(kit.is_demo("workout"), 10.0).gesture != demo.gesture


def test_workout_reports_the_score_every_five(kit):
    d = kit.Driver(kit.game_session("workout"))
    for _ in range(5):
        demo = d.run_until(kit.is_demo("workout"))
        d.pose(*kit.pose_of(gesture(demo.gesture)))
        d.run_until(_exercise, 3.0)
    score = d.run_until(kit.is_say("score"), 5.0)
    assert "5" in score.text


# ------------------------------------------------------------------- Sequence
def test_sequence_counts_three_repetitions_of_the_pair(kit):
    d = kit.Driver(kit.game_session("sequence"))
    a = d.run_until(kit.is_demo("sequence", 1))
    b = d.run_until(kit.is_demo("sequence", 2))
    assert not same_target(gesture(a.gesture), gesture(b.gesture))
    d.run_until(kit.is_say("your_turn"), 10.0)
    d.quiet()
    counts = []
    for rep in range(3):
        for demo in (a, b):
            d.pose(*kit.pose_of(gesture(demo.gesture)))
            rec = d.run_until(_exercise, 3.0)
            assert rec.data["gesture"] == demo.gesture and rec.data["outcome"] == "success"
            d.run_for(0.5)
        counts.append(next(s.text for s in reversed(d.says(category="count"))))
    assert counts == ["One!", "Two!", "Three!"]
    assert len(d.records("sequence_pair")) == 3 and len(d.records("sequence_done")) == 1
    t_done = d.t
    d.run_for(10.0)
    assert all(_praise_text(p.text) for p in d.says(category="praise"))
    assert [x for x in d.demos(t_done - 1.0) if x.position == 1], "a new pair follows"


def test_sequence_stuck_user_gets_the_gesture_again(kit):
    d = kit.Driver(kit.game_session("sequence"))
    a = d.run_until(kit.is_demo("sequence", 1))
    d.run_until(kit.is_say("your_turn"), 10.0)
    d.quiet()
    t0 = d.t
    redemo = d.run_until(kit.is_demo("sequence", 1), 15.0)
    assert redemo.gesture == a.gesture and d.t - t0 >= 9.0
    assert any(s.category == "redemo" for s in d.says(t0))


# ------------------------------------------------------------------- Imitation
def test_imitation_mirrors_the_user_and_prompts_after_a_pause(kit):
    d = kit.Driver(kit.game_session("imitation", seconds=90.0))
    d.run_until(kit.is_say("game_intro"))
    d.quiet()
    d.pose(ArmAngles(170, 0), ArmAngles(45, 30))
    out = d.run_for(1.5)
    mirror = [a for a in out if isinstance(a, MirrorUser)]
    assert len(mirror) >= 25, "one target per frame"
    last = mirror[-1]
    assert abs(last.robot_right.shoulder_deg - 170) < 2 and abs(last.robot_left.shoulder_deg - 45) < 2
    t0 = d.t
    prompt = d.run_until(kit.is_say("prompt"), 8.0)
    assert prompt.text in P.PROMPT_IMITATION and 4.5 <= d.t - t0 + 1.5 <= 7.0
    d.run_for(20.0)
    assert not d.says(category="correction"), "no instructive feedback in Imitation"


# ------------------------------------------------------------------- Memory
def _memory_round(d, kit, shown, wrong_at=None):
    """Perform gestures 1..n; a wrong pose at ``wrong_at`` first. Returns the robot's replies."""
    replies = []
    for k in sorted(shown):
        g = gesture(shown[k])
        if k == wrong_at:
            bad = next(m for m in MEMORY_POOL if not same_target(m, g))
            d.pose(*kit.pose_of(bad))
            d.run_for(0.3)
            d.press(Button.ATTEMPT)
            reply = d.run_until(lambda a: isinstance(a, Say) and a.category in ("empathy", "redemo"), 2.0)
            again = d.run_until(kit.is_demo("memory", k), 1.0)
            assert again.gesture == shown[k]
            replies.append(reply.text)
            d.quiet()
        d.pose(*kit.pose_of(g))
        d.run_for(0.3)
        d.press(Button.ATTEMPT)
        replies.append(d.run_until(kit.is_say("count"), 2.0).text)
        d.quiet()
    return replies


def _collect_shown(d, kit, shown):
    """Step until the robot says "your turn"; note every Memory gesture shown since the last call."""
    seen = getattr(d, "_memory_seen", 0)
    while True:
        for a in [a for _, a in d.trace[seen:]]:
            seen += 1
            if isinstance(a, Demonstrate) and a.game == "memory":
                shown[a.position] = a.gesture
            if isinstance(a, Say) and a.category == "your_turn":
                d._memory_seen = seen
                d.quiet()
                return
        d.step()


def test_memory_adds_two_gestures_after_a_full_recall_and_helps_on_failure(kit):
    d = kit.Driver(kit.game_session("memory", seconds=400.0, minutes=12.0))
    shown: dict[int, str] = {}
    _collect_shown(d, kit, shown)
    assert sorted(shown) == [1, 2]
    assert _memory_round(d, kit, shown) == ["One!", "Two!"]
    rnd = d.records("memory_round")[-1].data
    assert rnd["score"] == 2 and not rnd["helped"]
    assert d.records("high_score")[-1].data == {"game": "memory", "score": 2, "previous": 0}
    _collect_shown(d, kit, shown)
    assert sorted(shown) == [1, 2, 3, 4], "two more after an unaided recall"
    replies = _memory_round(d, kit, shown, wrong_at=3)
    assert any(replies[2].endswith(w.format(k="three")) for w in P.MEMORY_AGAIN)
    assert any(replies[2].startswith(e) for e in P.EMPATHY)
    rnd = d.records("memory_round")[-1].data
    assert rnd == {"shown": 4, "score": 2, "helped": True, "complete": True}
    _collect_shown(d, kit, shown)  # the retry: same length, nothing new shown
    assert sorted(shown) == [1, 2, 3, 4]
    assert any(s.text in P.MEMORY_RETRY for s in d.says())
    assert _memory_round(d, kit, shown) == ["One!", "Two!", "Three!", "Four!"]
    assert d.records("high_score")[-1].data["score"] == 4
    _collect_shown(d, kit, shown)
    assert sorted(shown) == [1, 2, 3, 4, 5, 6]
    attempts = d.records("memory_attempt")
    assert len(attempts) == 2 + 5 + 4 and sum(not r.data["correct"] for r in attempts) == 1


def test_memory_reminds_then_reshows_when_no_attempt_comes(kit):
    d = kit.Driver(kit.game_session("memory"))
    shown: dict[int, str] = {}
    _collect_shown(d, kit, shown)
    t0 = d.t
    a, b = ArmAngles(30.0, 0.0), ArmAngles(50.0, 0.0)
    while True:  # moving (thinking aloud with her arms) but never pressing
        d.pose(a if int(d.t) % 4 < 2 else b, kit.REST)
        said = [x for x in d.step() if isinstance(x, Say) and x.category == "reminder"]
        if said:
            rem = said[0]
            break
    assert rem.text in [w.format(k="one") for w in P.MEMORY_REMIND] and d.t - t0 >= 14.9
    while True:
        d.pose(a if int(d.t) % 4 < 2 else b, kit.REST)
        again = [x for x in d.step() if isinstance(x, Demonstrate) and x.game == "memory" and x.position == 1]
        if again:
            break
        assert d.t - t0 < 40.0
    assert again[0].gesture == shown[1]
    assert not d.says(t0, "check_in")


def test_memory_in_the_plain_condition_helps_without_empathy(kit):
    d = kit.Driver(kit.game_session("memory", relational=False))
    shown: dict[int, str] = {}
    _collect_shown(d, kit, shown)
    replies = _memory_round(d, kit, shown, wrong_at=1)
    assert replies[0] in [w.format(k="one") for w in P.MEMORY_AGAIN]


def test_praise_raises_the_eyebrows_and_the_next_demonstration_relaxes_them(kit):
    from skills.coach import FaceExpression
    d = kit.Driver(kit.game_session("workout"))
    for _ in range(8):  # praise comes within a few successes
        demo = d.run_until(kit.is_demo("workout"))
        d.pose(*kit.pose_of(gesture(demo.gesture)))
        d.run_until(_exercise, 3.0)
        d.run_for(1.0)
        d.pose(kit.REST, kit.REST)
        happy = [t for t, a in d.trace if isinstance(a, FaceExpression) and a.expression == "happy"]
        if happy:
            break
    assert happy, "praise within eight successes"
    assert d.run_until(lambda a: isinstance(a, FaceExpression), 10.0).expression == "neutral"
    assert d.run_until(kit.is_demo("workout"), 0.1), "relaxed as the next gesture is shown"


# ------------------------------------------------------------------- games end properly
def test_after_a_break_the_same_sequence_pair_resumes_at_the_interrupted_repetition(kit):
    d = kit.Driver(kit.game_session("sequence"))
    a = d.run_until(kit.is_demo("sequence", 1))
    b = d.run_until(kit.is_demo("sequence", 2))
    d.run_until(kit.is_say("your_turn"), 10.0)
    d.quiet()
    for demo in (a, b):  # repetition one
        d.pose(*kit.pose_of(gesture(demo.gesture)))
        d.run_until(_exercise, 3.0)
        d.run_for(0.5)
    d.press(Button.BREAK)
    d.run_until(kit.is_say("break_start"), 2.0)
    d.run_for(25.0)
    d.press(Button.YES)
    d.run_until(kit.is_say("break_end"), 5.0)
    again = [d.run_until(kit.is_demo("sequence", 1), 20.0), d.run_until(kit.is_demo("sequence", 2), 10.0)]
    assert [x.gesture for x in again] == [a.gesture, b.gesture], "the same pair, not a new one"
    assert any(s.text in P.SEQUENCE_RESUME for s in d.says(category="instruction"))
    d.run_until(kit.is_say("your_turn"), 10.0)
    d.quiet()
    for demo in (a, b):
        d.pose(*kit.pose_of(gesture(demo.gesture)))
        d.run_until(_exercise, 3.0)
        d.run_for(0.5)
    assert [r.data["rep"] for r in d.records("sequence_pair")] == [1, 2], "the count carries on: two, not one"


def test_after_a_break_the_same_memory_sequence_resumes(kit):
    d = kit.Driver(kit.game_session("memory", seconds=400.0, minutes=12.0))
    shown: dict[int, str] = {}
    _collect_shown(d, kit, shown)
    _memory_round(d, kit, shown)
    _collect_shown(d, kit, shown)
    assert sorted(shown) == [1, 2, 3, 4]
    before = dict(shown)
    d.press(Button.BREAK)
    d.run_until(kit.is_say("break_start"), 2.0)
    d.run_for(20.0)
    d.press(Button.YES)
    d.run_until(kit.is_say("break_end"), 5.0)
    again: dict[int, str] = {}
    t_back = d.t
    _collect_shown(d, kit, again)
    assert again == before, "the gestures shown so far, shown again in the same order"
    assert any(s.text in P.MEMORY_RESHOW for s in d.says(t_back))
    assert _memory_round(d, kit, again) == ["One!", "Two!", "Three!", "Four!"]


def test_a_memory_round_is_played_to_its_end_and_a_wrong_answer_is_answered_at_time_up(kit):
    d = kit.Driver(kit.game_session("memory", seconds=60.0, minutes=10.0))
    shown: dict[int, str] = {}
    _collect_shown(d, kit, shown)
    _memory_round(d, kit, shown)
    _collect_shown(d, kit, shown)  # round two starts before the game's minute is up
    game_end = d.session._game.end_time
    replies = []
    for k in (1, 2, 3):  # slowly, so the game's time runs out in the middle of the round
        d.run_for(9.0)
        d.pose(*kit.pose_of(gesture(shown[k])) if k != 3 else (kit.REST, kit.REST))
        d.run_for(0.3)
        d.press(Button.ATTEMPT)
        replies.append(d.run_until(lambda a: isinstance(a, Say) and a.category in ("count", "empathy"), 3.0))
        d.quiet()
    assert d.t > game_end, "the time is up by now"
    assert [r.category for r in replies] == ["count", "count", "empathy"], "the wrong answer gets its answer"
    assert any(replies[2].text.endswith(w.format(k="three")) for w in P.MEMORY_AGAIN)
    assert d.session.current_game == "memory", "the round goes on after time-up"
    d.pose(*kit.pose_of(gesture(shown[3])))
    d.run_for(0.3)
    d.press(Button.ATTEMPT)
    assert d.run_until(kit.is_say("count"), 3.0).text == "Three!"
    d.quiet()
    d.pose(*kit.pose_of(gesture(shown[4])))
    d.run_for(0.3)
    d.press(Button.ATTEMPT)
    assert d.run_until(kit.is_say("count"), 3.0).text == "Four!"
    rounds = d.records("memory_round")
    assert rounds[-1].data["shown"] == 4 and rounds[-1].data["complete"], "ended with the round, not in it"


def test_the_record_is_mentioned_once_a_session(kit, alice_history):
    cfg = CoachConfig(user_name="Alice", session_minutes=12,
                      schedule=(Segment("workout", 140), Segment("memory", 90), Segment("workout", 140),
                                Segment("memory", 90)))
    res = simulate_session(cfg, SimulatedUser("typical", seed=2), history=alice_history, seed=2)
    says = [a.text for _, a in res.trace if isinstance(a, Say)]
    workout_record = [t for t in says if any(b.format(best=40) in t for b in P.SCORE_BEST)]
    memory_record = [t for t in says if t in [m.format(best=4) for m in P.MEMORY_BEST]]
    assert len(workout_record) == 1 and len(memory_record) == 1, (workout_record, memory_record)


def test_the_session_does_not_end_right_after_a_correction(kit):
    for seed in range(6):
        res = simulate_session(CoachConfig(user_name="Alice", session_minutes=5),
                               SimulatedUser("frail", seed=seed), seed=seed)
        says = [(t, a) for t, a in res.trace if isinstance(a, Say)]
        farewell_t = next(t for t, a in says if a.category == "farewell")
        last_correction = [t for t, a in says if a.category == "correction"]
        if last_correction:
            assert farewell_t - last_correction[-1] >= 5.0, (seed, farewell_t, last_correction[-1])


def test_imitation_never_praises_a_user_who_is_hardly_moving(kit):
    """ "You make this look easy" is for someone moving freely; a user who changes pose rarely hears
    neutral commentary at most, and a still one no more than two prompts in a row."""
    d = kit.Driver(kit.game_session("imitation", seconds=90.0))
    d.run_until(kit.is_say("game_intro"))
    d.quiet()
    t0 = d.t
    poses = [ArmAngles(30, 0), ArmAngles(60, 0)]
    while d.t - t0 < 85.0:  # one slow change every 12 s, and the check-in never due
        p = poses[int((d.t - t0) / 12.0) % 2]
        d.pose(p, ArmAngles(0, 0))
        d.step()
    said = d.says(t0)
    assert not [s for s in said if s.text in P.IMITATION_COMMENT_MOVING], [s.text for s in said]
    prompts = [s for s in said if s.category == "prompt"]
    assert prompts and all(s.text in P.PROMPT_IMITATION for s in prompts)
