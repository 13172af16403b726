"""The out-of-scope screen is conservative by construction: a verb that is one of our commands
only with a place, a disposal, a put onto a person or an idiom of "take" is declined unless the
words name a place of ours; with a place, the same verbs still run. Also the smaller readings
found on the second development batch: the recipient said first ("bring to me X"), a colour in
a relative clause, "whoops" before a correction, and rooms sharing a name in a "which" question.
Examples are our own, on the shipped and corpus maps; none is a corpus item."""
from __future__ import annotations

import pytest


def _declined(out):
    assert out.instructions == [] or list(out.instructions) == [], out.reply
    assert out.clarification is None, out.reply
    assert out.reply.startswith(("Sorry", "I don't know where")), out.reply
    return out.reply


@pytest.mark.parametrize("mp,utterance", [
    ("flat", "chuck the newspaper out"),
    ("flat", "toss the jar away"),
    ("home", "bin the coke can"),
    ("carehome", "dump the magazine"),
    ("flat", "tidy the radio away"),
    ("home", "put the remote away"),
])
def test_disposal_and_put_away_without_a_place_are_declined(scene_kb, talk, mp, utterance):
    _declined(talk(scene_kb(mp), utterance)[0])


def test_a_disposal_verb_with_a_place_is_a_put(scene_kb, talk):
    out = talk(scene_kb("flat", holding="MAG"), "toss the magazine onto the armchair")[0]
    assert [(i.command, i.figure, i.reference) for i in out.instructions] == \
        [("object_movement", "MAG", ("F-armchair",))], out.reply


@pytest.mark.parametrize("mp,utterance", [
    ("flat", "shove the sofa"),
    ("home", "hide the olive oil"),
    ("carehome", "drag the armchair"),
    ("flat", "tip the jug"),
    ("home", "push the couch please"),
])
def test_verbs_that_need_a_place_are_declined_without_one(scene_kb, talk, mp, utterance):
    reply = _declined(talk(scene_kb(mp), utterance)[0])
    assert "can't" in reply


@pytest.mark.parametrize("mp,holding,utterance,figure,reference", [
    ("flat", "KEYS", "hang the keys in the study", "KEYS", "study"),
    ("home", "R1", "hide the remote under the couch", "R1", "F-couch"),
])
def test_verbs_that_need_a_place_run_with_one(scene_kb, talk, mp, holding, utterance, figure, reference):
    out = talk(scene_kb(mp, holding=holding), utterance)[0]
    assert [(i.command, i.figure, i.reference) for i in out.instructions] == \
        [("object_movement", figure, (reference,))], out.reply


@pytest.mark.parametrize("mp,utterance", [
    ("carehome", "put the slippers on me"),
    ("lab", "place the mug on mary"),
    ("flat", "leave the telly on"),
    ("home", "keep the tv on"),
])
def test_dressing_a_person_and_leaving_a_device_on_are_declined(scene_kb, talk, mp, utterance):
    _declined(talk(scene_kb(mp), utterance)[0])


def test_leave_with_a_surface_is_still_a_put(scene_kb, talk):
    out = talk(scene_kb("flat", holding="RADIO"), "leave the radio on the desk")[0]
    assert [(i.command, i.figure, i.reference) for i in out.instructions] == \
        [("object_movement", "RADIO", ("F-desk",))], out.reply


@pytest.mark.parametrize("utterance", ["take a nap", "take a seat", "take my pulse", "take a photo"])
def test_idioms_of_take_are_declined_not_asked_about(scene_kb, talk, utterance):
    _declined(talk(scene_kb("carehome"), utterance)[0])


@pytest.mark.parametrize("utterance,figure", [
    ("give to me the remote", "REMOTE"),
    ("please hand to me my keys", "KEYS"),
])
def test_the_recipient_said_first_is_a_retrieval(scene_kb, talk, utterance, figure):
    out = talk(scene_kb("flat"), utterance)[0]
    assert [(i.command, i.figure, i.reference) for i in out.instructions] == \
        [("object_retrieval", figure, ("user",))], out.reply


def test_a_colour_in_a_relative_clause_restricts_the_noun(scene_kb, talk):
    out = talk(scene_kb("flat"), "bring me the mug which is blue")[0]
    assert [(i.command, i.figure) for i in out.instructions] == [("object_retrieval", "MUG2")], out.reply


def test_whoops_before_a_correction_corrects_the_last_instruction(scene_kb, talk):
    first, fixed = talk(scene_kb("flat"), "go to the study", "whoops, I meant the bathroom")
    assert [i.reference for i in first.instructions] == [("study",)]
    kept = [(i.command, i.reference) for i in fixed.instructions if i.alteration != "cancel"]
    assert kept == [("robot_movement", ("bathroom",))], fixed.reply


def test_rooms_sharing_a_name_are_told_apart_in_a_question(scene_kb, talk):
    out = talk(scene_kb("flat"), "go to the wardrobe")[0]
    assert out.clarification is not None, out.reply
    assert "main bedroom" in out.reply and "spare bedroom" in out.reply, out.reply


def test_a_terse_note_thing_then_place_is_a_put(scene_kb, talk):
    out = talk(scene_kb("home", holding="R1"), "Remote. Left end of the couch.")[0]
    assert [(i.command, i.figure, i.reference) for i in out.instructions] == \
        [("object_movement", "R1", ("F-couch",))], out.reply


def test_a_terse_note_that_names_no_place_is_not_guessed(scene_kb, talk):
    out = talk(scene_kb("home", holding="R1"), "Remote, couch")[0]
    assert list(out.instructions) == [], out.reply


def test_put_it_there_with_no_place_said_asks_where(scene_kb, talk):
    out = talk(scene_kb("carehome", holding="MAG"), "set it there")[0]
    assert list(out.instructions) == [] and out.clarification is not None, out.reply
    assert out.reply.startswith("Where should I put it?"), out.reply


def test_there_after_a_place_is_that_place(scene_kb, talk):
    _, out = talk(scene_kb("carehome", holding="MAG"), "go to the round table", "put it there")
    assert [(i.command, i.figure, i.reference) for i in out.instructions] == \
        [("object_movement", "MAG", ("F-table",))], out.reply


@pytest.mark.parametrize("mp,utterance,figure,reference", [
    ("flat", "dad would like his newspaper on the armchair", "PAPER", "F-armchair"),
    ("carehome", "Nan wants her magazine on the round table", "MAG", "F-table"),
])
def test_a_wish_for_a_thing_to_be_somewhere_is_a_put(scene_kb, talk, mp, utterance, figure, reference):
    out = talk(scene_kb(mp), utterance)[0]
    assert [(i.command, i.figure, i.reference) for i in out.instructions] == \
        [("object_movement", figure, (reference,))], out.reply


def test_a_wish_for_a_thing_from_somewhere_is_not_a_put(scene_kb, talk):
    out = talk(scene_kb("flat"), "I need the keys from the hall table")[0]
    assert all(i.command != "object_movement" for i in out.instructions), out.reply


@pytest.mark.parametrize("utterance", ["I want the radio on", "can I have the telly off please", "I'd like the radio on"])
def test_a_device_wanted_on_or_off_is_declined_not_fetched(scene_kb, talk, utterance):
    _declined(talk(scene_kb("flat"), utterance)[0])


def test_a_wish_with_a_relative_clause_restricts_and_does_not_put(scene_kb, talk):
    out = talk(scene_kb("flat"), "Dad would like the one that's on the armchair")[0]
    assert all(i.command != "object_movement" for i in out.instructions), out.reply
