"""Understanding answers to clarification questions (seed §7.2.2, §7.5.2; Table 10.3 dialogues).

An answer is one of: yes / no (to a confirmation), a choice among the offered candidates ("the
second one", "the coffee table", "the one in the kitchen", "the one in front of you", "no, the
other one", or a repetition of how the question described a candidate: "the one with the olive oil",
"the other one"), all of them ("both", "both of them", "all three": one instruction each), "mine"
(the candidate the map calls "my …"), a colour alone ("white"), a new ground for an unknown place, or not an answer at all (a new instruction).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from dialogue import lexicon as lx
from dialogue.chart_parser import noun_phrases
from dialogue.describe import match_description
from dialogue.grounding import GroundingContext, ground_np
from dialogue.kb import ROBOT, KnowledgeBase
from dialogue.pos_tagger import Token, tag_assignments

YES = frozenset("yes yeah yep yup sure ok okay correct right please affirmative definitely absolutely".split())
NO = frozenset("no nope nah wrong incorrect negative cancel stop".split())
MAX_QUERIES = 6  # per ground (seed §10.3.1: "experimentally set to 6 per ground")


@dataclass(frozen=True, slots=True)
class Answer:
    kind: str  # "yes" | "no" | "choose" | "all" | "narrow" | "unclear" | "new"
    choice: str | None = None
    narrowed: tuple[str, ...] = ()  # "narrow": the candidates the answer still allows


def parse_answer(tokens: Sequence[Token], candidates: Sequence[str], kb: KnowledgeBase, *,
                 suggested: str | None = None, open_choice: bool = False, has_instruction: bool = False,
                 descriptions: Sequence[str] = ()) -> Answer:
    """Interpret the user's reply to a question about ``candidates``.

    ``open_choice``: the question was about an unknown ground, so any grounded NP answers it.
    ``has_instruction``: the reply parses as a new instruction (with a verb) — not an answer.
    ``descriptions``: how the question described each candidate; an answer that repeats one
    ("the one with the olive oil", "the other one") chooses it when grounding alone does not.
    """
    words = [t.text for t in tokens]
    if not words:
        return Answer("unclear")
    other = "other" in words
    yes = words[0] in YES or (words[:2] == ["that", "one"])
    no = words[0] in NO or "not" in words[:2] or "n't" in words[:3]
    if other and len(candidates) == 2 and suggested in candidates:
        return Answer("choose", next(c for c in candidates if c != suggested))
    ordinal = next((lx.ORDINALS[w] for w in words if w in lx.ORDINALS), None)
    if ordinal is None and "number" in words:
        k = words.index("number")
        if k + 1 < len(words) and words[k + 1] in lx.NUMBERS:
            ordinal = lx.NUMBERS[words[k + 1]]
    if ordinal is not None and candidates:
        idx = ordinal - 1 if ordinal > 0 else len(candidates) - 1
        if 0 <= idx < len(candidates):
            return Answer("choose", candidates[idx])
    if len(candidates) > 1 and not open_choice and _all_of_them(words, len(candidates)):
        return Answer("all", narrowed=tuple(candidates))  # "both of them", "all three"
    if candidates and not open_choice and _any_will_do(words):
        return Answer("choose", candidates[0])  # "either", "I don't mind", "whichever"
    if has_instruction and not yes and not no:
        return Answer("new")
    if "with" in words and not open_choice:  # "the one with a book on it": what rests on it decides
        holder = _holder_choice(tokens, candidates, kb)
        if holder is not None:
            return Answer("choose", holder)
    if not open_choice and len(candidates) > 1 and _EARLY & set(words):
        related = relational_choice(words, candidates, kb)  # before grounding reads "farthest from" as "from"
        if related is not None:
            return Answer("choose", related)
    mine = _mine_choice(words, candidates, kb) if not open_choice else None
    if mine is not None:  # "mine", "my one": the candidate the map calls "my …"
        return Answer("choose", mine)
    colour = _colour_choice(words, candidates, kb) if not open_choice else None
    if colour is not None:  # "white", "the red, please": a colour alone names the candidate of that colour
        return Answer("choose", colour)
    choice = _ground_choice(tokens, candidates, kb, open_choice)
    if isinstance(choice, str):
        return Answer("choose", choice)
    said = match_description(words, descriptions[:len(candidates)]) if not open_choice else None
    if said is not None:
        return Answer("choose", candidates[said])
    holder = _holder_choice(tokens, candidates, kb) if "with" in words and not open_choice else None
    if holder is not None:
        return Answer("choose", holder)
    related = relational_choice(words, candidates, kb) if not open_choice and len(candidates) > 1 else None
    if related is not None:
        return Answer("choose", related)
    if isinstance(choice, tuple):
        return Answer("narrow", narrowed=choice)
    if yes and not no:
        return Answer("yes", suggested)
    if no:
        return Answer("no")
    return Answer("unclear")


_LEFT = frozenset({"left", "leftmost", "lefthand"})
_RIGHT = frozenset({"right", "rightmost", "righthand"})
_NEARER = frozenset({"nearer", "nearest", "closer", "closest", "near", "nearby", "by", "beside", "next",
                     "close"})
_FARTHER = frozenset({"farther", "further", "furthest", "farthest", "far"})
_HOLDING = ("holding", "supporting", "carrying", "has", "having", "under", "underneath", "below", "beneath")
_EARLY = _LEFT | _RIGHT | (_NEARER - {"near", "nearby", "by", "beside", "next", "close"}) | _FARTHER \
    | frozenset(_HOLDING) | {"bigger", "biggest", "larger", "largest", "smaller", "smallest"}
_SKIP = frozenset("the a an to from of away one ones that this is 's which".split())


_ANY = frozenset({"either", "whichever", "any", "anyone", "either one", "any one", "whichever one", "any of them",
                  "either of them", "it does n't matter", "does n't matter", "doesn't matter", "i do n't mind",
                  "i don't mind", "do n't mind", "i do n't care", "you choose", "you pick", "your choice",
                  "you decide", "whatever", "whichever you like", "any will do", "either will do", "up to you",
                  "it 's up to you"})


_ALL_WORDS = frozenset({"both", "all", "each", "every"})
_ALL_FILLER = frozenset({"of", "them", "the", "ones", "one", "please", "oh", "well", "um", "er", "just", "."
                         , ",", "!", "i", "want", "need", "take", "bring", "me", "lot", "thanks"})


def _all_of_them(words: Sequence[str], count: int) -> bool:
    """"Both", "both of them", "all three", "the two of them": every candidate asked about
    ("both" only of two, a number only of as many)."""
    said = set(words)
    numbers = [lx.NUMBERS[w] for w in words if w in lx.NUMBERS and w != "one"]
    if not said & _ALL_WORDS and not (numbers and said & {"them", "ones", "of"}):  # "the two of them"
        return False
    if said - _ALL_WORDS - _ALL_FILLER - set(w for w in words if w in lx.NUMBERS):
        return False
    if "both" in said and count != 2:
        return False
    return all(n == count for n in numbers)


def _mine_choice(words: Sequence[str], candidates: Sequence[str], kb: KnowledgeBase) -> str | None:
    said = [w for w in words if w not in ("the", "one", "please", ".", ",", "!", "thanks", "it's", "it", "'s", "own")]
    if said not in (["mine"], ["my"]):
        return None
    fits = [c for c in candidates if any(n.startswith("my ") for n in kb.entity(c).names)]
    return fits[0] if len(fits) == 1 else None


def _colour_choice(words: Sequence[str], candidates: Sequence[str], kb: KnowledgeBase) -> str | None:
    colours = {w for w in words if w in lx.COLORS}
    if len(colours) != 1 or set(words) - colours - {"the", "one", "please", "a", "that", ".", ",", "!", "thanks"}:
        return None
    fits = [c for c in candidates if kb.entity(c).color in colours]
    return fits[0] if len(fits) == 1 else None


def _any_will_do(words: Sequence[str]) -> bool:
    ws = [w for w in words if w not in ("oh", "well", "um", "er", "please", "really", "just", "honestly", "one", ".")]
    return " ".join(ws) in _ANY or " ".join(words) in _ANY


def relational_choice(words: Sequence[str], candidates: Sequence[str], kb: KnowledgeBase) -> str | None:
    """Answers that pick a candidate by where it is rather than by what it is called:
    "the left one" / "the one on the right" (seen from the robot), "the one nearer the door",
    "the closest one" (to the robot), "the one farthest from the bed", "the one holding the lamp",
    "the one the cup is on", "the bigger one" (floor area). The candidate that fits clearly best, else None."""
    ws = list(words)
    size = next((w for w in ws if w in _BIGGER or w in _SMALLER), None)
    if size is not None:  # "the bigger one", "the smallest": by floor area
        area = getattr(kb, "floor_area", None)
        sizes = {c: area(c) for c in candidates} if area is not None else {}
        if not sizes or any(v is None for v in sizes.values()):
            return None
        sign = 1.0 if size in _BIGGER else -1.0
        return _clear_best({c: sign * v for c, v in sizes.items()}, margin=0.05)
    side = next((w for w in ws if w in _LEFT | _RIGHT), None)
    if side is not None and "of" not in ws[ws.index(side):ws.index(side) + 2]:
        lateral = _lateral(candidates, kb)
        if lateral is None:
            return None
        sign = 1.0 if side in _LEFT else -1.0
        return _clear_best({c: sign * v for c, v in lateral.items()}, margin=0.1)
    k = next((i for i, w in enumerate(ws) if w in _NEARER or w in _FARTHER), None)
    if k is not None:
        far = ws[k] in _FARTHER
        refs = _referents(ws[k + 1:], kb, exclude=candidates)
        if refs is None:
            return None
        best: dict[str, float] = {c: 0.0 for c in candidates}
        for ref in refs:
            for c, v in kb.relation_scores("near", list(candidates), [ref]).items():
                best[c] = max(best[c], v)
        if far:
            best = {c: -v for c, v in best.items()}
        return _clear_best(best, margin=1e-3)
    k = next((i for i, w in enumerate(ws) if w in _HOLDING), None)
    if k is None and "is" in ws[2:] and ws[-1] in ("on", "in", "under") and ws[:2] in (["the", "one"], ["that", "one"]):
        thing = ws[2:ws.index("is", 2)]  # "the one the cup is on"
    elif k is not None:
        thing = ws[k + 1:]
    else:
        return None
    things = _referents(thing, kb, exclude=candidates) or ()
    held = set()
    for x in things:
        try:
            info = kb.entity(x)
        except KeyError:
            continue
        held |= {c for c in candidates if c in (info.on, info.room)}
    return held.pop() if len(held) == 1 else None


_BIGGER = frozenset({"bigger", "biggest", "big", "larger", "largest", "large", "long", "longer", "longest"})
_SMALLER = frozenset({"smaller", "smallest", "small", "little", "littler", "tiny", "short", "shorter", "shortest"})


def _lateral(candidates: Sequence[str], kb: KnowledgeBase) -> dict[str, float] | None:
    """How far each candidate is to the left (positive, metres) as seen from the robot looking
    at the candidates together: the view of someone standing where the robot is."""
    where = getattr(kb, "position", None)
    me = kb.robot_pose()
    if where is None or me is None:
        return None
    pts = {c: where(c) for c in candidates}
    if any(p is None for p in pts.values()):
        return None
    cx = sum(p[0] for p in pts.values()) / len(pts)
    cy = sum(p[1] for p in pts.values()) / len(pts)
    dx, dy = cx - me[0], cy - me[1]
    norm = (dx * dx + dy * dy) ** 0.5
    if norm < 1e-6:
        return None
    return {c: (dx * (p[1] - me[1]) - dy * (p[0] - me[0])) / norm for c, p in pts.items()}


def _clear_best(scores: dict[str, float], margin: float) -> str | None:
    ranked = sorted(scores.items(), key=lambda kv: -kv[1])
    if len(ranked) >= 2 and ranked[0][1] - ranked[1][1] > margin:
        return ranked[0][0]
    return None


def _referents(words: Sequence[str], kb: KnowledgeBase, exclude: Sequence[str] = ()) -> tuple[str, ...] | None:
    """Ids a short phrase names ("the door", "you", "me", "the window on it"); None for none."""
    ws = [w for w in words if w not in _SKIP and w not in ("on", "in", "it", "them")]
    if not ws or ws[0] in ("you", "yourself", "robot"):
        return (ROBOT,)
    if ws[0] in ("me", "i", "myself", "us"):
        me = kb.speaker()
        return (me,) if me else None
    for n in range(len(ws), 0, -1):
        for i in range(0, len(ws) - n + 1):
            ids = tuple(x for x in kb.lookup(" ".join(ws[i:i + n])) if x not in exclude)
            if ids:
                return ids
    return None


def _ground_choice(tokens: Sequence[Token], candidates: Sequence[str], kb: KnowledgeBase,
                   open_choice: bool) -> str | tuple[str, ...] | None:
    """Ground the longest NP of the answer against the candidate set ("one" = a candidate)."""
    for tags in tag_assignments(tokens, limit=8):
        spans = noun_phrases(tags)
        if not spans:
            continue
        for (i, j) in sorted(spans, key=lambda ij: (-(ij[1] - ij[0]), ij[0])):
            for np in spans[(i, j)]:
                ctx = GroundingContext(kb, tokens, tags, focus=tuple(candidates))
                g = ground_np(np, ctx)
                if open_choice:
                    if g.ids and not g.flags:
                        return g.ids[0]
                    continue
                picked = [c for c in g.ids if c in candidates] if not g.flags else []
                if len(picked) == 1:
                    return picked[0]
                hits = [c for c in g.candidates if c in candidates]
                if len(hits) == 1:
                    return hits[0]
                if 1 < len(hits) < len(candidates):
                    return tuple(hits)
                if g.ids and len(g.ids) == 1 and g.ids[0] not in candidates:
                    within = _within(g.ids[0], candidates, kb)
                    if within is not None:
                        return within
    return None


def _within(place: str, candidates: Sequence[str], kb: KnowledgeBase) -> str | None:
    """"the kitchen" as an answer to "which table?": the only candidate in/on/near that place."""
    try:
        kind = kb.entity(place).kind
    except KeyError:
        return None
    ssr = "in" if kind == "room" else "near"
    scores = kb.relation_scores(ssr, list(candidates), [place])
    ranked = sorted(scores.items(), key=lambda kv: -kv[1])
    if ranked and ranked[0][1] > 0 and (len(ranked) == 1 or ranked[1][1] < 0.5 * ranked[0][1]):
        return ranked[0][0]
    return None


def _holder_choice(tokens: Sequence[Token], candidates: Sequence[str], kb: KnowledgeBase) -> str | None:
    """"the one with the cup (on it)": the only candidate something so named rests on, or is in."""
    k = next(i for i, t in enumerate(tokens) if t.text == "with")
    rest = list(tokens[k + 1:])
    if len(rest) > 2 and rest[-1].text in ("it", "them", "top") and rest[-2].text in ("on", "in", "inside"):
        rest = rest[:-2]  # "with a book on it": the book names the thing, "on it" only says where
    for tags in tag_assignments(rest, limit=4):
        spans = [(j, nps) for (i, j), nps in noun_phrases(tags).items() if i == 0]
        if not spans:
            continue
        end, nps = max(spans, key=lambda x: x[0])
        g = ground_np(nps[0], GroundingContext(kb, rest, tags))
        things = g.ids or g.candidates
        if not things or rest[0].text in ("a", "an", "some", "any"):
            things = tuple(things) + kb.lookup(rest[end - 1].text)  # "a book": any book
        holders = set()
        for x in things:
            try:
                info = kb.entity(x)
            except KeyError:
                continue
            holders |= {c for c in candidates if c in (info.on, info.room)}
        if len(holders) == 1:
            return holders.pop()
        if holders:
            return None
    return None
