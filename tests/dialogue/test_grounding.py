"""NP grounding, parse pruning and PP attachment (seed §7.2.2, §7.5.2, §10.4.3; Tables 7.1, 7.5)."""
from __future__ import annotations

import math

import pytest

from dialogue.chart_parser import parse
from dialogue.grounding import LOW_PROBABLE, MULTIPLE, NO_GROUND, GroundingContext, ground_np
from dialogue.pos_tagger import tag_assignments, tokenize
from dialogue.semantics import evaluate


def _sentences(kb, text):
    toks = tokenize(text, kb.vocabulary())
    tags = tag_assignments(toks)[0]
    chart = parse(tags)
    ctx = GroundingContext(kb, toks, tags, robot_room=kb.robot_room())
    words = [t.text for t in toks]
    return [(s, s.bracket(words)) for s in chart.sentences[0]], ctx


def test_table_7_1_near_kitchen_ranks_the_five_tables_as_the_seed(home_kb):
    tables = ["F-etable", "F-ltable", "F-ctable", "F-dtable", "F-stable"]  # candidates 1..5
    scores = home_kb.relation_scores("near", tables, ["kitchen"])
    logs = {t: math.log(max(v, 1e-300)) for t, v in scores.items()}
    seed = {"F-etable": -13.60, "F-ltable": -46.77, "F-ctable": -27.67, "F-dtable": -5.92, "F-stable": -28.51}
    assert sorted(tables, key=lambda t: -logs[t]) == sorted(tables, key=lambda t: -seed[t])
    (s, _), ctx = _sentences(home_kb, "Go to the table by the kitchen")[0][0], _sentences(home_kb, "x")[1]
    sents, ctx = _sentences(home_kb, "Go to the table by the kitchen")
    g = ground_np(sents[0][0].nps[0], ctx)
    assert g.ids == ("F-dtable",) and g.candidates[0] == "F-dtable"  # candidate 4, bold in Table 7.1


def test_apartment_parse_pruning_keeps_parse_2(apartment_kb, model):
    sents, ctx = _sentences(apartment_kb, "Put the cup on the bookcase in the kitchen")
    full = {b: evaluate(s, ctx, model) for s, b in sents if s.length == 9}
    p1 = full["[V put] [NP the cup] [P on] [NP [N' the bookcase] [Ps in] [NP the kitchen]]"]
    p2 = full["[V put] [NP [N' the cup] [Ps on] [NP the bookcase]] [P in] [NP the kitchen]"]
    p3 = full["[V put] [NP [N' the cup] [Ps on] [NP [N' the bookcase] [Ps in] [NP the kitchen]]]"]
    assert LOW_PROBABLE in p1.flags and LOW_PROBABLE in p3.flags  # no bookcase in the kitchen
    assert p2.valid and p2.figure == "C1" and p2.reference == ("kitchen",)  # one cup of three on the bookcase
    assert (p2.command, p2.dsr, p2.ssr) == ("object_movement", "to", "in")
    assert [g.kind for g in p2.grounds] == ["mobile", "room"]


def test_child_first_grounding_and_multiple_ground(home_kb):
    sents, ctx = _sentences(home_kb, "Pick up the medicine")
    g = ground_np(sents[0][0].nps[0], ctx)
    assert g.flags == {MULTIPLE} and set(g.candidates) == {"M1", "M2"}
    sents, ctx = _sentences(home_kb, "Go to the garage")
    assert NO_GROUND in ground_np(sents[0][0].nps[0], ctx).flags


def test_sink_in_the_bathroom_not_the_kitchen_sink(home_kb):
    sents, ctx = _sentences(home_kb, "Stand away from the sink in the bathroom")
    assert ground_np(sents[0][0].nps[0], ctx).ids == ("F-bsink",)


def test_ppa_greedy_grounding_keeps_leftovers_as_constraints(home_kb, model):
    # §10.4.3 (1): "the kitchen" is unique before its PPs, which then ground "the bottle".
    sents, ctx = _sentences(home_kb, "Pick up the bottle in the kitchen on the counter by the stove")
    r = evaluate(sents[0][0], ctx, model)
    assert r.valid and r.figure == "B2"
    assert [(c.polarity, c.ssr, c.reference) for c in r.constraints] == [("prefer", "on", ("F-kcounter",))]
    # (3): a proper hierarchy, no PPAs.
    sents, ctx = _sentences(home_kb, "Pick up the bottle on the counter in the kitchen")
    r = evaluate(sents[0][0], ctx, model)
    assert r.figure == "B2" and r.constraints == ()


def test_generic_noun_and_person_relation(lab_kb, model):
    sents, ctx = _sentences(lab_kb, "Lift up the object close to Juan")
    r = evaluate(sents[0][0], ctx, model)
    assert r.figure == "B2" and lab_kb.entity("B2").type == "bottle"  # Fig. 9.6: a bottle


def test_colour_and_possessive_filters(home_kb):
    sents, ctx = _sentences(home_kb, "Pick up the red cup")
    assert ground_np(sents[0][0].nps[0], ctx).ids == ("C1",)
    sents, ctx = _sentences(home_kb, "Go to my room")
    assert ground_np(sents[0][0].nps[0], ctx).ids == ("bedroom",)


# --------------------------------------------------------------------------- does a PP hold? (Table 7.5)


def _kitchen(bottles: dict[str, float], robot=(1.0, 3.0, 0.0)):
    """A 10 m room: the cereal at (1, 1) and bottles at the given distances east of it.

    The fake KB's near field is exp(-d²/2σ²) with σ = 1.0 m, the default σ of the shipped maps
    (2.5 × the 0.40 m robot width, Fig. 7.6)."""
    from dialogue import FakeEntity, FakeKnowledgeBase

    return FakeKnowledgeBase([
        FakeEntity("room", "room", ("room",), box=(0, 0, 10, 4)),
        FakeEntity("cereal", "mobile", ("cereal",), position=(1.0, 1.0), type="cereal"),
        *(FakeEntity(b, "mobile", ("bottle",), position=(1.0 + d, 1.0), type="bottle") for b, d in bottles.items()),
        FakeEntity("u", "person", ("me",), position=(5.0, 3.5), gender="female"),
    ], robot=robot)


def test_pp_holds_up_to_four_sigma_and_keeps_table_7_1():
    from dialogue.grounding import PP_HOLDS_MIN
    from skills.scene import DEFAULT_ROBOT_RADIUS_M

    sigma = 2.5 * 2 * DEFAULT_ROBOT_RADIUS_M
    assert sigma == 1.0 and _kitchen({}).sigma_near_m == sigma
    assert math.isclose(PP_HOLDS_MIN, math.exp(-(4.0 * sigma) ** 2 / (2 * sigma ** 2)))  # near at 4σ = 4.0 m
    assert math.exp(-5.92) > PP_HOLDS_MIN  # Table 7.1's winner (ln -5.92) still grounds


def test_the_bottle_next_to_the_cereal_holds_at_0_3_m(talk):
    out, = talk(_kitchen({"B": 0.3}), "Pick up the bottle next to the cereal")
    assert out.clarification is None
    assert [(i.command, i.figure) for i in out.instructions] == [("object_action", "B")]


def test_the_bottle_next_to_the_cereal_does_not_hold_at_4_8_m(talk):
    # 4.8σ: near = exp(-11.5) ≈ 1e-5, above the old ε = 1e-8 but below exp(-8): a Low Probable
    # Ground, and with one bottle the question is a confirmation (§7.5.2: a flagged parse is clarified).
    kb = _kitchen({"B": 4.8})
    assert kb.relation_scores("near", ["B"], ["cereal"])["B"] < math.exp(-8)
    q, yes = talk(kb, "Pick up the bottle next to the cereal", "yes")
    assert q.instructions == () and q.clarification is not None
    assert (q.clarification.kind, q.clarification.candidates) == ("confirm", ("B",))
    assert q.clarification.text == "I couldn't find the bottle next to the cereal. Do you mean the bottle?"
    assert [(i.command, i.figure) for i in yes.instructions] == [("object_action", "B")]
    q, no = talk(kb, "Pick up the bottle next to the cereal", "no")
    assert no.instructions == () and no.clarification is None


@pytest.mark.parametrize("d,holds", [(3.7, True), (4.2, False)])  # either side of 4σ = 4.0 m
def test_the_line_is_four_sigma(talk, d, holds):
    out, = talk(_kitchen({"B": d}), "Bring me the bottle next to the cereal")
    assert (out.clarification is None) == holds
    assert [i.figure for i in out.instructions] == (["B"] if holds else [])


def test_several_bottles_none_next_to_the_cereal_asks_which(talk):
    q, = talk(_kitchen({"B1": 4.8, "B2": 6.5}), "Pick up the bottle next to the cereal")
    assert q.clarification.kind == "which" and set(q.clarification.candidates) == {"B1", "B2"}
    assert q.clarification.text.startswith("I couldn't find the bottle next to the cereal.")
    out, = talk(_kitchen({"B1": 0.3, "B2": 4.8}), "Pick up the bottle next to the cereal")
    assert out.clarification is None and out.instructions[0].figure == "B1"


def test_nearest_to_the_robot_is_a_preference_not_a_pp(talk):
    # "a bottle": any will do, taken nearest the robot; 5.4 m (5.4σ) away is no reason to ask.
    kb = _kitchen({"B": 5.0, "B2": 7.0}, robot=(1.0, 3.0, 0.0))
    assert kb.relation_scores("near", ["B"], ["robot"])["B"] < math.exp(-8)
    out, = talk(kb, "Pick up a bottle")
    assert out.clarification is None and [i.figure for i in out.instructions] == ["B"]
