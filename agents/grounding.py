"""``grounding``: owns the live world model the language side grounds noun phrases in.

It merges the static home (the map file) with what ``world`` reports (object and people
positions, the robot's pose and gripper) and answers ``grounding/scene`` queries with the whole
model — or "unchanged" when the caller's revision is current — so one utterance costs one round
trip however many noun phrases it holds (seed-spatial §6, §7.2.2). Scoring of candidates then runs
in the caller with ``skills.grounding`` over this snapshot.
"""
from __future__ import annotations

from pathlib import Path

import msgspec

from bus_schemas import world as W
from bus_schemas.grounding import SCENE, SceneRequest, SceneSnapshot
from agents.runtime.agent import Agent, on, serves
from world2d.layout import MAPS_DIR, load_map


class GroundingConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    map: str = "home"
    move_threshold_m: float = 0.02  # object moves smaller than this do not bump the revision
    holding: str | None = None  # what the gripper holds before the world's first report (``--holding``)


def map_text(name_or_path: str) -> str:
    p = Path(name_or_path)
    if not p.suffix and not p.exists():
        p = MAPS_DIR / f"{name_or_path}.toml"
    return p.read_text()


class GroundingAgent(Agent):
    name = "grounding"
    publishes = ()
    Config = GroundingConfig

    def __init__(self, bus, clock=None, config: GroundingConfig | None = None):
        super().__init__(bus, clock, config)
        self.layout = load_map(self.config.map)
        self.toml = map_text(self.config.map)
        self.revision = 0
        self._state: W.WorldState | None = None
        self._key: tuple | None = None

    def _fingerprint(self, s: W.WorldState) -> tuple:
        q = self.config.move_threshold_m
        objs = tuple((o.id, round(o.position[0] / q), round(o.position[1] / q), o.on, o.in_, o.held, o.held_by)
                     for o in s.objects)
        people = tuple((p.id, round(p.position[0] / 0.1), round(p.position[1] / 0.1)) for p in s.people)
        x, y, th = s.robot.pose
        return objs, people, (round(x / 0.05), round(y / 0.05), round(th / 0.05)), s.robot.holding

    @on(W.WORLD_STATE)
    async def on_world_state(self, msg: W.WorldState) -> None:
        key = self._fingerprint(msg)
        if key != self._key:
            self._key = key
            self.revision += 1
        self._state = msg

    @serves(SCENE)
    async def scene(self, req: SceneRequest) -> SceneSnapshot:
        if req.known_revision == self.revision:
            return SceneSnapshot(request_id=req.request_id, revision=self.revision,
                                 map_name=self.layout.map.name, unchanged=True)
        s = self._state
        if s is None:
            pose = self.layout.robot.pose
            return SceneSnapshot(request_id=req.request_id, revision=self.revision, map_name=self.layout.map.name,
                                 map_toml=self.toml, robot_pose=tuple(pose), holding=self.config.holding)
        return SceneSnapshot(request_id=req.request_id, revision=self.revision, map_name=self.layout.map.name,
                             map_toml=self.toml, robot_pose=s.robot.pose, holding=s.robot.holding,
                             objects=s.objects, people=s.people)
