"""Synonyms of rooms, furniture and objects (``data/synonyms.toml``, sources cited there).

A word the map does not use is read as the map's word for the same thing: "settee" is the couch,
"telly" the tv, "kitchenette" the kitchen, "tablets" the medicine. Only unknown words are mapped:
a word any map entity is named by means that entity, never its synonym's. A word with no group,
or whose group has no word on this map, stays as it is, and grounding then asks about it.
"""
from __future__ import annotations

import tomllib
from functools import lru_cache
from pathlib import Path

from dialogue.kb import KnowledgeBase

DATA = Path(__file__).with_name("data") / "synonyms.toml"
TYPES = ("room", "furniture", "object")
MIN_SUPPORT = 2  # a verb seen fewer times in training is read as its group's common verb


@lru_cache(maxsize=1)
def groups() -> dict[str, tuple[tuple[str, str, tuple[str, ...]], ...]]:
    """word -> the groups it belongs to, as (type, sense, words in order of preference)."""
    with DATA.open("rb") as f:
        doc = tomllib.load(f)
    out: dict[str, list[tuple[str, str, tuple[str, ...]]]] = {}
    for kind in TYPES:
        for g in doc.get(kind, ()):
            words = tuple(w.lower() for w in g["words"])
            for w in words:
                out.setdefault(w, []).append((kind, g["sense"], words))
    return {w: tuple(gs) for w, gs in out.items()}


@lru_cache(maxsize=1)
def verb_groups() -> dict[str, tuple[tuple[str, tuple[str, ...]], ...]]:
    """verb -> its groups, as (frame, words in order of preference): frame "object" or "path"."""
    with DATA.open("rb") as f:
        doc = tomllib.load(f)
    out: dict[str, list[tuple[str, tuple[str, ...]]]] = {}
    for g in doc.get("verb", ()):
        words = tuple(w.lower() for w in g["words"])
        for w in words:
            out.setdefault(w, []).append((g["frame"], words))
    return {w: tuple(gs) for w, gs in out.items()}


def map_verb(verb: str, frame: str, support) -> str | None:
    """The common verb for a verb training has (almost) never seen, in this frame ("object": a noun
    phrase follows; "path": a preposition follows), else None. ``support(verb)`` counts training
    examples of a verb."""
    if support(verb) >= MIN_SUPPORT:
        return None
    for f, words in verb_groups().get(verb, ()):
        if f == frame:
            best = max(words, key=support)
            if best != verb and support(best) >= MIN_SUPPORT:
                return best
    return None


def in_lexicon(phrase: str) -> bool:
    """Whether the phrase (or its singular) is a word of some group: a cheap test before lookups."""
    table = groups()
    if phrase in table:
        return True
    head = phrase.rsplit(" ", 1)
    sing, plural = split_plural(head[-1])
    return plural and (" ".join(head[:-1] + [sing]) in table)


def first_words() -> frozenset[str]:
    """First words of the lexicon's phrases, and plural forms of one-word entries ("tablets")."""
    firsts = {p.split()[0] for p in groups()}
    return frozenset(firsts | {_plural(w) for w in firsts})


def known_words() -> frozenset[str]:
    """Every single word of the lexicon ("settee", "telly", "washbasin")."""
    return frozenset(w for phrase in groups() for w in phrase.split())


def split_plural(word: str) -> tuple[str, bool]:
    """("tablet", True) for "tablets"; plural-insensitive lookup needs only the singular."""
    w = word.lower()
    if len(w) > 4 and w.endswith("ies"):
        return w[:-3] + "y", True
    if len(w) > 4 and w.endswith(("ches", "shes", "sses", "xes")):
        return w[:-2], True
    if len(w) > 3 and w.endswith("s") and not w.endswith(("ss", "us")):
        return w[:-1], True
    return w, False


def _plural(phrase: str) -> str:
    head = phrase.split()[-1]
    if head.endswith("s"):
        return phrase
    if head.endswith(("ch", "sh", "x")):
        return phrase + "es"
    if head.endswith("y") and head[-2:-1] not in "aeiou":
        return phrase[:-1] + "ies"
    return phrase + "s"


def map_word(phrase: str, kb: KnowledgeBase, vocab: frozenset[str]) -> str | None:
    """The map's word for ``phrase`` when the map does not use ``phrase`` itself, else None."""
    if kb.lookup(phrase):
        return None  # the map's own word (a word used only inside a longer name, "rubbish bin", is not)
    table = groups()
    found = table.get(phrase)
    plural = False
    if found is None:
        words = phrase.split()
        sing, plural = split_plural(words[-1])
        found = table.get(" ".join(words[:-1] + [sing])) if plural else None
        if found is None:
            return None
    for kind, _sense, words in found:
        # the group's words the map uses; the most specific (fewest entities) wins, then group order:
        # "tumbler" is the water glass, not also the reading glasses that "glass" would match
        on_map = [(len(ids), n, w) for n, w in enumerate(words)
                  if w != phrase and _has_kind(kb, ids := _lookup(kb, w), _KIND[kind])]
        if on_map:
            w = min(on_map)[2]
            return _plural(w) if plural and not split_plural(w)[1] else w
    return None


_KIND = {"room": "room", "furniture": "static", "object": "mobile"}
# Plural-only nouns: "glasses" (spectacles) must not find two drinking glasses through "glass".
PLURALIA_TANTUM = frozenset("glasses spectacles specs eyeglasses scissors trousers pants jeans tongs pliers "
                            "binoculars headphones slippers shorts tweezers".split())


def _lookup(kb: KnowledgeBase, word: str) -> tuple[str, ...]:
    ids = kb.lookup(word)
    if word.split()[-1] in PLURALIA_TANTUM:
        ids = tuple(g for g in ids if _named(kb, g, word))
    return ids


def _named(kb: KnowledgeBase, gid: str, word: str) -> bool:
    try:
        info = kb.entity(gid)
    except KeyError:
        return False
    return word in info.names or info.type == word


def _has_kind(kb: KnowledgeBase, ids, kind: str) -> bool:
    for gid in ids:
        try:
            if kb.entity(gid).kind == kind:
                return True
        except KeyError:
            continue
    return False
