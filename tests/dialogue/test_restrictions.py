"""How a reference is restricted, said the ways other people say it: negated relatives of a colour
or of an indefinite place, "whose", contact relatives about what someone did with the thing, a PP
chain after a relative, "whichever … is closer", a tied superlative, and the carry/pick frames of
fetch, get and take with a source then a goal."""
from __future__ import annotations

import pytest


def _one(out):
    assert out.clarification is None, out.reply
    ins, = out.instructions
    return ins


@pytest.mark.parametrize("map_name, utterance, figure", [
    ("carehome", "pass me the jar that isn't red", "J2"),      # a negated colour
    ("flat", "pick up the other jar, not the red one", "J2"),  # ", not the red one" after the noun
    ("home", "pick up the bottle that isn't on a table", "B2"),  # B1 and B3 stand on tables
    ("flat", "hand me the jar whose lid is blue", "J2"),
    ("flat", "fetch whichever knife is closer to the sink", "KN1"),
])
def test_a_restriction_picks_the_one_thing(scene_kb, talk, map_name, utterance, figure):
    assert _one(talk(scene_kb(map_name), utterance)[0]).figure == figure


def test_a_negated_colour_with_no_other_candidate_still_asks_nothing_wrong(scene_kb, talk):
    # two jars, neither excluded by a colour the map does not have: the question stays open
    out = talk(scene_kb("carehome"), "pass me the jar that isn't green")[0]
    assert out.clarification is not None and set(out.clarification.candidates) == {"J1", "J2"}


@pytest.mark.parametrize("utterance", ["bring me the mug that's in the study on the desk",
                                       "fetch the mug sitting on the desk in the study",
                                       "bring me the mug sitting in the study on the desk"])
def test_a_pp_chain_after_a_relative_says_where_the_object_is(scene_kb, talk, utterance):
    ins = _one(talk(scene_kb("flat"), utterance)[0])
    assert (ins.command, ins.figure, ins.reference, ins.constraints) == ("object_retrieval", "MUG2", ("user",), ())


@pytest.mark.parametrize("map_name, utterance, command, figure, reference", [
    ("bungalow", "fetch the cup I had my tea in, it's on the kitchen table", "object_retrieval", "MG1", ("user",)),
    ("cottage", "bring me the cup I was using", "object_retrieval", "MUG", ("user",)),
    ("bungalow", "fetch the pills I take in the morning", "object_retrieval", "M1", ("user",)),
    ("cottage", "take the newspaper tom was reading to the kitchen", "object_movement", "NEWS", ("kitchen",)),
])
def test_a_contact_relative_about_someones_doing_is_no_destination(scene_kb, talk, map_name, utterance, command,
                                                                   figure, reference):
    ins = _one(talk(scene_kb(map_name), utterance)[0])
    assert (ins.command, ins.figure, ins.reference) == (command, figure, reference)


def test_get_x_beside_y_is_a_pick_up_there(scene_kb, talk):
    ins = _one(talk(scene_kb("bungalow"), "get the book that's beside the bed")[0])
    assert (ins.command, ins.action, ins.figure) == ("object_action", "pick_up", "BK1")


def test_a_source_then_a_goal_is_one_carry(scene_kb, talk):
    ins = _one(talk(scene_kb("cottage"), "take the washing powder out of the utility room and into the kitchen")[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "DET", ("kitchen",))
    # a source alone still carries it out of the room
    ins = _one(talk(scene_kb("cottage"), "take the washing powder out of the utility room")[0])
    assert (ins.ssr, ins.reference) == ("out", ("utility",))


def test_a_tied_superlative_is_ambiguous_until_an_outer_phrase_decides(scene_kb, talk):
    # carehome: the two side tables stand 0.2 m either side of the window
    out = talk(scene_kb("carehome"), "go to the side table nearest the window")[0]
    assert out.clarification is not None and set(out.clarification.candidates) == {"F-stable1", "F-stable2"}
    # only one side table holds a book
    assert _one(talk(scene_kb("carehome"), "bring me the book on the side table nearest the window")[0]).figure == "BK1"


def test_the_inside_of_a_receptacle_is_in_it(scene_kb, talk):
    ins = _one(talk(scene_kb("flat", holding="BK3"), "put it in the inside of the wardrobe in the spare room")[0])
    assert (ins.command, ins.ssr, ins.reference) == ("object_movement", "in", ("F-wardrobe2",))


@pytest.mark.parametrize("map_name, utterance, figure, reference", [
    ("flat_narrow", "pull the watering can over to the plant", "WC1", ("F-plant",)),
    ("flat", "run the keys round to the living room", "KEYS", ("living_room",)),
])
def test_a_verb_of_hurrying_with_a_thing_and_a_goal_is_a_carry(scene_kb, talk, map_name, utterance, figure, reference):
    ins = _one(talk(scene_kb(map_name), utterance)[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", figure, reference)


def test_the_far_left_of_a_surface_is_on_it_but_the_left_of_it_is_beside_it(scene_kb, talk):
    kb = scene_kb("flat", holding="MUG1")
    assert _one(talk(kb, "pop it on the far left of the kitchen counter")[0]).ssr == "on"
    assert _one(talk(kb, "put it to the left of the kitchen counter")[0]).ssr == "left_of"


@pytest.mark.parametrize("map_name, utterance, figure", [
    ("flat", "the jar on the counter with the red lid, pass it here", "J1"),  # the lid is the jar's
    ("home", "the medicine I keep in the bathroom, bring it to me", "M2"),   # a relative's verb, then the command
])
def test_a_dislocated_noun_phrase_keeps_its_restriction(scene_kb, talk, map_name, utterance, figure):
    ins = _one(talk(scene_kb(map_name), utterance)[0])
    assert (ins.command, ins.figure) == ("object_retrieval", figure)


def test_a_source_and_a_goal_with_a_particle_is_one_carry(scene_kb, talk):
    ins = _one(talk(scene_kb("home"), "take the can off the sideboard and over to the dining table")[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "CAN", ("F-dtable",))


def test_hand_over_the_thing_to_a_person(scene_kb, talk):
    ins = _one(talk(scene_kb("cottage"), "hand over the remote to tom")[0])
    assert (ins.command, ins.figure, ins.recipient) == ("object_retrieval", "REM", "tom")


def test_where_a_named_person_left_it_restricts_but_a_compound_noun_does_not(scene_kb, talk):
    assert _one(talk(scene_kb("cottage"), "bring me the mug tom left on the table")[0]).figure == "MUG"
    # "hall table and keep away …": "table" is no person and "keep" is the next command
    ins = _one(talk(scene_kb("carehome"), "take the jar with the blue lid to the hall table and keep away from the bed")[0])
    assert ins.reference == ("F-htable",) and ins.constraints
