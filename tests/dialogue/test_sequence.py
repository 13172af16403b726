"""Ranking the instruction-sequence candidates of different tag arrays (seed §9.1.1 step 5)."""
from __future__ import annotations

import copy

import pytest

from dialogue import Dialogue
from dialogue.naive_bayes import Label, Observation


def _taught(model, preferred: Observation, label: Label, rival: Observation):
    """A copy of the model taught (online, 30 times) to like ``preferred`` as ``label`` more than ``rival``."""
    m = copy.deepcopy(model)
    for _ in range(30):
        m.learn(preferred, label)
    assert m.infer(preferred).probability > m.infer(rival).probability
    return m


def test_a_reading_that_leaves_instruction_words_unparsed_loses_whatever_its_probability(home_kb, model):
    # "back" is a particle (put it back: to where it was) or a verb; as a verb it starts no S, and
    # the tag array then reads only "put it" (put down). Teach the model to like that partial
    # reading more than the full one: the full reading must still win, because it accounts for a
    # word the other leaves unparsed.
    m = _taught(model, Observation("put", 1, "none", "mobile", "none"), Label("object_action", "down", "none"),
                rival=Observation("put", 1, "none", "mobile", "back"))
    d = Dialogue(home_kb, m)
    d.interpret("Pick up the remote")
    ins, = d.interpret("Put it back").instructions
    assert ins.text.lower() == "put it back" and ins.figure == "R1"


def test_fillers_do_not_count_as_unparsed_content(home_kb, talk):
    # "can" is a filler or a noun; neither tag array parses it, and the request is the same.
    out, = talk(home_kb, "Can you pick up the remote please")
    ins, = out.instructions
    assert (ins.command, ins.figure) == ("object_action", "R1")


def test_an_impossible_request_is_explained_by_the_reading_whose_words_ground(home_kb, model):
    # "put [the kitchen] on [the table]": the room cannot be moved. "put [the kitchen on the
    # table]" (down) has an NP that describes nothing (no kitchen is on a table); it must not be
    # the one explained even when the model finds it the more probable.
    m = _taught(model, Observation("put", 1, "none", "room", "none"), Label("object_action", "down", "none"),
                rival=Observation("put", 2, "room", "static", "on"))
    out = Dialogue(home_kb, m).interpret("Put the kitchen on the table")
    assert out.instructions == () and out.clarification is None
    assert "can't move the kitchen" in out.reply, out.reply


def test_an_anaphor_does_not_take_what_the_utterance_goes_on_to_name(study, talk):
    # After "put the bottle next to the cereal" the cereal is the most recent reference, but
    # "pick it up and put it next to the cereal" names the cereal itself: both "it" are the bottle
    # (as in Table 10.3, "pick it up and put it between the cereal and the milk").
    first, second = talk(study, "Put the bottle next to the cereal", "Pick it up and put it next to the cereal")
    assert [(i.command, i.figure, i.reference) for i in first.instructions] == [
        ("object_movement", "bottle", ("cereal",))]
    assert [(i.command, i.figure) for i in second.instructions] == [
        ("object_action", "bottle"), ("object_movement", "bottle")]


@pytest.mark.parametrize("kb,utterance,figure,ssr,reference", [
    ("home", "Put the remote next to the tv", "R1", "near", ("F-tv",)),
    ("home", "Put the oil near the stove", "OIL", "near", ("F-stove",)),
    ("study", "Put the bottle on the dinner table", "bottle", "on", ("T2",)),  # where it already is
])
def test_a_pp_that_restricts_nothing_is_the_destination(kb, utterance, figure, ssr, reference, world, talk):
    # "put [the remote next to the tv]" (put down) parses too, but with one remote in the home the
    # PP identifies nothing: it says where the remote should go.
    out, = talk(world(kb), utterance)
    assert out.clarification is None
    assert [(i.command, i.figure, i.ssr, i.reference) for i in out.instructions] == [
        ("object_movement", figure, ssr, reference)]


@pytest.mark.parametrize("utterance,command,ssr", [
    ("Go stand by the coffee table", "robot_movement", "near"),  # not "go to [stand by the ...]"
    ("Turn to face me", "robot_orientation", None),  # not "turn to [face me]"
])
def test_words_that_ground_nothing_are_not_accounted_for(home_kb, talk, utterance, command, ssr):
    out, = talk(home_kb, utterance)
    assert out.clarification is None, out.reply
    ins, = out.instructions
    assert ins.command == command and (ssr is None or ins.ssr == ssr)
