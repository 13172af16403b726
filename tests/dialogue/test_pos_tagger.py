"""Tokens and ambiguity-keeping tags (seed-spatial §5.1, §9.1 step 1)."""
from __future__ import annotations

from hypothesis import given, settings, strategies as st

from dialogue.pos_tagger import MAX_ASSIGNMENTS, segments, tag_assignments, tokenize

SEED_TO_OURS = {"N": "N", "V": "V", "P": "Pp", "PRP$": "POSS", "CC": "CC", "PRP": "PRO"}


def test_table_9_2_default_tags_match_the_seed():
    toks = tokenize("PR2 please go into my room and get me my shoes thank you")
    seed = ["N", "V", "V", "P", "PRP$", "N", "CC", "V", "PRP", "PRP$", "N", "V", "PRP"]
    assert [t.text for t in toks][:3] == ["pr2", "please", "go"]
    assert list(tag_assignments(toks)[0]) == [SEED_TO_OURS[t] for t in seed]


def test_place_is_kept_as_noun_and_verb():
    toks = tokenize("Place the cup on the table")
    assert toks[0].tags == ("N", "V")
    arrays = tag_assignments(toks)
    assert {a[0] for a in arrays} == {"N", "V"}


def test_multiword_prepositions_are_one_token():
    words = [t.text for t in tokenize("go to the left of the sink, stand in front of the tv and move away from it")]
    assert "to the left of" in words and "in front of" in words and "away from" in words


def test_static_and_path_prepositions():
    tags = {w: tokenize(w)[0].tags[0] for w in ("near", "to", "through", "around", "on", "onto")}
    assert tags["near"] == "Psp" and tags["to"] == "Pp" and tags["through"] == "Pp"
    assert tags["around"] == "Pspt"  # static, path and particle (seed §7.5.1: "e.g., around")
    assert tags["onto"] == "Pp"


def test_possessives_pronouns_numbers_fillers_negation():
    toks = {t.text: t for t in tokenize("please don't give Juan's cup to her, the second one, 2 cups")}
    assert toks["juan's"].tags == ("POSS",) and toks["juan's"].owner == "juan"
    assert toks["n't"].tags == ("NEG",)
    assert toks["her"].tags == ("POSS", "PRO")
    assert toks["second"].tags == ("NUM",) and toks["2"].tags == ("NUM",)


def test_amount_phrases_merge():
    toks = tokenize("a little more to the left")
    assert toks[0].text == "a little more" and toks[0].tags == ("AMT",) and toks[0].amount == 0.5


def test_unknown_words_get_a_guess_and_map_words_are_nouns():
    toks = tokenize("frobnicate the quickly glorbed zzyzx", known_nouns={"zzyzx"})
    tags = {t.text: t.tags for t in toks}
    assert tags["frobnicate"][0] == "N" and tags["quickly"] == ("FIL",) and tags["glorbed"][0] == "A"
    assert tags["zzyzx"] == ("N",)


def test_segments_split_at_sentence_punctuation():
    toks = tokenize("Go to the kitchen. Then pick up the cup!")
    assert [(a, b) for a, b in segments(toks)] == [(0, 4), (5, 10)]


def test_assignment_count_is_capped():
    toks = tokenize(" ".join(["place the water"] * 20))
    assert len(tag_assignments(toks)) == MAX_ASSIGNMENTS


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=300))
def test_tokenize_never_fails(text):
    toks = tokenize(text)
    assert all(t.tags for t in toks)
    assert tag_assignments(toks)[0] == tuple(t.tags[0] for t in toks)


def test_a_particle_right_after_an_object_is_no_verb():
    # "back" is a particle or a verb ("back away from the couch"); right after its verb's object
    # (V NP Prt: "put the remote back", "put it back on") it is the particle, as a default tagger
    # has it. Where a sentence can start, both readings stay.
    toks = tokenize("Put the remote back on the couch")
    assert toks[3].text == "back" and toks[3].tags == ("Ppt",)
    assert tokenize("put it back")[2].tags == ("Ppt",)
    assert tokenize("Back away from the couch")[0].tags == ("Ppt", "V")
    assert tokenize("pick up the cup and back away from the table")[5].tags == ("Ppt", "V")
    assert tokenize("go back")[1].tags == ("Ppt", "V")
    assert tokenize("can you back up")[2].tags == ("Ppt", "V")  # the addressee is no object
