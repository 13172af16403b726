"""Exceptions to a plural ("bring me all the mugs except the blue one") and the rest of a kind
after one of it was handled ("bring me the blue book" — "and now the other two").

The phrase "except (for) / apart from / other than / but not <NP>" names referents to leave out of
the plural it follows; it is no instruction of its own. It is cut from the text before parsing;
the rest is read as usual (one instruction per referent), and then the excepted NP is grounded
among the figures of those instructions, as an answer to "which?" is grounded among the
candidates (``clarify.parse_answer``: "the blue one", "the one on the desk", "the red"). The
instructions for the referent it picks are dropped. A negated relative restricts a singular the
same way: "the knife that isn't on the counter" is the knife other than the one on the counter,
"the bottle that isn't on a table" the one on no table, "the jar that isn't red" and "the other
jar, not the red one" the jar other than the red one
(the question "which knife?" loses that candidate, and is answered when one is left); so does
"the side table that hasn't got a book on it" (not the one with the book). When it picks none, or the rest asks a
question, the exception is said back rather than silently ignored.

"The other two", "the rest (of them)", "the others", said with no verb after an instruction about
one thing, repeat that instruction for every other thing of its kind (a number must match how
many there are, else the robot says what it sees instead of guessing).
"""
from __future__ import annotations

import re

from msgspec.structs import replace

from bus_schemas.dialogue import Interpretation
from dialogue import phrasing
from dialogue.clarify import parse_answer
from dialogue.kb import ROBOT, KnowledgeBase
from dialogue.lexicon import COLORS
from dialogue.pos_tagger import tokenize

_EXCEPT = re.compile(
    r"\s*,?\s*\b(?:except(?:\s+for)?|apart\s+from|other\s+than|but\s+not|save\s+for)\s+"
    r"(?P<np>(?:the|my|that|this|those|these|your)\b[^,.;!?]*?)"
    r"(?=\s*(?:,|\.|;|!|\?|$|\b(?:and|then|please|to|onto|into)\b))",
    re.IGNORECASE)


_NOT_THERE = re.compile(
    r"\s+(?:that|which)\s*(?:is\s+not|isn't|'s\s+not|is\s+n't|are\s+not|aren't)\s+"
    r"(?P<pp>(?:on|in|inside|by|near|next\s+to|beside|at|under|behind|in\s+front\s+of)\s+(?:the|my|your|a|an|any)\b[^,.;!?]*?)"
    r"(?=\s*(?:,|\.|;|!|\?|$|\b(?:and|then|please|to|onto|into)\b))",
    re.IGNORECASE)


_NOT_SO = re.compile(
    r"\s+(?:that|which)\s*(?:is\s+not|isn't|'s\s+not|is\s+n't|are\s+not|aren't)\s+(?P<adj>[a-z]+)"
    r"(?=\s*(?:,|\.|;|!|\?|$|\b(?:and|then|please|to|onto|into|for)\b))",
    re.IGNORECASE)

_NOT_THE_ONE = re.compile(  # "pick up the other jar, not the red one"
    r"\s*,\s*(?:but\s+)?not\s+(?P<np>the\s+[a-z]+\s+ones?)(?=\s*(?:,|\.|;|!|\?|$|\bplease\b))",
    re.IGNORECASE)


_HAS_NOT = re.compile(
    r"\s+(?:that|which)\s*(?:has\s*n't\s+got|hasn't\s+got|has\s+not\s+got|does\s*n't\s+have|doesn't\s+have|"
    r"does\s+not\s+have|has\s+no|'s\s+not\s+got)\s+(?P<np>(?:(?:the|a|an|any|my)\s+)?[a-z][^,.;!?]*?)"
    r"(?:\s+(?:on|in)\s+it)?(?=\s*(?:,|\.|;|!|\?|$|\b(?:and|then|please|to|onto|into)\b))",
    re.IGNORECASE)


def split_exception(text: str) -> tuple[str, str | None]:
    """(text without the exception, the excepted noun phrase) or (text, None). A negated relative
    ("the knife that isn't on the counter") excepts "the one on the counter"."""
    m = _EXCEPT.search(text)
    if m is not None:
        np = m.group("np").strip()
    elif (m := _NOT_THERE.search(text)) is not None:  # "that isn't on a table": on any table
        np = "the one " + re.sub(r"\b(?:a|an|any)\s+", "the ", m.group("pp").strip(), flags=re.IGNORECASE)
    elif (m := _NOT_SO.search(text)) is not None and m.group("adj").lower() in COLORS:
        np = f"the {m.group('adj').lower()} one"  # "the jar that isn't red"
    elif (m := _NOT_THE_ONE.search(text)) is not None:
        np = m.group("np")
    elif (m := _HAS_NOT.search(text)) is not None and m.group("np"):  # "the side table that hasn't got a book on it"
        thing = "the " + re.sub(r"^(?:a|an|any|the)\s+", "", m.group("np").strip(), flags=re.IGNORECASE)
        np = "the one with " + thing
    else:
        return text, None
    rest = (text[:m.start()] + " " + text[m.end():]).strip(" ,")
    return re.sub(r"\s{2,}", " ", rest), np


def excepted_choices(phrase: str, candidates, kb: KnowledgeBase, vocabulary=()) -> tuple[str, ...]:
    """The candidates the excepted phrase names: one ("the one on the counter"), several ("the
    one on the table" when two stand on tables), or none."""
    ans = parse_answer(tokenize(phrase, vocabulary), list(candidates), kb)
    if ans.kind == "choose" and ans.choice is not None:
        return (ans.choice,)
    return ans.narrowed if ans.kind == "narrow" else ()


def drop_excepted(interp: Interpretation, phrase: str, kb: KnowledgeBase, vocabulary=()) -> Interpretation:
    """The interpretation without the instructions whose figure ``phrase`` names among its figures."""
    figures = list(dict.fromkeys(i.figure for i in interp.instructions if i.figure and i.figure != ROBOT))
    if interp.clarification is not None or len(figures) < 2:
        return interp
    ans = parse_answer(tokenize(phrase, vocabulary), figures, kb)
    if ans.kind != "choose" or ans.choice is None:
        return replace(interp, reply=interp.reply + f" (I couldn't tell which one \"{phrase}\" leaves out.)")
    kept = tuple(i for i in interp.instructions if i.figure != ans.choice)
    reply = interp.reply
    if len(kept) < len(interp.instructions):
        reply = "Okay, I'll " + ", then ".join(phrasing.verb_phrase(i, kb) for i in kept) + "."
    return replace(interp, instructions=kept, reply=reply)


_REST = re.compile(
    r"^\s*(?:and\s+|now\s+|then\s+|also\s+|ok(?:ay)?\s*,?\s+)*(?:(?:bring|do|get|take)\s+(?:me\s+)?)?"
    r"(?:the\s+other\s+(?P<n>one|two|three|four|five|ones|\w+s)|the\s+rest(?:\s+of\s+them)?|the\s+others)"
    r"(?:\s+(?:as\s+well|too|please|now))*\s*[.!]?\s*$", re.IGNORECASE)
_COUNT = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5}


def rest_of_kind(text: str, last: tuple, kb: KnowledgeBase, seen: tuple = ()) -> tuple[tuple, str] | None:
    """(instructions, reply) for "the other two" after ``last``, or None when the text is no such
    phrase or ``last`` was not about things. ``seen``: things mentioned lately, which are no
    "others" either. The reply says so when the count does not fit."""
    m = _REST.match(text)
    figures = [i.figure for i in last if i.figure and i.figure != ROBOT]
    if m is None or not figures:
        return None
    try:
        kind = kb.entity(figures[-1]).type or kb.entity(figures[-1]).names[0]
    except KeyError:
        return None
    others = [x for x in kb.lookup(kind) if x not in figures and x not in seen and kb.entity(x).kind == "mobile"]
    want = _COUNT.get((m.group("n") or "").lower())
    if not others:
        return (), f"There are no other {kind}s that I know of."
    if want is not None and want != len(others):
        plural = "s" if len(others) != 1 else ""
        return (), f"I can only see {len(others)} other {kind}{plural}, not {want}; say which you would like."
    template = next(i for i in reversed(last) if i.figure == figures[-1])
    done = tuple(replace(template, figure=x, text=text) for x in others)
    return done, "Okay, I'll " + ", then ".join(phrasing.verb_phrase(i, kb) for i in done) + "."
