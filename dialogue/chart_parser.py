"""Chart parser for the Table 7.4 grammar: every parse of every span (seed §7.5.1, §9.1 step 2).

``parse(tags)`` depends on the tag array only, so it is memoised on it: the fork of tag arrays in
§9.1 step 1 and repeated utterances reuse charts. For each start index the chart lists the
sentences (S) beginning there, longest first, as the sequence extractor wants them. Span length
and trees per span are capped (``MAX_SPAN``, ``MAX_TREES``) so "and"-chains and 2,000-word input
stay polynomial: each NP start is expanded once (memo), to at most ``MAX_SPAN`` tokens.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from dialogue.grammar import DET_TAGS, NOUN_TAGS, NP, PREMOD_TAGS, NBar, Sentence, is_np_internal, is_particle, is_prep

MAX_SPAN = 30  # tokens in one sentence
MAX_TREES = 6  # parses kept per (symbol, span)
MAX_SENTENCES_PER_START = 24


@dataclass(frozen=True, slots=True)
class Chart:
    """Parse results for one tag array."""

    n: int
    nbar_end: tuple[int | None, ...]  # N' span starting at i ends here (maximal N'), if any
    sentences: tuple[tuple[Sentence, ...], ...]  # per start index, longest first


class _Builder:
    def __init__(self, tags: tuple[str, ...]) -> None:
        self.tags = tags
        self.n = len(tags)
        self.nbar = tuple(self._nbar_end(i) for i in range(self.n))
        self.memo: dict[int, dict[int, list[NP]]] = {}

    def _nbar_end(self, i: int) -> int | None:
        tags, n = self.tags, self.n
        t = tags[i]
        if t == "PRO":
            return i + 1
        prev = tags[i - 1] if i > 0 else None
        if t not in DET_TAGS and prev is not None and (prev in NOUN_TAGS or prev in PREMOD_TAGS or prev in DET_TAGS):
            return None  # not maximal on the left
        k = i
        if t in DET_TAGS:
            k += 1
        while k < n and tags[k] in PREMOD_TAGS:
            k += 1
        if k >= n or tags[k] not in NOUN_TAGS:
            return None
        while k < n and tags[k] in NOUN_TAGS:
            k += 1
        return k

    def np_at(self, i: int) -> dict[int, list[NP]]:
        if i in self.memo:
            return self.memo[i]
        self.memo[i] = {}  # guards against re-entry; filled below
        res: dict[int, list[NP]] = {}
        if i < self.n and self.nbar[i] is not None:
            k = self.nbar[i]
            head = NBar(i, k)
            _add(res, NP(i, k, head))
            # A pronoun takes no PP: "put it on the counter" never means "the it on the counter".
            if k < self.n - 1 and is_np_internal(self.tags[k]) and k + 1 - i < MAX_SPAN and self.tags[i] != "PRO":
                for j, trees in self.np_at(k + 1).items():
                    if j - i <= MAX_SPAN:
                        for t in trees:
                            _add(res, NP(i, j, head, prep=k, child=t))
            for k2, lefts in list(res.items()):
                if k2 < self.n - 1 and self.tags[k2] == "CC" and k2 + 1 - i < MAX_SPAN:
                    for j, rights in self.np_at(k2 + 1).items():
                        if j - i > MAX_SPAN:
                            continue
                        for lt in lefts:
                            for rt in rights:
                                parts = (lt,) + (rt.parts or (rt,))
                                _add(res, NP(i, j, parts=parts))
        self.memo[i] = res
        return res

    def _prep_run(self, q: int) -> int:
        """End of the run of prepositions (and amount phrases: "move a little away from") at q."""
        while q < self.n and (is_prep(self.tags[q]) or self.tags[q] == "AMT"):
            q += 1
        return q

    def _preps(self, a: int, b: int) -> tuple[int, ...]:
        return tuple(k for k in range(a, b) if self.tags[k] != "AMT")

    def sentences_at(self, i: int) -> tuple[Sentence, ...]:
        if self.tags[i] != "V" or i + 1 >= self.n:
            return ()
        out: list[Sentence] = []
        q = self._prep_run(i + 1)
        preps = self._preps(i + 1, q)
        for j, nps in self.np_at(q).items():
            if j - i <= MAX_SPAN:
                out.extend(Sentence(i, j, i, (np,), preps) for np in nps)
        if preps and is_particle(self.tags[q - 1]):
            out.append(Sentence(i, q, i, (), preps))
        if preps and all(is_particle(self.tags[k]) for k in preps):
            # "put down the bottle on the desk" = "put the bottle down on the desk" (semantics keeps
            # this only for "down"/"back": "pick up [the cup on the table]" is no placement)
            for m, firsts in self.np_at(q).items():
                q2 = self._prep_run(m)
                mid = self._preps(m, q2)
                if not mid:
                    continue
                for j, seconds in self.np_at(q2).items():
                    if j - i <= MAX_SPAN:
                        out.extend(Sentence(i, j, i, (np1, np2), preps + mid) for np1 in firsts for np2 in seconds)
        for m, firsts in self.np_at(i + 1).items():
            q2 = self._prep_run(m)
            mid = self._preps(m, q2)
            if mid and is_particle(self.tags[q2 - 1]) and q2 - i <= MAX_SPAN:
                out.extend(Sentence(i, q2, i, (np1,), mid, particle_end=True) for np1 in firsts)
            for j, seconds in self.np_at(q2).items():
                if j - i <= MAX_SPAN:
                    out.extend(Sentence(i, j, i, (np1, np2), mid) for np1 in firsts for np2 in seconds)
        out.sort(key=lambda s: -s.length)
        return tuple(out[:MAX_SENTENCES_PER_START])


def _add(res: dict[int, list[NP]], np: NP) -> None:
    bucket = res.setdefault(np.end, [])
    if len(bucket) < MAX_TREES:
        bucket.append(np)


@lru_cache(maxsize=8192)
def parse(tags: tuple[str, ...]) -> Chart:
    """Every S of every span of a tag array (memoised on the array)."""
    b = _Builder(tags)
    # Fill NP memo right to left so recursion stays shallow on long input.
    for i in range(b.n - 1, -1, -1):
        b.np_at(i)
    sents = tuple(b.sentences_at(i) for i in range(b.n))
    return Chart(b.n, b.nbar, sents)


def noun_phrases(tags: tuple[str, ...]) -> dict[tuple[int, int], list[NP]]:
    """Every NP parse of every span (for inspection and tests)."""
    b = _Builder(tags)
    out: dict[tuple[int, int], list[NP]] = {}
    for i in range(b.n - 1, -1, -1):
        for j, trees in b.np_at(i).items():
            out[(i, j)] = trees
    return out
