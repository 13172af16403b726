"""Words the robot says: names of grounds, verb phrases, questions (seed §10.3 Table 10.3 dialogues).

Table 10.3 shows the templates: a low-confidence command gets "Would you like me to <verb
phrase>?", and an answer "Ok, I'll <verb phrase>". A Multiple Ground gets a "which" question
naming each candidate by what sets it apart: its own name ("the coffee table"), else its room
("the one in the kitchen"), what it rests on, its colour, a landmark by it ("the one by the
stove"), what rests on it, "the other one", and only then its order (``dialogue.describe``).
"""
from __future__ import annotations

from collections.abc import Sequence

from bus_schemas.dialogue import Constraint, Instruction
from dialogue.describe import OTHER, describe
from dialogue.kb import ROBOT, KnowledgeBase

_REL = {"at": "to", "in": "into", "out": "out of", "near": "next to", "away_from": "away from",
        "left_of": "to the left of", "right_of": "to the right of", "in_front_of": "in front of",
        "behind": "behind", "on": "onto", "between": "between"}
_PLACE_REL = {**_REL, "at": "at", "in": "in", "on": "on"}


def name(kb: KnowledgeBase, gid: str, *, article: bool = True) -> str:
    """"the coffee table", "Juan", "you" (the speaker), "me" (the robot)."""
    if gid == ROBOT:
        return "me"
    if gid == kb.speaker():
        return "you"
    try:
        info = kb.entity(gid)
    except KeyError:
        return gid
    label = info.names[0] if info.names else (info.type or gid)
    if info.kind == "person":
        return label.title()
    if label.startswith("my "):
        return "your " + label[3:]
    return f"the {label}" if article else label


def names(kb: KnowledgeBase, ids: Sequence[str]) -> str:
    parts = [name(kb, g) for g in ids]
    if len(parts) <= 1:
        return "".join(parts)
    return ", ".join(parts[:-1]) + " and " + parts[-1]


def verb_phrase(ins: Instruction, kb: KnowledgeBase) -> str:
    """"go to the kitchen", "put the cup on the dining table", "pick up the medicine, going into
    your room" (a goal's constraints are said with it, so the user hears they were understood)."""
    core = _core_phrase(ins, kb)
    if ins.alteration or not ins.constraints:
        return core
    return core + ", " + " and ".join(constraint_phrase(c, kb, placing=ins.command == "object_movement")
                                      for c in ins.constraints)


def constraint_phrase(c: Constraint, kb: KnowledgeBase, *, placing: bool = False) -> str:
    """"going into your room", "not going through the kitchen", "staying away from the tv",
    "along the wall"; for a placement ("placing"), a static relation is where it goes: "between
    the couch and the tv"."""
    ref = names(kb, c.reference) if c.reference else "the wall"
    if c.dsr is not None:
        phrase = f"going {c.dsr} {ref}"
    elif placing and c.ssr not in ("away_from",):
        return ("not " if c.polarity == "avoid" else "") + f"{_PLACE_REL.get(c.ssr or 'at', 'at')} {ref}"
    elif c.ssr in ("near", "away_from", "at", "left_of", "right_of", "in_front_of", "behind"):
        phrase = f"staying {_PLACE_REL.get(c.ssr, 'near').replace('next to', 'near')} {ref}"
    else:
        phrase = f"going {_REL.get(c.ssr or 'at', 'to')} {ref}"
    return ("not " + phrase) if c.polarity == "avoid" else phrase


def _core_phrase(ins: Instruction, kb: KnowledgeBase) -> str:
    ref = names(kb, ins.reference) if ins.reference else ""
    if ins.alteration:
        return "move " + {"left_of": "to the left", "right_of": "to the right", "in_front_of": "forward",
                          "behind": "back", "near": "closer", "away_from": "further away"}.get(
            ins.alteration, ins.alteration) + " a bit"
    if ins.command == "object_action":
        obj = name(kb, ins.figure)
        return {"put_down": f"put down {obj}", "release": f"let go of {obj}", "grasp": f"hold {obj}"}.get(
            ins.action or "", f"pick up {obj}")
    if ins.command == "object_retrieval":
        return f"bring {name(kb, ins.recipient) if ins.recipient else 'you'} {name(kb, ins.figure)}"
    if ins.command == "object_movement":
        fig = name(kb, ins.figure)
        if ins.dsr in (None, "to"):
            if ins.ssr in (None, "at"):
                return f"take {fig} to {ref}".strip()
            return f"put {fig} {_PLACE_REL.get(ins.ssr, 'at')} {ref}".strip()
        if ins.dsr == "from":
            return f"take {fig} away from {ref}".strip()
        return f"move {fig} {ins.dsr} {ref}".strip()
    if ins.command == "robot_orientation":
        if ins.dsr == "around":
            return "turn around"
        if ins.ssr in ("left_of", "right_of") and not ins.reference:
            return "turn " + ("left" if ins.ssr == "left_of" else "right")
        return f"turn toward {ref}".strip()
    if ins.dsr in (None, "to"):
        if not ins.reference:
            if ins.ssr in _REL:
                return "move " + {"left_of": "to the left", "right_of": "to the right", "in_front_of": "forward",
                                  "behind": "back"}.get(ins.ssr, _REL[ins.ssr])
            return "go"
        return f"go {_REL.get(ins.ssr or 'at', 'to')} {ref}"
    return f"go {ins.dsr} {ref}".strip()


def describe_candidates(kb: KnowledgeBase, noun: str, cands: Sequence[str]) -> list[str]:
    """One distinguishing description per candidate, in order (``dialogue.describe``)."""
    return describe(kb, noun, cands, place_name=lambda gid: name(kb, gid))


def spoken_order(kb: KnowledgeBase, noun: str, cands: Sequence[str]) -> tuple[str, ...]:
    """The candidates in the order the question lists them: as ranked, except that the one
    described as "the other one" comes last among those shown ("…, the bedroom door or the other
    one?"), so ordinals in the answer count the spoken list."""
    shown = list(cands[:6])
    desc = describe_candidates(kb, noun, shown)
    if OTHER in desc[:-1]:
        k = desc.index(OTHER)
        shown = shown[:k] + shown[k + 1:] + [shown[k]]
    return tuple(shown) + tuple(cands[6:])


def which_question(kb: KnowledgeBase, noun: str, cands: Sequence[str]) -> str:
    """"Which table: the one in the kitchen or the coffee table?" (``cands`` in spoken order)."""
    shown = list(cands[:6])
    desc = describe_candidates(kb, noun, shown)
    if not desc:
        return f"Which {noun} do you mean?"
    listed = desc[0] if len(desc) == 1 else ", ".join(desc[:-1]) + " or " + desc[-1]
    extra = len(cands) - 6
    more = "" if extra <= 0 else " There is one more." if extra == 1 else f" There are {extra} more."
    return f"Which {noun}: {listed}?{more}"


def sentence_case(text: str) -> str:
    return text[:1].upper() + text[1:]
