"""Language as people speak it: corrections and cancellations, disfluency, answers to questions,
requests the robot cannot do, and words the map does not use. Examples are our own, on the shipped
maps (home, flat, carehome); none is copied from the evaluation corpus."""
from __future__ import annotations

import pytest

from dialogue import Dialogue
from dialogue.discourse import is_cancel
from dialogue.pos_tagger import tokenize
from dialogue import normalize, synonyms


@pytest.fixture(scope="module")
def kbs():
    from dialogue.scene_kb import SceneKnowledgeBase
    from world2d.layout import load_map

    return {m: SceneKnowledgeBase.from_layout(load_map(m)) for m in ("home", "flat", "carehome")}


def talk(kb, model, *lines, holding=None):
    if holding is not None:
        kb = kb.with_robot(kb.robot_pose(), holding)
    d = Dialogue(kb, model)
    return [d.interpret(t) for t in lines]


def acts(out):
    return [(i.command, i.dsr, i.ssr, i.figure, tuple(i.reference)) for i in out.instructions if not is_cancel(i)]


# ------------------------------------------------------------------ corrections and cancellations
@pytest.mark.parametrize("first, fix, want", [
    ("walk to the study", "no sorry, the kitchen", ("robot_movement", "to", "at", "robot", ("kitchen",))),
    ("head over to the bathroom", "actually, I meant the hallway", ("robot_movement", "to", "at", "robot", ("hallway",))),
    ("carry the tray to the living room", "oops, I mean the study", ("object_movement", "to", "at", "TRAY", ("study",))),
    ("put the radio on the coffee table", "no wait, on the sideboard", ("object_movement", "to", "on", "RADIO", ("F-sideboard",))),
    ("go to the kitchen", "not the kitchen, the study", ("robot_movement", "to", "at", "robot", ("study",))),
])
def test_a_correction_alters_the_last_instruction(kbs, model, first, fix, want):
    a, b = talk(kbs["flat"], model, first, fix)
    assert a.instructions and b.clarification is None
    assert acts(b) == [want], b.reply
    assert is_cancel(b.instructions[0])  # what was running stops first


@pytest.mark.parametrize("text, want", [
    ("take the jug to the kitchen, no wait, to the study", ("object_movement", "to", "at", "JUG", ("study",))),
    ("go to the bathroom, sorry, I mean the living room", ("robot_movement", "to", "at", "robot", ("living_room",))),
    ("bring me the keys, I mean the radio", ("object_retrieval", "to", "at", "RADIO", ("user",))),
])
def test_a_correction_inside_one_utterance(kbs, model, text, want):
    (out,) = talk(kbs["flat"], model, text)
    assert acts(out) == [want], out.reply


@pytest.mark.parametrize("cancel", ["never mind", "forget about it", "cancel that", "don't bother", "scratch that"])
def test_a_cancellation_stops_and_starts_nothing(kbs, model, cancel):
    a, b = talk(kbs["flat"], model, "take the newspaper to the study", cancel)
    assert a.instructions
    assert [is_cancel(i) for i in b.instructions] == [True] and b.clarification is None


def test_a_cancellation_while_asking_drops_the_question(kbs, model):
    q, out, after = talk(kbs["flat"], model, "bring me the book", "oh forget it", "go to the kitchen")
    assert q.clarification is not None
    assert out.clarification is None and [is_cancel(i) for i in out.instructions] == [True]
    assert acts(after) == [("robot_movement", "to", "at", "robot", ("kitchen",))]


@pytest.mark.parametrize("back", ["never mind, take it back to where you found it",
                                  "forget that and put it back where it came from",
                                  "cancel that, return it to its place"])
def test_returning_an_object_puts_it_where_it_was_picked_up(kbs, model, back):
    _, out = talk(kbs["flat"], model, "pick up the radio", back)
    assert acts(out) == [("object_movement", "to", "on", "RADIO", ("F-sideboard",))], out.reply
    assert is_cancel(out.instructions[0])


# ------------------------------------------------------------------ disfluency
@pytest.mark.parametrize("text, plain", [
    ("uh, could you, um, take the jug to the, the kitchen", "take the jug to the kitchen"),
    ("er go to to the study thanks", "go to the study"),
    ("take the — bring me the radio please", "bring me the radio"),
    ("put the mug, no, bring me the radio", "bring me the radio"),
    ("fetch the, erm, you know, the magazine for me", "fetch the magazine"),
    ("go, go, go to the hall, thank you", "go to the hall"),
    ("like, pick up the keys, if you don't mind", "pick up the keys"),
])
def test_disfluency_does_not_change_the_reading(kbs, model, text, plain):
    (got,) = talk(kbs["flat"], model, text)
    (want,) = talk(kbs["flat"], model, plain)
    assert want.instructions and acts(got) == acts(want), got.reply


def test_normalising_keeps_the_words_said(kbs):
    kb = kbs["flat"]
    text = "um, go, go to the kitchen please"
    toks = normalize.clean(tokenize(text, kb.vocabulary()), text, kb, kb.vocabulary())
    assert [t.text for t in toks] == ["go", "to", "the", "kitchen"]
    assert text[toks[0].start:toks[-1].end].endswith("go to the kitchen")


# ------------------------------------------------------------------ answers to questions
@pytest.mark.parametrize("answer, want", [
    ("the one on the left", "F-stable2"),
    ("the right-hand one", "F-stable1"),
    ("the one closer to you", "F-stable2"),
    ("the one farthest from the armchair", "F-stable1"),
    ("the one with a book on it", "F-stable1"),
    ("the one holding the cup", "F-stable2"),
    ("the one the book is on", "F-stable1"),
    ("the second one", None),
])
def test_answers_pick_the_destination(kbs, model, answer, want):
    q, out = talk(kbs["carehome"], model, "set it down on the side table", answer, holding="MAG")
    assert q.clarification is not None and set(q.clarification.candidates) == {"F-stable1", "F-stable2"}
    want = want or q.clarification.candidates[1]
    assert acts(out) == [("object_movement", "to", "on", "MAG", (want,))], out.reply


def test_an_answer_nobody_asked_for_refines_the_last_instruction(kbs, model):
    a, b = talk(kbs["flat"], model, "bring me the mug", "the one in the study")
    assert a.clarification is not None and acts(b) == [("object_retrieval", "to", "at", "MUG2", ("user",))]
    _, ran, refined = talk(kbs["flat"], model, "go to the bedroom", "the main one", "no, the spare one")
    assert acts(ran) == [("robot_movement", "to", "at", "robot", ("bedroom1",))]
    assert acts(refined) == [("robot_movement", "to", "at", "robot", ("bedroom2",))], refined.reply


def test_an_answer_with_nothing_to_refine_is_answered(kbs, model):
    _, out = talk(kbs["flat"], model, "pick up the radio", "the left one")
    assert not acts(out) and out.clarification is None and "asked" in out.reply


# ------------------------------------------------------------------ out of scope
@pytest.mark.parametrize("text", [
    "close the bedroom door", "could you turn the lamp off", "put the kettle on", "switch the telly on",
    "unlock the back door", "look for my purse", "find my phone", "help me get up", "come with me to the hall",
    "follow the carer", "what's the weather like", "is it going to rain", "how old are you", "who am I",
    "ring my sister", "text my daughter that I'm fine", "remind me to take my pills", "make me a coffee",
    "wash up the plates", "hoover the hall", "read the paper to me", "sing me a song", "water my plant",
    "defrost the fridge", "iron my blouse",
])
def test_requests_we_cannot_do_are_declined_never_acted_on(kbs, model, text):
    for kb in kbs.values():
        (out,) = talk(kb, model, text)
        assert not acts(out), f"{text!r} acted on: {out.reply}"
        assert out.clarification is None and out.reply.startswith("Sorry"), out.reply
        assert out.reply.count(".") <= 1  # one sentence


@pytest.mark.parametrize("text, want", [
    ("go to the kitchen and turn on the stove", ("robot_movement", "to", "at", "robot", ("kitchen",))),
    ("switch off the lamp and then come to me", ("robot_movement", "to", "at", "robot", ("user",))),
    ("bring me the radio and play some music", ("object_retrieval", "to", "at", "RADIO", ("user",))),
])
def test_a_mixed_request_runs_the_part_we_can_do_and_declines_the_rest(kbs, model, text, want):
    (out,) = talk(kbs["flat"], model, text)
    assert acts(out) == [want], out.reply
    assert "can't" in out.reply


def test_asking_where_something_is_gets_an_answer_not_an_action(kbs, model):
    (out,) = talk(kbs["flat"], model, "where are my keys?")
    assert not out.instructions and "hall table" in out.reply


def test_in_scope_requests_are_not_declined(kbs, model):
    for text in ("turn left", "turn around", "go to the kitchen", "find the bathroom", "could you bring me the jug",
                 "put the magazine close to the tv", "face the window"):
        (out,) = talk(kbs["flat"], model, text)
        assert out.instructions or out.clarification is not None, f"{text!r}: {out.reply}"


# ------------------------------------------------------------------ words the map does not use
@pytest.mark.parametrize("text, want", [
    ("go to the lounge", ("robot_movement", "to", "at", "robot", ("living_room",))),
    ("take the magazine to the kitchenette", ("object_movement", "to", "at", "MAG", ("kitchen",))),
    ("leave the jug on the chesterfield", ("object_movement", "to", "on", "JUG", ("F-sofa",))),
    ("leave the radio on the settee", ("object_movement", "to", "on", "RADIO", ("F-sofa",))),
    ("go over to the telly", ("robot_movement", "to", "at", "robot", ("F-tv",))),
    ("bring me my meds", ("object_retrieval", "to", "at", "PILLS", ("user",))),
    ("put the tray on the worktop", ("object_movement", "to", "on", "TRAY", ("F-kcounter",))),
    ("go to the loo", ("robot_movement", "to", "at", "robot", ("bathroom",))),
])
def test_synonyms_map_to_what_the_map_has(kbs, model, text, want):
    (out,) = talk(kbs["flat"], model, text)
    got = acts(out)
    assert got and got[0][0] == want[0] and got[0][3:] == want[3:], out.reply


def test_a_word_the_map_uses_is_never_replaced(kbs):
    kb = kbs["flat"]
    assert synonyms.map_word("sofa", kb, kb.vocabulary()) is None
    assert synonyms.map_word("settee", kb, kb.vocabulary()) in ("sofa", "couch")
    assert synonyms.map_word("telly", kb, kb.vocabulary()) == "tv"
    assert synonyms.map_word("tablets", kbs["carehome"], kbs["carehome"].vocabulary()) in ("pills", "medicine")


def test_every_synonym_group_cites_its_source():
    import tomllib

    doc = tomllib.loads(synonyms.DATA.read_text())
    assert all(g["sense"] and g["words"] for kind in synonyms.TYPES for g in doc[kind])
    assert "WordNet" in synonyms.DATA.read_text().split("[[room]]")[0]


@pytest.mark.parametrize("text, word, role", [
    ("put the glasses on the credenza", "credenza", "piece of furniture"),
    ("go to the snug", "snug", "place"),
    ("bring me the thingamajig", "thingamajig", "object"),
])
def test_an_unknown_word_gets_a_question_about_that_word(kbs, model, text, word, role):
    (out,) = talk(kbs["carehome"], model, text)
    assert out.clarification is not None and not acts(out)
    assert f"'{word}'" in out.clarification.text and role in out.clarification.text, out.reply


# ------------------------------------------------------------------ more ways of saying it
@pytest.mark.parametrize("cancel", ["oh well, never mind, leave it then", "on second thoughts, forget it",
                                    "actually, don't worry, I'll do it myself", "no, cancel that please",
                                    "I've changed my mind"])
def test_cancellations_in_their_many_forms(kbs, model, cancel):
    _, out = talk(kbs["flat"], model, "take the tray to the kitchen", cancel)
    assert [is_cancel(i) for i in out.instructions] == [True], out.reply


@pytest.mark.parametrize("fix, want", [
    ("how about the study instead", ("study",)),
    ("the living room, not the kitchen", ("living_room",)),
    ("oh, wait, I meant the hall", ("hallway",)),
])
def test_corrections_in_their_many_forms(kbs, model, fix, want):
    _, out = talk(kbs["flat"], model, "go to the kitchen", fix)
    assert acts(out) == [("robot_movement", "to", "at", "robot", want)], out.reply
    assert is_cancel(out.instructions[0])


def test_a_new_verb_after_a_marker_replaces_the_last_request(kbs, model):
    _, _, out = talk(kbs["flat"], model, "pick up the jug", "take it to the study", "no, put it back")
    assert acts(out) == [("object_movement", "to", "on", "JUG", ("F-sideboard",))]
    assert is_cancel(out.instructions[0])


@pytest.mark.parametrize("text, plain", [
    ("would you mind taking the tray to the kitchen", "take the tray to the kitchen"),
    ("could I have the magazine", "bring me the magazine"),
    ("I'd like you to go to the study", "go to the study"),
    ("be a love and fetch the radio", "fetch the radio"),
    ("go to the... the bathroom", "go to the bathroom"),
    ("bring me the, what's it called, the jug", "bring me the jug"),
    ("put the radio on the - on the desk", "put the radio on the desk"),
    ("take the tray to the kitchen, that'd be lovely", "take the tray to the kitchen"),
])
def test_indirect_and_broken_off_requests(kbs, model, text, plain):
    (got,) = talk(kbs["flat"], model, text)
    (want,) = talk(kbs["flat"], model, plain)
    assert want.instructions and acts(got) == acts(want), got.reply


@pytest.mark.parametrize("answer", ["either", "I don't mind", "whichever"])
def test_any_will_do(kbs, model, answer):
    q, out = talk(kbs["carehome"], model, "set it down on the side table", answer, holding="MAG")
    assert acts(out) == [("object_movement", "to", "on", "MAG", (q.clarification.candidates[0],))]


@pytest.mark.parametrize("text, want", [
    ("hang the magazine on the armchair", ("object_movement", "to", "on", "MAG", ("F-armchair",))),
    ("nip to the corridor", ("robot_movement", "to", "at", "robot", ("corridor",))),
    ("stick the book on the bed", None),
])
def test_unfamiliar_verbs_of_putting_and_going(kbs, model, text, want):
    (out,) = talk(kbs["carehome"], model, text)
    if want is None:  # two books: the verb is understood, so the robot asks which book
        assert out.clarification is not None and out.clarification.kind == "which"
    else:
        assert acts(out) == [want], out.reply


@pytest.mark.parametrize("text", ["take the trash out", "make my bed", "get the door", "give me a hand",
                                  "do the washing up", "put the kettle on", "turn the radio down"])
def test_chores_and_idioms_are_declined(kbs, model, text):
    for kb in kbs.values():
        (out,) = talk(kb, model, text)
        assert not acts(out) and out.clarification is None and out.reply.startswith("Sorry"), out.reply


@pytest.mark.parametrize("text, said", [
    ("have you seen my keys?", "hall table"),
    ("where did I leave the radio", "sideboard"),
    ("do you know where my phone is", "don't know where your phone is"),
])
def test_where_questions_are_answered_from_the_map(kbs, model, text, said):
    (out,) = talk(kbs["flat"], model, text)
    assert not out.instructions and said in out.reply


def test_specs_are_not_drinking_glasses(kbs, model):
    (flat,) = talk(kbs["flat"], model, "bring me my specs")  # the flat has two drinking glasses, no spectacles
    assert not acts(flat)
    (care,) = talk(kbs["carehome"], model, "bring me my specs")
    assert acts(care) == [("object_retrieval", "to", "at", "G1", ("user",))]


def test_a_trailing_apology_marks_a_correction(kbs, model):
    _, out = talk(kbs["flat"], model, "go to the kitchen", "the bathroom, sorry")
    assert acts(out) == [("robot_movement", "to", "at", "robot", ("bathroom",))] and is_cancel(out.instructions[0])


def test_correcting_a_pending_request_cancels_nothing_that_runs(kbs, model):
    # the question interrupts "take the book to …": nothing of it runs, so nothing is called off
    _, q, out = talk(kbs["flat"], model, "go to the hall", "take the book to the kitchen", "sorry, I meant to say the study")
    assert q.clarification is not None
    assert not any(is_cancel(i) for i in out.instructions)


@pytest.mark.parametrize("said, back", [
    ("put it back", True), ("put the remote back on the couch", True), ("return it to where it was", True),
    ("put it back on the couch please", True), ("put it on the couch", False), ("take the remote to the kitchen", False),
])
def test_the_dialogue_marks_a_put_back_on_the_instruction(kbs, model, said, back):
    """Whether the object goes back to its old spot is read from the words here, once, and carried as
    ``Instruction.put_back``: the planner never reads the words."""
    kb = kbs["home"]
    (interp,) = talk(kb.with_robot(kb.robot_pose(), "R1"), model, said)
    assert interp.instructions, interp.reply
    assert interp.instructions[-1].put_back is back
