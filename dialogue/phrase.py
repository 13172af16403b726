"""Ground one noun phrase on its own ("the cup by the sink"): candidates and their field scores.

What the ``grounding`` agent answers (DESIGN.md agent table): the phrase is tagged and parsed
with the dialogue's grammar, grounded by ``dialogue.grounding.ground_np`` exactly as inside an
utterance, and every candidate is then scored by each relation the phrase used (the PPs that
disambiguated the head and those left over): ``value`` is the relation's field at the candidate
(``KnowledgeBase.relation_scores``), ``score`` their product (1.0 when no relation ranks them).
"""
from __future__ import annotations

from dataclasses import dataclass

from dialogue.chart_parser import noun_phrases
from dialogue import lexicon as lx
from dialogue.grounding import MAX_JOINT, Ground, GroundingContext, ground_nbar, ground_np
from dialogue.kb import KnowledgeBase
from dialogue.pos_tagger import tag_assignments, tokenize

MAX_TAGGINGS = 8  # tag assignments tried for a phrase (clarify.py reads answers the same way)


@dataclass(frozen=True, slots=True)
class FieldValue:
    ssr: str  # the relation, e.g. "near"
    reference: tuple[str, ...]  # what it is relative to
    value: float  # the field at the candidate, 0..1


@dataclass(frozen=True, slots=True)
class Candidate:
    id: str
    score: float
    fields: tuple[FieldValue, ...] = ()


@dataclass(frozen=True, slots=True)
class PhraseGrounding:
    text: str
    candidates: tuple[Candidate, ...] = ()  # best first
    best: str | None = None  # the one entity the phrase names, when it names one
    flags: tuple[str, ...] = ()  # dialogue.grounding flags: no_ground, low_probable_ground, multiple_ground, ...
    parsed: bool = True  # False: no tagging of the words reads as one noun phrase


def _whole_phrase(kb: KnowledgeBase, text: str):
    """(tokens, tags, NP) of the first tagging under which all the words are one noun phrase."""
    tokens = [t for t in tokenize(text, kb.vocabulary()) if t.tags != ("END",)]
    if not tokens:
        return None
    for tags in tag_assignments(tokens, limit=MAX_TAGGINGS):
        nps = noun_phrases(tags).get((0, len(tokens)))
        if nps:
            return tokens, tags, nps[0]
    return None


def _relations(np, ctx: GroundingContext) -> list[tuple[str, list[tuple[str, ...]]]]:
    """The relations a phrase states, each with the references it may be relative to: the PP of
    the phrase ("by the sink": near, every sink the child NP may name) and the child's own PPs."""
    if np.child is None or ctx.tokens[np.prep].text in ("with", "of"):
        return []
    child = ground_np(np.child, ctx)
    refs = [child.ids] if child.ids else [(c,) for c in child.candidates[:MAX_JOINT]]
    out = [(lx.STATIC_SSR.get(ctx.tokens[np.prep].text, "near"), refs)] if refs else []
    return out + [(ssr, [tuple(r)]) for ssr, r in dict.fromkeys(child.ppas + child.attached) if r]


def ground_phrase(kb: KnowledgeBase, text: str) -> PhraseGrounding:
    """Ground ``text`` as one noun phrase in ``kb``; never raises on words it cannot read."""
    found = _whole_phrase(kb, text)
    if found is None:
        return PhraseGrounding(text=text, parsed=False)
    tokens, tags, np = found
    ctx = GroundingContext(kb, tokens, tags)
    g: Ground = ground_np(np, ctx)
    head = ground_nbar(np.head, ctx) if np.child is not None and not np.parts else g
    ids = tuple(dict.fromkeys(g.ids + g.candidates + head.ids + head.candidates))
    fields: dict[str, list[FieldValue]] = {c: [] for c in ids}
    scores = dict.fromkeys(ids, 1.0)
    for ssr, refs in _relations(np, ctx) if not np.parts else []:
        best = dict.fromkeys(ids, 0.0)
        for ref in refs:
            got = kb.relation_scores(ssr, list(ids), list(ref))
            for c in ids:
                v = float(got.get(c, 0.0))
                fields[c].append(FieldValue(ssr, tuple(ref), v))
                best[c] = max(best[c], v)
        for c in ids:
            scores[c] *= best[c]
    order = {c: i for i, c in enumerate(ids)}  # the grounder's own ranking breaks ties
    cands = sorted((Candidate(c, scores[c], tuple(fields[c])) for c in ids), key=lambda c: (-c.score, order[c.id]))
    best_id = g.ids[0] if len(g.ids) == 1 and g.resolved else None
    return PhraseGrounding(text=text, candidates=tuple(cands), best=best_id, flags=tuple(sorted(g.flags)))
