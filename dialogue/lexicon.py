"""Curated lexicon for spatial-language directives (seed-spatial §5.1; seed §7.2.1, §7.5.1, §9.1.1).

The seed used the Stanford tagger for base tags plus a hand-made preposition lexicon, and forked
the tag array wherever the domain lexicon disagreed ("Place" as N vs V). With no statistical
tagger installed from the package index with its model, this module is that domain lexicon, with
suffix rules (``pos_tagger``) for words it does not list.

Tag set (strings, so tag arrays are cheap hashable tuples for the memoised chart parser):
``V`` verb, ``N`` noun, ``A`` adjective, ``NUM`` number/ordinal (adjective-like), ``DET``
determiner, ``POSS`` possessive determiner (PRP$: "my"), ``PRO`` pronoun (PRP: "me", "it"),
``CC`` "and", ``NEG`` negation, ``FIL`` politeness/filler/non-spatial word, and prepositions
``P`` + flags: ``s`` static (Ps), ``p`` path (Pp), ``t`` particle (may end a sentence:
"pick it up"). "around" is ``Pspt``: static, path and particle at once.
"""
from __future__ import annotations

# Multi-word prepositions, longest first when matched (tokens are lower-case words).
MULTIWORD_PREPOSITIONS: dict[tuple[str, ...], str] = {
    ("to", "the", "left", "of"): "Psp",
    ("to", "the", "right", "of"): "Psp",
    ("on", "the", "left", "of"): "Psp",
    ("on", "the", "right", "of"): "Psp",
    ("in", "front", "of"): "Psp",
    ("on", "top", "of"): "Psp",
    ("in", "back", "of"): "Psp",
    ("on", "the", "other", "side", "of"): "Psp",
    ("out", "of"): "Pp",
    ("away", "from"): "Psp",
    ("far", "from"): "Psp",
    ("next", "to"): "Psp",
    ("close", "to"): "Psp",
    ("closer", "to"): "Psp",
    ("near", "to"): "Psp",
    ("inside", "of"): "Psp",
    ("outside", "of"): "Psp",
    ("off", "of"): "Psp",
    ("clear", "of"): "Psp",  # "keep clear of the chair" = away from it
    ("left", "of"): "Psp",
    ("right", "of"): "Psp",
    ("front", "of"): "Psp",
    ("in", "between"): "Psp",
    ("in", "line", "with"): "Psp",
    ("all", "the", "way", "around"): "Pspt",
    ("over", "to"): "Pp",
    ("up", "to"): "Pp",
    ("by", "way", "of"): "Pp",
}

# Multi-word verbs, read as their one-word sense ("let go of it" = "release it").
VERB_PHRASES: dict[tuple[str, ...], str] = {
    ("let", "go", "of"): "release", ("let", "go"): "release it", ("get", "hold", "of"): "grab",
    ("pick", "out"): "pick",
    ("take", "hold", "of"): "grab", ("grab", "hold", "of"): "grab", ("catch", "hold", "of"): "grab",
    # a reflexive object of a turn or a move says nothing more: "turn yourself around"
    ("turn", "yourself"): "turn", ("spin", "yourself"): "spin", ("move", "yourself"): "move",
    ("rotate", "yourself"): "rotate", ("swing", "yourself"): "swing",
    # requests in the first person: "can I have the remote" = "bring me the remote"
    ("can", "i", "have"): "bring me", ("could", "i", "have"): "bring me", ("may", "i", "have"): "bring me",
    ("can", "i", "get"): "bring me", ("could", "i", "get"): "bring me", ("can", "you", "get", "me"): "bring me",
    ("i", "'d", "like"): "bring me", ("i", "would", "like"): "bring me",
    # turns said by their amount
    ("face", "the", "other", "way"): "turn around", ("turn", "the", "other", "way"): "turn around",
    ("do", "a", "u", "turn"): "turn around", ("make", "a", "u", "turn"): "turn around",
    ("do", "a", "half", "turn"): "turn around", ("turn", "half", "way", "round"): "turn around",
    ("turn", "halfway", "round"): "turn around", ("about", "face"): "turn around", ("about", "turn"): "turn around", ("turn", "back"): "turn around",
    ("a", "quarter", "turn"): "", ("a", "quarter", "of", "a", "turn"): "",
    # openers that ask nothing themselves
    ("when", "you", "get", "a", "chance"): "", ("if", "you", "get", "a", "chance"): "",
    ("when", "you", "have", "a", "moment"): "", ("if", "you", "have", "a", "moment"): "",
    ("if", "you", "do", "n't", "mind"): "", ("if", "you", "would"): "", ("if", "you", "could"): "",
    ("if", "you", "can"): "", ("when", "you", "can"): "", ("if", "possible"): "",
    # reflexive idioms of going and waiting somewhere: "park yourself at the foot of my bed"
    ("park", "yourself"): "go", ("plant", "yourself"): "go", ("put", "yourself"): "go",
    ("position", "yourself"): "go", ("station", "yourself"): "go", ("get", "yourself"): "go",
}

# Single-word prepositions: tag (flags s/p/t).
PREPOSITIONS: dict[str, str] = {
    "to": "Pp", "into": "Pp", "onto": "Pp", "toward": "Pp", "towards": "Pp", "through": "Pp",
    "thru": "Pp", "throughout": "Pp", "across": "Pp", "along": "Pp", "alongside": "Psp", "past": "Pp",
    "via": "Pp", "from": "Psp", "in": "Psp", "on": "Psp", "upon": "Psp", "at": "Psp", "near": "Psp",
    "nearby": "Psp", "by": "Psp", "beside": "Psp", "besides": "Psp", "between": "Psp", "behind": "Psp",
    "inside": "Psp", "within": "Psp", "outside": "Psp", "of": "OF", "with": "WITH", "around": "Pspt", "round": "Pspt",
    "up": "Ppt", "down": "Ppt", "back": "Ppt", "away": "Ppt", "over": "Pspt", "off": "Pspt",
    "out": "Ppt", "forward": "Ppt", "forwards": "Ppt", "backward": "Ppt", "backwards": "Ppt",
    "under": "Psp", "underneath": "Psp", "beneath": "Psp", "below": "Psp", "above": "Psp",
    "against": "Psp", "beyond": "Pp", "toward's": "Pp", "nearest to": "Ps",
}

# Verbs the robot knows (its training vocabulary is wider than this; unknown verbs get suffix rules).
VERBS: frozenset[str] = frozenset("""
go walk move head travel come get enter leave exit stand wait stay keep stop relocate roll drive run
step return approach visit turn face look rotate spin put place set take bring carry fetch give hand
deliver pick grab lift grasp hold drop release toss throw remove lay need want find wash follow
pass proceed navigate hurry reach retrieve collect transfer drag push pull avoid remain sit
park position situate deposit store shift slide rest drop dump hang pour hide clean show let
thank see watch check meet join cross circle pack unload load milk wander detour pop stick plonk
gather
""".split())

# Words that are nouns by default but also verbs in the domain lexicon (fork both, §9.1.1 step 1),
# and verbs that are also nouns. Each entry lists the tags in default-first order.
AMBIGUOUS: dict[str, tuple[str, ...]] = {
    "place": ("N", "V"), "head": ("V", "N"), "set": ("V", "N"), "stand": ("V", "N"),
    "can": ("FIL", "N"), "back": ("Ppt", "V"), "left": ("N", "A"), "right": ("N", "A"),
    "drink": ("N", "V"), "water": ("N", "V"), "book": ("N", "V"), "step": ("V", "N"),
    "turn": ("V", "N"), "face": ("V", "N"), "hold": ("V", "N"), "wait": ("V", "N"),
    "milk": ("N", "V"), "light": ("N", "V"), "watch": ("V", "N"), "check": ("V", "N"),
    "clean": ("V", "A"), "close": ("A", "V"), "pass": ("V", "N"), "rest": ("N", "V"),
    "run": ("V", "N"), "park": ("V", "N"), "store": ("V", "N"), "dump": ("V", "N"),
    "this": ("DET", "PRO"), "that": ("DET", "PRO", "FIL"), "her": ("POSS", "PRO"),
    "front": ("N", "A"), "top": ("N", "A"), "side": ("N",), "cross": ("V", "N"),
    "middle": ("N", "A"), "center": ("N", "A"), "centre": ("N", "A"),  # "the middle of the table"
    "plant": ("N", "V"), "pen": ("N", "V"), "counter": ("N",), "position": ("V", "N"),
    "lay": ("V",), "circle": ("V", "N"), "shift": ("V", "N"), "pack": ("V", "N"), "show": ("V", "N"),
    "medicine": ("N",), "slide": ("V", "N"), "drop": ("V", "N"), "hand": ("V", "N"),
    "move": ("V", "N"), "leave": ("V",), "table": ("N",), "over": ("Pspt", "FIL"),
    "please": ("V", "FIL"), "pr2": ("N",),  # Table 9.2 tags "PR2" N and "please" V
}

DETERMINERS: frozenset[str] = frozenset(
    "the a an these those some any each every another either both all".split())
# Quantifying determiners: how many referents the NP names (0 = all that fit).
QUANTIFIERS: dict[str, int] = {"both": 2, "all": 0, "every": 0, "each": 0}
POSSESSIVES: frozenset[str] = frozenset("my your his our their its mine".split())
# Pronouns: (anaphor class, gender). Classes: object, person, speaker, robot, place, here.
PRONOUNS: dict[str, tuple[str, str | None]] = {
    "it": ("object", None), "itself": ("object", None), "this": ("object", None),
    "that": ("object", None), "them": ("object", None), "they": ("object", None),
    "him": ("person", "male"), "he": ("person", "male"), "himself": ("person", "male"),
    "her": ("person", "female"), "she": ("person", "female"), "herself": ("person", "female"),
    "me": ("speaker", None), "i": ("speaker", None), "myself": ("speaker", None), "us": ("speaker", None),
    "you": ("robot", None), "yourself": ("robot", None), "u": ("robot", None),
    "here": ("here", None), "there": ("place", None),
}
CONJUNCTIONS: frozenset[str] = frozenset({"and", "&"})
NEGATIONS: frozenset[str] = frozenset({"not", "never", "n't", "dont"})
NUMBERS: dict[str, int] = {
    "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8,
    "nine": 9, "ten": 10,
}
ORDINALS: dict[str, int] = {
    "first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5, "sixth": 6, "last": -1,
    "1st": 1, "2nd": 2, "3rd": 3, "4th": 4, "5th": 5,
}
# Politeness, fillers, modal and other non-spatial words: never part of a parse.
FILLERS: frozenset[str] = frozenset("""
pls thanks thankyou kindly could would will shall should may might must can cannot
robot bandit hey hi hello ok okay now then also just maybe perhaps so if when while as
ahead again too very really quite well oh um uh er like go-ahead sure yes yeah yep no nope but
be is are am was were been being do does did have has had 'd 'll 're 've 's great nice good
for about what which who how why where soon later right-now quickly slowly carefully
gently first-of-all finally lastly afterwards after before until once already
""".split()) - {"first"}
# Adjectives the grounding uses as filters; unknown adjectives come from suffix rules.
ADJECTIVES: frozenset[str] = frozenset("""
blue red green pink yellow white black brown orange purple grey gray silver big small large little
tall short round square empty full open closed dirty clean new old other same whole entire main
central north south east west northern southern eastern western upper lower middle nearest
closest farthest furthest near far guest master living dining coffee kitchen
""".split()) - {"living", "dining", "coffee", "kitchen", "near"}
# Amount phrases, merged into one AMT token; they may sit between a verb and its preposition
# ("move a little away from the wall") and mark feedback ("a little more to the left").
AMOUNT_PHRASES: dict[tuple[str, ...], float] = {
    ("a", "little", "bit", "more"): 0.5, ("a", "little", "more"): 0.5, ("a", "bit", "more"): 0.5,
    ("a", "little", "bit"): 0.5, ("a", "little"): 0.5, ("a", "bit"): 0.5, ("a", "tad"): 0.3,
    ("a", "lot", "more"): 2.0, ("a", "lot"): 2.0, ("little", "bit"): 0.5, ("slightly",): 0.5,
    ("bit", "more"): 0.5, ("more",): 1.0, ("further",): 1.0, ("farther",): 1.0, ("much", "more"): 2.0,
    ("way", "more"): 2.0, ("even", "more"): 1.0,
}
# Generic nouns that match any entity of a kind (seed §9.4 "the object close to Juan").
GENERIC_NOUNS: dict[str, str] = {
    "object": "mobile", "thing": "mobile", "item": "mobile", "stuff": "mobile", "one": "*",
    "room": "room", "place": "*", "area": "*", "spot": "*", "person": "person", "guy": "person",
    "man": "person", "woman": "person", "lady": "person", "furniture": "static",
}
# Spatial nouns that name a side of a reference rather than an entity (Table 10.5 note).
DIRECTION_NOUNS: dict[str, str] = {"left": "left_of", "right": "right_of", "front": "in_front_of",
                                   "back": "behind", "behind": "behind", "middle": "at",
                                   "center": "at", "centre": "at", "side": "near", "edge": "near",
                                   "corner": "near", "end": "near", "foot": "near", "head": "near",
                                   "top": "on", "shelf": "on", "surface": "on", "part": "near",
                                   "half": "near", "bit": "near", "seat": "on", "cushion": "on",
                                   "arm": "near", "drawer": "in"}
# Static relation (DESIGN.md name) a preposition expresses inside an NP ("the cup on the table").
STATIC_SSR: dict[str, str] = {
    "in": "in", "inside": "in", "inside of": "in", "within": "in", "into": "in",
    "on": "on", "upon": "on", "on top of": "on", "onto": "on", "over": "on", "above": "on",
    "at": "at", "by": "near", "near": "near", "near to": "near", "nearby": "near", "next to": "near",
    "beside": "near", "besides": "near", "close to": "near", "closer to": "near", "alongside": "near",
    "against": "near", "around": "near", "under": "near", "underneath": "near", "beneath": "near",
    "below": "near", "from": "near", "of": "near", "in line with": "near", "with": "near", "nearest to": "near",
    "away from": "away_from", "far from": "away_from", "clear of": "away_from",
    # inside a noun phrase a source names where the thing is now: "the jug off the sideboard"
    "off": "near", "off of": "near", "out of": "near",
    "outside": "out", "outside of": "out",
    "between": "between", "in between": "between", "behind": "behind", "in back of": "behind",
    "in front of": "in_front_of", "front of": "in_front_of",
    "to the left of": "left_of", "on the left of": "left_of", "left of": "left_of",
    "to the right of": "right_of", "on the right of": "right_of", "right of": "right_of",
    "on the other side of": "behind",
}
# Spelling and elliptical variants of one root preposition, folded into one Naive Bayes observation
# (seed §7.2.3 observation 5 is "the preposition used"): "towards"/"toward", "thru"/"through",
# "left of"/"on the left of"/"to the left of", "go over to"/"go up to" = "go to". Only the observation
# folds; the tokens keep their surface text. Synonyms that are different words ("by", "next to",
# "beside") stay apart: the model learns them.
PREPOSITION_VARIANTS: dict[str, str] = {
    "towards": "toward", "toward's": "toward", "thru": "through", "round": "around",
    "all the way around": "around", "forwards": "forward", "backwards": "backward",
    "over to": "to", "up to": "to",
    "left of": "to the left of", "on the left of": "to the left of",
    "right of": "to the right of", "on the right of": "to the right of",
    "front of": "in front of", "inside of": "inside", "outside of": "outside", "off of": "off",
    "near to": "near", "in between": "between", "clear of": "away from",
}


def gerund_stem(word: str) -> str | None:
    """The known verb a gerund comes from ("going" → "go", "putting" → "put", "taking" →
    "take"), else None: "go to the kitchen, going through the hall"."""
    if not word.endswith("ing") or len(word) < 5:
        return None
    stem = word[:-3]
    for cand in (stem, stem + "e", stem[:-1] if len(stem) > 2 and stem[-1] == stem[-2] else ""):
        if cand and cand in VERBS:
            return cand
    return None


def past_stem(word: str) -> str | None:
    """The known verb a regular past form comes from ("picked" → "pick", "placed" → "place",
    "dropped" → "drop"): "once you have picked up the remote, …"."""
    if not word.endswith("ed") or len(word) < 5:
        return None
    stem = word[:-2]
    for cand in (stem, word[:-1], stem[:-1] if len(stem) > 2 and stem[-1] == stem[-2] else ""):
        if cand and cand in VERBS:
            return cand
    return None


COLORS: frozenset[str] = frozenset(
    "blue red green pink yellow white black brown orange purple grey gray silver".split())
WALL_NOUNS: frozenset[str] = frozenset({"wall", "walls"})
