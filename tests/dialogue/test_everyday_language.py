"""Language people use that the training sentences do not: parts of landmarks as destinations,
readings ranked by what the world allows, relative clauses, plurals, everyday verb frames, late
path constraints and ambiguous constraint references. Examples are our own, on the shipped maps
(home, apartment, lab) and the two corpus maps (carehome, flat); none is a corpus item."""
from __future__ import annotations

import pytest

from dialogue.pos_tagger import tokenize


def _one(out):
    assert out.clarification is None, out.reply
    assert len(out.instructions) == 1, out.reply
    return out.instructions[0]


def _sig(ins):
    return (ins.command, ins.action, ins.dsr, ins.ssr, ins.figure, tuple(ins.reference))


# -- 1. destinations by a part or side of a landmark ---------------------------------------------------
@pytest.mark.parametrize("utterance,ssrs,reference", [
    ("set the mug down on the near end of the kitchen table", {"on"}, "F-ktable"),
    ("leave it on the left-hand side of the sofa", {"on", "left_of"}, "F-sofa"),
    ("put it on the middle shelf of the bookcase", {"on"}, "F-bookcase"),
    ("pop the mug on the corner of the desk", {"on"}, "F-desk"),
    ("leave the mug on the edge of the bath", {"on"}, "F-bath"),
])
def test_a_part_of_a_landmark_is_a_destination_on_it(scene_kb, talk, utterance, ssrs, reference):
    ins = _one(talk(scene_kb("flat", holding="MUG2"), utterance)[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "MUG2", (reference,))
    assert ins.ssr in ssrs


def test_a_name_with_of_in_it_is_one_landmark(scene_kb, talk):
    ins = _one(talk(scene_kb("carehome", holding="G1"), "put them on the top of the chest of drawers")[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "G1", ("F-drawers",))


def test_a_name_with_its_adjective_is_one_landmark(scene_kb, talk):
    # "round" is no preposition after "the"; "the round table" is the name of one table of four
    ins = _one(talk(scene_kb("carehome", holding="W1"), "put the glass on the round table")[0])
    assert _sig(ins)[4:] == ("W1", ("F-table",)) and ins.command == "object_movement"


def test_the_right_hand_side_is_the_right_side():
    assert [t.text for t in tokenize("the right-hand side of the desk")] == ["the", "right", "side", "of", "the", "desk"]


# -- 2. readings ranked by what the world allows ------------------------------------------------------
@pytest.mark.parametrize("utterance,reference", [
    ("place the glass next to the radio", ("RADIO",)),
    ("leave the glass in the kitchen", ("kitchen",)),
    ("put the glass on the coffee table", ("F-ctable",)),
])
def test_the_held_object_goes_where_the_pp_says(scene_kb, talk, utterance, reference):
    # two glasses in the flat, one in the gripper: "the glass" is that one, so its PP is the destination
    ins = _one(talk(scene_kb("flat", holding="GL1"), utterance)[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "GL1", reference)


def test_a_held_object_with_an_ambiguous_destination_asks_which_destination(scene_kb, talk):
    out, = talk(scene_kb("flat", holding="GL1"), "set the glass down by the sink")
    assert out.instructions == () and out.clarification is not None
    assert set(out.clarification.candidates) == {"F-bsink", "F-ksink"}


def test_a_put_down_of_an_object_not_held_loses_to_a_movement(scene_kb, talk):
    # nothing held: "put [the mug on the kitchen counter]" (a put-down where the robot stands) is
    # impossible; the movement reading asks which mug
    out, = talk(scene_kb("home"), "put the mug on the kitchen counter")
    assert out.instructions == () and out.clarification is not None
    assert set(out.clarification.candidates) == {"C1", "C2"}


def test_the_figure_of_a_pick_up_is_among_the_movable_candidates(scene_kb, talk):
    out, = talk(scene_kb("carehome"), "pick up the one by the window")
    assert out.clarification is not None
    assert all(c in ("C1", "C2", "BK1", "BK2", "MAG", "J1", "J2", "R1", "HB", "SL", "G1", "M1", "W1")
               for c in out.clarification.candidates)


def test_an_impossible_split_loses_to_one_possible_reading(scene_kb, talk):
    # "book" may be a verb: "bring me" (can't carry you) + "book on the side table" must not win
    ins = _one(talk(scene_kb("carehome"), "bring me the book on the side table")[0])
    assert (ins.command, ins.figure, ins.recipient) == ("object_retrieval", "BK1", "user")


# -- 3. relative clauses and reduced relatives --------------------------------------------------------
@pytest.mark.parametrize("utterance,figure", [
    ("bring me the magazine lying on the armchair", "MAG"),
    ("grab the cup which is on the side table", "C1"),
    ("grab the cup that is sitting on the side table", "C1"),
    ("pick up the jar with the blue lid", "J2"),
])
def test_a_relative_clause_restricts_the_figure(scene_kb, talk, utterance, figure):
    ins = _one(talk(scene_kb("carehome"), utterance)[0])
    assert ins.figure == figure


def test_an_object_relative_names_the_furniture_under_it(scene_kb, talk):
    ins = _one(talk(scene_kb("home"), "go to the table the remote is on")[0])
    assert (ins.command, ins.reference) == ("robot_movement", ("F-etable",)) or ins.reference == ("F-couch",)
    out, = talk(scene_kb("carehome"), "go to the table that the cup is on")  # two cups on two tables: ask
    assert out.clarification is not None and set(out.clarification.candidates) == {"F-stable2", "F-table"}


# -- 4. plurals and quantifiers -----------------------------------------------------------------------
def test_both_names_two_referents_one_instruction_each(scene_kb, talk):
    out, = talk(scene_kb("home"), "bring me both cups")
    assert out.clarification is None
    assert sorted(i.figure for i in out.instructions) == ["C1", "C2"]
    assert all(i.command == "object_retrieval" and i.recipient == "user" for i in out.instructions)


def test_all_the_books_on_a_place_are_those_the_pp_holds_for(scene_kb, talk):
    out, = talk(scene_kb("flat"), "put all of the books on the desk")
    assert out.clarification is None
    assert sorted(i.figure for i in out.instructions) == ["BK1", "BK2", "BK3"]
    out, = talk(scene_kb("home"), "take all the bottles on the tables to the kitchen")
    assert sorted(i.figure for i in out.instructions) == ["B1", "B3"]  # B2 is on a counter
    assert {i.reference for i in out.instructions} == {("kitchen",)}


def test_a_count_that_does_not_fit_asks(scene_kb, talk):
    out, = talk(scene_kb("home"), "bring me both bottles")  # three bottles
    assert out.instructions == () and out.clarification is not None
    assert set(out.clarification.candidates) == {"B1", "B2", "B3"}


def test_the_referents_are_fetched_nearest_first(scene_kb, talk):
    out, = talk(scene_kb("flat"), "bring me the two mugs")
    near = scene_kb("flat").relation_scores("near", ["MUG1", "MUG2"], ["robot"])
    assert [i.figure for i in out.instructions] == sorted(["MUG1", "MUG2"], key=lambda m: -near[m])


def test_a_name_in_the_plural_is_one_thing(scene_kb, talk):
    ins = _one(talk(scene_kb("home"), "bring me my shoes")[0])
    assert ins.figure == "SH1"


# -- 7. everyday verbs in all their frames ------------------------------------------------------------
@pytest.mark.parametrize("utterance,figure", [
    ("take the radio off the sideboard", "RADIO"),
    ("lift the magazine off the sofa", "MAG"),
    ("grab the pills off the nightstand", "PILLS"),
    ("get the newspaper out of the coffee table", "PAPER"),
])
def test_taking_from_furniture_is_a_pick_up(scene_kb, talk, utterance, figure):
    ins = _one(talk(scene_kb("flat"), utterance)[0])
    assert (ins.command, ins.action, ins.figure) == ("object_action", "pick_up", figure)


def test_taking_off_then_carrying_is_a_pick_up_then_a_carry(scene_kb, talk):
    out, = talk(scene_kb("flat"), "take the tray off the counter and carry it into the living room")
    assert [(i.command, i.figure) for i in out.instructions] == [("object_action", "TRAY"), ("object_movement", "TRAY")]
    assert out.instructions[1].reference == ("living_room",)


@pytest.mark.parametrize("utterance,reference", [
    ("bring the newspaper to the study", ("study",)),
    ("carry the jug into the kitchen", ("kitchen",)),
])
def test_bringing_to_a_place_is_a_carry(scene_kb, talk, utterance, reference):
    ins = _one(talk(scene_kb("flat"), utterance)[0])
    assert (ins.command, ins.reference) == ("object_movement", reference)


def test_fetching_from_furniture_brings_it_to_the_speaker(scene_kb, talk):
    ins = _one(talk(scene_kb("flat"), "fetch the keys from the hall table")[0])
    assert (ins.command, ins.figure, ins.recipient) == ("object_retrieval", "KEYS", "user")


def test_bring_it_here_is_a_retrieval(scene_kb, talk):
    ins = _one(talk(scene_kb("flat", holding="JUG"), "bring it here")[0])
    assert (ins.command, ins.figure, ins.recipient) == ("object_retrieval", "JUG", "user")


@pytest.mark.parametrize("utterance", ["let go of it", "let go of the jug", "drop it"])
def test_letting_go_is_a_release(scene_kb, talk, utterance):
    ins = _one(talk(scene_kb("flat", holding="JUG"), utterance)[0])
    assert (ins.command, ins.action, ins.figure) == ("object_action", "release", "JUG")


@pytest.mark.parametrize("utterance,dsr,ssr", [
    ("turn left by 90 degrees", "toward", "left_of"),
    ("turn 90 degrees to the right", "toward", "right_of"),
    ("turn 180 degrees", "around", None),
])
def test_turning_by_an_angle(scene_kb, talk, utterance, dsr, ssr):
    ins = _one(talk(scene_kb("flat"), utterance)[0])
    assert (ins.command, ins.dsr, ins.ssr) == ("robot_orientation", dsr, ssr)


# -- 11. sequences and late constraints ---------------------------------------------------------------
def test_a_late_path_constraint_qualifies_the_goal(scene_kb, talk):
    ins = _one(talk(scene_kb("flat"), "carry the jug to the kitchen table, and go through the hallway")[0])
    assert ins.command == "object_movement" and ins.reference == ("F-ktable",)
    assert [(c.polarity, c.dsr, c.reference) for c in ins.constraints] == [("prefer", "through", ("hallway",))]


def test_a_gerund_path_qualifies_the_goal(scene_kb, talk):
    ins = _one(talk(scene_kb("flat"), "go to the study, going through the hallway")[0])
    assert [(c.dsr, c.reference) for c in ins.constraints] == [("through", ("hallway",))]


def test_then_makes_the_path_a_step_of_its_own(scene_kb, talk):
    out, = talk(scene_kb("flat"), "go to the kitchen, then go through the hallway")
    assert [(i.command, i.dsr) for i in out.instructions] == [("robot_movement", "to"), ("robot_movement", "through")]


# -- 8. an ambiguous constraint reference is asked about ----------------------------------------------
def test_an_ambiguous_constraint_reference_is_asked_and_the_answer_attaches_it(scene_kb, talk):
    q, done = talk(scene_kb("carehome"), "walk over to the window but stay well clear of the chair", "the first one")
    assert q.instructions == () and q.clarification is not None
    assert set(q.clarification.candidates) == {"F-chair1", "F-chair2", "F-chair3", "F-chair4"}
    ins = _one(done)
    assert ins.reference == ("F-window",)
    assert [(c.polarity, c.reference) for c in ins.constraints] == [("avoid", (q.clarification.candidates[0],))]


# -- more frames, found while generalising -----------------------------------------------------------
def test_a_conjunct_that_fits_several_is_asked_about_and_the_rest_kept(scene_kb, talk):
    q, done = talk(scene_kb("home"), "bring me the remote and the cup", "the red one")
    assert q.clarification is not None and set(q.clarification.candidates) == {"C1", "C2"}
    assert sorted(i.figure for i in done.instructions) == ["C1", "R1"]
    assert all(i.command == "object_retrieval" for i in done.instructions)


def test_taking_something_to_a_person_is_a_hand_over(scene_kb, talk):
    ins = _one(talk(scene_kb("lab"), "take the water bottle to mary")[0])
    assert (ins.command, ins.figure, ins.recipient) == ("object_retrieval", "B1", "mary")


def test_next_to_does_not_reach_through_a_wall(scene_kb, talk):
    # the bathroom counter is a metre from the stove, behind the kitchen wall
    ins = _one(talk(scene_kb("apartment", holding="C1"), "place it on the counter next to the stove")[0])
    assert ins.reference == ("F-kcounter",)


@pytest.mark.parametrize("utterance", ["can I have the remote", "could I have the remote please"])
def test_asking_to_have_something_is_a_retrieval(scene_kb, talk, utterance):
    ins = _one(talk(scene_kb("flat"), utterance)[0])
    assert (ins.command, ins.figure, ins.recipient) == ("object_retrieval", "REMOTE", "user")


def test_let_go_alone_releases_what_is_held(scene_kb, talk):
    ins = _one(talk(scene_kb("flat", holding="TRAY"), "ok you can let go")[0])
    assert (ins.action, ins.figure) == ("release", "TRAY")


def test_a_noun_phrase_said_first_is_what_it_refers_to(scene_kb, talk):
    ins = _one(talk(scene_kb("flat"), "the knife on the kitchen table, take it to the kitchen counter")[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "KN2", ("F-kcounter",))


def test_a_verbless_goal_after_then_repeats_the_verb(scene_kb, talk):
    out, = talk(scene_kb("flat"), "walk to the study and then to the kitchen")
    assert [(i.command, i.reference) for i in out.instructions] == [
        ("robot_movement", ("study",)), ("robot_movement", ("kitchen",))]


def test_the_robots_own_room_does_not_pick_an_object(scene_kb, talk):
    # one bottle in the lab where the robot stands, one in the pen: ask
    out, = talk(scene_kb("lab"), "grab the bottle")
    assert out.instructions == () and set(out.clarification.candidates) == {"B1", "B2"}


def test_them_is_the_group_and_each_is_carried_on_its_own(scene_kb, talk):
    out, = talk(scene_kb("flat"), "pick up both mugs and put them on the coffee table")
    assert sorted((i.command, i.figure) for i in out.instructions) == [
        ("object_movement", "MUG1"), ("object_movement", "MUG2")]
    assert {i.reference for i in out.instructions} == {("F-ctable",)}


def test_a_superlative_picks_the_best_however_close_the_next(scene_kb, talk):
    ins = _one(talk(scene_kb("carehome", holding="M1"), "put the pills on the nightstand closest to the wardrobe")[0])
    assert ins.reference == ("F-nstand2",)


def test_wanting_something_brought_is_a_carry(scene_kb, talk):
    ins = _one(talk(scene_kb("flat"), "I'd like the jug taken to the kitchen")[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "JUG", ("kitchen",))


def test_where_someone_left_it_restricts_it(scene_kb, talk):
    ins = _one(talk(scene_kb("flat"), "bring me the book I left on the desk")[0])
    assert (ins.command, ins.figure) == ("object_retrieval", "BK2")


def test_moving_furniture_is_explained_not_driven_to(scene_kb, talk):
    out, = talk(scene_kb("flat"), "lift the sofa and move it")
    assert out.instructions == () and "sofa" in out.reply


def test_a_reason_after_the_request_is_no_second_request(scene_kb, talk):
    ins = _one(talk(scene_kb("flat"), "could you bring me the radio, I want it for the news")[0])
    assert (ins.command, ins.figure) == ("object_retrieval", "RADIO")


def test_a_verbless_object_after_then_repeats_the_verb(scene_kb, talk):
    out, = talk(scene_kb("carehome"), "grab the hairbrush, then the slippers")
    assert [(i.action, i.figure) for i in out.instructions] == [("pick_up", "HB"), ("pick_up", "SL")]


def test_a_part_noun_names_the_furniture_it_belongs_to(scene_kb, talk):
    ins = _one(talk(scene_kb("carehome", holding="MAG"), "leave the magazine on the cushion of the armchair")[0])
    assert (ins.command, ins.reference) == ("object_movement", ("F-armchair",))


def test_a_pp_on_the_held_object_is_its_destination_not_a_tie(scene_kb, talk):
    ins = _one(talk(scene_kb("flat", holding="PAPER"), "put the newspaper on the sofa in the living room")[0])
    assert (ins.figure, ins.reference, ins.ssr) == ("PAPER", ("F-sofa",), "on")


@pytest.mark.parametrize("utterance,reference", [
    ("put down the mug on the desk", ("F-desk",)), ("set down the mug next to the radio", ("RADIO",)),
])
def test_a_particle_before_the_object_keeps_the_destination(scene_kb, talk, utterance, reference):
    ins = _one(talk(scene_kb("flat", holding="MUG2"), utterance)[0])
    assert (ins.command, ins.figure, ins.reference) == ("object_movement", "MUG2", reference)


def test_pick_up_x_on_y_is_no_placement(scene_kb, talk):
    out, = talk(scene_kb("flat"), "pick up the radio on the desk")  # the radio is on the sideboard
    assert not any(i.command == "object_movement" for i in out.instructions)


def test_a_superlative_inside_a_relative(scene_kb, talk):
    ins = _one(talk(scene_kb("carehome", holding="MAG"), "put it on the chair which is nearest the window")[0])
    assert ins.reference == ("F-chair1",)


def test_whatever_is_there_is_the_thing_there(scene_kb, talk):
    ins = _one(talk(scene_kb("carehome"), "bring me whatever's on the armchair")[0])
    assert ins.figure == "MAG"


@pytest.mark.parametrize("utterance,dsr,ssr", [
    ("face the other way", "around", None), ("please do a u-turn", "around", None),
    ("turn a quarter turn to the left", "toward", "left_of"),
])
def test_turns_said_by_their_amount(scene_kb, talk, utterance, dsr, ssr):
    ins = _one(talk(scene_kb("carehome"), utterance)[0])
    assert (ins.command, ins.dsr, ins.ssr) == ("robot_orientation", dsr, ssr)


def test_a_room_the_robot_was_sent_to_settles_the_object(scene_kb, talk, model):
    import copy

    from dialogue import Dialogue
    d = Dialogue(scene_kb("lab"), copy.deepcopy(model))
    d.interpret("go to the pen")
    d.observe(scene_kb("lab", robot_pose=(9.5, 6.5, 0.0)))  # it is there now
    assert d.kb.robot_room() == "pen"
    ins = _one(d.interpret("grab the bottle"))
    assert ins.figure == "B2"  # the pen's bottle


def test_a_pointing_word_before_a_pp_adds_nothing(scene_kb, talk):
    ins = _one(talk(scene_kb("apartment", holding="C2"), "put it over there on the couch")[0])
    assert (ins.command, ins.reference) == ("object_movement", ("F-couch",))


def test_the_other_one_is_not_the_one_in_hand(scene_kb, talk):
    out, = talk(scene_kb("apartment", holding="C2"), "set the cup next to the other cup")  # three cups
    assert out.clarification is not None and set(out.clarification.candidates) == {"C1", "C3"}


def test_gerunds_of_known_verbs_are_those_verbs(scene_kb, talk):
    out, = talk(scene_kb("flat"), "would you mind picking up both mugs and putting them on the desk")
    assert sorted((i.command, i.figure) for i in out.instructions) == [
        ("object_movement", "MUG1"), ("object_movement", "MUG2")]
    assert tokenize("go to the meeting room")[3].text == "meeting"  # a gerund after "the" stays a word


def test_where_x_is_names_what_x_rests_on(scene_kb, talk):
    ins = _one(talk(scene_kb("home"), "go to the counter where the oil is, please")[0])
    assert ins.reference == ("F-kcounter",)


def test_a_retrieval_always_ends_at_the_person(scene_kb, talk):
    ins = _one(talk(scene_kb("carehome"), "grab me the jar with the blue lid from the chest of drawers")[0])
    assert (ins.command, ins.dsr, ins.ssr, ins.figure, ins.recipient) == ("object_retrieval", "to", "at", "J2", "user")


@pytest.mark.parametrize("utterance", [
    "walk to the study, but first pick up the radio",
    "before you walk to the study, pick up the radio",
    "once you have picked up the radio, walk to the study",
    "after picking up the radio, walk to the study",
])
def test_steps_said_out_of_order_are_done_in_order(scene_kb, talk, utterance):
    out, = talk(scene_kb("flat"), utterance)
    assert [(i.command, i.figure if i.figure != "robot" else i.reference) for i in out.instructions] == [
        ("object_action", "RADIO"), ("robot_movement", ("study",))]
