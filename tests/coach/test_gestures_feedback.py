"""Gesture library, matching and the feedback procedure's wording and variety rules (§4.0, §4.6.2)."""
from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bus_schemas.perception import ArmAngles
from skills.coach import CoachConfig, CoachError, HoldDetector, Say, gesture, matches
from skills.coach import phrases as P
from skills.coach.feedback import PhrasePicker, Voice, correction, estimate_speech_s
from skills.coach.gestures import (ELBOW_LIMITS, LIBRARY, MEMORY_POOL, SHOULDER_LIMITS, make_gesture,
                                   robot_targets, GOALPOST, OUT, UP, DOWN, UP_BENT, same_target)

A = ArmAngles


def test_library_respects_joint_limits_and_has_one_and_two_arm_gestures():
    assert len(LIBRARY) > 40
    assert any(g.left is None for g in LIBRARY) and any(g.right is None for g in LIBRARY)
    for g in LIBRARY:
        for _, pose in g.constrained():
            assert SHOULDER_LIMITS[0] <= pose.shoulder_deg <= SHOULDER_LIMITS[1]
            assert ELBOW_LIMITS[0] <= pose.elbow_deg <= ELBOW_LIMITS[1]
        assert not (g.left is DOWN and g.right is DOWN), "rest is not an exercise"
    assert all(g.two_arm for g in MEMORY_POOL)


def test_bad_gestures_are_rejected_with_a_reason():
    with pytest.raises(CoachError, match="crosses"):
        make_gesture(UP_BENT, UP_BENT)
    with pytest.raises(CoachError, match="at least one arm"):
        make_gesture(None, None)
    with pytest.raises(CoachError, match="unknown gesture"):
        gesture("L:flap/R:flap")


def test_matches_uses_the_tolerance_on_constrained_arms_only():
    g = gesture("L:out/R:any")
    assert matches(g, A(90 + 19, 24), A(170, 100))  # right arm free
    assert not matches(g, A(90 + 21, 0), None)
    assert not matches(g, A(90, 26), None)
    assert not matches(g, None, A(90, 0)), "an unseen constrained arm does not match"
    assert same_target(gesture("L:out/R:out"), gesture("L:out/R:any"))
    assert not same_target(gesture("L:out/R:out"), gesture("L:up/R:out"))


def test_hold_detector_needs_the_dwell_and_resets_on_a_miss():
    h = HoldDetector(dwell_s=0.25, min_frames=3)
    assert [h.update(t, True) for t in (0.0, 0.05, 0.10, 0.15, 0.20)] == [False] * 5
    assert h.update(0.25, True)
    h.update(0.30, False)
    assert not h.update(0.35, True) and not h.update(0.40, True)


def test_robot_mirrors_the_user_by_default_and_rests_a_free_arm():
    rl, rr = robot_targets(A(180, 0), None, mirror=True)
    assert rr == A(180, 0) and rl == A(0, 0)  # the robot's right arm shows the user's left
    rl, rr = robot_targets(A(180, 0), None, mirror=False)
    assert rl == A(180, 0)
    rl, _ = robot_targets(None, A(200, 150))
    assert rl == A(180, 120), "clamped to Bandit's limits"


# ------------------------------------------------------------------- corrections (seed wording)
def test_corrections_reproduce_the_seed_examples():
    c = correction(gesture("L:out/R:down"), A(0, 0), A(90, 0))
    assert c.text == "Raise your left arm and lower your right arm."
    c = correction(gesture("L:goalpost/R:any"), A(90, 50), None)
    assert c.text == "Bend your left forearm inward a little."
    c = correction(gesture("L:any/R:out"), None, A(90, 70))
    assert c.text == "Stretch out your right arm."
    prev = c
    c = correction(gesture("L:up/R:out"), A(90, 0), A(90, 0), previous=prev)
    assert c.text == "Now raise your left arm above your head."
    assert correction(gesture("L:up/R:out"), A(175, 5), A(95, 10)) is None


def test_correction_names_the_dominant_error_and_a_little():
    c = correction(gesture("L:any/R:diagonal_up"), None, A(105, 0))
    assert c.text == "Raise your right arm a little." and c.key == (("right", "shoulder", 1),)


# ------------------------------------------------------------------- variety rules
@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), size=st.integers(2, 14))
def test_phrase_picker_never_repeats_back_to_back(seed, size):
    bank = tuple(f"p{i}" for i in range(size))
    picker = PhrasePicker(random.Random(seed))
    picks = [picker.pick(bank) for _ in range(200)]
    assert all(a != b for a, b in zip(picks, picks[1:]))
    if size >= 5:  # the last three are avoided
        assert all(len({*picks[i:i + 4]}) == 4 for i in range(len(picks) - 3))


def _voice(relational: bool, seed: int = 1) -> Voice:
    return Voice(CoachConfig(user_name="Alice", relational=relational), random.Random(seed))


def test_a_repeated_correction_gets_a_filler_or_the_name_and_never_the_same_words():
    v = _voice(True)
    c = correction(gesture("L:out/R:down"), A(0, 0), A(90, 0))
    texts = []
    for _ in range(40):
        texts.append(next(a.text for a in v.correct(c) if isinstance(a, Say)))
    assert texts[0] == c.text
    assert all(a != b for a, b in zip(texts, texts[1:]))
    repeats = texts[1:]
    assert all(("just" in t.lower() or "try to" in t.lower() or "Alice" in t) for t in repeats)
    assert any("Alice" in t for t in repeats) and any("Alice" not in t for t in repeats)


def test_the_plain_condition_never_uses_the_name_nor_praise():
    v = _voice(False)
    c = correction(gesture("L:out/R:down"), A(0, 0), A(90, 0))
    texts = [next(a.text for a in v.correct(c) if isinstance(a, Say)) for _ in range(30)]
    assert not any("Alice" in t for t in texts)
    assert all(a != b for a, b in zip(texts, texts[1:]))
    assert v.praise() == []
    empathy = [a for a in v.empathy("Here is gesture five again.") if isinstance(a, Say)]
    assert empathy[0].text == "Here is gesture five again." and empathy[0].category == "redemo"


def test_relational_praise_and_empathy_draw_from_their_banks():
    v = _voice(True)
    praise = [a for a in v.praise(effort=True) if isinstance(a, Say)][0]
    assert praise.text.replace(", Alice", "") in P.PRAISE_EFFORT and praise.category == "praise"
    said = [a for _ in range(12) for a in v.praise() if isinstance(a, Say)]
    assert 2 <= len(said) <= 6, "plain successes are praised on a varied schedule, not every time"
    assert all(s.text.replace(", Alice", "") in P.PRAISE + P.PRAISE_BOTH + P.PRAISE_STEADY for s in said)
    emp = [a for a in v.empathy("Here is gesture five again.") if isinstance(a, Say)][0]
    assert emp.category == "empathy" and emp.text.endswith("Here is gesture five again.")
    assert any(emp.text.startswith(e) for e in P.EMPATHY)
    assert len(P.PRAISE) > 10, "the seed: more than ten ways to praise"


def test_voice_never_says_the_same_text_twice_in_a_row():
    v = _voice(True)
    a = [x for x in v.say("Keep going.", "commentary") if isinstance(x, Say)][0]
    b = [x for x in v.say("Keep going.", "commentary") if isinstance(x, Say)][0]
    assert a.text != b.text and b.utterance_id == a.utterance_id + 1


def test_speech_estimate_is_about_150_words_per_minute():
    text = " ".join(["word"] * 150)
    assert 59.0 < estimate_speech_s(text) < 61.5
    assert estimate_speech_s("Great job!") == pytest.approx(0.2 + 0.8 + 0.3)


def test_the_seed_utterances_are_in_the_banks():
    for line in ("Awesome!", "Nice job!", "Fantastic!", "Great job!"):
        assert line in P.PRAISE
    assert "Now you've got the hang of it." in P.PRAISE_IMPROVED
    assert "Oh, that's too bad!" in P.EMPATHY
    assert P.FILLERS == ("try to", "just")
    for bank in (P.PRAISE, P.EMPATHY, P.PROMPT_MOVE, P.PROMPT_IMITATION, P.IMITATION_COMMENT, P.TRANSITION,
                 P.SCORE, P.WORKOUT_DEMO):
        assert len(bank) >= 10 and len(set(bank)) == len(bank)
    assert [P.count_word(k) for k in (1, 2, 3)] == ["One", "Two", "Three"]
    assert P.number_word(5) == "five"
