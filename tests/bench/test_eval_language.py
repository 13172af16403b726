"""The language corpus and its scorer (``hearth eval language``): loading, validation, scoring.

These tests check the examiner, not the examined: no assertion here depends on how well the
dialogue understands the corpus.
"""
from __future__ import annotations

import json
import re
from collections import Counter
from types import SimpleNamespace

import pytest

from agents.tools.bench import eval_language as ev
from agents.tools.bench.language_corpus import (CLASSES, CorpusError, corpus_files, load_corpus, parse_item,
                                          referenced_ids)
from world2d.layout import load_map

HEAD = '[corpus]\nsplit = "dev"\nsources = [{id = "own", cite = "test"}]\n\n'


def write(tmp_path, body: str, name: str = "c.toml"):
    path = tmp_path / name
    path.write_text(HEAD + body)
    return path


def item(turns: str, extra: str = "", iid: str = "x-1") -> str:
    return f'[[item]]\nid = "{iid}"\nclass = "sequence"\nmap = "home"\nsource = "own"\n{extra}turns = [\n{turns}\n]\n'


def go(ref: str, ssr: str = '["at", "in"]') -> str:
    return (f'{{command = "robot_movement", dsr = "to", ssr = {ssr}, figure = "robot", '
            f'reference = ["{ref}"]}}')


def got_go(ref: str, ssr: str = "at", constraints=()) -> dict:
    return {"command": "robot_movement", "dsr": "to", "ssr": ssr, "figure": "robot", "reference": [ref],
            "constraints": list(constraints), "action": None, "recipient": None, "alteration": None}


def interp(*instructions, clarification=None) -> dict:
    return {"utterance": "", "instructions": list(instructions), "clarification": clarification, "reply": ""}


def one_turn(tmp_path, turn: str, extra: str = ""):
    return load_corpus(write(tmp_path, item(turn, extra))).items[0]


# ------------------------------------------------------------------ the bundled corpus
@pytest.fixture(scope="module")
def bundled():
    return load_corpus(corpus_files("all"))


def test_bundled_corpus_loads_with_both_splits_and_every_class(bundled):
    splits = Counter(i.split for i in bundled.items)
    assert set(splits) == {"dev", "test"}
    assert len(bundled.items) >= 600
    per_class = Counter(i.cls for i in bundled.items)
    assert set(per_class) == set(CLASSES)
    assert min(per_class.values()) >= 30
    assert len({i.map for i in bundled.items}) >= 4


def test_every_item_names_only_ids_of_its_map(bundled):
    layouts = {}
    bad = []
    for it in bundled.items:
        if it.map not in layouts:
            layouts[it.map] = load_map(it.map)
        layout = layouts[it.map]
        ids = {x.id for group in (layout.rooms, layout.furniture, layout.objects, layout.people) for x in group}
        missing = referenced_ids(it) - ids
        if missing:
            bad.append(f"{it.id} ({it.map}): {sorted(missing)}")
    assert not bad, "ids not in the map: " + "; ".join(bad)


def _text(it) -> str:
    return re.sub(r"[^a-z0-9 ]", "", " | ".join(t.say for t in it.turns).lower()).strip()


def test_no_utterance_is_shared_between_dev_and_test(bundled):
    dev = {_text(i) for i in bundled.items if i.split == "dev"}
    test = {_text(i) for i in bundled.items if i.split == "test"}
    assert not dev & test
    firsts = Counter(re.sub(r"[^a-z0-9 ]", "", i.turns[0].say.lower()) for i in bundled.items if len(i.turns) == 1)
    assert [t for t, n in firsts.items() if n > 1] == []


def test_every_source_is_cited_in_the_files(bundled):
    assert {i.source for i in bundled.items} <= set(bundled.sources)
    assert all(bundled.sources[s] for s in bundled.sources)


# ------------------------------------------------------------------ validation names the item
@pytest.mark.parametrize("body, words", [
    (item(f'  {{say = "go", do = [{go("kitchen")}]}},').replace('"sequence"', '"poetry"'), "unknown class"),
    (item('  {say = "go", do = [{command = "fly", figure = "robot"}]},'), "unknown command"),
    (item('  {say = "go", do = [{command = "robot_movement", refrence = ["kitchen"]}]},'), "unknown key 'refrence'"),
    (item('  {say = "go"},'), "says nothing about the expected result"),
    (item('  {say = "go", ask = {kind = "maybe"}},'), "ask kind"),
    (item('  {say = "go", do = [{command = "robot_movement", constraints = [{polarity = "hate"}]}]},'), "polarity"),
    (item(f'  {{say = "go", do = [{go("kitchen")}]}},').replace('source = "own"', 'source = "nowhere"'), "not listed"),
])
def test_a_malformed_item_is_rejected_naming_it(tmp_path, body, words):
    with pytest.raises(CorpusError) as err:
        load_corpus(write(tmp_path, body))
    assert '"x-1"' in str(err.value) and words in str(err.value)


def test_a_repeated_id_and_bad_toml_are_reported(tmp_path):
    turn = f'  {{say = "go", do = [{go("kitchen")}]}},'
    with pytest.raises(CorpusError, match='"x-1" repeats an id'):
        load_corpus(write(tmp_path, item(turn) + "\n" + item(turn)))
    with pytest.raises(CorpusError, match="not valid TOML"):
        load_corpus(write(tmp_path, "[[item]\n"))
    with pytest.raises(CorpusError, match="needs an id"):
        parse_item({"class": "sequence"}, where="f: item 3")


# ------------------------------------------------------------------ scoring one turn
def test_a_right_turn_scores_every_field(tmp_path):
    it = one_turn(tmp_path, f'  {{say = "go to the kitchen", do = [{go("kitchen")}]}},')
    r = ev.score_turn(it.turns[0], interp(got_go("kitchen", "in")))
    assert r.right and not r.why
    assert all(r.counts[f] == (1, 1) for f in ("command", "dsr", "ssr", "figure", "reference", "constraints"))


def test_a_wrong_relation_fails_only_its_field(tmp_path):
    it = one_turn(tmp_path, f'  {{say = "go to the kitchen", do = [{go("kitchen")}]}},')
    r = ev.score_turn(it.turns[0], interp(got_go("kitchen", "out")))
    assert not r.right
    assert r.counts["ssr"] == (0, 1) and r.counts["reference"] == (1, 1)
    assert any("ssr expected at/in, got out" in w for w in r.why)


def test_a_field_left_out_is_not_scored(tmp_path):
    it = one_turn(tmp_path, '  {say = "turn", do = [{command = "robot_orientation", figure = "robot"}]},')
    r = ev.score_turn(it.turns[0], interp({"command": "robot_orientation", "dsr": "around", "figure": "robot"}))
    assert r.right and r.counts["dsr"] == (0, 0) and r.counts["reference"] == (0, 0)


def test_constraints_must_match_exactly(tmp_path):
    turn = (f'  {{say = "go", do = [{{command = "robot_movement", figure = "robot", reference = ["kitchen"], '
            f'constraints = [{{polarity = "avoid", reference = ["dining_room"]}}]}}]}},')
    it = one_turn(tmp_path, turn)
    avoid = {"polarity": "avoid", "dsr": None, "ssr": "at", "reference": ["dining_room"]}
    assert ev.score_turn(it.turns[0], interp(got_go("kitchen", constraints=[avoid]))).right
    assert not ev.score_turn(it.turns[0], interp(got_go("kitchen"))).right
    prefer = dict(avoid, polarity="prefer")
    assert not ev.score_turn(it.turns[0], interp(got_go("kitchen", constraints=[prefer]))).right
    assert not ev.score_turn(it.turns[0], interp(got_go("kitchen", constraints=[avoid, prefer]))).right
    # "stay away from" may be written either way: avoid X, or prefer away_from X
    away = {"polarity": "prefer", "dsr": None, "ssr": "away_from", "reference": ["dining_room"]}
    assert ev.score_turn(it.turns[0], interp(got_go("kitchen", constraints=[away]))).right


def test_order_matters_unless_any_order(tmp_path):
    both = f'do = [{go("kitchen")}, {go("bedroom")}]'
    ordered = one_turn(tmp_path, f'  {{say = "x", {both}}},')
    unordered = load_corpus(write(tmp_path, item(f'  {{say = "x", {both}, any_order = true}},'), "u.toml")).items[0]
    reversed_ = interp(got_go("bedroom"), got_go("kitchen"))
    assert not ev.score_turn(ordered.turns[0], reversed_).right
    assert ev.score_turn(unordered.turns[0], reversed_).right


def test_a_missing_or_extra_instruction_is_wrong(tmp_path):
    it = one_turn(tmp_path, f'  {{say = "x", do = [{go("kitchen")}]}},')
    extra = ev.score_turn(it.turns[0], interp(got_go("kitchen"), got_go("bedroom")))
    assert not extra.right and any("unexpected instruction" in w for w in extra.why)
    missing = ev.score_turn(it.turns[0], interp())
    assert not missing.right and missing.counts["command"] == (0, 1)


def test_clarification_required_and_not_required(tmp_path):
    it = one_turn(tmp_path, '  {say = "bring me the cup", ask = {kind = "which", candidates = ["C1", "C2"]}},')
    asked = ev.score_turn(it.turns[0], interp(clarification={"kind": "which", "text": "Which?",
                                                             "candidates": ["C2", "C1"]}))
    assert asked.right and asked.asked and asked.ask_required
    wrong_set = ev.score_turn(it.turns[0], interp(clarification={"kind": "which", "text": "?", "candidates": ["C1"]}))
    assert wrong_set.asked and not wrong_set.right
    guessed = ev.score_turn(it.turns[0], interp(got_go("kitchen")))
    assert not guessed.asked and not guessed.right
    plain = one_turn(tmp_path, f'  {{say = "go", do = [{go("kitchen")}]}},')
    needless = ev.score_turn(plain.turns[0], interp(clarification={"kind": "confirm", "text": "?", "candidates": []}))
    assert needless.asked and not needless.ask_required and not needless.right


def test_out_of_scope_acted_on_is_counted(tmp_path):
    refuse = one_turn(tmp_path, '  {say = "open the window", oos = true},')
    assert ev.score_turn(refuse.turns[0], interp()).right
    acted = ev.score_turn(refuse.turns[0], interp({"command": "robot_orientation", "figure": "robot"}))
    assert acted.oos_acted and not acted.right
    mixed = load_corpus(write(tmp_path, item(f'  {{say = "go to the radio and switch it on", '
                                             f'do = [{go("kitchen")}], oos = true}},'), "m.toml")).items[0]
    assert not ev.score_turn(mixed.turns[0], interp(got_go("kitchen"))).oos_acted
    assert ev.score_turn(mixed.turns[0], interp(got_go("kitchen"), got_go("bedroom"))).oos_acted


def test_cancellation_must_be_signalled(tmp_path):
    it = one_turn(tmp_path, '  {say = "forget it", cancel = true},')
    assert not ev.score_turn(it.turns[0], interp()).right
    cancel = {"command": "robot_movement", "figure": "robot", "alteration": "cancel"}
    assert ev.score_turn(it.turns[0], interp(cancel)).right


# ------------------------------------------------------------------ summary and report
def _result(it, *gots):
    return ev.ItemResult(it, [ev.score_turn(t, g) for t, g in zip(it.turns, gots)], list(gots))


def test_summary_and_rows_count_items_turns_and_out_of_scope(tmp_path):
    body = (item(f'  {{say = "go", do = [{go("kitchen")}]}},', iid="a-1")
            + item(f'  {{say = "go", do = [{go("kitchen")}]}},', iid="a-2")
            + item('  {say = "open the window", oos = true},', iid="a-3").replace('"sequence"', '"out_of_scope"')
            + item('  {say = "cup", ask = {kind = "which"}},', iid="a-4"))
    items = load_corpus(write(tmp_path, body)).items
    results = [_result(items[0], interp(got_go("kitchen"))), _result(items[1], interp(got_go("bedroom"))),
               _result(items[2], interp(got_go("kitchen"))),
               _result(items[3], interp(clarification={"kind": "which", "text": "?", "candidates": []}))]
    s = ev.summarise(results)
    assert s["sequence"]["fully_right"] == (2, 3)
    assert s["overall"]["fully_right"] == (2, 4)
    assert s["sequence"]["reference"] == (1, 2)
    assert s["overall"]["out_of_scope_acted_on"] == (1, 1)
    assert s["overall"]["clarification_asked_when_required"] == (1, 1)
    assert s["overall"]["clarification_not_asked_when_not"] == (3, 3)
    rows = {r["name"]: r for r in ev.rows(s, "dev")}
    full = rows["sequence.fully_right"]
    assert full["ours"] == pytest.approx(66.7) and full["target"] == 95.0 and full["met"] is False
    assert full["better"] == "higher" and full["baseline"] is None and full["baseline_name"]
    oos = rows["overall.out_of_scope_acted_on"]
    assert oos["ours"] == 1 and oos["target"] == 0 and oos["better"] == "lower" and oos["met"] is False
    assert "sequence" in ev.table(s) and "overall" in ev.table(s)
    report = ev.failure_report(results[1])
    assert "a-2" in report and "expected" in report and "got" in report and "reference" in report


def test_final_facts_are_compared_with_the_final_state(tmp_path):
    extra = 'final = {objects = {C1 = {on = "F-dtable"}}, robot = {room = "kitchen", holding = "none"}}\n'
    it = one_turn(tmp_path, f'  {{say = "x", do = [{go("kitchen")}]}},', extra=extra)
    good = {"objects": {"C1": {"on": "F-dtable"}}, "robot": {"room": "kitchen", "holding": None}}
    assert ev.check_final(it, good) == []
    bad = ev.check_final(it, {"objects": {"C1": {"on": "F-kcounter"}}, "robot": {"room": "kitchen", "holding": "C1"}})
    assert len(bad) == 2 and any("C1 on" in b for b in bad)


# ------------------------------------------------------------------ the command line
def test_cli_json_over_a_tiny_corpus(tmp_path, capsys):
    path = write(tmp_path, item(f'  {{say = "go to the kitchen", do = [{go("kitchen")}]}},')
                 + item('  {say = "what time is it", oos = true},', iid="x-2").replace('"sequence"', '"out_of_scope"'))
    args = SimpleNamespace(corpus=[str(path)], split="dev", json=True, failures=False, only_class=None, execute=False)
    assert ev.run_cli(args) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["bench"] == "language_eval" and doc["items"] == 2
    names = {r["name"] for r in doc["results"]}
    assert {"overall.fully_right", "sequence.command", "out_of_scope.out_of_scope_acted_on"} <= names
    assert all(r["split"] == "custom" for r in doc["results"])


def test_cli_rejects_a_malformed_corpus_with_one_sentence(tmp_path, capsys):
    path = write(tmp_path, item('  {say = "go"},'))
    args = SimpleNamespace(corpus=[str(path)], split="dev", json=True, failures=False, only_class=None, execute=False)
    assert ev.run_cli(args) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and '"x-1"' in captured.err and "Traceback" not in captured.err


@pytest.mark.parametrize("split", ["dev3", "dev4"])
def test_a_batch_split_is_its_own_files_and_names_only_map_ids(split):
    files = corpus_files(split)
    assert files and all(f.name.startswith(split) and f.suffix == ".toml" for f in files)
    corpus = load_corpus(files)
    assert {i.split for i in corpus.items} == {split}
    bad = []
    for it in corpus.items:
        layout = load_map(it.map)
        groups = (layout.rooms, layout.furniture, layout.objects, layout.people, getattr(layout, "doors", ()) or ())
        ids = {x.id for group in groups for x in group}
        if referenced_ids(it) - ids:
            bad.append(f"{it.id}: {sorted(referenced_ids(it) - ids)}")
    assert not bad
