"""``grounding``: answers "which things does this noun phrase name?" (DESIGN.md agent table).

``grounding/ground`` takes a noun phrase (and optionally the robot's pose and where the speaker
is) and answers every candidate entity, best first, with the field value of each relation the
phrase states — grounded in the map ``world`` serves (``MapFollower``, once per revision) with
objects, people and the robot where the latest ``world/state`` has them, by the same pure code the
dialogue grounds with (``dialogue.phrase.ground_phrase``).
"""
from __future__ import annotations

import msgspec

from bus_schemas import grounding as G
from bus_schemas import world as W
from bus_schemas.keys import UTTERANCE_TEXT_MAX_CHARS
from agents.runtime.agent import Agent, on, serves
from agents.runtime.world_map import MapFollower, MapUnavailable, state_positions
from skills.scene import Scene


class GroundingConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    world_timeout_s: float = 2.0  # how long a query waits for world's map


class GroundingAgent(Agent):
    name = "grounding"
    publishes = ()
    Config = GroundingConfig

    def __init__(self, bus, clock=None, config: GroundingConfig | None = None):
        super().__init__(bus, clock, config)
        self.world_map: MapFollower[Scene] = MapFollower(self, Scene.from_layout,
                                                          timeout_s=self.config.world_timeout_s)
        self._state: W.WorldState | None = None

    async def setup(self) -> None:
        import dialogue.phrase  # noqa: F401  (import the language side now, not on the first query)

        await self.world_map.try_now()  # and the home's scene, if world already serves it

    @on(W.WORLD_STATE)
    async def on_world_state(self, msg: W.WorldState) -> None:
        self._state = msg
        await self.world_map.follow(msg.map_revision)

    @serves(G.GROUND)
    async def ground(self, req: G.GroundRequest) -> G.GroundReply:
        from dialogue.phrase import ground_phrase
        from dialogue.scene_kb import SceneKnowledgeBase

        text = req.text[:UTTERANCE_TEXT_MAX_CHARS]
        try:
            current = await self.world_map.get(wait_s=self.config.world_timeout_s)
        except MapUnavailable as exc:
            self.log.warning("grounding.no_map", text=text, error=str(exc))
            return G.GroundReply(text=text, request_id=req.request_id, error="I can't see the house right now.")
        scene, s = current.built, self._state
        moves: dict[str, tuple[float, float]] = {}
        pose = tuple(current.layout.robot.pose)
        holding = None
        if s is not None and s.map_revision == current.revision:
            moves = state_positions(scene, s)
            pose, holding = s.robot.pose, s.robot.holding
        kb = SceneKnowledgeBase(scene.with_positions(moves) if moves else scene, robot_pose=pose, holding=holding)
        speaker = kb.speaker()
        if req.speaker_position is not None and speaker is not None:
            moves[speaker] = tuple(req.speaker_position)
        if req.robot_pose is not None or req.speaker_position is not None:
            kb = SceneKnowledgeBase(scene.with_positions(moves) if moves else scene,
                                    robot_pose=req.robot_pose or pose, holding=holding)
        result = ground_phrase(kb, text)
        cands = []
        for c in result.candidates:
            e = kb.scene.get(c.id) if kb.scene.has(c.id) else None  # "you": the robot is no map entity
            cands.append(G.GroundCandidate(id=c.id, name=e.name if e else c.id, kind=e.kind if e else "robot",
                                           score=c.score, fields=tuple(
                G.FieldScore(ssr=f.ssr, reference=f.reference, value=f.value) for f in c.fields)))
        error = "" if result.parsed else f"I can't read {text!r} as the name of a thing."
        return G.GroundReply(text=text, request_id=req.request_id, candidates=tuple(cands), best=result.best,
                             flags=result.flags, map_name=current.name, map_revision=current.revision, error=error)
