"""Tokens and ambiguity-keeping part-of-speech tags (seed-spatial §5.1, §9.1 step 1).

Every token carries all plausible tags, default first ("place" → N, V). ``tag_assignments``
expands them into the tag arrays the seed's sequence extraction iterates over, ordered by the
number of non-default choices and capped (the seed saw 1–4 arrays per input in practice).
Unknown words never fail: suffix rules guess a tag, else noun.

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

MAX_ASSIGNMENTS = 32  # tag arrays considered per segment (seed: "typically only 1-4")

_WORD = re.compile(r"[a-z0-9]+(?:'[a-z]+)?|&|[.!?;]")
_CONTRACTIONS = {
    "don't": ("do", "n't"), "dont": ("do", "n't"), "doesn't": ("does", "n't"), "didn't": ("did", "n't"),
    "can't": ("can", "n't"), "cannot": ("can", "n't"), "won't": ("will", "n't"), "wouldn't": ("would", "n't"),
    "shouldn't": ("should", "n't"), "isn't": ("is", "n't"), "i'm": ("i", "am"), "i'd": ("i", "'d"),
    "i'll": ("i", "'ll"), "you'll": ("you", "'ll"), "let's": ("let", "us"), "it's": ("it", "'s"),
    "that's": ("that", "'s"), "there's": ("there", "'s"), "here's": ("here", "'s"), "what's": ("what", "'s"),
    "we'll": ("we", "'ll"), "you're": ("you", "'re"), "i've": ("i", "'ve"), "we'd": ("we", "'d"),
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


def _words(text: str) -> list[tuple[str, int, int]]:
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
    # "the right-hand side" is "the right side": "hand" here is no noun (nor the verb "hand").
    out = [x for k, x in enumerate(out)
           if not (x[0] == "hand" and 0 < k < len(out) - 1 and out[k - 1][0] in ("left", "right")
                   and out[k + 1][0] in ("side", "end", "corner", "edge"))]
    out = _dislocated(out, text)
    return _quantifiers(_relatives(_intensifiers(_angles(_ellipsis(_verb_phrases(_wanted_done(out)))))))


_DONE = frozenset({"brought", "taken", "put", "moved", "carried", "placed", "set", "left"})
_WANT = (("i", "'d", "like"), ("i", "would", "like"), ("i", "want"), ("i", "need"), ("we", "need"),
         ("she", "wants"), ("he", "wants"), ("mum", "wants"), ("dad", "wants"))


def _wanted_done(words: list[_Word]) -> list[_Word]:
    """"I'd like the bottle brought to the dining table" = "take the bottle to the dining table"."""
    w = [x[0] for x in words]
    for k in range(len(w)):
        for phrase in _WANT:
            n = len(phrase)
            if tuple(w[k:k + n]) != phrase:
                continue
            j = next((j for j in range(k + n + 1, len(w) - 1) if w[j] in _DONE and _is_p(w[j + 1])), None)
            if j is None:
                return words
            a, b = words[k][1], words[k + n - 1][2]
            return words[:k] + [("take", a, b)] + words[k + n:j] + words[j + 1:]
    return words


def _dislocated(words: list[_Word], text: str) -> list[_Word]:
    """"The mug that's in the study, bring it to me": a noun phrase said first and taken up by
    "it" later is read in the pronoun's place ("bring the mug that's in the study to me")."""
    comma = text.find(",")
    if comma < 0:
        return words
    head = [x for x in words if x[2] <= comma]
    rest = words[len(head):]
    if len(head) < 2 or head[0][0] not in lx.DETERMINERS | lx.POSSESSIVES or not rest:
        return words
    if any(w in lx.VERBS and w not in ("left", "set") for w, _, _ in head):
        return words
    k = next((i for i, x in enumerate(rest) if x[0] in ("it", "them") and i > 0), None)
    if k is None:
        return words
    return rest[:k] + head + rest[k + 1:]


def _ellipsis(words: list[_Word]) -> list[_Word]:
    """"go to the living room and then to the bedroom", "grab the brush, then the slippers": a
    goal with no verb of its own after "then" repeats the last verb (and its "to"), said where
    "then" ends."""
    out: list[_Word] = []
    verb: _Word | None = None
    path: _Word | None = None  # the path preposition right after that verb ("go to")
    for k, x in enumerate(words):
        out.append(x)
        if x[0] in lx.VERBS:
            verb = x
            nxt = words[k + 1][0] if k + 1 < len(words) else ""
            path = words[k + 1] if nxt in ("to", "into", "onto", "towards", "toward") else None
        nxt = words[k + 1][0] if k + 1 < len(words) else ""
        if x[0] == "then" and verb is not None and nxt in ("to", "into", "onto", "over", "back"):
            out.append((verb[0], x[2], x[2]))
        elif x[0] == "then" and verb is not None and (nxt in lx.DETERMINERS or nxt in lx.POSSESSIVES):
            # "grab the hairbrush, then the slippers"; "go to the bathroom, then the kitchen"
            out.append((verb[0], x[2], x[2]))
            if path is not None:
                out.append((path[0], x[2], x[2]))
    return out


_INTENSIFIERS = frozenset({"well", "just", "directly", "straight", "exactly", "right", "immediately", "safely"})


def _intensifiers(words: list[_Word]) -> list[_Word]:
    """Degree words in front of a preposition say nothing the grammar reads: "well clear of",
    "right next to", "just by", "straight to". "Right" after a verb is a direction ("turn right
    into the hall") and stays."""
    out: list[_Word] = []
    for k, x in enumerate(words):
        nxt = words[k + 1][0] if k + 1 < len(words) else ""
        prev = out[-1][0] if out else ""
        if x[0] in _INTENSIFIERS and (_is_p(nxt) or nxt == "clear") and nxt not in ("of",) \
                and not (x[0] == "right" and (prev in lx.VERBS or prev in lx.AMBIGUOUS or prev in ("the", "your", "my"))):
            continue
        out.append(x)
    return out


def _quantifiers(words: list[_Word]) -> list[_Word]:
    """"all (of) the books", "both of the cups": the quantifier is the NP's determiner."""
    out: list[_Word] = []
    for k, x in enumerate(words):
        if k + 1 < len(words) and words[k + 1][0] == "way":  # "all the way around"
            out.append(x)
            continue
        if out and x[0] in ("the", "of", "my", "your", "these", "those") and out[-1][0] in lx.QUANTIFIERS:
            continue
        if len(out) > 1 and x[0] in ("the", "my", "your") and out[-1][0] == "of" and out[-2][0] in lx.QUANTIFIERS:
            out.pop()
            continue
        out.append(x)
    return out


_Word = tuple[str, int, int]


def _verb_phrases(words: list[_Word]) -> list[_Word]:
    """Multi-word verbs the grammar has no rule for become their sense: "let go of" is "release"
    (its object follows), "let go" alone "release it", "can I have" "bring me"."""
    out: list[_Word] = []
    k = 0
    while k < len(words):
        for phrase, verb in lx.VERB_PHRASES.items():
            n = len(phrase)
            if tuple(w for w, _, _ in words[k:k + n]) == phrase:
                a, b = words[k][1], words[k + n - 1][2]
                out.extend((v, a, b) for v in verb.split())
                k += n
                break
        else:
            out.append(words[k])
            k += 1
    return out


def _angles(words: list[_Word]) -> list[_Word]:
    """"turn (right) (by) 90 degrees": the angle is the turn the direction already names (a right
    or left turn is a quarter turn); "180 degrees" is turning around. Other angles are dropped."""
    out: list[_Word] = []
    for k, x in enumerate(words):
        if x[0] in ("degrees", "degree", "deg"):
            continue
        nxt = words[k + 1][0] if k + 1 < len(words) else ""
        after = words[k + 2][0] if k + 2 < len(words) else ""
        if nxt in ("degrees", "degree", "deg") and (x[0].isdigit() or x[0] in lx.NUMBERS):
            if x[0] in ("180", "one-eighty"):
                out.append(("around", x[1], words[k + 1][2]))
            continue
        if x[0] == "by" and (nxt.isdigit() or nxt in lx.NUMBERS) and after in ("degrees", "degree", "deg"):
            continue
        out.append(x)
    return out


_COPULA = frozenset({"is", "are", "'s", "sits", "stands", "lies", "was"})
_RELATIVE = frozenset({"that", "which", "who"})
_LEFT_VERBS = frozenset({"left", "put", "placed", "set", "dropped", "keeps", "keep", "kept", "stored", "leaves",
                         "puts", "hid", "hides"})
_HOLDING = frozenset({"holding", "having", "carrying", "containing", "supporting", "bearing"})
_PARTICIPLES = frozenset({"sitting", "lying", "standing", "resting", "placed", "located", "kept",
                          "sat", "stored", "laying", "hanging", "waiting"})


def _is_p(word: str) -> bool:
    return word != "of" and (word in lx.PREPOSITIONS or any(k[0] == word for k in lx.MULTIWORD_PREPOSITIONS))


def _relatives(words: list[_Word]) -> list[_Word]:
    """Relative clauses and reduced relatives that restrict a noun, as the PP the grammar reads:
    "the magazine sitting on the sofa" / "the one that's by the window" → "the magazine on the
    sofa" / "the one by the window"; "the shelf (that) the vase is on" → "the shelf with the
    vase" (what the vase is on; ``with`` is NP-internal, ``dialogue.grounding``)."""
    w = [x[0] for x in words]
    out: list[_Word] = []
    k = 0
    while k < len(words):
        x = words[k]
        prev = w[k - 1] if k > 0 else ""
        noun_before = bool(prev) and prev not in lx.VERBS and prev not in lx.PREPOSITIONS \
            and prev not in lx.DETERMINERS and prev not in lx.FILLERS and prev not in ("you", "i", "me")
        nxt = w[k + 1] if k + 1 < len(w) else ""
        # "that is by", "which are on", "that's near"
        if x[0] in _RELATIVE and noun_before and nxt in _COPULA and k + 2 < len(w) and _is_p(w[k + 2]):
            k += 2
            continue
        if x[0] in _RELATIVE and noun_before and nxt in _COPULA and k + 2 < len(w) and w[k + 2] in ("nearest", "closest"):
            to = k + 3 < len(w) and w[k + 3] == "to"
            out.append(("nearest to", words[k + 2][1], words[k + 3 if to else k + 2][2]))  # "that's closest to"
            k += 4 if to else 3
            continue
        if x[0] == "whatever" and nxt in _COPULA:  # "bring me whatever is on the armchair"
            out.extend([("the", x[1], x[1]), ("thing", x[1], x[2])])
            k += 2
            continue
        if x[0] in _RELATIVE and noun_before and nxt in _COPULA and k + 3 < len(w) and w[k + 2] in _PARTICIPLES \
                and _is_p(w[k + 3]):
            k += 3
            continue
        # "sitting on", "that is sitting on"
        if x[0] in _PARTICIPLES and k > 0 and (noun_before or prev in _COPULA) and _is_p(nxt) \
                and not (prev in lx.PRONOUNS and prev not in ("one",)):
            k += 1
            continue
        if x[0] in _COPULA and prev in _RELATIVE and nxt in _PARTICIPLES:
            k += 1
            continue
        # "the nightstand nearest (to) the wardrobe": a superlative relation (``dialogue.grounding``)
        if x[0] in ("nearest", "closest") and noun_before and nxt not in ("one",):
            out.append(("nearest to", x[1], words[k + 1][2] if nxt == "to" else x[2]))
            k += 2 if nxt == "to" else 1
            continue
        # "the one holding the cup", "the shelf carrying the vase": "with"
        if x[0] in _HOLDING and noun_before:
            out.append(("with", x[1], x[2]))
            k += 1
            continue
        # "the jar that has the red lid", "the side table that has the cup on it": "with"
        if x[0] in _RELATIVE and noun_before and nxt in ("has", "have", "holds", "carries") and k + 2 < len(w):
            out.append(("with", x[1], words[k + 1][2]))
            j = k + 2
            while j < len(w) and not (_is_p(w[j]) and j + 1 < len(w) and w[j + 1] in ("it", "them")):
                if w[j] in lx.VERBS or w[j] in ".!?;" or w[j] in lx.CONJUNCTIONS:
                    break
                out.append(words[j])
                j += 1
            if j + 1 < len(w) and _is_p(w[j]) and w[j + 1] in ("it", "them"):
                j += 2  # "… on it"
            k = j
            continue
        # "the cup (that) my daughter left on the coffee table": the place it was left is where it is
        start2 = k + 1 if x[0] in _RELATIVE else k
        if noun_before and start2 < len(w) and w[start2] in ("the", "my", "a", "your", "his", "her", "our", "i", "you",
                                                             "she", "he", "we", "they"):
            j = start2 + (1 if w[start2] in ("i", "you", "she", "he", "we", "they") else 2)
            while j < len(w) and j < start2 + 4 and w[j] not in _LEFT_VERBS and not _is_p(w[j]):
                j += 1
            if j + 1 < len(w) and w[j] in _LEFT_VERBS and _is_p(w[j + 1]) and w[j + 1] not in ("to", "into", "onto"):
                k = j + 1
                continue
        # "the cabinet with the tablets on it": the "on it" only repeats the "with"
        if x[0] in ("on", "in") and nxt in ("it", "them") and "with" in [y[0] for y in out[-5:]]:
            k += 2
            continue
        # object relative: "(that) the vase is on" closing the noun phrase
        start = k + 1 if x[0] in _RELATIVE else k
        if start < len(w) and w[start] in ("the", "my", "a", "your") and noun_before:
            j = start + 1
            while j < len(w) and j < start + 5 and w[j] not in _COPULA and not _is_p(w[j]) and w[j] not in lx.VERBS:
                j += 1
            if j + 1 < len(w) and w[j] in _COPULA and _is_p(w[j + 1]) and w[j + 1] not in ("to", "into", "onto") \
                    and (j + 2 >= len(w) or _is_p(w[j + 2]) or w[j + 2] in lx.CONJUNCTIONS
                         or w[j + 2] in ".!?;," or w[j + 2] in lx.FILLERS):
                out.append(("with", x[1], x[2]))
                out.extend(words[start:j])
                k = j + 2
                continue
        out.append(x)
        k += 1
    return out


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


def tokenize(text: str, known_nouns: Iterable[str] = ()) -> list[Token]:
    """Split an utterance into tagged tokens; multi-word prepositions become one token.

    ``known_nouns`` are words of the knowledge base's labels ("living", "dining"): they always
    get an N reading, so map names parse as nouns whatever their suffix.
    """
    nouns = known_nouns if isinstance(known_nouns, frozenset) else frozenset(known_nouns)
    words = _words(text)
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
