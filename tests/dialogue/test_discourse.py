"""Discourse: sequences, references, clarification, constraints, feedback, future context
(seed §9.1, §10.3; beyond the seed: ch. 11's future local context, "there", "back", "the other one")."""
from __future__ import annotations

import copy

import pytest

from dialogue import Dialogue, FakeEntity, FakeKnowledgeBase
from dialogue.clarify import MAX_QUERIES
from dialogue.pos_tagger import tokenize
from dialogue.sequence import SequenceContext, extract_segment


def test_table_9_2_steps(home_kb, model):
    toks = tokenize("PR2 please go into my room and get me my shoes thank you", home_kb.vocabulary())
    ctx = SequenceContext(home_kb, model, Dialogue(home_kb, model).refs, 1, home_kb.robot_room())
    cand = extract_segment(toks, ctx)
    steps = [(s.outcome, s.length) if s.outcome in ("valid", "invalid") else s.outcome for s in cand.steps]
    assert steps == ["no_s", "no_s", ("valid", 4), "skip", "skip", "skip", "no_s", ("valid", 4),
                     "skip", "skip", "skip", ("invalid", 2), "no_s"]
    assert [r.text for r in cand.readings] == ["go into my room", "get me my shoes"]


def test_fig_9_1_reference_lists(fig91, model):
    d = Dialogue(fig91, model)
    d.interpret("Go to the table by Mary")
    assert d.refs.entries == ((1, "10"), (1, "7"))
    d.interpret("Pick up the cup")
    assert d.refs.entries == ((2, "8"), (1, "10"), (1, "7"))
    out = d.interpret("Walk to the kitchen and toss it in the sink")
    toss = out.instructions[1]
    assert (toss.command, toss.dsr, toss.ssr, toss.figure, toss.reference) == ("object_movement", "to", "in", "8", ("5",))
    assert d.refs.entries == ((3, "5"), (3, "8"), (3, "2"), (1, "10"), (1, "7"))


def test_references_older_than_three_utterances_are_forgotten():
    from dialogue.anaphora import RecentReferences

    refs = RecentReferences().add(1, ["10", "7"]).add(2, ["8"]).add(3, ["2"]).add(3, ["8"])
    assert refs.entries == ((3, "8"), (3, "2"), (1, "7"), (1, "10"))  # re-adding moves an id to the top
    assert refs.recent(3) == ("8", "2", "7", "10")
    assert refs.recent(4) == ("8", "2")  # utterance 1 is more than three utterances back


def test_put_it_on_top_of_it_rejects_the_counter_as_figure(lab_kb, talk):
    out, = talk(lab_kb, "Grab the cup and then go to the kitchen counter and put it on top of it")
    put = out.instructions[-1]
    assert (put.figure, put.reference, put.ssr) == ("C1", ("F-kcounter",), "on")


def test_give_him_it(lab_kb, talk):
    _, out = talk(lab_kb, "Lift up the object close to Juan", "Give him it")
    give = out.instructions[0]
    assert (give.command, give.figure, give.recipient) == ("object_retrieval", "B2", "juan")


def test_which_question_names_candidates_and_answers(home_kb, talk):
    q, a = talk(home_kb, "Go to the table", "the coffee table")
    assert q.clarification.kind == "which" and q.instructions == ()
    assert q.clarification.text == ("Which table: the end table, the lamp table, the coffee table, "
                                    "the dining table or the side table?")
    assert a.instructions[0].reference == ("F-ctable",) and a.clarification is None


def test_which_question_by_room(home_kb, talk):
    q, a = talk(home_kb, "Take the cup to the kitchen", "the one in the living room")
    assert q.clarification.text == "Which cup: the one in the kitchen or the one in the living room?"
    assert a.instructions[0].figure == "C2"


@pytest.mark.parametrize("answer,expected", [("the second one", "M2"), ("the first one", "M1"),
                                             ("the vitamins", "M2"), ("the one in my room", "M1"),
                                             ("number two", "M2"), ("the last one", "M2")])
def test_answers_to_which_medicine(home_kb, talk, answer, expected):
    q, a = talk(home_kb, "Pick up the medicine", answer)
    assert set(q.clarification.candidates) == {"M1", "M2"}
    assert a.instructions[0].figure == expected and a.instructions[0].action == "pick_up"


def test_confirm_yes_and_no(study, talk):
    q, yes = talk(study, "I need a bottle between the cereal and the milk", "yes")
    assert q.clarification.kind == "confirm" and q.clarification.text.startswith("Would you like me to ")
    assert yes.instructions[0].figure == "bottle" and yes.reply.startswith("Ok, I'll")
    q, no = talk(study, "I need a bottle between the cereal and the milk", "no")
    assert no.instructions == () and no.clarification is None and "won't" in no.reply


def test_no_the_other_one(study, model):
    d = Dialogue(study, copy.deepcopy(model))
    d.interpret("Pick up the medicine")
    d.pending.suggested = "med2"  # as after "Do you mean the vitamins?"
    out = d.interpret("no, the other one")
    assert out.instructions[0].figure == "med8"


def test_narrowing_answer_then_choice(home_kb, talk):
    q, narrowed, chosen = talk(home_kb, "Put the remote on the table", "the one in the living room", "the coffee table")
    assert len(narrowed.clarification.candidates) == 3  # end, lamp and coffee tables are in the living room
    assert chosen.instructions[0].reference == ("F-ctable",) and chosen.instructions[0].figure == "R1"


def test_six_queries_then_give_up(home_kb, talk):
    outs = talk(home_kb, "Pick up the medicine", *["hmm"] * MAX_QUERIES)
    assert all(o.clarification is not None for o in outs[:MAX_QUERIES])
    assert outs[-1].clarification is None and "sorry" in outs[-1].reply.lower()
    assert outs[-1].instructions == ()


def test_a_new_instruction_abandons_the_question(home_kb, talk):
    q, new = talk(home_kb, "Pick up the medicine", "Go to the kitchen")
    assert new.clarification is None and new.instructions[0].reference == ("kitchen",)


def test_unknown_place_is_asked_and_answered(home_kb, talk):
    q, a = talk(home_kb, "Go to the garage", "the kitchen")
    assert q.clarification.kind == "which" and "garage" in q.clarification.text
    assert a.instructions[0].reference == ("kitchen",)


def test_future_location_grounds_the_medicine_in_the_bathroom(home_kb, talk):
    out, = talk(home_kb, "go to the bathroom and pick up the medicine")
    assert [i.figure for i in out.instructions] == ["robot", "M2"]
    out, = talk(home_kb, "go into my room and pick up the medicine")
    assert out.instructions[1].figure == "M1"


def test_the_object_in_the_gripper_wins(scene_kb, talk):
    kb = scene_kb("home", holding="C2")
    out, = talk(kb, "Put the cup on the coffee table")
    assert out.instructions[0].figure == "C2"
    out, = talk(kb, "Put it on the dining table")
    assert out.instructions[0].figure == "C2"


def test_there_back_and_the_other_one(home_kb, talk):
    outs = talk(home_kb, "Go to the kitchen", "Pick up the red cup", "Go to the living room", "go back",
                "Put it there", "Pick up the other one")
    assert outs[3].instructions[0].reference == ("kitchen",) and outs[3].instructions[0].ssr == "in"
    there = outs[4].instructions[0]
    assert there.figure == "C1" and there.reference == ("kitchen",)
    assert outs[5].instructions[0].figure == "C2"


def test_put_it_back(home_kb, talk):
    _, back = talk(home_kb, "Pick up the remote", "Put it back")
    ins = back.instructions[0]
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "R1", ("F-couch",))


def test_constraints_with_polarity(home_kb, talk):
    out, = talk(home_kb, "Go to the bedroom but stay away from the TV")
    c = out.instructions[0].constraints
    assert [(x.polarity, x.ssr, x.reference) for x in c] == [("prefer", "away_from", ("F-tv",))]
    out, = talk(home_kb, "Go to the kitchen and don't go through the dining room")
    assert [(x.polarity, x.dsr, x.reference) for x in out.instructions[0].constraints] == [
        ("avoid", "through", ("dining_room",))]
    out, = talk(home_kb, "Go to the kitchen via the hallway")
    assert [(x.polarity, x.dsr, x.reference) for x in out.instructions[0].constraints] == [
        ("prefer", "via", ("hallway",))]
    assert len(out.instructions) == 1


def test_constraint_alone_alters_the_last_instruction(home_kb, talk):
    first, second = talk(home_kb, "Go to the room by the entryway", "walk along the wall")
    ins = second.instructions[0]
    assert ins.reference == ("kitchen",) and [(c.polarity, c.dsr) for c in ins.constraints] == [("prefer", "along")]


def test_feedback_is_an_alteration(home_kb, talk):
    _, fb = talk(home_kb, "Go to the couch", "a little more to the left")
    ins = fb.instructions[0]
    assert ins.reference == ("F-couch",) and ins.alteration == "left_of" and ins.alteration_amount == 0.5
    _, fb = talk(home_kb, "Walk along the wall", "Move a little away from the wall")
    assert fb.instructions[0].ssr == "away_from"


def test_correction_teaches_the_model(home_kb, model):
    m = copy.deepcopy(model)
    d = Dialogue(home_kb, m)
    out = d.interpret("Scoot to the kitchen")
    assert out.clarification is not None and out.clarification.kind == "confirm"
    d.interpret("yes")
    fixed = d.correct(0, ssr="in")
    assert fixed.ssr == "in" and d.last_instructions[0].ssr == "in"
    assert m.verb_support("scoot") == 2  # the confirmation and the correction
    again = d.interpret("Scoot to the kitchen")
    assert again.clarification is None and again.instructions[0].reference == ("kitchen",)
    with pytest.raises(IndexError):
        d.correct(5, command="robot_movement")


def test_robot_orientation(home_kb, talk):
    for text, want in [("Turn left", ("robot_orientation", "toward", "left_of")),
                       ("Turn around", ("robot_orientation", "around", None)),
                       ("Face the tv", ("robot_orientation", "toward", None))]:
        out, = talk(home_kb, text)
        ins = out.instructions[0]
        assert (ins.command, ins.dsr, ins.ssr) == want, text


def test_reply_and_turns(home_kb, model):
    d = Dialogue(home_kb, model)
    a = d.interpret("Go to the kitchen")
    b = d.interpret("thank you")
    assert (a.turn, b.turn) == (1, 2)
    assert a.reply == "Okay, I'll go to the kitchen." and b.reply == "You're welcome." and b.instructions == ()


def test_low_probable_ground_asks_with_the_candidates(home_kb, talk):
    q, a = talk(home_kb, "Go to the table in the kitchen", "the dining table")
    assert q.clarification.kind == "which" and q.clarification.text.startswith("I couldn't find the table in the kitchen.")
    assert len(q.clarification.candidates) == 5
    assert a.instructions[0].reference == ("F-dtable",)


def test_equally_likely_parses_are_confirmed():
    from dialogue.naive_bayes import Label, NaiveBayesModel, Observation

    model = NaiveBayesModel.fit([
        (Observation("put", 2, "mobile", "static", "on"), Label("object_movement", "to", "on")),
        (Observation("put", 2, "mobile", "room", "in"), Label("object_movement", "to", "in")),
    ] * 2)
    kb = FakeKnowledgeBase([
        FakeEntity("k", "room", ("kitchen",), box=(0, 0, 4, 4)),
        FakeEntity("t", "static", ("table",), position=(1, 1)),
        FakeEntity("c", "mobile", ("cup",), position=(1, 1.1), on="t"),
    ])
    d = Dialogue(kb, model)
    out = d.interpret("Put the cup on the table in the kitchen")  # parses (1) and (2) both hold here
    assert out.clarification is not None and out.clarification.kind == "confirm"
    done = d.interpret("yes")
    assert done.instructions[0].figure == "c"


def test_observe_replaces_the_expected_context(scene_kb, model):
    told = Dialogue(scene_kb("home"), model)
    told.interpret("Go to the bathroom")
    assert told.interpret("Pick up the medicine").instructions[0].figure == "M2"  # expected: in the bathroom
    seen = Dialogue(scene_kb("home"), model)
    seen.interpret("Go to the bathroom")
    seen.observe(scene_kb("home", robot_pose=(2.0, 7.0, 0.0)))  # it went to the bedroom instead
    out = seen.interpret("Pick up the medicine")  # not the bathroom's: the robot's own room settles no object
    assert out.instructions == () and set(out.clarification.candidates) == {"M1", "M2"}


def test_the_rest_of_an_utterance_is_read_after_the_answer(home_kb, talk):
    q, a = talk(home_kb, "Go to the kitchen and pick up the medicine and bring it to me", "the vitamins")
    assert [i.text for i in q.instructions] == ["Go to the kitchen"] and q.clarification.kind == "which"
    assert [(i.command, i.figure) for i in a.instructions] == [
        ("robot_movement", "robot"), ("object_action", "M2"), ("object_retrieval", "M2")]  # "it" = the answer
    assert a.utterance == "the vitamins" and a.reply.startswith("Ok, I'll go to the kitchen")


def test_two_questions_in_one_utterance(home_kb, talk):
    q1, q2, done = talk(home_kb, "Go to the table and pick up the cup and put it on the table",
                        "the dining table", "the one in the kitchen")
    assert q1.clarification.candidates[0].startswith("F-") and q2.clarification.candidates == ("C1", "C2")
    assert [(i.figure, i.reference) for i in done.instructions] == [
        ("robot", ("F-dtable",)), ("C1", ()), ("C1", ("F-dtable",))]


@pytest.mark.parametrize("utterances,expected", [
    (["PR2 can you please head to the dinner table and then pick up the water bottle and take it to my desk so I "
      "can have a drink later"], ["head to the dinner table", "pick up the water bottle", "take it to my desk"]),
    (["Go ahead and grab the cup if you can and then it would be great if you could go to the kitchen counter and "
      "put it on top of it for me"], ["grab the cup", "go to the kitchen counter", "put it on top of it"]),
    (["Come into the pen", "Lift up the object close to Juan",
      "Give him it and then step back outside the pen and wait by the entryway"],
     ["give him it", "step back outside the pen", "wait by the entryway"]),
])
def test_table_9_4_extracted_sequences(lab_kb, talk, utterances, expected):
    out = talk(lab_kb, *utterances)[-1]
    assert [i.text.lower() for i in out.instructions] == expected


def test_unresolvable_pronoun_is_asked(home_kb, talk):
    q, a = talk(home_kb, "Bring it to me", "the remote")
    assert q.clarification.kind == "which" and q.clarification.text == 'Sorry, what do you mean by "it"?'
    assert (a.instructions[0].figure, a.instructions[0].recipient) == ("R1", "user")


def test_third_person_pronouns_never_mean_the_speaker(home_kb, talk):
    _, out = talk(home_kb, "Come to me", "Give her the remote")
    assert out.clarification is not None and out.instructions == ()  # no "her" in the home besides the user


def test_possessive_owner_grounds_by_proximity():
    kb = FakeKnowledgeBase([
        FakeEntity("r", "room", ("room",), box=(0, 0, 10, 10)),
        FakeEntity("juan", "person", ("juan",), position=(1, 1), gender="male"),
        FakeEntity("c1", "mobile", ("cup",), position=(1.3, 1.0)),
        FakeEntity("c2", "mobile", ("cup",), position=(8, 8)),
        FakeEntity("u", "person", ("me",), position=(5, 5)),
    ])
    from dialogue import load_model
    out = Dialogue(kb, load_model()).interpret("Bring me Juan's cup")
    assert out.instructions[0].figure == "c1"


def test_colour_narrows_and_a_side_of_the_robot_chooses(home_kb, talk):
    # The robot starts in the hallway facing south: its left is east, where the dining table is.
    q, narrowed, chosen = talk(home_kb, "Go to the table", "the brown one", "the one on the left")
    assert set(narrowed.clarification.candidates) == {"F-etable", "F-ctable", "F-dtable"}
    assert chosen.instructions[0].reference == ("F-dtable",)


def _remote_on_the_coffee_table():
    from msgspec.structs import replace as sreplace

    from dialogue.scene_kb import SceneKnowledgeBase
    from world2d.layout import load_map

    layout = load_map("home")
    objects = tuple(sreplace(o, position=(2.0, 2.3), on="F-ctable") if o.id == "R1" else o for o in layout.objects)
    return SceneKnowledgeBase.from_layout(sreplace(layout, objects=objects))


@pytest.mark.parametrize("where", ["held", "on the coffee table"])
def test_put_it_back_on_a_named_place_is_one_object_movement(home_kb, talk, where):
    # "back" is a particle here (to where it belongs); the destination is named, so "back" adds
    # nothing, but it must not split the instruction into "put the remote" (down) + "back on the
    # couch" (a robot movement away from the couch).
    if where == "held":
        outs = talk(home_kb, "Pick up the remote", "Put the remote back on the couch")
    else:
        outs = talk(_remote_on_the_coffee_table(), "Put the remote back on the couch")
    out = outs[-1]
    assert out.clarification is None
    ins, = out.instructions
    assert (ins.command, ins.figure, ins.dsr, ins.ssr, ins.reference) == (
        "object_movement", "R1", "to", "on", ("F-couch",))


def _plates(*extra):
    E = FakeEntity
    return FakeKnowledgeBase([
        E("k", "room", ("kitchen",), box=(0, 0, 6, 5)),
        E("t", "static", ("table",), position=(3, 2), type="table"),
        E("c", "static", ("counter",), position=(5, 4), type="counter"),
        E("p", "mobile", ("plate",), position=(5, 4.1), type="plate", on="c"),
        E("u", "person", ("me",), position=(1, 1), gender="female"),
        *extra,
    ], robot=(1, 4, 0))


def test_the_middle_of_the_table_is_a_place_on_it(talk):
    # "middle" is a noun here (it was an adjective only, so "the middle of the table" formed no NP
    # and the sentence read as a put-down); a thing set in the middle of a table rests on it: on(table),
    # whatever the preposition ("in the middle", "at the centre").
    for utterance in ("Put the plate in the middle of the table", "Put the plate at the centre of the table"):
        ins, = talk(_plates(), utterance)[0].instructions
        assert (ins.command, ins.figure, ins.dsr, ins.ssr, ins.reference) == ("object_movement", "p", "to", "on", ("t",))


@pytest.mark.parametrize("utterance", ["Put the plate at the end of the table", "Put the plate on the side of the table",
                                       "Place the plate at the edge of the table"])
def test_the_end_of_the_table_is_one_reference(talk, utterance):
    # "of" joins "the end" and "the table" into one NP (a region of the table). Read as the root
    # preposition (training takes the rightmost one, and "of" had the tag of real prepositions)
    # it made "put [the plate at the end] of [the table]", and "the plate at the end" silently
    # picked one of two plates; the plate is what is ambiguous, so the robot asks.
    blue = FakeEntity("p2", "mobile", ("plate",), position=(0.5, 4.5), type="plate", color="blue")
    one, = talk(_plates(), utterance)
    ins, = one.instructions
    assert (ins.command, ins.figure, ins.dsr, ins.ssr, ins.reference) == ("object_movement", "p", "to", "on", ("t",))
    q, a = talk(_plates(blue), utterance, "the blue one")
    assert q.instructions == () and q.clarification is not None and q.clarification.kind == "which"
    assert set(q.clarification.candidates) == {"p", "p2"}
    ins, = a.instructions
    assert (ins.command, ins.figure, ins.dsr, ins.ssr, ins.reference) == ("object_movement", "p2", "to", "on", ("t",))
