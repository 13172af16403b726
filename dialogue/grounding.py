"""NP grounding with semantic-field disambiguation and greedy PP attachment (seed §7.2.2, §10.4.3).

Child NPs are grounded first; a head noun with several label matches is disambiguated by the field
of its static PP evaluated at each candidate (Table 7.1: argmax of near(the kitchen) over five
tables). Greedy extension (§10.4.3): when an NP's head is already unique but its PP does not hold
for it ("the kitchen on the counter by the stove"), the PP is passed up as a prepositional-phrase
attachment (PPA) that further constrains the parent ("the bottle") and, at the root, is kept as a
constraint for the planner. Table 7.5 flags are raised, never exceptions.

Expert choices where the seed is silent (seed-spatial §18.7):

- A prepositional phrase of the utterance holds for a candidate when its field value is at least
  ``PP_HOLDS_MIN`` = exp(-4²/2) ≈ 3.4e-4: for the Gaussian near/at fields exp(-d²/2σ²) that is
  d ≤ 4σ, i.e. 4.0 m for the default σ = 2.5 × robot width = 2.5 × 0.40 m (Fig. 7.6 caption,
  ``skills.fields.default_sigma``). Below it the best candidate is a Low Probable Ground
  (Table 7.5): "the bottle next to the cereal" with the bottle 4.8 m away (4.8σ, 1e-5) does not
  hold, so the reading is flagged and the user is asked or told, as §7.5.2 says for flagged
  parses. Bound from below by the seed: Table 7.1's winner, ln value -5.92 (the natural-log
  reading of seed-spatial §6.2, d = 3.44σ), must stay grounded — so the limit sits past 3.44σ;
  4σ leaves a margin and is where a Gaussian has fallen to 0.03 % of its peak. (Under a log10
  reading the winner would be 1.2e-6 = 5.22σ, and no limit could reject 4.8σ while keeping it;
  we take the natural log, as the digest's §6.2 and Fig. 7.6 derivations do.) The crisp in/on
  fields (0 or 1) are unaffected. The former ε = 1e-8 (the §18.7 suggestion) meant d ≤ 6.07σ,
  which let phrases 5-6 m off stand.
- No separate "confirm" band: the seed's flow has none for field values (a flagged reading is
  clarified, an unflagged one is executed), and a band below 4σ would have to contain 3.44σ,
  where the seed goes straight on with Table 7.1's winner. A Low Probable Ground on a unique
  candidate is already asked as a confirmation ("I couldn't find X. Do you mean Y?").
- Rankings that are not a PP of the utterance — "a bottle" taken nearest the robot, "my"
  (near the owner), a modifier noun ("kitchen sink"), the side of the robot's own frame in
  "the one on the left" (a choice among candidates already named, whose distance from the robot
  is no part of the meaning) — only order candidates and keep the floor ``LOW_EPS`` = 1e-8.
- A runner-up within ``TIE_RATIO`` of the best is a Multiple Ground.
- A superlative ("the end of the counter nearest the fridge") holds for a unique head however far
  the reference is: the nearest of one is that one.
- "With" several things that do not rest on a candidate ("the table with the chairs round it")
  is near each of them: the field values multiply, so the table amid the four chairs wins over
  the one that is near only one.
- "Near"/"at" between things in different rooms counts a tenth (``_WALL_BETWEEN``): a wall
  between them is not "next to" as people say it ("the counter next to the stove" is the
  kitchen's, not the bathroom's a metre away behind the wall).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from dialogue import lexicon as lx
from dialogue.anaphora import RecentReferences
from dialogue.grammar import NP, NBar
from dialogue.kb import ROBOT, KnowledgeBase
from dialogue.pos_tagger import Token
from skills.grounding import singular

NO_GROUND = "no_ground"
LOW_PROBABLE = "low_probable_ground"
MULTIPLE = "multiple_ground"
PARAM_COUNT = "parameter_count"
PARAM_TYPE = "parameter_type"

PP_HOLDS_SIGMAS = 4.0  # a PP holds up to 4σ (4.0 m for the default σ = 1.0 m); see the module docstring
PP_HOLDS_MIN = math.exp(-PP_HOLDS_SIGMAS ** 2 / 2)  # ≈ 3.35e-4; Table 7.1's winner (ln -5.92 = 2.7e-3) passes
LOW_EPS = 1e-8  # floor for rankings that are not a PP of the utterance (seed-spatial §18.7's ε)
TIE_RATIO = 0.5  # runner-up ≥ 0.5 × best: the field does not tell them apart
MAX_JOINT = 8  # child candidates tried jointly with the parent's


@dataclass(frozen=True, slots=True)
class Ground:
    """The grounding of one NP: resolved ids, or ranked candidates with flags."""

    ids: tuple[str, ...] = ()
    candidates: tuple[str, ...] = ()  # ranked, best first (for clarification)
    flags: frozenset[str] = frozenset()
    noun: str = ""  # head noun words ("table"), for questions
    text: str = ""  # the NP's words
    kind: str = "unknown"  # room | static | mobile | person | robot | direction | wall | unknown
    ppas: tuple[tuple[str, tuple[str, ...]], ...] = ()  # leftover (ssr, reference ids)
    attached: tuple[tuple[str, tuple[str, ...]], ...] = ()  # PPAs that were used to ground this NP
    anaphor: tuple[str, str | None] | None = None  # ("object", None), ("person", "male")
    region: str | None = None  # "the left side of X": the NP is a region of X under this ssr
    confidence: float = 1.0
    indefinite: bool = False
    quantity: int | None = None  # plural NP: how many referents it names (0 = all that fit)
    parts: tuple["Ground", ...] = ()  # "the bottle and the cup": the conjuncts' own grounds

    @property
    def resolved(self) -> bool:
        return bool(self.ids) and not self.flags and self.anaphor is None


@dataclass
class GroundingContext:
    """Everything NP grounding reads besides the KB: words, discourse and the robot's future room."""

    kb: KnowledgeBase
    tokens: Sequence[Token]
    tags: tuple[str, ...]  # the tag array being parsed
    refs: RecentReferences = field(default_factory=RecentReferences)
    utterance: int = 0
    robot_room: str | None = None  # where the robot will be when this instruction runs
    focus: tuple[str, ...] = ()  # candidates "one" refers to (last clarification or mention)
    exclude: tuple[str, ...] = ()  # ids "the other one" moves away from
    memo: dict = field(default_factory=dict)
    held: str | None = None  # what the robot will be holding by then (default: the KB's gripper)
    held_known: bool = False
    sent_room: str | None = None  # the room earlier instructions sent the robot to

    def holding(self) -> str | None:
        return self.held if self.held_known else self.kb.holding()

    def kind_of(self, gid: str) -> str:
        if gid == ROBOT:
            return "robot"
        try:
            return self.kb.entity(gid).kind
        except KeyError:
            return "unknown"


def _singular(w: str) -> str:
    if w in ("knives", "shelves", "loaves", "wives", "leaves"):
        return singular(w)
    if w.endswith("ies") and len(w) > 4:
        return w[:-3] + "y"
    if w.endswith(("ches", "shes", "sses", "xes")):
        return w[:-2]
    if w.endswith("s") and not w.endswith("ss") and len(w) > 3:
        return w[:-1]
    return w


def _lookup(kb: KnowledgeBase, label: str) -> tuple[str, ...]:
    ids = kb.lookup(label)
    if not ids and _singular(label.split()[-1]) != label.split()[-1]:
        ids = kb.lookup(" ".join(label.split()[:-1] + [_singular(label.split()[-1])]))
    return ids


def _rank(ctx: GroundingContext, cands: Sequence[str], relations: Sequence[tuple[str, tuple[str, ...]]]
          ) -> list[tuple[str, float]]:
    scores = {c: 1.0 for c in cands}
    for ssr, refs in relations:
        if not refs:
            continue
        got = ctx.kb.relation_scores(ssr, list(scores), list(refs))
        for c in scores:
            scores[c] *= float(got.get(c, 0.0)) * (_WALL_BETWEEN if ssr in ("near", "at") and _other_room(c, refs, ctx)
                                                   else 1.0)
    return sorted(scores.items(), key=lambda kv: -kv[1])


SUPERLATIVE_TIE = 0.97  # "nearest the window" with two at the same distance names neither
_WALL_BETWEEN = 0.1  # "the counter next to the stove": not the one behind the wall, in the bathroom


def _other_room(cand: str, refs: Sequence[str], ctx: GroundingContext) -> bool:
    """A thing and a reference in different rooms are not near each other as people say it."""
    try:
        room = ctx.kb.entity(cand).room
        ref_rooms = {ctx.kb.entity(r).room for r in refs if ctx.kind_of(r) in ("static", "mobile")}
    except KeyError:
        return False
    return bool(room) and bool(ref_rooms) and None not in ref_rooms and room not in ref_rooms


def _decide(base: Ground, ranked: list[tuple[str, float]], floor: float = PP_HOLDS_MIN) -> Ground:
    """Pick the argmax of a ranked list, raising Low Probable / Multiple Ground as Table 7.5 says.

    ``floor``: the least field value for which the relation holds (``PP_HOLDS_MIN`` for a PP of
    the utterance, ``LOW_EPS`` for pragmatic preferences)."""
    if not ranked:
        return replace(base, flags=base.flags | {NO_GROUND})
    best_id, best = ranked[0]
    second = ranked[1][1] if len(ranked) > 1 else 0.0
    total = sum(s for _, s in ranked) or 1.0
    cands = tuple(c for c, _ in ranked)
    if best < floor:
        return replace(base, candidates=cands, flags=base.flags | {LOW_PROBABLE}, confidence=0.0)
    if second >= TIE_RATIO * best and not base.indefinite:
        tied = tuple(c for c, s in ranked if s >= TIE_RATIO * best)
        return replace(base, candidates=tied, flags=base.flags | {MULTIPLE}, confidence=best / total)
    return replace(base, ids=(best_id,), candidates=cands, confidence=best / total)


def ground_np(np: NP, ctx: GroundingContext) -> Ground:
    """Ground one NP (memoised per tree within an utterance)."""
    key = (np, ctx.tags[np.start:np.end], ctx.robot_room, ctx.refs, ctx.focus, ctx.exclude, ctx.holding())
    if key in ctx.memo:
        return ctx.memo[key]
    g = _ground_np(np, ctx)
    ctx.memo[key] = g
    return g


def _text(ctx: GroundingContext, start: int, end: int) -> str:
    return " ".join(t.text for t in ctx.tokens[start:end])


def _ground_np(np: NP, ctx: GroundingContext) -> Ground:
    if np.parts:
        parts = [ground_np(p, ctx) for p in np.parts]
        flags = frozenset().union(*(p.flags for p in parts))
        anaphor = next((p.anaphor for p in parts if p.anaphor), None)
        if anaphor is not None:
            flags = flags | {NO_GROUND}
        ids = tuple(i for p in parts for i in p.ids)
        if flags == {MULTIPLE}:
            return conjunction(tuple(parts), _text(ctx, np.start, np.end))
        return Ground(ids=ids if not flags else (), candidates=ids, flags=flags, noun=parts[0].noun,
                      text=_text(ctx, np.start, np.end), kind=parts[0].kind,
                      ppas=tuple(a for p in parts for a in p.ppas),
                      confidence=min(p.confidence for p in parts))
    head = ground_nbar(np.head, ctx)
    text = _text(ctx, np.start, np.end)
    head = replace(head, text=text)
    if np.child is None:
        return head
    if head.quantity is not None and ctx.tokens[np.prep].text != "with":
        return _plural_pp(head, np, ctx)
    if ctx.tokens[np.prep].text == "with":
        return _with(head, np, ctx)
    if ctx.tokens[np.prep].text == "of":  # a name with "of" in it: "the chest of drawers"
        named = _named_with_of(np, ctx)
        if named is not None:
            return named
    child = ground_np(np.child, ctx)
    ssr = lx.STATIC_SSR.get(ctx.tokens[np.prep].text, "near")
    # a part of a piece of furniture: a part noun, the piece itself ("the middle shelf of the
    # bookcase", a shelf being the bookcase), or furniture "of" furniture ("the seat of the armchair")
    part = ctx.tokens[np.prep].text == "of" and (
        ctx.tokens[np.head.end - 1].text in lx.DIRECTION_NOUNS or (bool(head.ids) and set(head.ids) <= set(child.ids))
        or (head.kind == "static" and child.kind == "static" and bool(child.ids)))
    if head.kind == "direction" or part:  # "the left side of the counter", "the top shelf of the bookcase"
        region = head.region if head.kind == "direction" else lx.DIRECTION_NOUNS.get(ctx.tokens[np.head.end - 1].text)
        if child.kind == "room" or set(head.ids) & set(child.ids):
            region = "near"  # "the back of the kitchen" is a place in it; "the middle (shelf) of the bookcase" is on it
        return replace(child, text=text, region=region or "near")
    if child.kind == "direction" and not child.ids and head.candidates:
        # "the one on the left": a side of the robot's own frame (as "in front of you")
        relations = ((child.region or "near", (ROBOT,)),)
        return _decide(replace(head, flags=head.flags - {MULTIPLE}), _rank(ctx, head.candidates, relations), LOW_EPS)
    if child.anaphor is not None or not child.ids:
        if child.flags & {NO_GROUND} or child.anaphor is not None:
            return replace(head, flags=head.flags | (child.flags or {NO_GROUND}), candidates=head.candidates)
        if MULTIPLE in child.flags and head.candidates:
            return _joint(head, ssr, child, ctx)
        return replace(head, flags=head.flags | child.flags)
    relations = ((ssr, child.ids),) + child.ppas
    any_of = child.quantity is not None and len(child.ids) > 1 and ssr != "between"  # "next to the glasses"
    rank = (lambda cands: _rank_any(ctx, cands, ssr, child.ids, child.ppas)) if any_of else \
        (lambda cands: _rank(ctx, cands, relations))
    if head.ids and len(head.ids) == 1 and not head.flags:
        # Greedy (§10.4.3): unique before the PP; if the PP fails for it, hand it up as a PPA.
        score = rank(head.ids)[0][1]
        superlative = ctx.tokens[np.prep].text == "nearest to" and score > 0.0  # the only one is the nearest
        if (score >= PP_HOLDS_MIN or superlative) and not _implausible(head, ssr, child, ctx):
            return replace(head, ppas=head.ppas + child.ppas)
        return replace(head, ppas=head.ppas + relations)
    if not head.candidates:
        return head
    ranked = rank(head.candidates)
    if ctx.tokens[np.prep].text == "nearest to" and ranked and ranked[0][1] >= LOW_EPS and \
            (len(ranked) < 2 or ranked[1][1] < ranked[0][1] * SUPERLATIVE_TIE):
        # a superlative picks the best, however close the next, unless the two are as near as
        # each other (two side tables either side of the window): then it is ambiguous
        return replace(head, ids=(ranked[0][0],), candidates=tuple(c for c, _ in ranked), flags=head.flags - {MULTIPLE})
    decided = _decide(replace(head, flags=head.flags - {MULTIPLE}), ranked)
    return replace(decided, confidence=decided.confidence * child.confidence,
                   attached=decided.attached + child.ppas + child.attached)


def _rank_any(ctx: GroundingContext, cands: Sequence[str], ssr: str, refs: Sequence[str],
              rest: Sequence[tuple[str, tuple[str, ...]]]) -> list[tuple[str, float]]:
    """A relation to a plural reference holds for a candidate when it holds to any one of them
    ("the knife next to the glasses": next to either glass)."""
    best = {c: 0.0 for c in cands}
    for ref in refs:
        for c, v in _rank(ctx, cands, ((ssr, (ref,)),) + tuple(rest)):
            best[c] = max(best[c], v)
    return sorted(best.items(), key=lambda kv: -kv[1])


def conjunction(parts: tuple[Ground, ...], text: str) -> Ground:
    """"The bottle and the cup" with two bottles: a question about the first ambiguous conjunct
    (its candidates and noun), the others kept; ``choose_part`` settles it."""
    amb = next((p for p in parts if p.flags == {MULTIPLE}), None)
    if amb is None:
        ids = tuple(i for p in parts for i in p.ids)
        return Ground(ids=ids, candidates=ids, noun=parts[0].noun, text=text, kind=parts[0].kind, parts=parts)
    return Ground(candidates=amb.candidates, flags=frozenset({MULTIPLE}), noun=amb.noun, text=text, kind=amb.kind,
                  parts=parts, confidence=amb.confidence)


def choose_part(g: Ground, gid: str, kind: str) -> Ground:
    """The conjunction with its first ambiguous conjunct grounded to ``gid`` (the answer)."""
    k = next(i for i, p in enumerate(g.parts) if p.flags == {MULTIPLE})
    chosen = replace(g.parts[k], ids=(gid,), candidates=(gid,), flags=frozenset(), kind=kind)
    return conjunction(g.parts[:k] + (chosen,) + g.parts[k + 1:], g.text)


def _quantity(det: Token | None, mods: Sequence[str], nouns: Sequence[str], cands: Sequence[str],
              ctx: GroundingContext) -> int | None:
    """How many referents a plural NP names: "both" 2, "all"/"every" all, "the two mugs" 2, "the
    books" (a plural whose singular is the label) all; None for a singular NP."""
    if det is not None and det.text in lx.QUANTIFIERS:
        return lx.QUANTIFIERS[det.text]
    counts = [lx.NUMBERS[m] for m in mods if m in lx.NUMBERS and lx.NUMBERS[m] > 1]
    if counts:
        return counts[0]
    last = nouns[-1] if nouns else ""
    label = " ".join(nouns)
    if (det is not None and det.text in ("the", "these", "those", "my", "your") and _singular(last) != last
            and len(cands) > 1 and not any(label in ctx.kb.entity(c).names for c in cands)):
        return 0  # "the books"; not "my glasses", "the shoes" when that is one thing's name
    return None


def _plural(base: Ground, cands: Sequence[str]) -> Ground:
    """A plural NP over the candidates that fit it: all of them when the count agrees, else a
    question ("both glasses" with three glasses: which two?)."""
    want = base.quantity or len(cands)
    if not cands:
        return replace(base, flags=base.flags | {NO_GROUND})
    if len(cands) == want and want > 0:
        return replace(base, ids=tuple(cands), candidates=tuple(cands), flags=base.flags - {MULTIPLE})
    if len(cands) < want:
        return replace(base, candidates=tuple(cands), flags=(base.flags - {MULTIPLE}) | {LOW_PROBABLE})
    return replace(base, candidates=tuple(cands), flags=base.flags | {MULTIPLE}, confidence=want / len(cands))


def _plural_pp(head: Ground, np: NP, ctx: GroundingContext) -> Ground:
    """"All the books on the shelf": the candidates for which the PP holds."""
    child = ground_np(np.child, ctx)
    prep = ctx.tokens[np.prep].text
    ssr = lx.STATIC_SSR.get(prep, "near")
    refs = child.ids or (child.candidates if child.flags == {MULTIPLE} else ())
    if not refs:
        return replace(head, flags=head.flags | (child.flags or {NO_GROUND}))
    # "everything from the chest of drawers": what is on or in it, not all that is within 4 m of it
    ssrs = ("on", "in") if prep in ("from", "off", "off of", "out of") and child.kind == "static" else (ssr,)
    generic = lx.GENERIC_NOUNS.get(_singular((head.noun or "x").split()[-1])) == "mobile"
    if generic and not set(ssrs) <= {"on", "in"}:  # "all the things near the tv": no edge to "near"; ask
        return replace(head, flags=head.flags | {MULTIPLE})
    scores = {c: 0.0 for c in head.candidates}
    for rel in ssrs:
        for ref in refs if len(refs) > 1 and rel != "between" else [refs]:  # "on the tables": on any of them
            for c, v in _rank(ctx, head.candidates, ((rel, tuple(ref) if isinstance(ref, tuple) else (ref,)),)):
                scores[c] = max(scores[c], v)
    ranked = sorted(scores.items(), key=lambda kv: -kv[1])
    return _plural(replace(head, ids=(), flags=frozenset()), [c for c, v in ranked if v >= PP_HOLDS_MIN])


def _named_with_of(np: NP, ctx: GroundingContext) -> Ground | None:
    toks = ctx.tokens[np.start:np.end]
    words = [t.text for t in toks]
    if words and words[0] in lx.DETERMINERS | lx.POSSESSIVES:
        words = words[1:]
    label = " ".join(w for w in words if w not in lx.DETERMINERS)
    ids = _lookup(ctx.kb, label)
    if not ids:
        return None
    base = Ground(noun=label, text=_text(ctx, np.start, np.end), kind=ctx.kind_of(ids[0]))
    return _resolve(base, list(ids), [], ctx)


def _with(head: Ground, np: NP, ctx: GroundingContext) -> Ground:
    """"The jar with the red lid", "the shelf with the vase (on it)": a restriction that never
    fails the NP. A named thing picks the candidates it rests on (else the nearest); a part we do
    not know ("the red lid") still lends its colour. If nothing is left, the head stands alone."""
    child = ground_np(np.child, ctx)
    cands = list(head.candidates or head.ids)
    if len(cands) <= 1:
        return head
    things = child.ids if child.ids and not child.flags else child.candidates if child.flags == {MULTIPLE} else ()
    if things:
        hosts = [c for c in cands if any(ctx.kb.entity(i).on == c or (ctx.kind_of(c) == "room" and ctx.kb.entity(i).room == c)
                                         for i in things if ctx.kind_of(i) == "mobile")]  # "the bedroom with the pills"
        if child.flags:  # "the table the bottle is on", several bottles: the tables holding one
            if len(hosts) == 1:
                return replace(head, ids=(hosts[0],), candidates=tuple(hosts), flags=head.flags - {MULTIPLE})
            return replace(head, candidates=tuple(hosts)) if len(hosts) > 1 else head
        if len(hosts) == 1:
            return replace(head, ids=(hosts[0],), candidates=tuple(hosts), flags=head.flags - {MULTIPLE})
        # "the table with the chairs (round it)": near each of them, not merely near one
        near = tuple(("near", (i,)) for i in child.ids) if len(child.ids) > 1 and not hosts else (("near", child.ids),)
        ranked = _rank(ctx, hosts or cands, near)
        decided = _decide(replace(head, flags=head.flags - {MULTIPLE}), ranked)
        return decided if not decided.flags & {LOW_PROBABLE, NO_GROUND} else head
    words = ctx.tokens[np.child.start:np.child.end]
    colors = [t.text for t in words if t.text in lx.COLORS]
    coloured = [c for c in cands if ctx.kb.entity(c).color in colors] if colors else []
    if coloured:
        return _resolve(replace(head, flags=head.flags - {MULTIPLE}), coloured, [], ctx)
    return head


def restrict(g: Ground, ssr: str, refs: Sequence[str], ctx: GroundingContext) -> Ground:
    """An ambiguous ground narrowed by a relation the sentence states outside its NP ("take the
    book off the shelf": the book on the shelf), decided as a PP of the utterance."""
    if g.flags != {MULTIPLE} or not refs:
        return g
    return _decide(replace(g, flags=frozenset()), _rank(ctx, g.candidates, ((ssr, tuple(refs)),)))


def _implausible(head: Ground, ssr: str, child: Ground, ctx: GroundingContext) -> bool:
    """Relations that cannot hold whatever the geometry says: a room is never on or in furniture."""
    return head.kind == "room" and ssr in ("on", "in") and any(ctx.kind_of(i) != "room" for i in child.ids)


def _joint(head: Ground, ssr: str, child: Ground, ctx: GroundingContext) -> Ground:
    """Parent and child both ambiguous: score every (candidate, child candidate) pair."""
    best: dict[str, float] = {}
    for cc in child.candidates[:MAX_JOINT]:
        for c, s in _rank(ctx, head.candidates, ((ssr, (cc,)),) + child.ppas):
            best[c] = max(best.get(c, 0.0), s)
    ranked = sorted(best.items(), key=lambda kv: -kv[1])
    return _decide(replace(head, flags=head.flags - {MULTIPLE}), ranked)


def ground_nbar(nb: NBar, ctx: GroundingContext) -> Ground:
    toks = ctx.tokens[nb.start:nb.end]
    tags = ctx.tags[nb.start:nb.end]
    text = " ".join(t.text for t in toks)
    if len(toks) == 1 and tags[0] == "PRO":
        return _pronoun(toks[0].text, ctx)
    det = toks[0] if tags[0] in ("DET", "POSS") else None
    body = list(zip(toks[1:], tags[1:])) if det is not None else list(zip(toks, tags))
    mods = [t.text for t, tag in body if tag != "N"]
    nouns = [t.text for t, tag in body if tag == "N"]
    if not nouns:
        nouns = [body[-1][0].text] if body else [text]
    indefinite = det is not None and det.text in ("a", "an", "any", "some", "another")
    base = Ground(noun=" ".join(nouns), text=text, indefinite=indefinite)
    named = _lookup(ctx.kb, " ".join(t.text for t, _ in body)) if mods and len(body) > 1 else ()
    if named:  # a name that includes its adjectives: "the round table", "the small table"
        cands, used, mods = named, 0, []
    else:
        cands, used = _noun_candidates(nouns, det, ctx)
    if not cands:
        g = _special(nouns, mods, base, ctx)
        if lx.GENERIC_NOUNS.get(_singular(nouns[-1])) == "mobile" and len(g.candidates) > 1:
            quantity = _quantity(det, mods, nouns, g.candidates, ctx)  # "all the things", "everything"
            if quantity is not None:  # plural only through a PP ("… on the desk"); alone it still asks
                return replace(g, quantity=quantity, indefinite=False)
        return g
    kind = ctx.kind_of(cands[0])
    base = replace(base, kind=kind, noun=" ".join(nouns[used:]))
    relations: list[tuple[str, tuple[str, ...]]] = []
    for modifier in nouns[:used]:  # "kitchen sink" when no entity is named that: in(kitchen)
        m_ids = _lookup(ctx.kb, modifier)
        if len(m_ids) == 1:
            relations.append(("in" if ctx.kind_of(m_ids[0]) == "room" else "near", m_ids))
    if det is not None and det.owner:
        o_ids = _lookup(ctx.kb, det.owner)
        if o_ids:
            relations.append(("near", o_ids[:1]))
    colors = [m for m in mods if m in lx.COLORS]
    if colors:
        coloured = [c for c in cands if ctx.kb.entity(c).color in colors]
        cands = coloured or cands
    if "other" in mods and len(cands) > 1:
        # "the other cup": not the one just named, or else not the one in the gripper
        held = ctx.holding()
        cands = [c for c in cands if c not in (ctx.exclude or ctx.refs.recent(ctx.utterance)[:1]
                                               or ((held,) if held else ()))] or cands
    quantity = _quantity(det, mods, nouns, cands, ctx)
    if quantity is not None:
        base = replace(base, quantity=quantity, indefinite=False)
        if relations:
            ranked = _rank(ctx, cands, relations)
            cands = [c for c, v in ranked if v >= LOW_EPS]
        return _plural(base, list(cands))
    return _resolve(base, list(cands), relations, ctx)


def _noun_candidates(nouns: list[str], det: Token | None, ctx: GroundingContext) -> tuple[tuple[str, ...], int]:
    """Label matches for the longest noun suffix; returns (ids, number of leading modifier nouns)."""
    for k in range(len(nouns)):
        label = " ".join(nouns[k:])
        if det is not None and det.text in lx.POSSESSIVES:
            ids = _lookup(ctx.kb, f"{det.text} {label}")
            if ids:
                return ids, k
        ids = _lookup(ctx.kb, label)
        if ids:
            return ids, k
    return (), 0


def _resolve(base: Ground, cands: list[str], relations, ctx: GroundingContext) -> Ground:
    if len(cands) == 1 and not relations:
        return replace(base, ids=(cands[0],), candidates=(cands[0],))
    if not relations:
        if base.indefinite:  # "a bottle": any will do; take the one nearest the robot
            relations = [("near", (ROBOT,))]
        else:
            return replace(base, candidates=tuple(cands), flags=base.flags | {MULTIPLE}, confidence=1 / len(cands))
    return _decide(base, _rank(ctx, cands, relations), LOW_EPS)  # modifiers, owners, nearest: not PPs


def prefer_context(g: Ground, ctx: GroundingContext) -> Ground:
    """A root NP left with a Multiple Ground, settled by context if context singles one out."""
    if g.flags != {MULTIPLE} or g.anaphor is not None:
        return g
    pick = _local_context(g.candidates, ctx)
    if pick is None:
        return g
    return replace(g, ids=(pick,), flags=frozenset(), confidence=max(g.confidence, 1 / max(len(g.candidates), 1)))


def _local_context(cands: Sequence[str], ctx: GroundingContext) -> str | None:
    """The candidate the discourse or the robot's (future) local context singles out: the object
    in its gripper, else the only one mentioned in the last utterances, else the only one in the
    room the robot will be in by then (beyond the seed: its ch. 11 limitation) — for furniture
    also the room it stands in now ("put it on the counter" in the bathroom); for objects only
    a room it was sent to ("go to the kitchen", then "take the cup …": the kitchen's cup), not
    one it merely stands in ("grab the bottle", one here and one next door: ask)."""
    held = ctx.holding()
    if held in cands:
        return held
    recent = [c for c in ctx.refs.recent(ctx.utterance) if c in cands]
    if len(recent) >= 1 and len(set(recent)) == 1:
        return recent[0]
    if ctx.robot_room is None:
        return None
    kinds = {ctx.kind_of(c) for c in cands}
    if not kinds <= {"mobile", "static"}:
        return None
    if "mobile" in kinds and ctx.robot_room == ctx.kb.robot_room() and ctx.robot_room != ctx.sent_room:
        return None  # the room the robot merely stands in says no object ("grab the bottle": ask); one it was sent to does
    here = [c for c in cands if ctx.kb.entity(c).room == ctx.robot_room]
    return here[0] if len(here) == 1 else None


def _special(nouns: list[str], mods: list[str], base: Ground, ctx: GroundingContext) -> Ground:
    """Nouns with no label match: generic nouns, sides/directions, walls, "one"."""
    head = nouns[-1]
    if head in lx.WALL_NOUNS:
        return replace(base, kind="wall")
    if head in lx.DIRECTION_NOUNS or any(m in lx.DIRECTION_NOUNS for m in mods):
        # "the left side", "the far end": a named side beats the generic part noun it qualifies
        side = next((m for m in mods + nouns[:-1] if m in lx.DIRECTION_NOUNS), None)
        word = side if side is not None and lx.DIRECTION_NOUNS.get(head, "near") == "near" else \
            head if head in lx.DIRECTION_NOUNS else side
        return replace(base, kind="direction", region=lx.DIRECTION_NOUNS[word])
    generic = lx.GENERIC_NOUNS.get(_singular(head))
    if generic is None:
        return replace(base, flags=frozenset({NO_GROUND}))
    if generic == "*":
        cands = list(ctx.focus)
        if not cands:  # "the other one": the same kind of thing as the last object mentioned
            last = next((g for g in ctx.refs.recent(ctx.utterance) if ctx.kind_of(g) == "mobile"), None)
            if last is not None:
                kind_label = ctx.kb.entity(last).type or ctx.kb.entity(last).names[0]
                cands = [c for c in ctx.kb.lookup(kind_label) if c != last] if "other" in mods else [last]
            elif head == "one":  # "the one by the window", nothing said before: any thing, for its PP
                cands = list(ctx.kb.entities("mobile")) + list(ctx.kb.entities("static"))
        elif "other" in mods and ctx.exclude:
            cands = [c for c in cands if c not in ctx.exclude]
    else:
        cands = list(ctx.kb.entities(generic))
    if not cands:
        return replace(base, flags=frozenset({NO_GROUND}))
    colors = [m for m in mods if m in lx.COLORS]
    if colors:
        cands = [c for c in cands if ctx.kb.entity(c).color in colors] or cands
    return _resolve(replace(base, kind=ctx.kind_of(cands[0])), cands, [], ctx)


def _pronoun(word: str, ctx: GroundingContext) -> Ground:
    cls, gender = lx.PRONOUNS[word]
    base = Ground(noun=word, text=word)
    if cls == "robot":
        return replace(base, ids=(ROBOT,), candidates=(ROBOT,), kind="robot")
    if cls in ("speaker", "here"):
        sp = ctx.kb.speaker()
        if sp is None:
            return replace(base, kind="person", flags=frozenset({NO_GROUND}))
        return replace(base, ids=(sp,), candidates=(sp,), kind="person")
    if cls == "place":  # "there": the most recent place mentioned
        places = ctx.refs.candidates(ctx.utterance, lambda g: ctx.kind_of(g) in ("room", "static"))
        if not places:
            return replace(base, flags=frozenset({NO_GROUND}))
        return replace(base, ids=places[:1], candidates=places[:1], kind=ctx.kind_of(places[0]))
    if cls == "person":
        speaker = ctx.kb.speaker()

        def accept(g: str) -> bool:
            if ctx.kind_of(g) != "person" or g == speaker:  # "him"/"her" is never the speaker ("me")
                return False
            got = ctx.kb.entity(g).gender
            return gender is None or got is None or got == gender
    else:
        def accept(g: str) -> bool:
            return ctx.kind_of(g) not in ("person", "robot", "unknown")
    group = ctx.refs.plural(ctx.utterance) if word in ("them", "they", "those", "these") else ()
    if len(group) > 1:  # "pick up both cups and put them on the table": the group
        return replace(base, ids=group, candidates=group, kind=ctx.kind_of(group[0]), quantity=0)
    cands = ctx.refs.candidates(ctx.utterance, accept)
    if cls == "object":
        # "it" names a thing before a place: "go to the bathroom and pick up the medicine ... put it
        # on the counter" means the medicine; a room is "it" only when no object was mentioned.
        things = tuple(g for g in cands if ctx.kind_of(g) != "room")
        cands = things or cands
    held = ctx.holding()
    if cls == "object" and held and held not in cands:
        cands = cands + (held,)  # the object in the gripper, last: after the recent references
    if not cands and cls == "person":
        people = [p for p in ctx.kb.entities("person") if accept(p)]
        cands = tuple(people) if len(people) == 1 else ()
    if not cands:
        return replace(base, flags=frozenset({NO_GROUND}), anaphor=(cls, gender))
    return replace(base, candidates=cands, anaphor=(cls, gender), kind=ctx.kind_of(cands[0]))
