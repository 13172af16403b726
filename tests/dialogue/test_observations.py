"""The five Naive Bayes observations (seed §7.2.3) as training and interpretation extract them.

Spelling and elliptical variants of one root preposition are one observation ("towards" is
"toward", "on the left of" is "to the left of"), the same in the training data and at run time;
different words that mean much the same ("by", "beside") stay apart.
"""
from __future__ import annotations

import pytest

from dialogue.naive_bayes import Label, NaiveBayesModel
from dialogue.semantics import root_preposition
from dialogue.training import extract_observation


@pytest.mark.parametrize("variant,canonical,kinds", [
    ("Walk towards the door", "Walk toward the door", ["static"]),
    ("Go thru the hallway", "Go through the hallway", ["room"]),
    ("Go round the sofa", "Go around the sofa", ["static"]),
    ("Go all the way around the table", "Go around the table", ["static"]),
    ("Head over to the fridge", "Head to the fridge", ["static"]),
    ("Stand on the right of the table", "Stand to the right of the table", ["static"]),
    ("Move the plate left of the cup", "Move the plate to the left of the cup", ["mobile", "mobile"]),
])
def test_variants_of_a_root_preposition_are_one_observation(variant, canonical, kinds):
    a, b = extract_observation(variant, kinds), extract_observation(canonical, kinds)
    assert a == b
    assert a.preposition == root_preposition(a.preposition)


def test_different_prepositions_stay_apart():
    assert extract_observation("Wait by the door", ["static"]).preposition == "by"
    assert extract_observation("Wait beside the door", ["static"]).preposition == "beside"
    assert root_preposition("back") == "back"  # "go back" is read from this observation


def test_interpretation_folds_the_variant_as_training_did(home_kb):
    # Trained only on "toward", the interpreter reads "towards" the same way (unfolded, "towards"
    # would be an unseen value and the tie would go to "to").
    from dialogue import Dialogue

    m = NaiveBayesModel()
    m.learn(extract_observation("Go toward the couch", ["static"]), Label("robot_movement", "toward", "none"), 3)
    m.learn(extract_observation("Go to the couch", ["static"]), Label("robot_movement", "to", "at"), 3)
    out = Dialogue(home_kb, m).interpret("Go towards the couch")
    assert [(i.command, i.dsr, i.reference) for i in out.instructions] == [("robot_movement", "toward", ("F-couch",))]
