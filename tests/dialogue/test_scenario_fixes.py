"""Failures found by running the seed's scenarios end to end, each reproduced and pinned: constraints of a goal stay its constraints
and may ground its figure (Table 8.7 run 2), impossible requests are explained (Table 7.5 Parameter
Type), PPs after a pronoun stay root PPs, and "which" questions describe candidates so a person can
answer (seed §7.5.2, Table 10.3)."""
from __future__ import annotations

import functools
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dialogue import FakeEntity, FakeKnowledgeBase, clarify, phrasing

from dialogue.describe import OTHER, describe, match_description
from dialogue.pos_tagger import tokenize

BATHROOM = (5.5, 7.5, 0.0)
KITCHEN = (8.5, 6.0, 0.0)


def _cons(ins):
    return [(c.polarity, c.dsr, c.ssr, c.reference) for c in ins.constraints]


# -- 1. "Grab the medicine but go inside my room" (Table 8.7 run 2) ------------------------------------
@pytest.mark.parametrize("utterance,figure,constraint", [
    ("Grab the medicine but go inside my room", "M1", ("prefer", None, "in", ("bedroom",))),
    ("Grab the medicine but go into the bathroom", "M2", ("prefer", None, "in", ("bathroom",))),
    ("Pick up the medicine but don't go into my room", "M2", ("avoid", None, "in", ("bedroom",))),
    ("Grab the cup but go inside the kitchen", "C1", ("prefer", None, "in", ("kitchen",))),
])
def test_a_place_constraint_stays_a_constraint_and_grounds_the_figure(home_kb, talk, utterance, figure, constraint):
    out, = talk(home_kb, utterance)
    assert out.clarification is None
    assert len(out.instructions) == 1
    ins = out.instructions[0]
    assert (ins.command, ins.action, ins.figure) == ("object_action", "pick_up", figure)
    assert _cons(ins) == [constraint]


@pytest.mark.parametrize("utterance,answer,figure,constraint", [
    ("Grab the cup but stay away from the tv", "the red one", "C1", ("prefer", None, "away_from", ("F-tv",))),
    ("Pick up the bottle but walk along the wall", "the one in the kitchen", "B2", ("prefer", "along", None, ())),
])
def test_a_question_about_the_goal_keeps_its_constraint(home_kb, talk, utterance, answer, figure, constraint):
    q, a = talk(home_kb, utterance, answer)
    assert q.clarification is not None and q.clarification.kind == "which" and q.instructions == ()
    assert a.clarification is None and len(a.instructions) == 1  # the constraint is not re-read as a goal
    assert a.instructions[0].figure == figure
    assert _cons(a.instructions[0]) == [constraint]


@pytest.mark.parametrize("utterance,reply", [
    ("Grab the medicine but go inside my room", "Okay, I'll pick up the medicine, going into the bedroom."),
    ("Drop the medicine in the living room but put the Tylenol between the couch and the tv",
     "Okay, I'll put the medicine in the living room, between the couch and the tv."),
    ("go to the kitchen but don't go through the dining room",
     "Okay, I'll go to the kitchen, not going through the dining room."),
    ("Go to the kitchen but stay away from the tv", "Okay, I'll go to the kitchen, staying away from the tv."),
])
def test_the_reply_says_the_constraints(scene_kb, talk, utterance, reply):
    out, = talk(scene_kb("home", holding="M1"), utterance)  # Table 8.7 run 2, after "Grab the medicine"
    assert out.reply == reply


def test_a_constraint_that_does_not_decide_still_asks(home_kb, talk):
    # Neither cup is in the bathroom, so avoiding it decides nothing: still "which cup?".
    q, = talk(home_kb, "Grab the cup but don't go into the bathroom")
    assert q.clarification is not None and set(q.clarification.candidates) == {"C1", "C2"}


# -- 2. impossible requests are explained (Table 7.5 Parameter Type) ----------------------------------
@pytest.mark.parametrize("utterance,pattern", [
    ("Put the kitchen on the table", r"can't move the kitchen; it's a room"),
    ("Pick up the table", r"can't pick up the table; it's fixed in place"),
    ("Bring me the bed", r"can't bring you the bed; it's fixed in place"),
    ("Move the couch to the kitchen", r"can't move the couch"),
    ("Take me to the kitchen", r"can't carry you"),
])
def test_an_immovable_figure_is_explained_not_asked_about(home_kb, talk, utterance, pattern):
    out, = talk(home_kb, utterance)
    assert out.instructions == () and out.clarification is None
    assert re.search(pattern, out.reply), out.reply


def test_an_explanation_follows_the_part_that_can_be_done(home_kb, talk):
    out, = talk(home_kb, "go to the kitchen and pick up the sink")
    assert [i.reference for i in out.instructions] == [("kitchen",)]
    assert out.reply.startswith("Okay, I'll go to the kitchen.") and "can't pick up the kitchen sink" in out.reply


def test_an_impossible_request_ends_an_open_question(home_kb, talk):
    q, out = talk(home_kb, "Pick up the medicine", "move the couch to the kitchen")
    assert q.clarification is not None
    assert out.clarification is None and "can't move the couch" in out.reply


# -- 3./4. a PP after a pronoun is the root PP; two counters are a Multiple Ground ---------------------
@pytest.mark.parametrize("utterance,cands", [
    ("put it on the counter", {"F-vanity", "F-kcounter", "F-kcounter2"}),
    ("Put it on the counter in the kitchen", {"F-kcounter", "F-kcounter2"}),
    ("put the medicine on the kitchen counter", {"F-kcounter", "F-kcounter2"}),
])
def test_holding_m2_the_counter_is_asked_about(scene_kb, talk, utterance, cands):
    q, = talk(scene_kb("home", holding="M2"), utterance)
    assert q.instructions == ()
    assert q.clarification.kind == "which" and set(q.clarification.candidates) == cands


@pytest.mark.parametrize("utterance,answer,reference", [
    ("put it on the counter", "the bathroom counter", "F-vanity"),
    ("put it on the counter", "the one by the stove", "F-kcounter"),
    ("put it on the counter", "the one with the olive oil", "F-kcounter"),
    ("put it on the counter", "the other one", "F-kcounter2"),
    ("Put it on the counter in the kitchen", "the one by the sink", "F-kcounter"),
    ("Put it on the counter in the kitchen", "the other one", "F-kcounter2"),
])
def test_the_counter_answer_gives_object_movement_onto_it(scene_kb, talk, utterance, answer, reference):
    q, a = talk(scene_kb("home", holding="M2"), utterance, answer)
    ins, = a.instructions
    assert (ins.command, ins.dsr, ins.ssr, ins.figure, ins.reference) == ("object_movement", "to", "on", "M2",
                                                                          (reference,))


def test_the_room_decides_the_counter(scene_kb, talk):
    # In the bathroom only the vanity is a counter of this room: the local context settles it.
    out, = talk(scene_kb("home", holding="M2", robot_pose=BATHROOM), "put it on the counter")
    assert out.clarification is None
    ins, = out.instructions
    assert (ins.command, ins.ssr, ins.reference) == ("object_movement", "on", ("F-vanity",))


# -- 5. "Which kitchen counter: ...?" can be answered --------------------------------------------------
def test_kitchen_counter_question_describes_by_landmark(scene_kb, talk):
    q, = talk(scene_kb("home", holding="M2"), "put the medicine on the kitchen counter")
    assert q.clarification.text == "Which kitchen counter: the one by the kitchen sink or the other one?"
    assert q.clarification.candidates == ("F-kcounter", "F-kcounter2")


@pytest.mark.parametrize("answer,reference", [
    ("the one by the sink", "F-kcounter"), ("the one by the kitchen sink", "F-kcounter"),
    ("the first one", "F-kcounter"), ("the second one", "F-kcounter2"), ("the other one", "F-kcounter2"),
    ("no, the other one", "F-kcounter2"), ("the one by the stove", "F-kcounter"),
    ("the one with the olive oil", "F-kcounter"), ("the one with the cup on it", "F-kcounter"),
])
def test_kitchen_counter_answers_resolve(scene_kb, talk, answer, reference):
    q, a = talk(scene_kb("home", holding="M2"), "put the medicine on the kitchen counter", answer)
    assert a.clarification is None, a.reply
    assert a.instructions[0].reference == (reference,) and a.instructions[0].figure == "M2"


def test_an_answer_true_of_both_counters_asks_again(scene_kb, talk):
    q, a = talk(scene_kb("home", holding="M2"), "put the medicine on the kitchen counter", "the one in the kitchen")
    assert a.instructions == () and a.clarification is not None
    assert a.clarification.candidates == ("F-kcounter", "F-kcounter2")


# -- 6. every "which" question is answerable ---------------------------------------------------------
_ORDINAL = re.compile(r"^the (first|second|third|fourth|fifth|sixth) one$")


def _ambiguous_labels(kb):
    labels: dict[str, list[str]] = {}
    for e in kb.entities():
        for n in kb.entity(e).names:
            labels.setdefault(n, []).append(e)
    return {lab: tuple(dict.fromkeys(ids)) for lab, ids in labels.items() if len(set(ids)) > 1
            and kb.entity(ids[0]).kind != "person"}


@pytest.mark.parametrize("map_name", ["home", "apartment", "lab"])
def test_every_which_question_on_the_shipped_maps_is_answerable(scene_kb, map_name):
    """Each candidate gets its own description, none is an ordinal, and repeating it as the answer
    chooses that candidate (the answer parser grounds it, or matches the words it was described by)."""
    kb = scene_kb(map_name)
    for label, ids in _ambiguous_labels(kb).items():
        shown = ids[:6]
        desc = phrasing.describe_candidates(kb, label, shown)
        assert len(set(desc)) == len(desc), (label, desc)
        assert not [d for d in desc if _ORDINAL.match(d)], (label, desc)
        for k, d in enumerate(desc):
            ans = clarify.parse_answer(tokenize(d, kb.vocabulary()), shown, kb, descriptions=desc)
            assert (ans.kind, ans.choice) == ("choose", shown[k]), (label, d, ans)


def _kitchen(**extra):
    E = FakeEntity
    return FakeKnowledgeBase([
        E("k", "room", ("kitchen",), box=(0, 0, 10, 10)),
        E("stove", "static", ("stove",), box=(0, 0, 1, 1), type="stove"),
        E("fridge", "static", ("fridge",), box=(9, 0, 10, 1), type="fridge"),
        E("t", "static", ("table",), box=(0, 4, 10, 6), type="table"),
        E("c1", "mobile", ("cup",), position=(1.5, 1.5), type="cup", on="t", **extra.get("c1", {})),
        E("c2", "mobile", ("cup",), position=(8.5, 1.5), type="cup", on="t", **extra.get("c2", {})),
        E("u", "person", ("me",), position=(5, 9)),
    ], robot=(5, 8, 0))


@pytest.mark.parametrize("extra,expected", [
    ({}, ["the one by the stove", "the one by the fridge"]),  # same room, same support: landmarks
    ({"c1": {"color": "red"}, "c2": {"color": "blue"}}, ["the red one", "the blue one"]),  # colour first
])
def test_descriptions_by_colour_then_landmark(extra, expected):
    kb = _kitchen(**extra)
    assert describe(kb, "cup", ["c1", "c2"]) == expected


def test_ordinal_only_when_nothing_distinguishes():
    E = FakeEntity
    kb = FakeKnowledgeBase([E("r", "room", ("room",), box=(0, 0, 10, 10)),
                            E("a", "mobile", ("cup",), position=(1, 1)), E("b", "mobile", ("cup",), position=(1.2, 1))])
    assert describe(kb, "cup", ["a", "b"]) == ["the first one", "the second one"]
    three = FakeKnowledgeBase([*kb.items, E("stove", "static", ("stove",), position=(9, 9)),
                               E("c", "mobile", ("cup",), position=(8.8, 9))])
    assert describe(three, "cup", ["a", "b", "c"]) == ["the first one", "the second one", "the one by the stove"]


def test_the_other_one_names_the_single_undescribed_candidate(scene_kb):
    kb = scene_kb("home")
    desc = describe(kb, "kitchen counter", ["F-kcounter", "F-kcounter2"])
    assert desc[1] == OTHER
    assert match_description("the other one".split(), desc) == 1
    assert match_description("the one by the sink".split(), desc) == 0
    assert match_description("hmm".split(), desc) is None
    assert match_description("the one in the kitchen".split(), desc) is None  # both are: it says neither


@functools.lru_cache(maxsize=1)
def _home():
    from dialogue.scene_kb import SceneKnowledgeBase
    from world2d.layout import load_map
    return SceneKnowledgeBase.from_layout(load_map("home"))


@settings(max_examples=40, deadline=None)
@given(kind=st.sampled_from([("mobile", "thing"), ("static", "furniture"), ("room", "room")]), data=st.data())
def test_any_set_of_home_candidates_gets_answerable_descriptions(kind, data):
    """Property: for any 2-5 things of one kind, the descriptions differ and each, said back as the
    answer, chooses its own candidate."""
    kb = _home()
    ids = [i for i in kb.entities(kind[0]) if kb.entity(i).type != "door"]
    sub = tuple(data.draw(st.lists(st.sampled_from(ids), min_size=2, max_size=5, unique=True)))
    desc = phrasing.describe_candidates(kb, kind[1], sub)
    assert len(set(desc)) == len(desc), desc
    for k, d in enumerate(desc):
        ans = clarify.parse_answer(tokenize(d, kb.vocabulary()), sub, kb, descriptions=desc)
        assert ans.choice == sub[k], (sub, d, ans)


def test_the_other_one_is_listed_last_and_ordinals_count_the_spoken_list(home_kb, talk):
    q, a = talk(home_kb, "go to the door", "the last one")
    assert q.clarification.text.endswith(" or the other one?")
    assert q.clarification.candidates[-1] == "door-hallway"  # the one nothing else describes
    assert a.instructions[0].reference == ("door-hallway",)


@pytest.mark.parametrize("utterance,goals", [
    ("walk along the wall to the kitchen", [("to", "at", ("kitchen",), [("along", None)])]),
    ("go to the bedroom and walk along the wall into the kitchen",
     [("to", "at", ("bedroom",), []), ("to", "in", ("kitchen",), [("along", None)])]),
    ("go to the kitchen along the wall", [("to", "at", ("kitchen",), [("along", None)])]),
])
def test_a_goal_after_a_path_shaping_phrase_is_kept(home_kb, talk, utterance, goals):
    out, = talk(home_kb, utterance)
    got = [(i.dsr, i.ssr, i.reference, [(c.dsr, c.ssr) for c in i.constraints]) for i in out.instructions]
    assert got == goals
