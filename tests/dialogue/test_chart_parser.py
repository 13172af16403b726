"""The Table 7.4 grammar as a chart parser: every parse of every span (seed §7.5.1-7.5.2)."""
from __future__ import annotations

from dialogue.chart_parser import noun_phrases, parse
from dialogue.pos_tagger import tag_assignments, tokenize


def _full_parses(text: str) -> list[str]:
    toks = tokenize(text)
    words = [t.text for t in toks]
    out = []
    for tags in tag_assignments(toks):
        chart = parse(tags)
        out += [s.bracket(words) for s in chart.sentences[0] if s.length == len(toks)]
    return out


def test_put_the_cup_in_the_kitchen_has_the_three_parses_of_7_5_2():
    got = _full_parses("Put the cup on the bookcase in the kitchen")
    assert sorted(got) == sorted([
        "[V put] [NP the cup] [P on] [NP [N' the bookcase] [Ps in] [NP the kitchen]]",       # (1)
        "[V put] [NP [N' the cup] [Ps on] [NP the bookcase]] [P in] [NP the kitchen]",       # (2)
        "[V put] [NP [N' the cup] [Ps on] [NP [N' the bookcase] [Ps in] [NP the kitchen]]]",  # (3)
    ])


def test_into_leaves_a_single_parse():
    assert _full_parses("Put the cup on the bookcase into the kitchen") == [
        "[V put] [NP [N' the cup] [Ps on] [NP the bookcase]] [P into] [NP the kitchen]"]


def test_static_prepositions_only_inside_noun_phrases():
    good = noun_phrases(tag_assignments(tokenize("Give me the ball by the couch"))[0])
    bad = noun_phrases(tag_assignments(tokenize("Give me the ball to the couch"))[0])
    assert (2, 7) in good  # [the ball by the couch] is an NP
    assert (2, 7) not in bad  # [the ball to the couch] is not


def test_table_7_1_parse_is_one_root_np_with_two_children():
    assert _full_parses("Go to the table by the kitchen") == [
        "[V go] [P to] [NP [N' the table] [Ps by] [NP the kitchen]]"]


def test_grammar_coverage_of_7_2_1():
    assert _full_parses("Enter the room") == ["[V enter] [NP the room]"]  # no preposition
    assert _full_parses("Come up on over here") == ["[V come] [P up] [P on] [P over] [NP here]"]
    toks = tokenize("PR2, can you please wait at the counter by the entryway, thanks")
    words = [t.text for t in toks]
    spans = {(s.start, s.end) for tags in tag_assignments(toks) for ss in parse(tags).sentences for s in ss}
    assert (words.index("wait"), words.index("entryway") + 1) in spans  # partial parse


def test_and_joined_noun_phrases_and_particles():
    assert "[V stand] [P between] [NP [NP the tv] and [NP the bookcase]]" in _full_parses(
        "Stand between the tv and the bookcase")
    assert _full_parses("pick it up") == ["[V pick] [NP it] [P up]"]
    assert _full_parses("turn around") == ["[V turn] [P around]"]
    assert "[V get] [NP me] [NP my shoes]" in _full_parses("get me my shoes")


def test_compound_nouns_are_never_split():
    assert _full_parses("go to the coffee table") == ["[V go] [P to] [NP the coffee table]"]


def test_parse_is_memoised_on_the_tag_array():
    tags = tag_assignments(tokenize("walk to the kitchen and toss it in the sink"))[0]
    parse(tags)
    hits = parse.cache_info().hits
    assert parse(tags) is parse(tags)
    assert parse.cache_info().hits >= hits + 2


def test_long_input_stays_bounded():
    tags = tuple(["V", "Pp", "DET", "N", "CC"] * 400)  # 2,000 tokens of "go to the X and ..."
    chart = parse(tags)
    assert chart.n == 2000
    assert all(s.length <= 30 for ss in chart.sentences for s in ss)


def test_every_parse_of_an_ambiguous_span():
    toks = tokenize("the cup on the table and the book")
    words = [t.text for t in toks]
    spans = noun_phrases(tag_assignments(toks)[0])
    got = sorted(np.bracket(words) for np in spans[(0, len(toks))])
    assert got == sorted([
        "[NP [N' the cup] [Ps on] [NP [NP the table] and [NP the book]]]",
        "[NP [NP [N' the cup] [Ps on] [NP the table]] and [NP the book]]",
    ])
    assert (3, 5) in spans and (6, 8) in spans  # and every sub-span's NP


def test_an_of_phrase_is_part_of_its_noun_phrase_never_a_root_preposition():
    # "the end of the table", "the middle of the room": "of" joins two N's into one NP (the
    # region of a reference); it relates no figure to a reference, so no S takes it as a root P.
    got = _full_parses("Put the plate at the end of the table")
    assert "[V put] [NP the plate] [P at] [NP [N' the end] [Ps of] [NP the table]]" in got
    assert not any("[P of]" in s for s in got)
    assert _full_parses("Go to the side of the bed") == ["[V go] [P to] [NP [N' the side] [Ps of] [NP the bed]]"]
    toks = tokenize("Put the plate at the end of the table")
    sents = [s for tags in tag_assignments(toks) for s in parse(tags).sentences[0]]
    assert all(toks[s.root_prep].text != "of" for s in sents if s.root_prep is not None)
