"""Tokens and ambiguity-keeping part-of-speech tags (seed-spatial §5.1, §9.1 step 1).

Every token carries all plausible tags, default first ("place" → N, V). ``tag_assignments``
expands them into the tag arrays the seed's sequence extraction iterates over, ordered by the
number of non-default choices and capped (the seed saw 1–4 arrays per input in practice).
Unknown words never fail: suffix rules guess a tag, else noun. Before tagging, everyday
phrasings are rewritten into the grammar's forms (``dialogue.rephrase``).

The seed forks only where its domain lexicon disagrees with a context-sensitive default tagger;
our lexicon lists a word's tags out of context, so one context the default tagger settles is
settled here too: a particle right after its verb's object (V NP Prt: "put the remote back on
the couch", "put it back") is not a verb ("back away from the couch" keeps both readings). Else
the verb reading splits one instruction into two ("put the remote" + "back on the couch"), and
§9.1.1 step 5 favours the longer sequence.
"""
from __future__ import annotations

import itertools
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from dialogue import lexicon as lx
from dialogue.rephrase import rephrase

MAX_ASSIGNMENTS = 32  # tag arrays considered per segment (seed: "typically only 1-4")

_WORD = re.compile(r"[a-z0-9]+(?:'[a-z]+)?|&|[.!?;]")
_CONTRACTIONS = {
    "don't": ("do", "n't"), "dont": ("do", "n't"), "doesn't": ("does", "n't"), "didn't": ("did", "n't"),
    "can't": ("can", "n't"), "cannot": ("can", "n't"), "won't": ("will", "n't"), "wouldn't": ("would", "n't"),
    "shouldn't": ("should", "n't"), "isn't": ("is", "n't"), "i'm": ("i", "am"), "i'd": ("i", "'d"),
    "i'll": ("i", "'ll"), "you'll": ("you", "'ll"), "let's": ("let", "us"), "it's": ("it", "'s"),
    "that's": ("that", "'s"), "there's": ("there", "'s"), "here's": ("here", "'s"), "what's": ("what", "'s"),
    "we'll": ("we", "'ll"), "you're": ("you", "'re"), "i've": ("i", "'ve"), "you've": ("you", "'ve"), "we've": ("we", "'ve"), "we'd": ("we", "'d"),
    "whatever's": ("whatever", "'s"), "which's": ("which", "'s"), "who's": ("who", "'s"),
}


@dataclass(frozen=True, slots=True)
class Token:
    """One word (or one multi-word preposition) with the character span it came from."""

    text: str  # normalised lower-case form ("in front of" for a multi-word preposition)
    start: int  # character offsets in the utterance
    end: int
    tags: tuple[str, ...]  # plausible tags, default first
    owner: str | None = None  # "juan" for the possessive "juan's"
    amount: float | None = None  # AMT tokens: robot widths ("a little" 0.5)


def _words(text: str, known_nouns: frozenset[str] = frozenset()) -> list[tuple[str, int, int]]:
    out: list[tuple[str, int, int]] = []
    for m in _WORD.finditer(text.lower()):
        w, s, e = m.group(0), m.start(), m.end()
        if w in _CONTRACTIONS:
            a, b = _CONTRACTIONS[w]
            out.append((a, s, s + len(a)))
            out.append((b, s + len(a), e))
        elif w.endswith("n't"):
            out.append((w[:-3], s, e - 3))
            out.append(("n't", e - 3, e))
        else:
            out.append((w, s, e))
    return rephrase(out, text, known_nouns)


def _guess(word: str, known_nouns: frozenset[str]) -> tuple[str, ...]:
    """Tags of a word the lexicon does not list: map vocabulary first, then suffix rules."""
    if word in known_nouns:
        return ("N",)
    if word.isdigit():
        return ("NUM",)
    if len(word) > 4 and word.endswith("ly"):
        return ("FIL",)
    if len(word) > 4 and word.endswith(("ize", "ise", "ify")):
        return ("V", "N")
    if len(word) > 4 and word.endswith("ed"):
        return ("A", "V")
    if len(word) > 4 and word.endswith(("ful", "ous", "ish", "able", "ible", "ive", "al")):
        return ("A", "N")
    return ("N",)


def _word_tags(word: str, known_nouns: frozenset[str]) -> tuple[str, ...]:
    if word in lx.AMBIGUOUS:
        tags = lx.AMBIGUOUS[word]
    elif word in lx.PREPOSITIONS:
        tags = (lx.PREPOSITIONS[word],)
    elif word in lx.PRONOUNS:
        tags = ("PRO",)
    elif word in lx.DETERMINERS:
        tags = ("DET",)
    elif word in lx.POSSESSIVES:
        tags = ("POSS",)
    elif word in lx.CONJUNCTIONS:
        tags = ("CC",)
    elif word in lx.NEGATIONS:
        tags = ("NEG",)
    elif word == "one":
        tags = ("N", "NUM")
    elif word in lx.NUMBERS or word in lx.ORDINALS:
        tags = ("NUM",)
    elif word in lx.VERBS:
        tags = ("V", "N") if word in known_nouns else ("V",)
    elif word in lx.FILLERS:
        tags = ("FIL",)
    elif word in lx.ADJECTIVES:
        tags = ("A", "N") if word in known_nouns else ("A",)
    elif word.endswith("'s") and len(word) > 2:
        tags = ("POSS",)
    elif lx.gerund_stem(word) is not None and word not in known_nouns:
        tags = ("V", "N")  # "…, going through the hall"; "the meeting room" (N after a determiner)
    else:
        return _guess(word, known_nouns)
    if word in known_nouns and "N" not in tags and tags[0] in ("V", "A", "NUM", "FIL") and word not in lx.FILLERS:
        tags = tags + ("N",)
    return tags


_MULTI: dict[tuple[str, ...], tuple[str, float | None]] = {
    **{k: ("AMT", v) for k, v in lx.AMOUNT_PHRASES.items()},
    **{k: (v, None) for k, v in lx.MULTIWORD_PREPOSITIONS.items()},
}
_MW_MAX = max(len(k) for k in _MULTI)


def tokenize(text: str, known_nouns: Iterable[str] = (), *, notes: bool = True) -> list[Token]:
    """Split an utterance into tagged tokens; multi-word prepositions become one token.

    ``known_nouns`` are words of the knowledge base's labels ("living", "dining"): they always
    get an N reading, so map names parse as nouns whatever their suffix. ``notes=False`` reads a
    verbless "bed in the spare room" as the noun phrase it is (an answer), not as a note to put it.
    """
    nouns = known_nouns if isinstance(known_nouns, frozenset) else frozenset(known_nouns)
    words = _words(text, nouns if notes else frozenset())
    out: list[Token] = []
    i = 0
    while i < len(words):
        w, s, e = words[i]
        if w in ".!?;":
            out.append(Token(w, s, e, ("END",)))
            i += 1
            continue
        for n in range(min(_MW_MAX, len(words) - i), 0, -1):
            key = tuple(x[0] for x in words[i:i + n])
            if key in _MULTI and not (out and out[-1].tags[0] in ("DET", "POSS") and key[0] in lx.DIRECTION_NOUNS):
                # ("the front of the counter" is a part of it, not "the" + "front of")
                tag, amount = _MULTI[key]
                out.append(Token(" ".join(key), s, words[i + n - 1][2], (tag,), amount=amount))
                i += n
                break
        else:
            owner = w[:-2] if w.endswith("'s") and w not in _CONTRACTIONS and len(w) > 2 else None
            tags = ("FIL",) if w in {"'s", "'d", "'ll", "'re", "'ve"} else _word_tags(w, nouns)
            out.append(Token(w, s, e, tags, owner if tags == ("POSS",) else None))
            i += 1
    return _imperative_guess(_modifiers_after_determiners(_particles_after_objects(out)), nouns)


_AFTER_DET = {"round": ("A",), "back": ("N",), "far": ("A",), "near": ("A",)}


def _modifiers_after_determiners(tokens: list[Token]) -> list[Token]:
    """Right after a determiner a word is no preposition: "the round table", "the back of the
    room", "the far end", "the near side"; and after "of", a determiner or a preposition that
    is no particle, no verb."""
    out = list(tokens)
    for k in range(1, len(out)):
        t, prev = out[k], out[k - 1]
        if t.text in _AFTER_DET and prev.tags[0] in ("DET", "POSS") and " " not in t.text:
            out[k] = Token(t.text, t.start, t.end, _AFTER_DET[t.text], t.owner, t.amount)
        elif "V" in t.tags and len(t.tags) > 1 and (prev.tags == ("OF",) or prev.tags[0] in ("DET", "POSS")
                                                    or (prev.tags[0] in ("Ps", "Pp", "Psp") and prev.text != "to")):
            # no verb right after "of", a determiner or a non-particle preposition: "a glass of water"
            out[k] = Token(t.text, t.start, t.end, tuple(x for x in t.tags if x != "V"), t.owner, t.amount)
    return out


def _particles_after_objects(tokens: list[Token]) -> list[Token]:
    """A word that is a particle by default and also a verb ("back") is only the particle right
    after a noun or pronoun: there it ends its verb's object (V NP Prt), it starts no sentence."""
    out = list(tokens)
    for k in range(1, len(out)):
        t, prev = out[k], out[k - 1]
        if ("V" in t.tags and t.tags[0] in ("Ppt", "Pspt") and prev.tags[0] in ("N", "PRO")
                and prev.text not in ("you", "u")):
            out[k] = Token(t.text, t.start, t.end, tuple(x for x in t.tags if x != "V"), t.owner, t.amount)
    return out


def _imperative_guess(tokens: list[Token], nouns: frozenset[str]) -> list[Token]:
    """Directives start with their verb: an unlisted first word ("Scoot to the kitchen") may be one."""
    out, first = list(tokens), True
    for k, t in enumerate(out):
        if t.tags == ("END",):
            first = True
            continue
        if t.tags[0] == "FIL" or t.text in lx.PRONOUNS:
            continue
        if first and "V" not in t.tags and t.text not in nouns and _is_unlisted(t.text):
            out[k] = Token(t.text, t.start, t.end, t.tags + ("V",), t.owner, t.amount)
        first = False
    return out


def _is_unlisted(word: str) -> bool:
    return not any(word in table for table in (lx.AMBIGUOUS, lx.PREPOSITIONS, lx.PRONOUNS, lx.DETERMINERS,
                                                lx.POSSESSIVES, lx.CONJUNCTIONS, lx.NEGATIONS, lx.NUMBERS,
                                                lx.ORDINALS, lx.VERBS, lx.FILLERS, lx.ADJECTIVES)) \
        and " " not in word and not word.isdigit()


def segments(tokens: Sequence[Token]) -> list[tuple[int, int]]:
    """Spans between sentence-final punctuation: instructions never cross them."""
    spans, start = [], 0
    for i, t in enumerate(tokens):
        if t.tags == ("END",):
            if i > start:
                spans.append((start, i))
            start = i + 1
    if start < len(tokens):
        spans.append((start, len(tokens)))
    return spans


def tag_assignments(tokens: Sequence[Token], limit: int = MAX_ASSIGNMENTS) -> list[tuple[str, ...]]:
    """Tag arrays for ``tokens``: the default array first, then by number of non-default tags."""
    ambiguous = [i for i, t in enumerate(tokens) if len(t.tags) > 1]
    base = [t.tags[0] for t in tokens]
    out = [tuple(base)]
    for k in range(1, len(ambiguous) + 1):
        for chosen in itertools.combinations(ambiguous, k):
            for alts in itertools.product(*(tokens[i].tags[1:] for i in chosen)):
                arr = list(base)
                for i, tag in zip(chosen, alts):
                    arr[i] = tag
                out.append(tuple(arr))
                if len(out) >= limit:
                    return out
    return out
