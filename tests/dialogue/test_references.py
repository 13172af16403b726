"""References on maps no training sentence was written for: relative clauses about what the robot
holds, "that's got", a singular that is another thing's name, parts of a landmark, plurals and
answers to "which?"."""
from __future__ import annotations

import pytest


def _one(out):
    assert out.clarification is None, out.reply
    ins, = out.instructions
    return ins


@pytest.mark.parametrize("utterance", ["put the mug you're holding on the coffee table",
                                       "put the mug that you are holding on the coffee table",
                                       "put the one you've got in your hand on the coffee table"])
def test_what_you_are_holding_is_the_held_object(scene_kb, talk, utterance):
    # two mugs in the flat; the clause says which: the one in the gripper
    kb = scene_kb("flat", holding="MUG2")
    ins = _one(talk(kb, utterance)[0])
    assert (ins.command, ins.figure, ins.ssr, ins.reference) == ("object_movement", "MUG2", "on", ("F-ctable",))


def test_that_has_got_restricts_as_has(scene_kb, talk):
    kb = scene_kb("carehome")
    ins = _one(talk(kb, "could I have the jar that's got the red lid on it")[0])
    assert (ins.command, ins.figure) == ("object_retrieval", "J1")
    ins = _one(talk(scene_kb("carehome", holding="C2"), "put the cup on the nightstand that's got the glasses on it")[0])
    assert ins.reference == ("F-nstand1",)


def test_a_glass_is_not_the_glasses(scene_kb, talk):
    # carehome: a water glass (W1) and reading glasses (G1); "glass" names only the first
    kb = scene_kb("carehome")
    assert _one(talk(kb, "bring me the glass")[0]).figure == "W1"
    assert _one(talk(kb, "bring me my glasses")[0]).figure == "G1"
    # with no thing called "glasses", the plural still means the glasses (flat: two drinking glasses)
    figures = [i.figure for i in talk(scene_kb("flat"), "take the glasses to the coffee table")[0].instructions]
    assert sorted(figures) == ["GL1", "GL2"]


@pytest.mark.parametrize("utterance", ["set the mug down in the middle of the dining table",
                                       "place the mug in the centre of the dining table"])
def test_the_middle_of_a_table_is_on_it(scene_kb, talk, utterance):
    ins = _one(talk(scene_kb("home", holding="C1"), utterance)[0])
    assert (ins.command, ins.figure, ins.ssr, ins.reference) == ("object_movement", "C1", "on", ("F-dtable",))


def test_the_table_with_the_chairs_round_it(scene_kb, talk):
    # carehome: four chairs stand round the round table; "with" them is near each, "round" is "around"
    kb = scene_kb("carehome")
    assert _one(talk(kb, "Fetch me the cup on the table with the chairs round it")[0]).figure == "C2"
    assert _one(talk(kb, "bring me the book that's on the table the chairs are round")[0]).figure == "BK2"
    assert _one(talk(kb, "go to the round table")[0]).reference == ("F-table",)


def test_both_the_x_and_the_y_coordinates(scene_kb, talk):
    out = talk(scene_kb("flat"), "bring me both the jug and the radio")[0]
    assert out.clarification is None
    assert sorted(i.figure for i in out.instructions) == ["JUG", "RADIO"]


@pytest.mark.parametrize("answer", ["both", "both of them", "all of them please"])
def test_a_plural_answer_takes_every_candidate(scene_kb, talk, answer):
    q, a = talk(scene_kb("carehome"), "take the jar to the round table", answer)
    assert q.clarification is not None and set(q.clarification.candidates) == {"J1", "J2"}
    assert a.clarification is None
    assert sorted(i.figure for i in a.instructions) == ["J1", "J2"]
    assert {i.reference for i in a.instructions} == {("F-table",)}


def test_both_is_no_answer_among_three(scene_kb, talk):
    q, a = talk(scene_kb("apartment"), "bring me the cup", "both")
    assert a.instructions == () and a.clarification is not None  # still asks which
    q, a = talk(scene_kb("apartment"), "bring me the cup", "all three")
    assert sorted(i.figure for i in a.instructions) == ["C1", "C2", "C3"]


@pytest.mark.parametrize("answer, want", [("the bigger one", "F-dtable"), ("the smaller one", "F-ptable"),
                                          ("the smallest", "F-ptable")])
def test_size_answers_compare_floor_area(scene_kb, talk, answer, want):
    # lab, robot in the entryway (no table there): the dinner table is 1.6 m², the small table 0.8 m²
    kb = scene_kb("lab", robot_pose=(1.2, 1.2, 0.0), holding="C1")
    q, a = talk(kb, "leave the cup on the table", answer)
    assert set(q.clarification.candidates) == {"F-dtable", "F-ptable"}
    assert _one(a).reference == (want,)


def test_a_colour_alone_answers(scene_kb, talk):
    q, a = talk(scene_kb("apartment"), "fetch the cup for me", "white")
    assert _one(a).figure == "C2"


@pytest.mark.parametrize("utterance, want", [
    ("Put the red mug and the white one on the dining table", ["C1", "C2"]),   # "one" = the noun said before
    ("bring me the remote, the coke and the white mug", ["C2", "CAN", "R1"]),  # a comma list
])
def test_noun_phrases_joined_as_people_join_them(scene_kb, talk, utterance, want):
    out = talk(scene_kb("home"), utterance)[0]
    assert out.clarification is None
    assert sorted(i.figure for i in out.instructions) == want


def test_two_adjectives_share_one_noun(scene_kb, talk):
    out = talk(scene_kb("apartment"), "bring me the red and the white cups")[0]
    assert sorted(i.figure for i in out.instructions) == ["C1", "C2"]  # not the blue one


def test_both_before_a_plural_still_counts_it(scene_kb, talk):
    out = talk(scene_kb("carehome"), "bring both jars and the hairbrush over here")[0]
    assert sorted(i.figure for i in out.instructions) == ["HB", "J1", "J2"]


def test_an_endearment_is_no_noun(scene_kb, talk):
    out = talk(scene_kb("flat"), "Could you fetch me the mug, pet")[0]
    assert set(out.clarification.candidates) == {"MUG1", "MUG2"}  # which mug, not "what is a mug pet"


@pytest.mark.parametrize("map_name, held, utterance, want", [
    ("flat", "JUG", "jug on the left-hand side of the kitchen table, please", "F-ktable"),
    ("carehome", "W1", "Glass of water to the back of the nightstand where her pills are, please", "F-nstand2"),
    ("flat", "KEYS", "Keys go at the back of the hall table, ta", "F-console"),
])
def test_a_note_naming_a_thing_and_its_place_is_a_put(scene_kb, talk, map_name, held, utterance, want):
    ins = _one(talk(scene_kb(map_name, holding=held), utterance)[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", held, (want,))


@pytest.mark.parametrize("utterance", ["switch on the lamp", "nip to the corridor"])
def test_a_first_word_the_map_does_not_name_is_no_note(scene_kb, talk, utterance):
    out = talk(scene_kb("flat"), utterance)[0]
    assert all(i.command != "object_movement" for i in out.instructions)


def test_park_yourself_is_go(scene_kb, talk):
    ins = _one(talk(scene_kb("carehome"), "park yourself at the foot of my bed")[0])
    assert (ins.command, ins.reference) == ("robot_movement", ("F-bed",))


def test_a_plural_answer_then_the_destination_question(scene_kb, talk):
    q1, q2, a = talk(scene_kb("apartment"), "put the cup in the sink", "all of them", "the kitchen one")
    assert set(q2.clarification.candidates) == {"F-ksink", "F-bsink"}
    assert sorted(i.figure for i in a.instructions) == ["C1", "C2", "C3"]
    assert {i.reference for i in a.instructions} == {("F-ksink",)}


def test_the_two_of_them_answers_for_both(scene_kb, talk):
    _, a = talk(scene_kb("flat"), "bring me the glass", "the two of them")
    assert sorted(i.figure for i in a.instructions) == ["GL1", "GL2"]


def test_what_you_just_picked_up_is_held(scene_kb, talk):
    ins = _one(talk(scene_kb("home", holding="C2"), "take the cup you've just picked up to the kitchen")[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "C2", ("kitchen",))


def test_a_place_said_first_is_the_destination(scene_kb, talk):
    ins = _one(talk(scene_kb("home", holding="OIL"), "in the middle of the dining table, please, set the oil down")[0])
    assert (ins.command, ins.ssr, ins.reference) == ("object_movement", "on", ("F-dtable",))


def test_all_but_one_leaves_that_one_out(scene_kb, talk):
    out = talk(scene_kb("flat"), "bring me all the mugs except the blue one")[0]
    assert [i.figure for i in out.instructions] == ["MUG1"]
    out = talk(scene_kb("flat"), "put every book on the kitchen table apart from the red one")[0]
    assert sorted(i.figure for i in out.instructions) == ["BK1", "BK2"]


def test_the_other_two_repeat_the_last_instruction_for_the_rest(scene_kb, talk):
    first, rest, again = talk(scene_kb("flat"), "bring me the blue book", "and now the other two", "the rest")
    assert [i.figure for i in first.instructions] == ["BK1"]
    assert sorted(i.figure for i in rest.instructions) == ["BK2", "BK3"]
    assert all(i.command == "object_retrieval" for i in rest.instructions)
    assert again.instructions == ()  # nothing of the kind is left: said, not guessed


def test_the_other_n_must_fit_the_count(scene_kb, talk):
    _, out = talk(scene_kb("flat"), "bring me the blue book", "and the other three")
    assert out.instructions == () and "2 other books" in out.reply


def test_a_count_that_does_not_fit_is_confirmed_for_those_there_are(scene_kb, talk):
    q, a = talk(scene_kb("flat"), "take the three jars to the kitchen table", "yes")
    assert q.clarification.kind == "confirm" and "two jars" in q.clarification.text
    assert sorted(i.figure for i in a.instructions) == ["J1", "J2"]
    q, a = talk(scene_kb("flat"), "take the three jars to the kitchen table", "no")
    assert a.instructions == () and a.clarification is None


def test_a_negated_relative_leaves_the_other_one(scene_kb, talk):
    out = talk(scene_kb("flat"), "hand me the knife that isn't on the counter")[0]
    assert _one(out).figure == "KN2"
    q = talk(scene_kb("flat"), "take the book that's not on the desk to the kitchen")[0]
    assert set(q.clarification.candidates) == {"BK1", "BK3"}  # two left: still asks, between those


@pytest.mark.parametrize("utterance, want", [
    ("go to the side table that hasn't got a book on it", "F-stable2"),
    ("go to the nightstand that doesn't have the pills on it", "F-nstand1"),
])
def test_has_not_got_leaves_the_other_one(scene_kb, talk, utterance, want):
    assert _one(talk(scene_kb("carehome"), utterance)[0]).reference == (want,)


def test_a_note_with_goes(scene_kb, talk):
    ins = _one(talk(scene_kb("home", holding="R1"), "remote goes on the arm of the couch")[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "R1", ("F-couch",))


def test_an_appositive_one_restricts_the_noun_before_it(scene_kb, talk):
    kb = scene_kb("home", holding="M2")
    ins = _one(talk(kb, "Mum wants the vitamins at the back of her nightstand, the one with the tylenol already on it")[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "M2", ("F-nstand2",))
    ins = _one(talk(scene_kb("home"), "go to the nightstand, the one nearest the door")[0])
    assert ins.reference == ("F-nstand2",)


def test_a_wish_with_a_possessive_is_no_note(scene_kb, talk):
    out = talk(scene_kb("home"), "Grandad wants his book at the end of the couch")[0]
    assert out.clarification is not None and set(out.clarification.candidates) == {"BK1", "BK2"}  # which book


def test_a_bare_noun_answer_is_no_note(scene_kb, talk):
    # "bed in the spare room" answers "which bed?"; it is not a request to put the bed anywhere
    _, a = talk(scene_kb("flat", holding="BK1"), "put the book on the bed", "bed in the spare room")
    assert (_one(a).figure, _one(a).reference) == ("BK1", ("F-bed2",))


@pytest.mark.parametrize("utterance, ssrs", [
    ("put the mug on the desk's edge", {"on", "at"}),
    ("put the mug on the far right of the desk", {"on", "right_of"}),
    ("put the mug on the very end of the desk", {"on", "at"}),
])
def test_other_ways_to_name_a_part(scene_kb, talk, utterance, ssrs):
    ins = _one(talk(scene_kb("flat", holding="MUG1"), utterance)[0])
    assert (ins.command, ins.reference) == ("object_movement", ("F-desk",)) and ins.ssr in ssrs


def test_the_nearest_of_one_is_that_one(scene_kb, talk):
    # the fridge is about 4 m from the only kitchen counter: a superlative still holds for it
    ins = _one(talk(scene_kb("flat", holding="TRAY"), "put the tray on the end of the kitchen counter nearest the fridge")[0])
    assert ins.reference == ("F-kcounter",)


def test_a_relation_to_a_plural_holds_to_any_of_them(scene_kb, talk):
    # flat: the knife on the kitchen table lies by the two glasses; the other is on the counter
    assert _one(talk(scene_kb("flat"), "bring me the knife lying next to the glasses")[0]).figure == "KN2"


def test_nearer_in_a_relative_picks_the_nearer(scene_kb, talk):
    assert _one(talk(scene_kb("flat"), "bring me the glass that is nearer the fridge")[0]).figure == "GL1"


def test_a_room_with_a_thing_is_the_room_it_is_in(scene_kb, talk):
    ins = _one(talk(scene_kb("flat"), "go to the bedroom with the pills")[0])
    assert ins.reference == ("bedroom1",)


@pytest.mark.parametrize("answer", ["mine", "my one please", "it's mine"])
def test_mine_answers_for_the_thing_the_map_calls_my(scene_kb, talk, answer):
    _, a = talk(scene_kb("flat"), "go to the bedroom", answer)
    assert _one(a).reference == ("bedroom1",)  # "my bedroom" in the flat's names


def test_by_a_landmark_is_beside_it_whatever_the_verb(scene_kb, talk):
    ins = _one(talk(scene_kb("carehome"), "could you pop the slippers by the bed")[0])
    assert (ins.command, ins.figure, ins.ssr, ins.reference) == ("object_movement", "SL", "near", ("F-bed",))


def test_everything_on_a_landmark_is_every_thing_there(scene_kb, talk):
    out = talk(scene_kb("flat"), "bring me everything on the desk")[0]
    assert sorted(i.figure for i in out.instructions) == ["BK2", "MUG2"]
    alone = talk(scene_kb("flat"), "bring me everything")[0]
    assert alone.instructions == () and alone.clarification is not None  # no place: ask, never all of the flat


def test_a_couple_of_is_two(scene_kb, talk):
    out = talk(scene_kb("flat"), "take a couple of the glasses to the coffee table")[0]
    assert sorted(i.figure for i in out.instructions) == ["GL1", "GL2"]
    q = talk(scene_kb("flat"), "bring me a couple of books")[0]
    assert set(q.clarification.candidates) == {"BK1", "BK2", "BK3"}  # two of three: which?


def test_everything_from_a_piece_is_what_is_on_it_and_near_asks(scene_kb, talk):
    out = talk(scene_kb("carehome"), "could you put everything from the chest of drawers onto the bed")[0]
    assert sorted(i.figure for i in out.instructions) == ["HB", "J1", "J2", "R1"]  # not all within 4 m
    near = talk(scene_kb("flat"), "bring me all the things near the tv")[0]
    assert near.instructions == () and near.clarification is not None


def test_a_constraint_question_then_the_figure_question(scene_kb, talk):
    q1, q2, a = talk(scene_kb("home"), "take the cup to the kitchen, avoiding the table", "the coffee table", "the white one")
    assert "F-ctable" in q1.clarification.candidates and set(q2.clarification.candidates) == {"C1", "C2"}
    ins = _one(a)
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "C2", ("kitchen",))
    assert [(c.polarity, c.reference) for c in ins.constraints] == [("avoid", ("F-ctable",))]


def test_mind_the_chair_is_a_constraint_that_asks_which(scene_kb, talk):
    q, a = talk(scene_kb("carehome"), "go to the wardrobe but mind the chair", "the one nearest the window")
    assert len(q.clarification.candidates) == 4
    assert [(c.polarity, c.reference) for c in _one(a).constraints] == [("avoid", ("F-chair1",))]
