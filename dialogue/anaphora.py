"""Recent-references list for anaphora resolution (seed §9.1.2; seed-spatial §10).

Entries are ``(utterance_index, grounding_id)``, most recent first. Adding an id removes its
older entry; only entries of the last ``HISTORY`` utterances are candidates. Candidates match
the anaphor's type: object vs. human, and for humans the gender. The list is a value type:
sequence extraction copies it per tag array and per tentative sentence (§9.1.2, last paragraph).
"""
from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

HISTORY = 3  # utterances (seed: "a history size of three utterances")


@dataclass(frozen=True, slots=True)
class RecentReferences:
    entries: tuple[tuple[int, str], ...] = ()  # (utterance index, id), most recent first
    group: tuple[int, tuple[str, ...]] | None = None  # the last plural figure ("both cups"): what "them" is

    def add(self, utterance: int, ids: Iterable[str]) -> RecentReferences:
        """Add ids in textual order: the last added ends on top."""
        entries = list(self.entries)
        for gid in ids:
            entries = [e for e in entries if e[1] != gid]
            entries.insert(0, (utterance, gid))
        return RecentReferences(tuple(entries), self.group)

    def with_group(self, utterance: int, ids: Iterable[str]) -> RecentReferences:
        return RecentReferences(self.entries, (utterance, tuple(ids)))

    def plural(self, utterance: int) -> tuple[str, ...]:
        """The last plural figure, if it was named within the last ``HISTORY`` utterances."""
        if self.group is None or utterance - self.group[0] >= HISTORY:
            return ()
        return self.group[1]

    def recent(self, utterance: int) -> tuple[str, ...]:
        """Ids mentioned within the last ``HISTORY`` utterances, most recent first."""
        return tuple(gid for u, gid in self.entries if utterance - u < HISTORY)

    def candidates(self, utterance: int, accept: Callable[[str], bool]) -> tuple[str, ...]:
        return tuple(gid for gid in self.recent(utterance) if accept(gid))

