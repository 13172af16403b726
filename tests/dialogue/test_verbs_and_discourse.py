"""Verb frames, out-of-scope requests worded with in-scope verbs, cancellations with an aside,
corrections led by idioms, and steps said out of time order: the classes found on the third
development batch (tests/data/language/dev3_verbs.toml). Examples are our own variants on the
shipped maps; none is a corpus item."""
from __future__ import annotations

import pytest


def _steps(out):
    return [(i.command, i.action, i.dsr, i.ssr, i.figure, tuple(i.reference or ())) for i in out.instructions]


def _declined(out):
    assert list(out.instructions) == [], out.reply
    assert out.clarification is None, out.reply
    assert out.reply.startswith("Sorry"), out.reply
    return out.reply


@pytest.mark.parametrize("mp,utterance", [
    ("home", "shift the living room a little to the right"),   # a room
    ("flat", "move the wardrobe next to the window"),           # furniture
    ("carehome", "haul the chest of drawers over here"),
    ("home", "fetch my granddaughter from the bedroom"),        # people and pets the map lacks
    ("flat", "put the cat in the study"),
    ("bungalow", "collect Mr Smith from the hall"),
    ("flat", "nip down to the supermarket and get some milk"),  # outside the home, and its errand
    ("home", "go next door"),
    ("flat", "turn the radio down a bit"),                      # a device setting said mid-sentence
    ("home", "put the lamp on in the living room"),
    ("cottage", "take a photograph of the dog"),                # a chore whose noun the map lacks
    ("carehome", "give my grandson a call"),
])
def test_out_of_scope_requests_with_in_scope_words_are_declined(scene_kb, talk, mp, utterance):
    _declined(talk(scene_kb(mp), utterance)[0])


def test_a_thing_the_map_has_still_goes_where_it_is_told(scene_kb, talk):
    """The screens above leave carries of objects alone: "put the radio on the sofa" is a put."""
    out = talk(scene_kb("flat"), "put the radio on the sofa")[0]
    assert _steps(out) == [("object_movement", None, "to", "on", "RADIO", ("F-sofa",))], out.reply


@pytest.mark.parametrize("utterance,dsr,ssr", [
    ("turn seventy degrees to the left", None, "left_of"),
    ("rotate by a hundred and eighty degrees", "around", None),
    ("please turn yourself to the right", None, "right_of"),
])
def test_spoken_angles_and_reflexive_turns(scene_kb, talk, utterance, dsr, ssr):
    out = talk(scene_kb("flat"), utterance)[0]
    assert len(out.instructions) == 1 and out.instructions[0].command == "robot_orientation", out.reply
    if dsr:
        assert out.instructions[0].dsr == dsr
    if ssr:
        assert out.instructions[0].ssr == ssr


def test_let_the_thing_go_releases_it(scene_kb, talk):
    out = talk(scene_kb("flat", holding="TRAY"), "let the tray go please")[0]
    assert [(i.command, i.action, i.figure) for i in out.instructions] in (
        [("object_action", "release", "TRAY")], [("object_action", "put_down", "TRAY")]), out.reply


def test_fetch_then_place_picks_up_first(scene_kb, talk):
    out = talk(scene_kb("flat"), "get the magazine from the sofa and put it on the desk")[0]
    assert [(i.command, i.action, i.figure) for i in out.instructions][0] == ("object_action", "pick_up", "MAG")
    assert _steps(out)[1][0] == "object_movement" and _steps(out)[1][5] == ("F-desk",), out.reply


@pytest.mark.parametrize("utterance,order", [
    ("turn left, but before that go to the hall", ["hallway", "turn"]),
    ("go to the study after you've been to the bathroom", ["bathroom", "study"]),
    ("go to the kitchen and as soon as you get there turn around", ["kitchen", "turn"]),
    ("go to the hall and after that into the kitchen", ["hallway", "kitchen"]),
])
def test_steps_run_in_the_order_they_are_meant(scene_kb, talk, utterance, order):
    out = talk(scene_kb("flat"), utterance)[0]
    got = [i.reference[0] if i.command == "robot_movement" else "turn" for i in out.instructions]
    assert got == order, out.reply


@pytest.mark.parametrize("cancel", [
    "forget it, I've found them",
    "oh leave it, it doesn't matter",
    "stop where you are",
    "belay that",
    "never mind, she's got it",
])
def test_cancellations_with_an_aside(scene_kb, talk, cancel):
    first, out = talk(scene_kb("flat"), "bring me the keys", cancel)
    assert first.instructions, first.reply
    assert any(i.alteration == "cancel" for i in out.instructions), out.reply


@pytest.mark.parametrize("correction", ["hold on, the study", "my mistake, the study", "no, not there, the study",
                                        "sorry, I tell a lie, the study"])
def test_corrections_led_by_idioms_replace_the_goal(scene_kb, talk, correction):
    _, out = talk(scene_kb("flat"), "take the radio to the kitchen", correction)
    assert [(i.command, i.figure, i.reference) for i in out.instructions if i.alteration != "cancel"] == \
        [("object_movement", "RADIO", ("study",))], out.reply


def test_hold_on_to_it_is_a_grasp_not_a_correction(scene_kb, talk):
    _, out = talk(scene_kb("flat"), "pick up the radio", "hold on to it")
    assert all(i.alteration != "cancel" for i in out.instructions), out.reply


@pytest.mark.parametrize("mp,utterance,reference", [
    ("apartment", "nip to the john", "bathroom"),
    ("cottage", "go over to the washer-dryer", "F-washer"),
])
def test_regional_synonyms(scene_kb, talk, mp, utterance, reference):
    out = talk(scene_kb(mp), utterance)[0]
    assert [i.reference for i in out.instructions] == [(reference,)], out.reply


@pytest.mark.parametrize("mp,utterance", [
    ("flat", "time to go to bed"),                   # idioms of going that name no place of ours
    ("home", "go home now"),
    ("carehome", "move over please"),
    ("flat", "I have to go to the bathroom"),        # the speaker's own going
    ("home", "look outside and see if the post has come"),
    ("flat", "rotate the coffee table a bit"),        # a thing turned, not the robot
    ("carehome", "put the glasses on the corner"),    # a part with no landmark
])
def test_idioms_and_partless_places_are_never_acted_on(scene_kb, talk, mp, utterance):
    out = talk(scene_kb(mp, holding="G1" if mp == "carehome" else None), utterance)[0]
    assert list(out.instructions) == [], out.reply
    assert out.clarification is None, out.reply


@pytest.mark.parametrize("mp,utterance,reference", [
    ("flat", "go to the bed in the spare room", "F-bed2"),   # with a determiner: the furniture
    ("home", "put the cup on the end of the dining table", "F-dtable"),
])
def test_the_same_words_with_a_landmark_still_run(scene_kb, talk, mp, utterance, reference):
    out = talk(scene_kb(mp, holding="C1" if mp == "home" else None), utterance)[0]
    assert [i.reference for i in out.instructions] == [(reference,)], out.reply


def test_a_step_said_twice_on_purpose_runs_twice(scene_kb, talk):
    out = talk(scene_kb("flat"), "turn right, then turn right again")[0]
    assert [(i.command, i.ssr) for i in out.instructions] == [("robot_orientation", "right_of")] * 2, out.reply


def test_put_it_down_here_is_by_the_speaker_not_a_path_down(scene_kb, talk):
    out = talk(scene_kb("flat", holding="JUG"), "set the jug down here")[0]
    assert [(i.command, i.figure, i.reference) for i in out.instructions] == \
        [("object_retrieval", "JUG", ("user",))], out.reply


def test_turn_back_turns_around(scene_kb, talk):
    out = talk(scene_kb("home"), "please turn back")[0]
    assert [(i.command, i.dsr) for i in out.instructions] == [("robot_orientation", "around")], out.reply


@pytest.mark.parametrize("addition,figure", [("and the tray too", "TRAY"), ("the magazine as well", "MAG"),
                                              ("also the newspaper", "PAPER")])
def test_an_addition_repeats_the_last_request_without_calling_it_off(scene_kb, talk, addition, figure):
    _, out = talk(scene_kb("flat"), "bring me the keys", addition)
    assert all(i.alteration != "cancel" for i in out.instructions), out.reply
    assert [(i.command, i.figure) for i in out.instructions] == [("object_retrieval", figure)], out.reply


def test_wrong_room_leads_a_correction(scene_kb, talk):
    _, out = talk(scene_kb("flat"), "go to the kitchen", "oops, wrong room, the study")
    assert [i.reference for i in out.instructions if i.alteration != "cancel"] == [("study",)], out.reply


@pytest.mark.parametrize("utterance,ssr", [("turn a quarter turn anticlockwise", "left_of"),
                                           ("rotate clockwise please", "right_of")])
def test_clockwise_turns(scene_kb, talk, utterance, ssr):
    out = talk(scene_kb("home"), utterance)[0]
    assert [(i.command, i.ssr) for i in out.instructions] == [("robot_orientation", ssr)], out.reply


def test_give_to_me_without_an_object_hands_over_the_thing_just_named(scene_kb, talk):
    out = talk(scene_kb("flat"), "you take the keys and bring to me please")[0]
    assert [(i.command, i.figure) for i in out.instructions][-1] == ("object_retrieval", "KEYS"), out.reply


def test_a_bare_come_back_comes_to_the_speaker(scene_kb, talk):
    out = talk(scene_kb("flat"), "go to the bathroom and then come back")[0]
    assert [i.reference for i in out.instructions] == [("bathroom",), ("user",)], out.reply


@pytest.mark.parametrize("correction", ["better make it the kitchen", "sorry, not the study, the kitchen"])
def test_corrections_that_look_like_other_requests(scene_kb, talk, correction):
    _, out = talk(scene_kb("flat"), "take the jug to the study", correction)
    assert [(i.figure, i.reference) for i in out.instructions if i.alteration != "cancel"] == \
        [("JUG", ("kitchen",))], out.reply
