"""Parse-tree types for the directive grammar of Table 7.4 (seed §7.5.1; seed-spatial §5.3).

    S  → V (Ps | Pp)* NP          N' → (Det) A* N+          NP → N' Ps NP
    S  → V NP (Ps | Pp)* NP       NP → N'                   NP → NP and NP

Extensions, each needed by an utterance the seed quotes, and written down here:
  * a pronoun is an N' by itself ("me", "it": Table 9.2 tags PRP as NP₁) and a possessive
    determiner is a Det ("my room" = NP₂); a pronoun N' takes no PP of its own ("put it on the
    counter" is V NP P NP, never V [NP it on the counter]: a pronoun is already definite);
  * S → V NP P+ when the last P is a particle ("pick it up", "put it down", Table 10.3);
  * S → V P+ when the last P is a particle ("turn around", "go back");
  * S → V Prt NP P+ NP: the particle before the object ("put down the bottle on the desk");
    semantics keeps it only for "down"/"back";
  * an N' is maximal: it neither starts nor ends inside a run of nouns ("the coffee table" is
    never split into "the coffee" + "table");
  * NP → N' of NP, and "of" is in no S rule: it has its own tag (``OF``), not Ps. "The end of
    the table", "the side of the bed", "the middle of the room" name a region of the reference,
    one NP; "of" never relates a figure to a reference ("put the plate at [the end of the
    table]", not "put [the plate at the end] of [the table]"). Multi-word prepositions ending in
    "of" ("in front of", "out of") are single tokens and keep their P tags;
  * NP → N' with NP, likewise NP-internal only (tag ``WITH``): "the jar with the red lid", and
    object relatives rewritten by the tagger ("the shelf that the vase is on" → "the shelf with
    the vase").
Trees hold token indices only, so one parse of a tag array serves every utterance with it.
"""
from __future__ import annotations

from dataclasses import dataclass

NOUN_TAGS = frozenset({"N"})
PREMOD_TAGS = frozenset({"A", "NUM"})
DET_TAGS = frozenset({"DET", "POSS"})


PREP_TAGS = frozenset({"Ps", "Pp", "Psp", "Ppt", "Pspt"})
OF_TAG = "OF"  # NP-internal only: NP → N' of NP
WITH_TAG = "WITH"  # NP-internal only: NP → N' with NP ("the jar with the red lid")


def is_np_internal(tag: str) -> bool:
    """A preposition that may join an N' to an NP: a static one, "of" or "with"."""
    return tag == OF_TAG or tag == WITH_TAG or is_static(tag)


def is_prep(tag: str) -> bool:
    return tag in PREP_TAGS


def is_static(tag: str) -> bool:
    return is_prep(tag) and "s" in tag[1:]


def is_particle(tag: str) -> bool:
    return is_prep(tag) and "t" in tag[1:]


@dataclass(frozen=True, slots=True)
class NBar:
    """N' → (Det) A* N+, or a pronoun: tokens [start, end)."""

    start: int
    end: int


@dataclass(frozen=True, slots=True)
class NP:
    """A noun phrase: an N' (``head``) with an optional static PP (``prep`` + ``child``), or a
    conjunction of ``parts`` (then ``head`` is None)."""

    start: int
    end: int
    head: NBar | None = None
    prep: int | None = None  # token index of the static preposition
    child: "NP | None" = None
    parts: tuple["NP", ...] = ()

    def bracket(self, words: list[str]) -> str:
        """Bracketing in the seed's style, e.g. ``[NP [N' the table] [Ps by] [NP the kitchen]]``."""
        if self.parts:
            return "[NP " + " and ".join(p.bracket(words) for p in self.parts) + "]"
        head = " ".join(words[self.head.start:self.head.end])
        if self.child is None:
            return f"[NP {head}]"
        return f"[NP [N' {head}] [Ps {words[self.prep]}] {self.child.bracket(words)}]"


@dataclass(frozen=True, slots=True)
class Sentence:
    """S over tokens [start, end): the verb, its NP parameters in order, and root prepositions.

    ``preps`` are the root prepositions in order: before the NP (S → V P* NP), between the two
    NPs (S → V NP P* NP), or after the only NP when ``particle_end`` ("pick it up").
    """

    start: int
    end: int
    verb: int
    nps: tuple[NP, ...]
    preps: tuple[int, ...]
    particle_end: bool = False

    @property
    def length(self) -> int:
        return self.end - self.start

    @property
    def root_prep(self) -> int | None:
        """The preposition that relates the figure to the reference: the last root one."""
        return self.preps[-1] if self.preps else None

    def bracket(self, words: list[str]) -> str:
        parts = [f"[V {words[self.verb]}]"]
        p_text = [f"[P {words[p]}]" for p in self.preps]
        if len(self.nps) == 2:
            parts += [self.nps[0].bracket(words), *p_text, self.nps[1].bracket(words)]
        elif self.particle_end:
            parts += [self.nps[0].bracket(words), *p_text]
        else:
            parts += [*p_text, *(n.bracket(words) for n in self.nps)]
        return " ".join(parts)
