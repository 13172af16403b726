"""Distinguishing descriptions of clarification candidates, and answers that repeat them
(seed §7.2.2 and §7.5.2: the user settles a Multiple Ground; Table 10.3's "which" dialogues).

A "which" question is only useful if a person can answer it, so each candidate is named by the
first thing that sets it apart from *every* other candidate (the seed gives only "the one in the
kitchen"; the order is our choice, most natural first):

 1. a name of its own ("the coffee table" among tables, "the tylenol" among medicines);
 2. its room ("the one in the kitchen");
 3. what it rests on ("the one on the couch");
 4. its colour ("the red one");
 5. a landmark in its own room whose *near* field singles it out — by the same test an answer
    "the one by the stove" is grounded with (best ≥ ``LANDMARK_MIN``, every other candidate
    below ``TIE_RATIO`` × best), so the description is one the grounder will resolve. Fields
    reach through walls, hence "its own room";
 6. what rests on it ("the one with the olive oil on it"), or for a room what is in it ("the one
    with the desk");
 7. when every candidate but one is described: "the other one" for that one;
 8. its place in the list ("the second one"), only when nothing else tells them apart.

``match_description`` maps an answer back to the description it repeats ("the one with the
olive oil", "the other one", "the one by the oven" for "by the stove" goes through grounding).
"""
from __future__ import annotations

from collections.abc import Sequence

from dialogue.grounding import TIE_RATIO, _singular
from dialogue.kb import EntityInfo, KnowledgeBase

LANDMARK_MIN = 0.5  # near-field value a landmark must reach at the candidate it describes
ORDINALS = ("first", "second", "third", "fourth", "fifth", "sixth")
OTHER = "the other one"
_FUNCTION_WORDS = frozenset("the a an one ones by in on with of to at next near beside it its that this "
                            "your my our is please i mean want".split())


def _label(info: EntityInfo) -> str:
    return info.names[0] if info.names else (info.type or info.id)


def _the(label: str) -> str:
    return "your " + label[3:] if label.startswith("my ") else f"the {label}"


def _info(kb: KnowledgeBase, gid: str) -> EntityInfo | None:
    try:
        return kb.entity(gid)
    except KeyError:
        return None


def _room_phrase(kb: KnowledgeBase, room: str, other_rooms: Sequence[str | None], place_name) -> str:
    """The room named so the other candidates' rooms do not share the name: two rooms both called
    "bedroom" are "the main bedroom" and "the spare bedroom", never "the bedroom" twice."""
    said = place_name(room)
    if all(r is None or place_name(r) != said for r in other_rooms):
        return said
    taken = {n for r in other_rooms if r is not None and _info(kb, r) for n in _info(kb, r).names}
    own = [n for n in (_info(kb, room).names if _info(kb, room) else ()) if n not in taken]
    return _the(own[0]) if own else said


def describe(kb: KnowledgeBase, noun: str, cands: Sequence[str], *, place_name=None) -> list[str]:
    """One distinguishing description per candidate, in order (see the module docstring).

    ``place_name(gid)`` names a room or support ("the kitchen"); default: "the " + its first name.
    """
    place_name = place_name or (lambda gid: _the(_label(kb.entity(gid))) if _info(kb, gid) else gid)
    infos = [_info(kb, c) or EntityInfo(c, "unknown") for c in cands]
    out: list[str | None] = []
    for info in infos:
        others = [o for o in infos if o.id != info.id]
        own = [n for n in info.names if n != noun and not any(n in o.names for o in others)]
        if own:
            out.append(_the(own[0]))
        elif info.kind != "room" and info.room and all(o.room != info.room for o in others):
            out.append(f"the one in {_room_phrase(kb, info.room, [o.room for o in others], place_name)}")
        elif info.on and all(o.on != info.on for o in others):
            out.append(f"the one on {place_name(info.on)}")
        elif info.color and all(o.color != info.color for o in others):
            out.append(f"the {info.color} one")
        else:
            out.append(None)
    if None in out and len(infos) > 1:
        _by_landmark(kb, infos, out, place_name)
    if None in out and len(infos) > 1:
        _by_contents(kb, infos, out)
    missing = [k for k, d in enumerate(out) if d is None]
    if len(missing) == 1 and len(infos) > 1:
        out[missing[0]] = OTHER
    return [d if d is not None else f"the {ORDINALS[k] if k < len(ORDINALS) else str(k + 1)} one"
            for k, d in enumerate(out)]


def _by_landmark(kb: KnowledgeBase, infos: list[EntityInfo], out: list[str | None], place_name) -> None:
    """Fill undescribed candidates with "the one by <landmark>" where a landmark singles them out."""
    ids = [i.id for i in infos]
    rooms = {i.room for k, i in enumerate(infos) if out[k] is None and i.room}
    if not rooms:
        return
    statics = [s for s in kb.entities("static") if s not in ids]
    used: set[str] = set()
    for s in statics:
        info = _info(kb, s)
        if info is None or info.room not in rooms or info.type == "door":
            continue
        label = _label(info)
        if label in used:
            continue
        used.add(label)
        group = kb.lookup(label) or (s,)
        best = {c: 0.0 for c in ids}
        for g in group:
            for c, v in kb.relation_scores("near", ids, [g]).items():
                best[c] = max(best[c], v)
        top = max(ids, key=lambda c: best[c])
        k = ids.index(top)
        if out[k] is not None or infos[k].room != info.room or best[top] < LANDMARK_MIN:
            continue
        if all(best[c] < TIE_RATIO * best[top] for c in ids if c != top):
            out[k] = f"the one by {place_name(s)}"


def _by_contents(kb: KnowledgeBase, infos: list[EntityInfo], out: list[str | None]) -> None:
    """Fill undescribed furniture with "the one with <object> on it", and undescribed rooms with
    "the one with <furniture or object>", when that thing is there and in no other candidate."""
    ids = {i.id for i in infos}
    rooms = any(i.kind == "room" for k, i in enumerate(infos) if out[k] is None)
    held: dict[str, list[str]] = {}
    for m in kb.entities("mobile") + (kb.entities("static") if rooms else ()):
        info = _info(kb, m)
        if info is None:
            continue
        if info.on in ids:
            held.setdefault(info.on, []).append(_label(info))
        elif rooms and info.room in ids and info.type != "door":
            held.setdefault(info.room, []).append(_label(info))
    for k, info in enumerate(infos):
        if out[k] is not None:
            continue
        elsewhere = {lab for other, labs in held.items() if other != info.id for lab in labs}
        mine = [lab for lab in held.get(info.id, []) if lab not in elsewhere]
        if mine:
            out[k] = f"the one with {_the(mine[0])}" + ("" if info.kind == "room" else " on it")


def _content(text: str) -> list[str]:
    return [_singular(w) for w in text.lower().replace(",", " ").split() if w not in _FUNCTION_WORDS]


def match_description(words: Sequence[str], descriptions: Sequence[str]) -> int | None:
    """Index of the description the answer repeats, if exactly one.

    An answer repeats a description when it says all of the description's distinguishing words
    ("the one with the olive oil", "the other one") or its head word ("the one by the sink" for
    "the one by the kitchen sink"); a word it shares with several, or a modifier alone ("the one
    in the kitchen" for "by the kitchen sink"), repeats none.
    """
    if not descriptions:
        return None
    said = set(_content(" ".join(words)))
    lists = [_content(d) for d in descriptions]
    common = set.intersection(*(set(x) for x in lists)) if len(lists) > 1 else set()
    hits = []
    for k, words_k in enumerate(lists):
        own = [w for w in words_k if w not in common]
        if own and (set(own) <= said or own[-1] in said):
            hits.append(k)
    return hits[0] if len(hits) == 1 else None
