"""A constraint with a region clause holds in that region only ("... while you are in the kitchen")."""
from __future__ import annotations

from dialogue.region_scope import split_region_scope


def test_stay_away_from_the_stove_while_in_the_kitchen_scopes_the_constraint(home_kb, talk):
    (interp,) = talk(home_kb, "go to the bedroom and stay away from the stove while you are in the kitchen")
    (ins,) = interp.instructions
    assert ins.reference == ("bedroom",)
    (c,) = ins.constraints
    assert c.ssr == "away_from" and c.reference == ("F-stove",) and c.within == ("kitchen",)
    assert interp.utterance.endswith("while you are in the kitchen")


def test_the_clause_may_come_first_and_without_you_are(home_kb, talk):
    (interp,) = talk(home_kb, "go to the bedroom and while in the kitchen stay away from the stove")
    (c,) = interp.instructions[0].constraints
    assert c.within == ("kitchen",)


def test_without_a_region_clause_constraints_hold_everywhere(home_kb, talk):
    (interp,) = talk(home_kb, "go to the bedroom and stay away from the stove")
    assert interp.instructions[0].constraints[0].within == ()


def test_a_clause_naming_no_room_is_left_alone(home_kb):
    text = "go to the bedroom while you are in the stove"
    assert split_region_scope(text, home_kb) == (text, None)
    assert split_region_scope("stay away from the tv while I am in the kitchen", home_kb)[1] is None
