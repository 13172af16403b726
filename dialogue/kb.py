"""What language understanding needs from the world: the ``KnowledgeBase`` protocol (seed §7.2.2).

The seed's knowledge base holds labelled grounds (rooms, objects, people) "loaded from a file
along with additional world details". ``dialogue`` only asks it the questions below; the
adapter over ``skills.scene``/``skills.grounding`` is ``dialogue.scene_kb``. ``FakeKnowledgeBase``
is a small geometric stand-in (points and boxes, Gaussian *near*) for unit tests.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import Protocol, runtime_checkable

KINDS = ("room", "static", "mobile", "person")
ROBOT = "robot"  # the id that stands for the robot itself ("you", "in front of you")


@dataclass(frozen=True, slots=True)
class EntityInfo:
    """What the interpreter needs to know about one ground."""

    id: str
    kind: str  # "room" | "static" | "mobile" | "person"
    names: tuple[str, ...] = ()  # lower-case labels, e.g. ("coffee table", "table")
    type: str = ""  # class, e.g. "table", "bottle"
    room: str | None = None  # id of the room it is in
    gender: str | None = None  # people: "male" | "female"
    color: str | None = None
    on: str | None = None  # id of what it rests on (mobile objects)


@runtime_checkable
class KnowledgeBase(Protocol):
    """The world as language grounding sees it. Ids are strings; ``ROBOT`` is the robot."""

    def lookup(self, label: str) -> tuple[str, ...]:
        """Ids whose name or type equals ``label`` (lower case, e.g. "coffee table", "cup")."""

    def entity(self, entity_id: str) -> EntityInfo:
        """Facts about one id; raises ``KeyError`` for an unknown id."""

    def entities(self, kind: str | None = None) -> tuple[str, ...]:
        """All ids, or those of one kind."""

    def relation_scores(self, ssr: str, candidates: Sequence[str], references: Sequence[str]) -> dict[str, float]:
        """Field value in [0, 1] of each candidate under static relation ``ssr`` to ``references``.

        ``ssr`` is a DESIGN.md static relation ("near", "in", "on", "between", "in_front_of", …);
        a reference of ``ROBOT`` means the robot's own frame ("the one in front of you").
        """

    def robot_room(self) -> str | None:
        """Id of the room the robot is in now."""

    def robot_pose(self) -> tuple[float, float, float] | None:
        """x, y [m], heading [rad] of the robot, world frame."""

    def holding(self) -> str | None:
        """Id of the object in the gripper, if any."""

    def speaker(self) -> str | None:
        """Person id of the user who speaks ("me", "my")."""

    def vocabulary(self) -> frozenset[str]:
        """Every word used in a label, so the tagger reads map names as nouns."""


# --------------------------------------------------------------------------- fake for tests


@dataclass(frozen=True, slots=True)
class FakeEntity:
    """One ground of the fake world: a point, or a box (xmin, ymin, xmax, ymax) for areas."""

    id: str
    kind: str
    names: tuple[str, ...]
    position: tuple[float, float] = (0.0, 0.0)
    box: tuple[float, float, float, float] | None = None
    type: str = ""
    room: str | None = None
    gender: str | None = None
    color: str | None = None
    on: str | None = None


def _dist_to(p: tuple[float, float], e: FakeEntity) -> float:
    if e.box is None:
        return math.dist(p, e.position)
    x0, y0, x1, y1 = e.box
    dx = max(x0 - p[0], 0.0, p[0] - x1)
    dy = max(y0 - p[1], 0.0, p[1] - y1)
    return math.hypot(dx, dy)


def _centre(e: FakeEntity) -> tuple[float, float]:
    if e.box is None:
        return e.position
    x0, y0, x1, y1 = e.box
    return ((x0 + x1) / 2, (y0 + y1) / 2)


@dataclass
class FakeKnowledgeBase:
    """A geometric knowledge base from a list of ``FakeEntity`` (unit tests, seed worlds).

    Relations: *near*/*at* are Gaussians of the distance to the reference (σ 1.0 m / 0.5 m),
    *in*/*on* are crisp (room or support membership), *between* is a Gaussian of the distance
    to the segment joining two references, projective relations use the robot's viewpoint.
    """

    items: Sequence[FakeEntity]
    robot: tuple[float, float, float] = (0.0, 0.0, 0.0)
    held: str | None = None
    user: str | None = None
    sigma_near_m: float = 1.0
    _by_id: dict[str, FakeEntity] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._by_id = {e.id: e for e in self.items}
        if self.user is None:
            self.user = next((e.id for e in self.items if e.kind == "person" and "me" in e.names), None)

    # -- protocol
    def lookup(self, label: str) -> tuple[str, ...]:
        return tuple(e.id for e in self.items if label in e.names or label == e.type)

    def entity(self, entity_id: str) -> EntityInfo:
        e = self._by_id[entity_id]
        room = e.room if e.room is not None or e.kind == "room" else self._room_of(_centre(e))
        return EntityInfo(e.id, e.kind, tuple(e.names), e.type, room, e.gender, e.color, e.on)

    def entities(self, kind: str | None = None) -> tuple[str, ...]:
        return tuple(e.id for e in self.items if kind is None or e.kind == kind)

    def robot_room(self) -> str | None:
        return self._room_of(self.robot[:2])

    def robot_pose(self) -> tuple[float, float, float] | None:
        return self.robot

    def holding(self) -> str | None:
        return self.held

    def speaker(self) -> str | None:
        return self.user

    def vocabulary(self) -> frozenset[str]:
        return frozenset(w for e in self.items for n in (*e.names, e.type) for w in n.split())

    def relation_scores(self, ssr: str, candidates: Sequence[str], references: Sequence[str]) -> dict[str, float]:
        return {c: self._score(ssr, c, references) for c in candidates}

    def floor_area(self, entity_id: str) -> float | None:
        """Area of an entity's box [m²] (None for a point), for answers such as "the bigger one"."""
        e = self._by_id.get(entity_id)
        if e is None or e.box is None:
            return None
        x0, y0, x1, y1 = e.box
        return (x1 - x0) * (y1 - y0)

    def position(self, entity_id: str) -> tuple[float, float] | None:
        """Where an entity is (its centre), for answers such as "the left one"."""
        if entity_id != ROBOT and entity_id not in self._by_id:
            return None
        return self._point(entity_id)

    # -- helpers
    def with_robot(self, pose: tuple[float, float, float], held: str | None = None) -> FakeKnowledgeBase:
        return replace(self, robot=pose, held=held)

    def _point(self, entity_id: str) -> tuple[float, float]:
        if entity_id == ROBOT:
            return self.robot[:2]
        return _centre(self._by_id[entity_id])

    def _room_of(self, p: Iterable[float]) -> str | None:
        p = tuple(p)
        for e in self.items:
            if e.kind == "room" and e.box is not None and _dist_to(p, e) == 0.0:
                return e.id
        return None

    def _score(self, ssr: str, cand: str, refs: Sequence[str]) -> float:
        if not refs:
            return 0.0
        p = self._point(cand)
        ref = refs[0]
        if ssr in ("in", "out"):
            inside = self._inside(cand, ref, p)
            return float(inside if ssr == "in" else not inside)
        if ssr == "on":
            c = self._by_id.get(cand)
            return 1.0 if c is not None and c.on == ref else 0.0
        if ssr == "between" and len(refs) >= 2:
            a, b = self._point(refs[0]), self._point(refs[1])
            return math.exp(-_seg_dist(p, a, b) ** 2 / (2 * self.sigma_near_m ** 2))
        d = math.dist(p, self.robot[:2]) if ref == ROBOT else _dist_to(p, self._by_id[ref])
        near = math.exp(-d * d / (2 * self.sigma_near_m ** 2))
        if ssr in ("near", "at", "between"):
            return near if ssr != "at" else math.exp(-d * d / (2 * 0.25))
        if ssr == "away_from":
            return 1.0 - near
        return self._projective(ssr, p, ref) * max(near, 1e-3)

    def _inside(self, cand: str, ref: str, p: tuple[float, float]) -> bool:
        r = self._by_id[ref]
        if r.kind == "room":
            return self.entity(cand).room == ref
        c = self._by_id.get(cand)
        return (c is not None and c.on == ref) or (r.box is not None and _dist_to(p, r) == 0.0)

    def _projective(self, ssr: str, p: tuple[float, float], ref: str) -> float:
        rx, ry, heading = self.robot
        if ref == ROBOT:
            origin, facing = (rx, ry), heading
        else:
            origin = self._point(ref)
            facing = math.atan2(ry - origin[1], rx - origin[0])  # the reference's front faces the robot
        ang = math.atan2(p[1] - origin[1], p[0] - origin[0]) - facing
        want = {"in_front_of": 0.0, "behind": math.pi, "left_of": math.pi / 2, "right_of": -math.pi / 2}
        if ref != ROBOT:  # seen from the robot, the reference's left is the robot's left
            want = {**want, "left_of": -math.pi / 2, "right_of": math.pi / 2}
        if ssr not in want:
            return 0.0
        return max(0.0, math.cos(ang - want[ssr])) ** 2


def _seg_dist(p, a, b) -> float:
    ax, ay = a
    bx, by = b
    dx, dy = bx - ax, by - ay
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / L2))
    return math.hypot(p[0] - (ax + t * dx), p[1] - (ay + t * dy))
