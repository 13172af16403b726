"""The language-understanding corpus (``tests/data/language/*.toml``): load and validate it.

A corpus file holds ``[[item]]`` tables, each one situation (a map, a start state, utterances) with
the expected result of every utterance, written as an expert would judge it (the file format is
described in ``tests/data/language/README.md``). Loading checks the shape of every item and raises
``CorpusError`` naming the file and the item, so a typo never turns into a silent wrong score.
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

CORPUS_DIR = Path(__file__).resolve().parents[3] / "tests" / "data" / "language"
SPLITS = ("dev", "test")
EXTRA_SPLITS = ("dev2", "dev3", "dev4")  # further development batches, never part of "all"

CLASSES = (
    "part_destination",   # 1 destinations described by a part or side of a landmark
    "world_ranking",      # 2 readings ranked by what the world allows
    "relative_clause",    # 3 relative clauses and reduced relatives as restrictions
    "plural",             # 4 plurals and quantifiers
    "correction",         # 5 corrections and cancellations in discourse
    "disfluency",         # 6 spoken disfluency
    "verb_frames",        # 7 everyday verbs of carrying, picking, releasing, turning
    "ask_ambiguous",      # 8 asking instead of guessing, and answers to questions
    "out_of_scope",       # 9 requests we cannot do yet are refused, never acted on
    "unseen_words",       # 10 synonyms and unknown words
    "sequence",           # 11 sequences and late movement constraints
)
COMMANDS = ("robot_movement", "robot_orientation", "object_movement", "object_retrieval", "object_action")
ACTIONS = ("pick_up", "put_down", "grasp", "release")
POLARITIES = ("prefer", "avoid")

_ITEM_KEYS = {"id", "class", "map", "source", "start", "holding", "context", "turns", "final", "note"}
_TURN_KEYS = {"say", "do", "ask", "oos", "cancel", "any_order", "note"}
_INSTR_KEYS = {"command", "action", "dsr", "ssr", "figure", "reference", "recipient", "constraints", "alteration"}
_CONSTRAINT_KEYS = {"polarity", "dsr", "ssr", "reference"}
_ASK_KEYS = {"kind", "candidates"}
_OBJECT_FACT_KEYS = {"on", "in", "room", "held", "held_by"}
_ROBOT_FACT_KEYS = {"room", "holding"}


def read_toml(path: Path, error: type[Exception], what: str = "file") -> dict:
    """A TOML file as a dict; ``error`` (one line naming the file) when it cannot be read or parsed."""
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise error(f"{path}: cannot read {what} ({exc.strerror or exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML ({exc})") from None


class CorpusError(ValueError):
    """A corpus file or item breaks the format; the message names the file and the item."""


@dataclass(frozen=True)
class ConstraintSpec:
    polarity: str
    reference: tuple[str, ...]
    dsr: tuple | None = None  # accepted values (None: not scored)
    ssr: tuple | None = None


@dataclass(frozen=True)
class InstructionSpec:
    """One expected instruction. A field left out is not scored; a field with several values
    accepts any of them ("none" means the JSON null)."""

    command: tuple[str, ...]
    action: tuple | None = None
    dsr: tuple | None = None
    ssr: tuple | None = None
    figure: tuple[str, ...] | None = None
    reference: tuple[tuple[str, ...], ...] | None = None  # accepted id sets
    recipient: tuple | None = None
    constraints: tuple[ConstraintSpec, ...] = ()
    alteration: tuple | None = None


@dataclass(frozen=True)
class AskSpec:
    kind: str  # "which" | "confirm"
    candidates: frozenset[str] | None = None  # None: any candidates


@dataclass(frozen=True)
class TurnSpec:
    say: str
    do: tuple[InstructionSpec, ...] = ()
    ask: AskSpec | None = None
    oos: bool = False  # the utterance (or part of it) is out of scope: nothing beyond `do` may run
    cancel: bool = False  # the utterance cancels the pending or running task
    any_order: bool = False  # `do` may come in any order (plurals)


@dataclass(frozen=True)
class Item:
    id: str
    cls: str
    map: str
    source: str
    turns: tuple[TurnSpec, ...]
    start: tuple[float, float, float] | None = None
    holding: str | None = None
    context: tuple[str, ...] = ()
    final: dict = field(default_factory=dict)  # {"objects": {id: {fact: value}}, "robot": {fact: value}}
    split: str = ""
    file: str = ""


@dataclass(frozen=True)
class Corpus:
    items: tuple[Item, ...]
    sources: dict[str, str]
    files: tuple[str, ...]


def corpus_files(split: str = "dev") -> list[Path]:
    """The bundled files of one split ("dev", "test") or of both ("all"). A batch split such as
    "dev3" is every ``dev3_*.toml`` file (batches written side by side by several authors)."""
    names = SPLITS if split == "all" else (split,)
    if split != "all" and split not in SPLITS + EXTRA_SPLITS:
        raise CorpusError(f"unknown split {split!r} (choose dev, dev2, dev3, dev4, test or all)")
    if split == "dev3":
        return sorted(CORPUS_DIR.glob("dev3_*.toml"))
    return [CORPUS_DIR / f"{n}.toml" for n in names]


def load_corpus(paths: list[str | Path] | str | Path) -> Corpus:
    """Read and validate corpus files; raises ``CorpusError`` naming the file and item at fault."""
    if isinstance(paths, (str, Path)):
        paths = [paths]
    items: list[Item] = []
    sources: dict[str, str] = {}
    seen: dict[str, str] = {}
    for path in paths:
        path = Path(path)
        raw = read_toml(path, CorpusError, "corpus file")
        head = raw.get("corpus", {})
        split = head.get("split", "")
        for src in head.get("sources", []):
            if not isinstance(src, dict) or "id" not in src:
                raise CorpusError(f"{path}: each [corpus] sources entry needs an id")
            sources[src["id"]] = src.get("cite", "")
        entries = raw.get("item", [])
        if not isinstance(entries, list):
            raise CorpusError(f"{path}: items must be an array of tables ([[item]])")
        for n, entry in enumerate(entries):
            item = parse_item(entry, where=f"{path}: item {n + 1}", split=split, file=str(path))
            if item.id in seen:
                raise CorpusError(f'{path}: item "{item.id}" repeats an id already used in {seen[item.id]}')
            seen[item.id] = str(path)
            items.append(item)
    for item in items:
        if item.source not in sources:
            raise CorpusError(f'{item.file}: item "{item.id}": source "{item.source}" is not listed in '
                              f"[corpus] sources")
    return Corpus(tuple(items), sources, tuple(str(p) for p in paths))


def parse_item(entry: object, where: str, split: str = "", file: str = "") -> Item:
    """One ``[[item]]`` table as an ``Item``; ``where`` prefixes every error message."""
    if not isinstance(entry, dict):
        raise CorpusError(f"{where}: must be a table")
    iid = entry.get("id")
    if not isinstance(iid, str) or not iid:
        raise CorpusError(f"{where}: needs an id")
    where = f'{where.rsplit(": item", 1)[0]}: item "{iid}"'
    _no_unknown(entry, _ITEM_KEYS, where)
    cls = _need_str(entry, "class", where)
    if cls not in CLASSES:
        raise CorpusError(f"{where}: unknown class {cls!r} (known: {', '.join(CLASSES)})")
    start = entry.get("start")
    if start is not None:
        if not (isinstance(start, list) and len(start) == 3 and all(isinstance(v, (int, float)) for v in start)):
            raise CorpusError(f"{where}: start must be [x, y, heading]")
        start = tuple(float(v) for v in start)
    holding = entry.get("holding")
    if holding is not None and not isinstance(holding, str):
        raise CorpusError(f"{where}: holding must be an object id")
    context = entry.get("context", [])
    if not (isinstance(context, list) and all(isinstance(c, str) and c.strip() for c in context)):
        raise CorpusError(f"{where}: context must be a list of utterances")
    turns = entry.get("turns")
    if not isinstance(turns, list) or not turns:
        raise CorpusError(f"{where}: needs at least one turn")
    specs = tuple(_turn(t, f"{where}, turn {k + 1}") for k, t in enumerate(turns))
    final = entry.get("final", {})
    _final(final, where)
    return Item(id=iid, cls=cls, map=_need_str(entry, "map", where), source=_need_str(entry, "source", where),
                turns=specs, start=start, holding=holding, context=tuple(context), final=final,
                split=split, file=file)


def _turn(t: object, where: str) -> TurnSpec:
    if not isinstance(t, dict):
        raise CorpusError(f"{where}: must be a table")
    _no_unknown(t, _TURN_KEYS, where)
    say = _need_str(t, "say", where)
    do = t.get("do", [])
    if not isinstance(do, list):
        raise CorpusError(f"{where}: do must be a list of instructions")
    instrs = tuple(_instruction(i, f"{where}, instruction {k + 1}") for k, i in enumerate(do))
    ask = None
    if "ask" in t:
        a = t["ask"]
        if not isinstance(a, dict):
            raise CorpusError(f"{where}: ask must be a table")
        _no_unknown(a, _ASK_KEYS, f"{where}, ask")
        kind = a.get("kind", "which")
        if kind not in ("which", "confirm"):
            raise CorpusError(f"{where}: ask kind must be which or confirm, not {kind!r}")
        cands = a.get("candidates")
        if cands is not None and not _str_list(cands):
            raise CorpusError(f"{where}: ask candidates must be a list of ids")
        ask = AskSpec(kind, frozenset(cands) if cands is not None else None)
    for flag in ("oos", "cancel", "any_order"):
        if not isinstance(t.get(flag, False), bool):
            raise CorpusError(f"{where}: {flag} must be true or false")
    if not instrs and ask is None and not t.get("oos", False) and not t.get("cancel", False):
        raise CorpusError(f"{where}: says nothing about the expected result (give do, ask, oos or cancel)")
    return TurnSpec(say=say, do=instrs, ask=ask, oos=t.get("oos", False), cancel=t.get("cancel", False),
                    any_order=t.get("any_order", False))


def _instruction(i: object, where: str) -> InstructionSpec:
    if not isinstance(i, dict):
        raise CorpusError(f"{where}: must be a table")
    _no_unknown(i, _INSTR_KEYS, where)
    if "command" not in i:
        raise CorpusError(f"{where}: needs a command")
    command = _choices(i["command"], where, "command")
    for c in command:
        if c not in COMMANDS:
            raise CorpusError(f"{where}: unknown command {c!r} (known: {', '.join(COMMANDS)})")
    action = _choices(i["action"], where, "action") if "action" in i else None
    for a in action or ():
        if a not in ACTIONS + (None,):
            raise CorpusError(f"{where}: unknown action {a!r}")
    reference = None
    if "reference" in i:
        ref = i["reference"]
        if _str_list(ref):
            reference = (tuple(ref),)
        elif isinstance(ref, list) and ref and all(_str_list(r) for r in ref):
            reference = tuple(tuple(r) for r in ref)
        else:
            raise CorpusError(f"{where}: reference must be a list of ids (or a list of such lists)")
    cons = i.get("constraints", [])
    if not isinstance(cons, list):
        raise CorpusError(f"{where}: constraints must be a list")
    return InstructionSpec(
        command=command, action=action, reference=reference,
        dsr=_choices(i["dsr"], where, "dsr") if "dsr" in i else None,
        ssr=_choices(i["ssr"], where, "ssr") if "ssr" in i else None,
        figure=_choices(i["figure"], where, "figure") if "figure" in i else None,
        recipient=_choices(i["recipient"], where, "recipient") if "recipient" in i else None,
        alteration=_choices(i["alteration"], where, "alteration") if "alteration" in i else None,
        constraints=tuple(_constraint(c, f"{where}, constraint {k + 1}") for k, c in enumerate(cons)))


def _constraint(c: object, where: str) -> ConstraintSpec:
    if not isinstance(c, dict):
        raise CorpusError(f"{where}: must be a table")
    _no_unknown(c, _CONSTRAINT_KEYS, where)
    pol = c.get("polarity")
    if pol not in POLARITIES:
        raise CorpusError(f"{where}: polarity must be prefer or avoid")
    ref = c.get("reference", [])
    if not _str_list(ref):
        raise CorpusError(f"{where}: reference must be a list of ids")
    return ConstraintSpec(pol, tuple(ref), dsr=_choices(c["dsr"], where, "dsr") if "dsr" in c else None,
                          ssr=_choices(c["ssr"], where, "ssr") if "ssr" in c else None)


def _final(final: object, where: str) -> None:
    if not isinstance(final, dict):
        raise CorpusError(f"{where}: final must be a table")
    _no_unknown(final, {"objects", "robot"}, f"{where}, final")
    objs = final.get("objects", {})
    if not isinstance(objs, dict):
        raise CorpusError(f"{where}: final objects must be a table of object ids")
    for oid, facts in objs.items():
        if not isinstance(facts, dict):
            raise CorpusError(f"{where}: final objects.{oid} must be a table of facts")
        _no_unknown(facts, _OBJECT_FACT_KEYS, f"{where}, final objects.{oid}")
    robot = final.get("robot", {})
    if not isinstance(robot, dict):
        raise CorpusError(f"{where}: final robot must be a table of facts")
    _no_unknown(robot, _ROBOT_FACT_KEYS, f"{where}, final robot")


def _choices(v: object, where: str, name: str) -> tuple:
    """A scored field: one value or a list of accepted values; "none" stands for null."""
    vals = v if isinstance(v, list) else [v]
    if not vals or not all(isinstance(x, str) for x in vals):
        raise CorpusError(f"{where}: {name} must be a string or a list of strings")
    return tuple(None if x == "none" else x for x in vals)


def _need_str(d: dict, key: str, where: str) -> str:
    v = d.get(key)
    if not isinstance(v, str) or not v.strip():
        raise CorpusError(f"{where}: needs {key} (a non-empty string)")
    return v


def _str_list(v: object) -> bool:
    return isinstance(v, list) and all(isinstance(x, str) for x in v)


def _no_unknown(d: dict, allowed: set, where: str) -> None:
    extra = sorted(set(d) - allowed)
    if extra:
        raise CorpusError(f"{where}: unknown key {extra[0]!r} (allowed: {', '.join(sorted(allowed))})")


def referenced_ids(item: Item) -> set[str]:
    """Every id the item's expectations name (for checking them against the map)."""
    ids: set[str] = set()
    if item.holding:
        ids.add(item.holding)
    for t in item.turns:
        for i in t.do:
            for group in (i.figure, i.recipient):
                ids.update(x for x in group or () if x)
            for ref in i.reference or ():
                ids.update(ref)
            for c in i.constraints:
                ids.update(c.reference)
        if t.ask and t.ask.candidates:
            ids.update(t.ask.candidates)
    for oid, facts in item.final.get("objects", {}).items():
        ids.add(oid)
        ids.update(v for k, v in facts.items() if k in ("on", "in", "room", "held_by") and isinstance(v, str))
    robot = item.final.get("robot", {})
    ids.update(v for v in robot.values() if isinstance(v, str))
    return ids - {"robot"}
