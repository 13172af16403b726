"""Constraints that hold in one region: "stay away from the stove while you are in the kitchen".

A clause "while/when (you are) in <room>" names where the utterance's constraints hold; it is no
instruction of its own. It is cut from the text before parsing, and the constraints the rest of
the utterance yields get ``within = (room,)`` (``bus_schemas.dialogue.Constraint.within``), which
the planner applies only inside that room. The clause must name exactly one room; anything else is
left in the text as it was.
"""
from __future__ import annotations

import re

from msgspec.structs import replace

from bus_schemas.dialogue import Interpretation
from dialogue.kb import KnowledgeBase

_CLAUSE = re.compile(
    r"(?:,\s*)?\b(?:while|when|whenever|as long as)\s+(?:you\s+are\s+|you're\s+|you\s+)?(?:still\s+)?"
    r"(?:in|inside|within)\s+(?:the\s+|my\s+|our\s+|your\s+)?(?P<room>[a-z][a-z ]*?)"
    r"(?=\s*(?:,|\.|!|$|\b(?:and|then|but|stay|keep|don't|do|avoid|go|walk|please)\b))",
    re.IGNORECASE)


def split_region_scope(text: str, kb: KnowledgeBase) -> tuple[str, str | None]:
    """(text without the scope clause, the room id) or (text, None) when there is no such clause."""
    m = _CLAUSE.search(text)
    if m is None:
        return text, None
    rooms = [i for i in kb.lookup(m.group("room")) if kb.entity(i).kind == "room"]
    if len(rooms) != 1:
        return text, None
    rest = (text[:m.start()] + " " + text[m.end():]).strip(" ,")
    rest = re.sub(r"\s+,", ",", re.sub(r"\s{2,}", " ", rest))
    return rest, rooms[0]


def scope_constraints(interp: Interpretation, room: str) -> Interpretation:
    """Every constraint of the interpretation holds in ``room`` only (those already scoped keep theirs)."""
    out = []
    for ins in interp.instructions:
        cs = tuple(c if c.within else replace(c, within=(room,)) for c in ins.constraints)
        out.append(replace(ins, constraints=cs))
    return replace(interp, instructions=tuple(out))
