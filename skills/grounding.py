"""The scoring half of NP grounding (seed-spatial §6, §7, Tables 7.1 and 7.5).

- :func:`candidates` — entities whose names or type match a noun (plural-insensitive; a name
  matches when equal to the noun or when the noun is its head word: "table" ↔ "dining table"); the
  kind nouns "room", "object"/"thing", "person" match whole kinds.
- :func:`relation_scores` — the field of the parent's preposition (relative to the child NP's
  grounding) evaluated at each candidate figure: for extended figures the best value over the
  figure (the closest point for near, any point inside for in). Point evaluation, no grid: a dozen
  candidates cost well under a millisecond.
- :func:`log_scores` — natural-log field values (Table 7.1 reports log values; ln is our reading).
- :func:`ground` / :func:`check_parameters` — the flags of Table 7.5. A relation picks the argmax
  (§6.1); Multiple Ground is raised for a root NP with several matches and no relation, or when
  the relation leaves a tie (runner-up within 1 %, ours).
"""
from __future__ import annotations

import enum
import math
import re
from dataclasses import dataclass, field as dc_field
from typing import Iterable, Sequence

import numpy as np

from skills.fields import FieldError, field as make_field
from skills.fields.static import Proximity
from skills.scene import WALL_ID, Entity, Scene

LOW_PROBABLE = 1e-8  # §18.7: below this best field value the grounding is "low probable"
TIE_SHARE = 0.99  # a runner-up within 1 % of the best is a tie: the relation did not disambiguate

KIND_NOUNS = {"room": "room", "rooms": "room", "place": "room", "object": "mobile", "objects": "mobile",
              "thing": "mobile", "things": "mobile", "item": "mobile", "person": "person",
              "people": "person", "someone": "person", "furniture": "static"}
_ARTICLES = re.compile(r"^(the|a|an|my|your|this|that|these|those|some)\s+")


class Flag(enum.Enum):
    """Table 7.5: flags raised while grounding and pruning parses."""

    NO_GROUND = "No Ground"
    LOW_PROBABLE_GROUND = "Low Probable Ground"
    MULTIPLE_GROUND = "Multiple Ground"
    PARAMETER_COUNT = "Parameter Count"
    PARAMETER_TYPE = "Parameter Type"


@dataclass(frozen=True)
class GroundingFlags:
    """The flags raised for one NP or parse, with the reason for each."""

    flags: tuple[Flag, ...] = ()
    reasons: tuple[str, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.flags)

    def __contains__(self, flag: Flag) -> bool:
        return flag in self.flags

    def plus(self, flag: Flag, reason: str) -> "GroundingFlags":
        return GroundingFlags(self.flags + (flag,), self.reasons + (reason,))

    def merged(self, other: "GroundingFlags") -> "GroundingFlags":
        return GroundingFlags(self.flags + other.flags, self.reasons + other.reasons)


@dataclass(frozen=True)
class Grounding:
    """Result of grounding one NP: candidates, their field scores, the choice and the flags."""

    noun: str
    candidates: tuple[str, ...]
    scores: dict = dc_field(default_factory=dict)  # id -> field value (when a relation was applied)
    best: str | None = None
    flags: GroundingFlags = GroundingFlags()


_IRREGULAR_PLURALS = {"glasses": "glass", "dishes": "dish", "people": "person", "men": "man", "women": "woman",
                      "children": "child", "teeth": "tooth", "feet": "foot", "mice": "mouse"}


def singular(word: str) -> str:
    w = word.lower()
    if w in _IRREGULAR_PLURALS:
        return _IRREGULAR_PLURALS[w]
    if len(w) > 5 and w.endswith("ives"):  # knives, wives
        return w[:-3] + "fe"
    if len(w) > 4 and w.endswith(("lves", "aves", "eaves")):  # shelves, loaves, leaves
        return w[:-3] + "f"
    if len(w) > 4 and w.endswith("ies"):
        return w[:-3] + "y"
    if len(w) > 4 and w.endswith(("ches", "shes", "sses", "xes")):
        return w[:-2]
    if len(w) > 3 and w.endswith("s") and not w.endswith(("ss", "us")):
        return w[:-1]
    return w


def _norm(text: str) -> str:
    t = _ARTICLES.sub("", text.strip().lower())
    return " ".join(singular(w) for w in t.split())


def candidates(scene: Scene, noun: str) -> list[str]:
    """Ids of entities a noun can denote, in scene order."""
    raw = re.sub(r"^(the|a|an)\s+", "", noun.strip().lower())
    named = [e.id for e in scene.entities if raw in (x.lower() for x in e.names)]
    if named:
        return named
    n = _norm(noun)
    if not n:
        return []
    if n in KIND_NOUNS or noun.strip().lower() in KIND_NOUNS:
        kind = KIND_NOUNS.get(n) or KIND_NOUNS[noun.strip().lower()]
        return [e.id for e in scene.entities if e.kind == kind]
    if n in ("wall",) and scene.has(WALL_ID):
        return [WALL_ID]
    exact, head = [], []
    for e in scene.entities:
        names = [_norm(x) for x in e.names] + ([_norm(e.type)] if e.type else [])
        if n in names or _norm(e.id) == n:
            exact.append(e.id)
        elif any(x.split()[-1:] == n.split()[-1:] and len(n.split()) == 1 for x in names if x):
            head.append(e.id)
    return exact + [h for h in head if h not in exact] if exact else head


def _samples(e: Entity) -> np.ndarray:
    """Points that stand for a figure: its position, or its centroid and boundary samples."""
    if e.polygon is None:
        return e.centroid.reshape(1, 2)
    poly = e.poly
    nxt = np.roll(poly, -1, axis=0)
    t = np.linspace(0, 1, 4, endpoint=False)[None, :, None]
    boundary = (poly[:, None, :] + t * (nxt - poly)[:, None, :]).reshape(-1, 2)
    c = e.centroid.reshape(1, 2)
    return np.vstack([c, c + 0.98 * (boundary - c)])  # just inside the edges


def relation_scores(scene: Scene, ssr: str, figure_candidates: Iterable[str], reference_ids: Sequence[str],
                    *, robot_pose=None, frame: str = "viewer") -> dict[str, float]:
    """Field value of each candidate figure under ``ssr`` relative to the references."""
    f = make_field(scene, ssr, reference_ids, frame=frame, robot_pose=robot_pose)
    ids = list(figure_candidates)
    pts = [_samples(scene.get(cid)) for cid in ids]
    if not ids:
        return {}
    values = f(np.vstack(pts))  # one vectorised evaluation for every candidate
    out: dict[str, float] = {}
    k = 0
    for cid, p in zip(ids, pts):
        out[cid] = 0.0 if cid in reference_ids else float(np.max(values[k:k + len(p)]))  # nothing is by itself
        k += len(p)
    return out


def relation_log_scores(scene: Scene, ssr: str, figure_candidates: Iterable[str],
                        reference_ids: Sequence[str], **kw) -> dict[str, float]:
    """ln field values without underflow for Gaussian relations (Table 7.1 magnitudes)."""
    f = make_field(scene, ssr, reference_ids, **kw)
    out = {}
    for cid in figure_candidates:
        pts = _samples(scene.get(cid))
        if isinstance(f, Proximity) and not f.invert:
            out[cid] = float(np.max(f.log_value(pts))) if cid not in reference_ids else -math.inf
        else:
            v = float(np.max(f(pts))) if cid not in reference_ids else 0.0
            out[cid] = math.log(v) if v > 0 else -math.inf
    return out


def log_scores(scores: dict[str, float]) -> dict[str, float]:
    """Natural log of each score (-inf for 0)."""
    return {k: (math.log(v) if v > 0 else -math.inf) for k, v in scores.items()}


def ground(scene: Scene, noun: str, *, ssr: str | None = None, reference_ids: Sequence[str] = (),
           root: bool = True, robot_pose=None, frame: str = "viewer") -> Grounding:
    """Ground one NP, disambiguating by the parent's relation when given (§6.1)."""
    cands = tuple(candidates(scene, noun))
    flags = GroundingFlags()
    if not cands:
        return Grounding(noun, cands, flags=flags.plus(Flag.NO_GROUND, f"I don't know any {noun}."))
    if not ssr or not reference_ids:
        if len(cands) == 1:
            return Grounding(noun, cands, best=cands[0])
        if root:
            flags = flags.plus(Flag.MULTIPLE_GROUND, f"There are {len(cands)} things called {noun}.")
        return Grounding(noun, cands, flags=flags)
    try:
        scores = relation_scores(scene, ssr, cands, reference_ids, robot_pose=robot_pose, frame=frame)
    except FieldError as exc:
        return Grounding(noun, cands, flags=flags.plus(Flag.PARAMETER_TYPE, exc.reason))
    ranked = sorted(scores.items(), key=lambda kv: -kv[1])
    best_id, best = ranked[0]
    if best < LOW_PROBABLE:
        return Grounding(noun, cands, scores, None, flags.plus(
            Flag.LOW_PROBABLE_GROUND, f"No {noun} is {ssr.replace('_', ' ')} that."))
    if len(ranked) > 1 and ranked[1][1] >= TIE_SHARE * best:
        flags = flags.plus(Flag.MULTIPLE_GROUND, f"More than one {noun} fits equally well.")
    return Grounding(noun, cands, scores, best_id, flags)


# Command → (figure kinds allowed, reference kinds allowed, references needed) for Parameter checks.
_COMMANDS = {
    "robot_movement": (("robot",), ("room", "static", "mobile", "person", "robot"), 1),
    "robot_orientation": (("robot",), ("room", "static", "mobile", "person"), 0),
    "object_movement": (("mobile",), ("room", "static", "mobile", "person"), 1),
    "object_retrieval": (("mobile",), ("person",), 0),
    "object_action": (("mobile",), ("room", "static", "mobile", "person"), 0),
}


def entity_kind(scene: Scene, entity_id: str) -> str:
    if entity_id in ("robot", "you"):
        return "robot"
    return scene.get(entity_id).kind


def check_parameters(scene: Scene, command: str, figure: str, reference_ids: Sequence[str],
                     *, ssr: str | None = None, dsr: str | None = None) -> GroundingFlags:
    """Parameter Count / Parameter Type flags for a command (§7.5.2, §9.1.1 step 3)."""
    flags = GroundingFlags()
    if command not in _COMMANDS:
        return flags.plus(Flag.PARAMETER_TYPE, f"unknown command {command!r}")
    figs, refs_ok, need = _COMMANDS[command]
    if ssr == "between":
        need = 2
    if dsr in ("around", "along") and command == "robot_movement":
        need = 0
    if len(reference_ids) < need:
        flags = flags.plus(Flag.PARAMETER_COUNT, f"{command} needs {need} reference(s)")
    if not scene.has(figure) and figure not in ("robot", "you"):
        return flags.plus(Flag.NO_GROUND, f"unknown figure {figure!r}")
    fk = entity_kind(scene, figure)
    if fk not in figs:
        name = scene.get(figure).name if scene.has(figure) else figure
        flags = flags.plus(Flag.PARAMETER_TYPE, f"the {name} is a {fk}, not something I can {command}")
    for r in reference_ids:
        if not scene.has(r) and r not in ("robot", "you"):
            flags = flags.plus(Flag.NO_GROUND, f"unknown reference {r!r}")
        elif entity_kind(scene, r) not in refs_ok:
            flags = flags.plus(Flag.PARAMETER_TYPE, f"{r} cannot be the reference of {command}")
        elif ssr in ("in", "on") and scene.has(r) and scene.get(r).polygon is None:
            flags = flags.plus(Flag.PARAMETER_TYPE, f"nothing can be {ssr} {r}")
    return flags
