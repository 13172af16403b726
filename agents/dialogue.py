"""``dialogue``: takes utterances, keeps the discourse, asks clarification questions, and
publishes interpreted instruction sequences and spoken replies (seed §7.2, §9.1, §10.4.3).

Utterances are grounded here, in process, in the scene this agent keeps from ``world``: the map
``world/map`` serves (fetched once per revision, ``MapFollower``) with objects, people and the robot
where the latest ``world/state`` puts them — no request per utterance. "Stop" cancels what the robot is
doing. Task failures come back from ``planning`` and are said aloud. Every message of a turn carries
the turn id its utterance's sender minted. ``dialogue/turn`` says once how each turn ended, as its last
message: at once for a turn that asks for no work, else when every task has ended — or the planner or
the body died, so that no report will come.
"""
from __future__ import annotations

import asyncio
import contextlib
import re

import msgspec

from bus_schemas import dialogue as D
from bus_schemas import planning as P
from bus_schemas import world as W
from bus_schemas.keys import UTTERANCE_TEXT_MAX_CHARS
from agents.runtime.agent import Agent, on
from agents.runtime.turns import mint_turn_id
from agents.runtime.world_map import MapFollower, MapUnavailable, state_positions
from skills.scene import Scene

# "wait" alone stops; "wait by the entryway" (Table 9.4) is an instruction. Only a bare stop is
# handled here: "stop at the kitchen table" is an instruction, and "cancel that, put it back" a
# cancellation with what to do instead, which the dialogue signals with a "cancel" instruction.
STOP = re.compile(r"^\s*(please\s+)?(stop|halt|cancel|freeze)(\s+(it|that|this|now|please|everything|moving"
                  r"|right now))*\s*[.!]*\s*$|^\s*(never\s*mind|forget it)(\s+(please|then))?\s*[.!]*\s*$"
                  r"|^\s*(please\s+)?wait(\s+(a\s+(moment|second|minute|sec)|please|there))?\s*[.!]*\s*$", re.I)


def bounded(text: str) -> str:
    """The utterance cut to what the dialogue reads, before any per-word work: at most
    ``UTTERANCE_TEXT_MAX_CHARS`` characters, then at most one word more than the discourse reads
    (so it still notices, and says, that it read only the first ``MAX_TOKENS``). Everything the
    agent publishes about the utterance (interpretation, replies) then stays bounded too."""
    from dialogue.discourse import MAX_TOKENS

    text = text[:UTTERANCE_TEXT_MAX_CHARS]
    words = text.split(None, MAX_TOKENS + 1)  # at most MAX_TOKENS + 2 pieces, the last the unread rest
    return " ".join(words[:MAX_TOKENS + 1]) if len(words) > MAX_TOKENS + 1 else text


EXECUTORS = ("planning", "action")  # the agents whose death leaves a task without an end
EXECUTOR_LOST = {
    "planning": "I lost my plan, so I stopped. Please ask me again.",
    "action": "I can't move right now, so I stopped. Please ask me again in a moment.",
}


def _turn_outcome(finals: list[P.TaskStatus]) -> tuple[D.TurnEnd, D.TurnCause, str]:
    """(status, cause, reason) of a turn from its tasks' final reports: failed if one failed, else
    canceled if one was canceled, else succeeded; the reason is the first such report's."""
    for status, cause in (("failed", "task_failed"), ("canceled", "task_canceled")):
        first = next((f for f in finals if f.status == status), None)
        if first is not None:
            return status, cause, first.reason or ""
    return "succeeded", "done", ""


class DialogueConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    world_timeout_s: float = 2.0  # how long an utterance waits for world's map and first state
    speak_reports: bool = True  # say why a task failed


class DialogueAgent(Agent):
    name = "dialogue"
    publishes = (D.INTERPRETATION, D.REPLY, D.TURN_STATUS, P.INSTRUCTIONS, P.CANCEL)
    Config = DialogueConfig

    def __init__(self, bus, clock=None, config: DialogueConfig | None = None, *, model=None):
        super().__init__(bus, clock, config)
        self._model = model
        self._dialogue = None
        self._dialogue_revision: str | None = None  # the map the discourse's references point into
        self.world_map: MapFollower[Scene] = MapFollower(self, Scene.from_layout,
                                                          timeout_s=self.config.world_timeout_s)
        self._state: W.WorldState | None = None
        self._first_state = asyncio.Event()
        self._state_changed = asyncio.Event()
        self._turn_sizes: dict[str, int] = {}  # turn id -> instructions issued
        self._turn_done: dict[str, int] = {}
        self._turn_finals: dict[str, list[P.TaskStatus]] = {}  # open turns' final task reports so far
        self._turn_reports: dict[str, int] = {}  # open turns' spoken reports so far

    async def setup(self) -> None:
        if self._model is None:
            from dialogue.training import load_model

            self._model = load_model()
        import dialogue.discourse  # noqa: F401  (import the language side now, not on the first utterance)
        import dialogue.scene_kb  # noqa: F401

        await self.world_map.try_now()  # the home's scene too, if world already serves it

    @on(W.WORLD_STATE)
    async def on_world_state(self, msg: W.WorldState) -> None:
        self._state = msg
        self._first_state.set()
        self._state_changed.set()
        await self.world_map.follow(msg.map_revision)

    async def run(self) -> None:
        """Fetch world's map as soon as world serves it (so the first utterance does not wait for
        it), then watch the agents that carry out instructions: if the planner or the body dies
        mid-task, stop everything and say so instead of leaving the user waiting for a report that
        will never come."""
        watch = self.bus.watch_liveliness("*")
        try:
            await self.world_map.get()
            async for ev in watch:
                if ev.agent in EXECUTORS and not ev.alive and self._open_turns():
                    self._abandon(ev.agent)
        finally:
            watch.close()

    def _open_turns(self) -> list[str]:
        return [t for t, n in self._turn_sizes.items() if self._turn_done.get(t, 0) < n]

    def _abandon(self, agent: str) -> None:
        turns = self._open_turns()
        self.log.warning("dialogue.executor_lost", agent=agent, turns=turns)
        self.publish(P.CANCEL, P.CancelRequest(reason=f"{agent} stopped"))
        for t in turns:
            self._turn_done[t] = self._turn_sizes[t]
            self._report(t, EXECUTOR_LOST[agent])
            self._close_turn(t, "failed", "executor_lost", f"the {agent} agent stopped before the turn ended")

    async def _kb(self):
        """The knowledge base of this moment: world's map with everything where the latest state has it."""
        from dialogue.scene_kb import SceneKnowledgeBase

        if self._state is None:  # world states come at 10 Hz: wait for one rather than guess the gripper
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self._first_state.wait(), self.config.world_timeout_s)
        current = await self.world_map.get(wait_s=self.config.world_timeout_s)
        s = self._state
        if s is not None and s.map_revision != current.revision:  # a new map: take it before grounding
            await self.world_map.follow(s.map_revision)
            current = self.world_map.current
            s = await self._state_of(current.revision)
        base = current.built
        if s is None:  # world has not reported yet: the home as the map draws it
            return SceneKnowledgeBase(base, robot_pose=tuple(current.layout.robot.pose)), current.revision
        if s.map_revision != current.revision:  # a state of some other map is no model of this one
            raise MapUnavailable(f"world's state names map revision {s.map_revision!r}, not {current.revision!r}")
        moves = state_positions(base, s)
        scene = base.with_positions(moves) if moves else base
        return SceneKnowledgeBase(scene, robot_pose=s.robot.pose, holding=s.robot.holding), current.revision

    async def _state_of(self, revision: str) -> W.WorldState:
        """The latest state once it is one of map ``revision`` (a map just changed: its first state is
        on its way), waiting at most ``world_timeout_s``; the stale one if none comes."""
        loop = asyncio.get_running_loop()
        end = loop.time() + self.config.world_timeout_s
        while self._state.map_revision != revision and loop.time() < end:
            self._state_changed.clear()
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self._state_changed.wait(), max(0.0, end - loop.time()))
        return self._state

    @on(D.UTTERANCE)
    async def on_utterance(self, msg: D.UtteranceEvent) -> None:
        text = bounded(msg.text)
        turn_id = msg.turn_id[:64] or mint_turn_id(self.name)
        if STOP.match(text):
            self.publish(P.CANCEL, P.CancelRequest(reason=text))
            turn = self._dialogue.turn + 1 if self._dialogue else 1
            if self._dialogue is not None:
                self._dialogue.turn = turn
                self._dialogue.pending = None
            self._answer(D.Interpretation(utterance=text, reply="Okay, I'm stopping.", turn=turn, turn_id=turn_id))
            return
        try:
            kb, revision = await self._kb()  # a state that does not fit the map (KeyError) is no model
        except (MapUnavailable, KeyError, ValueError) as exc:
            self.log.warning("dialogue.no_world_model", error=str(exc))
            self._answer(D.Interpretation(utterance=text, reply="I can't see the house right now. Please try again.",
                                          turn=-1, turn_id=turn_id), cause="no_world_model")
            return
        if self._dialogue is None or revision != self._dialogue_revision:
            from dialogue import Dialogue

            turn = self._dialogue.turn if self._dialogue is not None else None
            self._dialogue = Dialogue(kb, self._model)  # a new home: nothing said before refers into it
            self._dialogue_revision = revision
            if turn is not None:
                self._dialogue.turn = turn
        else:
            self._dialogue.kb = kb
        try:
            interp = self._dialogue.interpret(text)
        except Exception:  # a bug in understanding must not leave the user without an answer
            self.log.exception("dialogue.interpret_failed", utterance=text)
            self._answer(D.Interpretation(utterance=text, turn=self._dialogue.turn, turn_id=turn_id,
                                          reply="Sorry, I got confused by that. Could you say it another way?"),
                         cause="not_understood")
            return
        interp = msgspec.structs.replace(interp, turn=self._dialogue.turn, turn_id=turn_id)
        self._emit(interp)
        runnable = D.runnable(interp.instructions)
        if len(runnable) < len(interp.instructions):  # "forget it", "no wait, the living room"
            for t in self._open_turns():
                self.publish(P.CANCEL, P.CancelRequest(turn_id=t, reason=text))
        if not runnable or interp.clarification is not None:
            self._close_answered(turn_id)
            return
        self._turn_sizes[turn_id] = len(runnable)
        self._turn_finals[turn_id] = []
        self._turn_reports[turn_id] = 0
        self.publish(P.INSTRUCTIONS, P.InstructionSequence(turn_id=turn_id, utterance=text, instructions=runnable))

    def _emit(self, interp: D.Interpretation) -> None:
        self.publish(D.INTERPRETATION, interp)
        if interp.reply:
            kind = "question" if interp.clarification is not None else "reply"
            self.publish(D.REPLY, D.SpokenReply(turn_id=interp.turn_id, text=interp.reply, kind=kind))

    def _answer(self, interp: D.Interpretation, cause: D.TurnCause = "answered") -> None:
        self._emit(interp)
        self._close_answered(interp.turn_id, cause)

    def _close_answered(self, turn_id: str, cause: D.TurnCause = "answered") -> None:
        """A turn that asks for no work (a reply, a question, a stop) ends with its answer."""
        self.publish(D.TURN_STATUS, D.TurnStatus(turn_id=turn_id, status="answered", cause=cause))

    def _report(self, turn_id: str, text: str) -> None:
        self._turn_reports[turn_id] = self._turn_reports.get(turn_id, 0) + 1
        self.publish(D.REPLY, D.SpokenReply(turn_id=turn_id, text=text, kind="report"))

    @on(P.TASK_STATUS)
    async def on_task_status(self, msg: P.TaskStatus) -> None:
        if not msg.final:
            return
        turn = msg.turn_id
        finals = self._turn_finals.get(turn)
        if finals is None:  # not a turn of ours, or closed already: the user was told
            return
        finals.append(msg)
        if self.config.speak_reports:
            if msg.status == "failed" and msg.reason and msg.cause != "earlier_failed":
                self._report(turn, msg.reason)
            elif msg.status == "succeeded" and msg.reason:  # e.g. where a put-down left the object
                self._report(turn, msg.reason)
        done = self._turn_done[turn] = self._turn_done.get(turn, 0) + 1
        if done == self._turn_sizes.get(turn):
            if self.config.speak_reports and msg.status == "succeeded":
                self._report(turn, "Done.")
            self._close_turn(turn, *_turn_outcome(finals))

    def _close_turn(self, turn_id: str, status: D.TurnEnd, cause: D.TurnCause, reason: str) -> None:
        """Say once how a turn ended (a report arriving after the turn was given up changes nothing)."""
        if self._turn_finals.pop(turn_id, None) is None:
            return
        self.publish(D.TURN_STATUS, D.TurnStatus(turn_id=turn_id, status=status, cause=cause, reason=reason,
                                                 tasks=self._turn_sizes.get(turn_id, 0),
                                                 reports=self._turn_reports.pop(turn_id, 0)))
