""""After that" between two steps is "then", also before a verb that is also a noun ("set",
"place", "leave") and before an elided step ("…, and after that the paper as well")."""
from __future__ import annotations

import pytest


def _steps(out):
    assert out.clarification is None, out.reply
    return [(i.command, i.action, i.figure, tuple(i.reference)) for i in out.instructions]


@pytest.mark.parametrize("utterance,second", [
    ("take the coke off the counter and after that set it on the dining table", "set"),
    ("pick up the tylenol, after that place it on the dining table", "place"),
    ("grab the remote and after this leave it on the dining table", "leave"),
    ("lift the olive oil off the counter, and after that put it on the dining table", "put"),
])
def test_after_that_starts_the_second_step_even_before_a_verb_that_is_a_noun(scene_kb, talk, utterance, second):
    steps = _steps(talk(scene_kb("home"), utterance)[0])
    assert len(steps) == 2, (second, steps)
    (c1, a1, f1, _), (c2, _, f2, ref2) = steps
    assert (c1, a1) == ("object_action", "pick_up")
    assert c2 == "object_movement" and f2 == f1 and ref2 == ("F-dtable",)


def test_after_that_before_an_elided_step_repeats_the_verb(scene_kb, talk):
    steps = _steps(talk(scene_kb("home"), "bring me the remote, and after that my shoes as well")[0])
    assert [s[0] for s in steps] == ["object_retrieval", "object_retrieval"]
    assert steps[0][2] != steps[1][2]


def test_after_that_at_the_start_is_no_step_of_its_own(scene_kb, talk):
    steps = _steps(talk(scene_kb("home"), "after that, go to the kitchen")[0])
    assert steps == [("robot_movement", None, "robot", ("kitchen",))]
