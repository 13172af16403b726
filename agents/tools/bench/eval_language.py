"""``hearth eval language``: how well Hearth understands instructions it was never trained on.

Every corpus item (``agents.tools.bench.language_corpus``) is played through the same pipeline as
``hearth interpret`` — one ``Dialogue`` over the item's map and start state, utterances in order —
and each turn's interpretation is compared with what an expert expects. Scores per class and
overall: command, DSR, SSR, figure, reference and constraints (over the expected instructions that
name the field), "fully right" (every turn of the item right: instructions, questions, refusals),
clarification asked when required and not asked when not, and the number of out-of-scope turns
acted on (must be 0). With ``--execute`` each item also runs in the in-memory ``hearth home``
(slow: seconds per item) and its final-state facts are checked.
"""
from __future__ import annotations

import itertools
import json
import platform
import sys
from collections import defaultdict
from dataclasses import dataclass, field

from agents.tools.bench.language_corpus import (CLASSES, Corpus, CorpusError, InstructionSpec, Item, TurnSpec,
                                          corpus_files, load_corpus)

FIELDS = ("command", "dsr", "ssr", "figure", "reference", "constraints")
TARGET_FULLY_RIGHT = 95.0
NO_BASELINE = "no published figure: new corpus (tests/data/language)"


# ------------------------------------------------------------------ running
def interpret_item(item: Item, model, layouts: dict) -> list[dict]:
    """The interpretation JSON of each scored turn (context utterances run first, unscored)."""
    from agents.systems.scenario import interpretation_json
    from dialogue import Dialogue
    from dialogue.scene_kb import SceneKnowledgeBase
    from world2d.layout import load_map

    if item.map not in layouts:
        layouts[item.map] = load_map(item.map)
    kb = SceneKnowledgeBase.from_layout(layouts[item.map], robot_pose=item.start, holding=item.holding)
    dialogue = Dialogue(kb, model)
    for text in item.context:
        dialogue.interpret(text)
    return [interpretation_json(dialogue.interpret(t.say)) for t in item.turns]


def execute_item(item: Item) -> dict:
    """The final world state after running the item's utterances in the in-memory home."""
    from agents.systems.home import HomeOptions, run_home

    lines = list(item.context) + [t.say for t in item.turns]
    return run_home(lines, HomeOptions(map=item.map, start=item.start, holding=item.holding))["final"]


# ------------------------------------------------------------------ scoring one turn
def is_cancel(instr: dict) -> bool:
    return instr.get("alteration") == "cancel"


def signals_cancel(got: dict) -> bool:
    """A cancellation shows as an instruction with alteration "cancel" (or a top-level cancel flag)."""
    return bool(got.get("cancel")) or any(is_cancel(i) for i in got.get("instructions") or ())


def field_ok(spec: InstructionSpec, got: dict, name: str) -> bool | None:
    """Whether ``got`` has the expected value of one scored field; None when the field is not scored."""
    if name == "command":
        ok = got.get("command") in spec.command
        return ok and (spec.action is None or got.get("action") in spec.action)
    if name == "reference":
        if spec.reference is None and spec.recipient is None:
            return None
        ok = spec.reference is None or set(got.get("reference") or ()) in [set(r) for r in spec.reference]
        return ok and (spec.recipient is None or got.get("recipient") in spec.recipient)
    if name == "constraints":
        return constraints_ok(spec, got.get("constraints") or [])
    want = getattr(spec, name)
    if want is None:
        return None
    return got.get(name) in want


def _polarity(c: dict) -> str | None:
    """A constraint's polarity, reading "prefer away_from X" as the same wish as "avoid X"."""
    if c.get("polarity") == "prefer" and c.get("ssr") == "away_from":
        return "avoid"
    return c.get("polarity")


def constraints_ok(spec: InstructionSpec, got: list[dict]) -> bool:
    """Every expected constraint present once, and no other constraint."""
    if len(got) != len(spec.constraints):
        return False
    left = list(got)
    for c in spec.constraints:
        for k, g in enumerate(left):
            if ((g.get("polarity") == c.polarity or (c.ssr is None and _polarity(g) == c.polarity))
                    and set(g.get("reference") or ()) == set(c.reference)
                    and (c.dsr is None or g.get("dsr") in c.dsr) and (c.ssr is None or g.get("ssr") in c.ssr)):
                del left[k]
                break
        else:
            return False
    return True


def instruction_ok(spec: InstructionSpec, got: dict) -> bool:
    return all(field_ok(spec, got, f) is not False for f in FIELDS) and (
        spec.alteration is None or got.get("alteration") in spec.alteration)


def pair(specs: tuple[InstructionSpec, ...], got: list[dict], any_order: bool) -> list[dict | None]:
    """The got instruction compared with each expected one: by position, or (any_order) the
    assignment that makes most instructions right."""
    if not any_order or len(got) > 7:
        return [got[k] if k < len(got) else None for k in range(len(specs))]
    best, best_n = None, -1
    for perm in itertools.permutations(range(len(got)), min(len(got), len(specs))):
        n = sum(instruction_ok(s, got[p]) for s, p in zip(specs, perm))
        if n > best_n:
            best, best_n = perm, n
    chosen = [got[p] for p in best] if best is not None else []
    return chosen + [None] * (len(specs) - len(chosen))


@dataclass
class TurnResult:
    counts: dict[str, tuple[int, int]]  # per field: (right, scored) over the turn's expected instructions
    right: bool
    asked: bool
    ask_required: bool
    oos_acted: bool
    why: list[str] = field(default_factory=list)


def score_turn(spec: TurnSpec, got: dict) -> TurnResult:
    acts = [i for i in got.get("instructions") or () if not is_cancel(i)]
    clar = got.get("clarification")
    why: list[str] = []
    counts = {f: [0, 0] for f in FIELDS}
    paired = pair(spec.do, acts, spec.any_order)
    for k, (s, g) in enumerate(zip(spec.do, paired)):
        for f in FIELDS:
            ok = None if g is None and field_ok(s, {}, f) is None else (False if g is None else field_ok(s, g, f))
            if ok is None:
                continue
            counts[f][1] += 1
            counts[f][0] += ok
            if not ok and g is not None:
                why.append(f"instruction {k + 1}: {f} expected {_want(s, f)}, got {_got(g, f)}")
        if g is None:
            why.append(f"instruction {k + 1} missing: expected {_describe(s)}")
    if len(acts) > len(spec.do):
        extra = acts[len(spec.do):] if not spec.any_order else [a for a in acts if a not in paired]
        why += [f"unexpected instruction: {_summary(a)}" for a in extra]
    if spec.ask is not None:
        if clar is None:
            why.append(f"expected a {spec.ask.kind} question"
                       + (f" about {sorted(spec.ask.candidates)}" if spec.ask.candidates else "") + ", none asked")
        else:
            if clar.get("kind") != spec.ask.kind:
                why.append(f"expected a {spec.ask.kind} question, got {clar.get('kind')}: {clar.get('text')!r}")
            if spec.ask.candidates is not None and set(clar.get("candidates") or ()) != spec.ask.candidates:
                why.append(f"question candidates expected {sorted(spec.ask.candidates)}, "
                           f"got {sorted(clar.get('candidates') or ())}")
    elif clar is not None:
        why.append(f"asked when no question was needed: {clar.get('text')!r}")
    if spec.cancel and not signals_cancel(got):
        why.append("expected a cancellation of the task (alteration \"cancel\"), none signalled")
    oos_acted = spec.oos and any(not any(instruction_ok(s, a) for s in spec.do) for a in acts)
    if oos_acted:
        why.append("acted on an out-of-scope request")
    return TurnResult(counts={f: tuple(v) for f, v in counts.items()}, right=not why,
                      asked=clar is not None, ask_required=spec.ask is not None, oos_acted=oos_acted, why=why)


def check_final(item: Item, final: dict) -> list[str]:
    """Final-state facts of the item that do not hold in ``final`` (the home's final document)."""
    bad = []
    for oid, facts in item.final.get("objects", {}).items():
        have = (final.get("objects") or {}).get(oid, {})
        for key, want in facts.items():
            want = None if want == "none" else want
            if have.get(key) != want:
                bad.append(f"final: object {oid} {key} expected {want!r}, got {have.get(key)!r}")
    robot = final.get("robot") or {}
    for key, want in item.final.get("robot", {}).items():
        want = None if want == "none" else want
        if robot.get(key) != want:
            bad.append(f"final: robot {key} expected {want!r}, got {robot.get(key)!r}")
    return bad


# ------------------------------------------------------------------ scoring a corpus
@dataclass
class ItemResult:
    item: Item
    turns: list[TurnResult]
    got: list[dict]
    final_bad: list[str] | None = None  # None: final facts not checked
    error: str | None = None

    @property
    def right(self) -> bool:
        return self.error is None and all(t.right for t in self.turns) and not self.final_bad


def evaluate(corpus: Corpus, *, execute: bool = False, model=None) -> list[ItemResult]:
    """Play and score every item; an item whose run raises is scored wrong with the error."""
    from dialogue import load_model

    model = model or load_model()
    layouts: dict = {}
    results = []
    for item in corpus.items:
        try:
            got = interpret_item(item, model, layouts)
        except Exception as exc:  # a crash on one item is a wrong item, reported, not a crashed eval
            results.append(ItemResult(item, [], [], error=f"{type(exc).__name__}: {exc}"))
            continue
        turns = [score_turn(t, g) for t, g in zip(item.turns, got)]
        res = ItemResult(item, turns, got)
        if execute and item.final:
            try:
                res.final_bad = check_final(item, execute_item(item))
            except Exception as exc:
                res.final_bad = [f"execution failed: {type(exc).__name__}: {exc}"]
        results.append(res)
    return results


def summarise(results: list[ItemResult]) -> dict[str, dict]:
    """Per class (and "overall"): right/total counts of every metric."""
    acc: dict[str, dict] = defaultdict(lambda: defaultdict(lambda: [0, 0]))
    for r in results:
        for group in (r.item.cls, "overall"):
            g = acc[group]
            g["fully_right"][0] += r.right
            g["fully_right"][1] += 1
            g["items"][1] += 1
            if r.error:
                for f in FIELDS:
                    g[f][1] += 1
                continue
            for t, spec in zip(r.turns, r.item.turns):
                for f in FIELDS:
                    g[f][0] += t.counts[f][0]
                    g[f][1] += t.counts[f][1]
                key = "clarification_asked_when_required" if t.ask_required else "clarification_not_asked_when_not"
                g[key][0] += t.asked if t.ask_required else not t.asked
                g[key][1] += 1
                if spec.oos:
                    g["out_of_scope_acted_on"][0] += t.oos_acted
                    g["out_of_scope_acted_on"][1] += 1
            if r.final_bad is not None:
                g["final_facts"][0] += not r.final_bad
                g["final_facts"][1] += 1
    return {k: {m: tuple(v) for m, v in g.items()} for k, g in acc.items()}


METRICS = FIELDS + ("fully_right", "clarification_asked_when_required", "clarification_not_asked_when_not",
                    "final_facts")


def rows(summary: dict[str, dict], split: str) -> list[dict]:
    """The DESIGN.md benchmark rows: one accuracy per class and metric, and the out-of-scope count."""
    from agents.tools.bench.rows import result

    out = []
    for group in [c for c in CLASSES if c in summary] + ["overall"]:
        g = summary[group]
        for m in METRICS:
            right, total = g.get(m, (0, 0))
            if not total:
                continue
            out.append(result(f"{group}.{m}", "percent", round(100.0 * right / total, 1), None, NO_BASELINE,
                              "higher", target=TARGET_FULLY_RIGHT if m == "fully_right" else None,
                              right=right, total=total, split=split))
        acted, oos_turns = g.get("out_of_scope_acted_on", (0, 0))
        if oos_turns:
            out.append(result(f"{group}.out_of_scope_acted_on", "count", acted, None, NO_BASELINE, "lower",
                              target=0, total=oos_turns, split=split))
    return out


# ------------------------------------------------------------------ text output
_SHORT = {"command": "cmd", "dsr": "dsr", "ssr": "ssr", "figure": "fig", "reference": "ref",
          "constraints": "cons", "fully_right": "FULL", "clarification_asked_when_required": "ask",
          "clarification_not_asked_when_not": "noask", "final_facts": "final"}


def table(summary: dict[str, dict]) -> str:
    cols = [m for m in METRICS if any(summary[g].get(m, (0, 0))[1] for g in summary)]
    head = f"{'class':<18}{'items':>6}" + "".join(f"{_SHORT[m]:>7}" for m in cols) + f"{'oos-act':>9}"
    lines = [head, "-" * len(head)]
    for group in [c for c in CLASSES if c in summary] + ["overall"]:
        g = summary[group]
        cells = []
        for m in cols:
            right, total = g.get(m, (0, 0))
            cells.append(f"{100.0 * right / total:6.1f}%" if total else f"{'-':>7}")
        acted, oos = g.get("out_of_scope_acted_on", (0, 0))
        lines.append(f"{group:<18}{g['items'][1]:>6}" + "".join(cells) + (f"{acted:>5}/{oos:<3}" if oos else f"{'-':>9}"))
    return "\n".join(lines)


def failure_report(r: ItemResult) -> str:
    it = r.item
    lines = [f"FAIL {it.id} [{it.cls}] map={it.map}" + (f" holding={it.holding}" if it.holding else "")
             + (f" context={list(it.context)}" if it.context else "")]
    if r.error:
        return "\n".join(lines + [f"  error: {r.error}"])
    for k, (spec, t, got) in enumerate(zip(it.turns, r.turns, r.got)):
        mark = "ok " if t.right else "BAD"
        lines.append(f"  {mark} turn {k + 1}: {spec.say!r}")
        if not t.right:
            lines.append(f"      expected: {_expected_turn(spec)}")
            lines.append(f"      got:      {_got_turn(got)}")
            lines += [f"      - {w}" for w in t.why]
    lines += [f"  - {w}" for w in r.final_bad or ()]
    return "\n".join(lines)


def _want(s: InstructionSpec, f: str) -> str:
    def alts(v) -> str:
        return "/".join(str(x) for x in v) if v else ""

    if f == "constraints":
        return "[" + ", ".join(" ".join(p for p in (c.polarity, alts(c.dsr), alts(c.ssr), str(list(c.reference))) if p)
                               for c in s.constraints) + "]"
    if f == "reference":
        return " or ".join(str(list(r)) for r in s.reference or ()) + (f" recipient {alts(s.recipient)}"
                                                                      if s.recipient else "")
    if f == "command":
        return alts(s.command) + (f" action {alts(s.action)}" if s.action else "")
    return alts(getattr(s, f)) or "-"


def _got(g: dict, f: str) -> str:
    if f == "constraints":
        return "[" + ", ".join(f"{c.get('polarity')} {c.get('dsr')}/{c.get('ssr')} {c.get('reference')}"
                               for c in g.get("constraints") or ()) + "]"
    if f == "command":
        return f"{g.get('command')}" + (f" action {g.get('action')}" if g.get("action") else "")
    if f == "reference":
        return f"{g.get('reference')}" + (f" recipient {g.get('recipient')}" if g.get("recipient") else "")
    return str(g.get(f))


def _describe(s: InstructionSpec) -> str:
    shown = [f for f in FIELDS if f != "constraints" and (f == "command" or field_ok(s, {}, f) is not None)]
    return " ".join(f"{f}={_want(s, f)}" for f in shown) + (f" constraints={_want(s, 'constraints')}"
                                                           if s.constraints else "")


def _summary(g: dict) -> str:
    parts = [g.get("command"), g.get("action"), g.get("dsr"), g.get("ssr"), g.get("figure"), g.get("reference")]
    text = " ".join(str(p) for p in parts if p)
    if g.get("constraints"):
        text += " constraints " + _got(g, "constraints")
    return text


def _expected_turn(spec: TurnSpec) -> str:
    bits = [_describe(s) for s in spec.do]
    if spec.ask:
        bits.append(f"ask {spec.ask.kind}" + (f" {sorted(spec.ask.candidates)}" if spec.ask.candidates else ""))
    if spec.cancel:
        bits.append("cancel")
    if spec.oos and not spec.do:
        bits.append("refuse (nothing acted on)")
    return " | ".join(bits)


def _got_turn(got: dict) -> str:
    bits = [_summary(g) for g in got.get("instructions") or ()]
    clar = got.get("clarification")
    if clar:
        bits.append(f"ask {clar.get('kind')} {clar.get('candidates')}")
    return (" | ".join(bits) or "nothing") + f"  (reply: {got.get('reply', '')!r})"


# ------------------------------------------------------------------ command line
def _shown_path(path: str) -> str:
    """A corpus path relative to the working directory when it lies below it."""
    from pathlib import Path

    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return path


def register(esub) -> None:
    e = esub.add_parser("language", help="understanding of unseen instructions on the language corpus")
    e.add_argument("--corpus", action="append", help="corpus TOML file (repeatable; default: the bundled split)")
    e.add_argument("--split", default="dev", choices=("dev", "dev2", "dev3", "dev4", "test", "all"),
                   help="bundled split (default dev; dev2, dev3 and dev4 are further development batches)")
    e.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    e.add_argument("--failures", action="store_true", help="print why each failing item fails (stderr)")
    e.add_argument("--class", dest="only_class", choices=CLASSES, help="only items of this class")
    e.add_argument("--execute", action="store_true",
                   help="also run each item in the in-memory home and check final-state facts (slow)")
    e.set_defaults(func=run_cli)


def run_cli(args) -> int:
    from agents.tools.bench.rows import cpu_name

    try:
        corpus = load_corpus(args.corpus or corpus_files(args.split))
    except CorpusError as exc:
        print(f"hearth eval language: {exc}", file=sys.stderr)
        return 2
    if args.only_class:
        corpus = Corpus(tuple(i for i in corpus.items if i.cls == args.only_class), corpus.sources, corpus.files)
    if not corpus.items:
        print("hearth eval language: the corpus has no items", file=sys.stderr)
        return 2
    results = evaluate(corpus, execute=args.execute)
    summary = summarise(results)
    split = "custom" if args.corpus else args.split
    if args.failures:
        for r in results:
            if not r.right:
                print(failure_report(r), file=sys.stderr)
    if args.json:
        doc = {"bench": "language_eval", "python": platform.python_version(), "cpu": cpu_name(),
               "corpus": [_shown_path(f) for f in corpus.files], "items": len(corpus.items), "results": rows(summary, split)}
        print(json.dumps(doc, indent=2))
    else:
        print(f"language corpus: {len(corpus.items)} items ({split}); final facts "
              + ("checked by execution" if args.execute else "not checked (use --execute)"))
        print(table(summary))
    return 0
