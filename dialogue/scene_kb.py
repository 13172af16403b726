"""``KnowledgeBase`` over ``skills.scene.Scene`` and ``skills.grounding`` (the real world model).

Label lookup is exact (a name or the type, plural-insensitive — except that a singular which is
itself another thing's name keeps to that thing: with a "glass" and "glasses" in the room, "the
glass" is the glass, never the spectacles): compound labels such as "coffee
table" and head-noun fallbacks are the dialogue grounder's job, so it can tell "the coffee table"
from "the table". Field values come from ``skills.grounding.relation_scores``; relations to the
robot itself ("the one in front of you") use the robot's own frame.
"""
from __future__ import annotations

from collections.abc import Sequence
from dialogue.kb import ROBOT, EntityInfo
from skills.fields import FieldError
from skills.grounding import relation_scores, singular
from skills.scene import Scene, SceneError


class SceneKnowledgeBase:
    """Adapter: ``Scene`` (+ the robot's pose and gripper) → ``dialogue.kb.KnowledgeBase``."""

    def __init__(self, scene: Scene, *, robot_pose: tuple[float, float, float] | None = None,
                 holding: str | None = None, colors: dict[str, str] | None = None) -> None:
        self.scene = scene
        self._colors = dict(colors or {})  # map colours the scene does not carry (furniture)
        self.pose = tuple(robot_pose) if robot_pose is not None else tuple(scene.robot_pose)
        self.held = holding
        if holding is not None and not scene.has(holding):
            raise KeyError(f"--holding names {holding!r}, which is not in the map")
        self._labels: dict[str, list[str]] = {}
        exact: dict[str, set[str]] = {}
        for e in scene.entities:
            for label in {*(n.lower() for n in e.names), e.type.lower()} - {""}:
                exact.setdefault(label, set()).add(e.id)
        for e in scene.entities:
            for label in {*(n.lower() for n in e.names), e.type.lower()} - {""}:
                for key in {label, " ".join(singular(w) for w in label.split())}:
                    if key != label and key in exact and e.id not in exact[key]:
                        continue  # "glass" names the water glass, not the (reading) "glasses" as well
                    self._labels.setdefault(key, []).append(e.id)
        self._vocab = frozenset(w for key in self._labels for w in key.split())
        # "me" is the person named so (or id "user"); never a bystander such as Juan.
        self._scores: dict[tuple, dict[str, float]] = {}
        self._infos: dict[str, EntityInfo] = {}
        self._speaker = next((p for p in scene.people if "me" in p.names or p.id == "user"), None)

    @classmethod
    def from_layout(cls, layout, **kw) -> SceneKnowledgeBase:
        colors = {item.id: item.color for group in ("furniture", "objects")
                  for item in getattr(layout, group, ()) or () if getattr(item, "color", None)}
        return cls(Scene.from_layout(layout), colors=colors, **kw)

    def with_robot(self, pose: tuple[float, float, float], holding: str | None = None) -> SceneKnowledgeBase:
        return SceneKnowledgeBase(self.scene, robot_pose=pose, holding=holding, colors=self._colors)

    # -- protocol
    def lookup(self, label: str) -> tuple[str, ...]:
        key = label.strip().lower()
        ids = self._labels.get(key) or self._labels.get(" ".join(singular(w) for w in key.split())) or []
        return tuple(dict.fromkeys(ids))

    def entity(self, entity_id: str) -> EntityInfo:
        hit = self._infos.get(entity_id)
        if hit is None:
            hit = self._infos[entity_id] = self._entity(entity_id)  # the scene is immutable
        return hit

    def _entity(self, entity_id: str) -> EntityInfo:
        try:
            e = self.scene.get(entity_id)
        except SceneError as exc:
            raise KeyError(entity_id) from exc
        room = e.room
        if room is None and e.kind != "room":
            try:
                room = self.scene.room_at(e.centroid)
            except SceneError:
                room = None
        names = tuple(n.lower() for n in e.names)
        return EntityInfo(e.id, e.kind, names, e.type, room, e.gender, e.color or self._colors.get(e.id),
                          e.on or e.in_)

    def entities(self, kind: str | None = None) -> tuple[str, ...]:
        return tuple(e.id for e in self.scene.entities if kind is None or e.kind == kind)

    def relation_scores(self, ssr: str, candidates: Sequence[str], references: Sequence[str]) -> dict[str, float]:
        key = (ssr, tuple(candidates), tuple(references))
        hit = self._scores.get(key)
        if hit is None:
            hit = self._scores[key] = self._relation_scores(ssr, candidates, references)
            if len(self._scores) > 4096:  # the scene is immutable; the cache only bounds memory
                self._scores.clear()
        return dict(hit)

    def _relation_scores(self, ssr: str, candidates: Sequence[str], references: Sequence[str]) -> dict[str, float]:
        cands = [c for c in candidates if self.scene.has(c)]
        refs = list(references)
        frame = "robot" if ROBOT in refs else "viewer"
        try:
            got = relation_scores(self.scene, ssr, cands, refs, robot_pose=self.pose, frame=frame)
        except (FieldError, SceneError, ValueError):
            got = {}
        return {c: float(got.get(c, 0.0)) for c in candidates}

    def robot_room(self) -> str | None:
        return self.scene.room_at(self.pose[:2])

    def floor_area(self, entity_id: str) -> float | None:
        """Floor area [m²] of a piece of furniture or a room, for answers such as "the bigger one"."""
        try:
            poly = self.scene.get(entity_id).polygon
        except SceneError:
            return None
        if not poly:
            return None
        return abs(sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(poly, poly[1:] + poly[:1]))) / 2.0

    def position(self, entity_id: str) -> tuple[float, float] | None:
        """Where an entity is (its centroid), for answers such as "the left one"."""
        if entity_id == ROBOT:
            return tuple(self.pose[:2])
        try:
            x, y = self.scene.get(entity_id).centroid
        except SceneError:
            return None
        return float(x), float(y)

    def robot_pose(self) -> tuple[float, float, float] | None:
        return self.pose

    def holding(self) -> str | None:
        return self.held

    def speaker(self) -> str | None:
        return self._speaker.id if self._speaker is not None else None

    def vocabulary(self) -> frozenset[str]:
        return self._vocab


__all__ = ["SceneKnowledgeBase"]
