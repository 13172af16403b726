"""``planning``: turns each interpreted instruction into a task plan and supervises its execution.

Instructions of one utterance run in order (seed §9.1.1); the last one plans to the field's
maximum, earlier ones stop early (``in_sequence``, §7.4). Each plan step goes to ``action`` and
its result is awaited; when the laser shows the path blocked by something not in the map (a person
walking, a dropped object — Fig. 9.3) the rest of the instruction is replanned around it, up to
``max_replans`` times. "Stop" (a ``CancelRequest``) cancels what is running and what is queued.
Every task reports ``planned → running → succeeded | failed | canceled`` with a reason a person
can understand.

Where the robot picks something up is remembered (position and support), so "put it back" returns it
to that spot; a put-down or put-back reports where the object went. In a sequence every step plans
from the state the one before left; the step that fails says which step it was and what had been
done already, and what was done stays done.
"""
from __future__ import annotations

import asyncio
import math
import threading
import uuid

import cv2
import msgspec
import numpy as np

from bus_schemas import action as A
from bus_schemas import planning as P
from bus_schemas import world as W
from bus_schemas.dialogue import Instruction
from agents.runtime.agent import Agent, on
from agents.runtime.world_map import FollowedMap, MapFollower, MapUnavailable
from skills.grid import Grid
from skills.planning import PlanningError, plan_instruction, prepare
from skills.scene import Scene
from world2d.robot import PioneerSpec


FLOOR_OBJECT_RADIUS_M = 0.15
# The failure reason of a step whose body died: said to the user as it is (the dialogue, which also
# watches the body, says the same kind of sentence when it notices first).
BODY_LOST = "I can't move right now, so I stopped."
STOPPED = "You asked me to stop."


_GRIDS: dict[tuple, Grid] = {}  # Scene.static_key() -> prepared grid, shared by the planners of a process
_GRIDS_LOCK = threading.Lock()  # planners prepare grids in worker threads: one builds, the others wait


def shared_grid(scene: Scene) -> Grid:
    """The prepared planning grid of a scene's walls and furniture, built once per process.

    A grid depends only on the static part of the scene (``Grid.static_key``) and its caches are keyed
    by geometry, so planners of the same home (tests, ``hearth home`` runs) can share it.
    """
    key = scene.static_key()
    with _GRIDS_LOCK:
        grid = _GRIDS.get(key)
        if grid is None:
            if len(_GRIDS) >= 4:
                _GRIDS.clear()
            grid = Grid(scene)
            prepare(grid)
            _GRIDS[key] = grid
    return grid


NO_MAP = "I don't know the layout of the house yet, so I can't plan that. Please try again in a moment."


class PlanningConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    world_timeout_s: float = 10.0  # how long an instruction waits for world's map before it fails
    max_replans: int = 3
    step_timeout_s: float = 300.0
    field_images: bool = True  # attach the goal field as a PNG to each TaskPlan (for the inspector)


def to_bus_step(step) -> P.PlanStep:
    return P.PlanStep(kind=step.kind, path=tuple((float(x), float(y)) for x, y in step.path),
                      goal=None if step.goal is None else tuple(float(v) for v in step.goal),
                      object_id=step.object_id,
                      point=None if step.place_point is None else tuple(float(v) for v in step.place_point),
                      target=step.target_furniture, person_id=step.person_id)


def field_png(field: np.ndarray | None) -> bytes:
    if field is None:
        return b""
    img = np.flipud(np.clip(field, 0.0, 1.0) * 255).astype(np.uint8)  # north up
    ok, png = cv2.imencode(".png", img)
    return png.tobytes() if ok else b""


class PlanningAgent(Agent):
    name = "planning"
    publishes = (P.PLAN, P.TASK_STATUS, P.ACTION_REQUEST)
    Config = PlanningConfig

    def __init__(self, bus, clock=None, config: PlanningConfig | None = None):
        super().__init__(bus, clock, config)
        # The home is world's map (MapFollower): base scene, grid and mapped positions follow its revision.
        self.world_map: MapFollower = MapFollower(self)
        self._revision: str | None = None
        self.layout = None
        self.base_scene: Scene | None = None
        self._scenes: dict[tuple, Scene] = {}
        self._grid: Grid | None = None
        self._map_positions: dict[str, tuple[float, float]] = {}
        self._state: W.WorldState | None = None
        self._state_changed = asyncio.Event()
        self._queue: asyncio.Queue[P.InstructionSequence] = asyncio.Queue()
        self._results: dict[str, asyncio.Future] = {}
        self._running: asyncio.Task | None = None
        self._canceled_turns: set[str] = set()
        self._queued_turns: set[str] = set()  # turns received and not finished: what "stop" stops
        self._origins: dict[str, tuple[tuple[float, float], str | None]] = {}  # object -> (where, support) at pick-up

    def _adopt(self, current: FollowedMap) -> None:
        """Take a map world serves: the scene of its walls and furniture, where its objects start."""
        if current.revision == self._revision:
            return
        self.layout = current.layout
        # Plan with the circle that covers the whole Pioneer footprint (nose included), so a goal
        # beside furniture never puts the bumper against it.
        self.base_scene = Scene.from_layout(self.layout, robot_radius=PioneerSpec().radius_m)
        self._map_positions = {o.id: (round(o.position[0], 2), round(o.position[1], 2)) for o in self.layout.objects}
        self._scenes = {}  # new objects, not cleared ones: a plan may be reading the old ones in its thread
        self._grid = None
        self._origins = {}  # spots of the old home mean nothing in the new one
        self._revision = current.revision

    async def _ensure_map(self, wait_s: float | None) -> None:
        self._adopt(await self.world_map.get(wait_s=wait_s))

    async def setup(self) -> None:
        """Build the planning grid and search graph of the home before the first instruction arrives
        (≈0.8 s on the home map), so the user does not wait for it — in a worker thread, so agents
        sharing the loop keep going meanwhile — when world already serves its map (in one process it
        does: queryables are declared before any setup); otherwise ``run`` waits for world first."""
        if await self.world_map.try_now():
            self._adopt(self.world_map.current)
            await self.run_in_thread(self._scene_now)

    # -- inputs ------------------------------------------------------------------------------
    @on(W.WORLD_STATE)
    async def on_world_state(self, msg: W.WorldState) -> None:
        self._state = msg
        self._state_changed.set()
        if await self.world_map.follow(msg.map_revision):
            self._adopt(self.world_map.current)

    @on(A.RESULT)
    async def on_action_result(self, msg: A.ActionResult) -> None:
        fut = self._results.pop(msg.request_id, None)
        if fut is not None and not fut.done():
            fut.set_result(msg)

    @on(P.INSTRUCTIONS)
    async def on_instructions(self, msg: P.InstructionSequence) -> None:
        for i, ins in enumerate(msg.instructions):
            self.publish(P.TASK_STATUS, P.TaskStatus(turn_id=msg.turn_id, index=i, status="planned"))
        self._queued_turns.add(msg.turn_id)
        self._queue.put_nowait(msg)

    @on(P.CANCEL)
    async def on_cancel(self, msg: P.CancelRequest) -> None:
        self._canceled_turns |= self._queued_turns if not msg.turn_id else {msg.turn_id}
        if self._running is not None and not self._running.done():
            self._running.cancel()

    async def run(self) -> None:
        """Execute queued instruction sequences one at a time, in order, while watching the body, and
        meanwhile wait for world's map (if ``setup`` did not get it) and build its grid. A sequence that
        comes while world is away waits ``world_timeout_s`` for the map, then fails with a sentence."""
        background = [self.spawn(self._prepare(), name="prepare-map"),
                      self.spawn(self._watch_action(), name="watch-action")]
        try:
            await self._execute_queue()
        finally:
            for task in background:
                task.cancel()
            await asyncio.gather(*background, return_exceptions=True)

    async def _prepare(self) -> None:
        await self._ensure_map(wait_s=None)
        await self.run_in_thread(self._scene_now)

    async def _watch_action(self) -> None:
        """A step waiting on an action agent that died ends at once, not at ``step_timeout_s``."""
        async with self.bus.watch_liveliness("action") as watch:
            async for ev in watch:
                if not ev.alive:
                    for rid, fut in list(self._results.items()):
                        if not fut.done():
                            fut.set_result(A.ActionResult(request_id=rid, ok=False, code="failed",
                                                          reason=BODY_LOST))
                    self._results.clear()

    async def _execute_queue(self) -> None:
        while True:
            seq = await self._queue.get()
            self._running = self.spawn(self._run_sequence(seq), name="sequence")
            try:
                await self._running
            except asyncio.CancelledError:
                if asyncio.current_task().cancelling():
                    raise
            finally:
                self._queued_turns.discard(seq.turn_id)
                self._canceled_turns.discard(seq.turn_id)

    # -- planning ----------------------------------------------------------------------------
    def _scene_now(self, state: W.WorldState | None = None) -> tuple[Scene, Grid, dict]:
        """The scene with objects where ``state`` says they are (cached per arrangement) and the grid."""
        s = state
        moves: dict[str, tuple[float, float]] = {}
        people: dict[str, tuple[float, float]] = {}
        if s is not None:
            for o in s.objects:
                pos = (round(o.position[0], 2), round(o.position[1], 2))
                if self.base_scene.has(o.id) and pos != self._map_positions.get(o.id):
                    moves[o.id] = pos  # only what moved: an unchanged home keeps the grid built in setup()
            people = {p.id: tuple(p.position) for p in s.people}
        key = tuple(sorted(moves.items()))
        scene = self._scenes.get(key)
        if scene is None:
            scene = self.base_scene.with_positions(moves) if moves else self.base_scene
            if len(self._scenes) > 8:
                self._scenes.clear()
            self._scenes[key] = scene
        if self._grid is None or self._grid.static_key != scene.static_key():
            self._grid = shared_grid(scene)  # one grid serves every arrangement of the same walls and furniture
        return scene, self._grid, people

    def _put_back_point(self, ins: Instruction, holding: str | None):
        """The spot to return the held object to when the instruction asks to put it back."""
        if not ins.put_back or holding is None or holding not in self._origins:
            return None
        point, support = self._origins[holding]
        if ins.reference and ins.reference[0] not in (support, holding):
            return None  # "put it back on the table" when it came from the couch: the table it is
        return point

    def _plan(self, ins: Instruction, in_sequence: bool, obstacles, s: W.WorldState | None):
        """Plan ``ins`` from world state ``s`` (a snapshot: this runs in a worker thread); the plan and
        its goal field as PNG."""
        scene, grid, people = self._scene_now(s)
        held_by = {o.id: o.held_by for o in s.objects if o.held_by} if s is not None else {}
        if ins.figure in held_by and ins.command in ("object_movement", "object_retrieval", "object_action"):
            who = held_by[ins.figure]
            name = scene.get(ins.figure).name if scene.has(ins.figure) else ins.figure
            person = "you have" if who == (scene.speaker().id if scene.speaker() else None) else f"{who} has"
            raise PlanningError(f"I can't; {person} the {name} now.")
        pose = s.robot.pose if s is not None else tuple(self.layout.robot.pose)
        holding = s.robot.holding if s is not None else None
        # objects lying on the floor are obstacles the map does not have (except the one to fetch)
        floor = tuple((o.position[0], o.position[1], FLOOR_OBJECT_RADIUS_M) for o in (s.objects if s else ())
                      if o.on is None and o.in_ is None and not o.held and o.held_by is None and o.id != ins.figure)
        plan = plan_instruction(scene, grid, ins, robot_pose=pose, holding=holding, in_sequence=in_sequence,
                                extra_obstacles=floor + tuple(obstacles), people=people,
                                return_field=self.config.field_images,
                                put_back=self._put_back_point(ins, holding))
        return plan, field_png(plan.field)

    async def _run_sequence(self, seq: P.InstructionSequence) -> None:
        instructions = _hold_between(seq.instructions)
        n = len(instructions)
        turn = seq.turn_id
        try:
            await self._ensure_map(wait_s=self.config.world_timeout_s)
        except MapUnavailable:
            for i in range(n):
                self._status(turn, i, "failed", "cannot_plan", NO_MAP)
            return
        await self._await_state(lambda st: st.map_revision == self._revision)  # not a state of a replaced map
        failed_reason: str | None = None
        done: list[str] = []
        for i, ins in enumerate(instructions):
            if turn in self._canceled_turns:
                self._status(turn, i, "canceled", "stopped", STOPPED)
                continue
            if failed_reason is not None:
                self._status(turn, i, "failed", "earlier_failed", f"I did not do this because {failed_reason}")
                continue
            try:
                cause, reason, path = await self._run_instruction(turn, i, ins, in_sequence=i < n - 1)
            except asyncio.CancelledError:
                for j in range(i, n):
                    self._status(turn, j, "canceled", "stopped", STOPPED)
                raise
            if cause == "done":
                self._status(turn, i, "succeeded", cause, reason, path)
                done.append(_quoted(ins, i))
            else:
                if n > 1:
                    reason = self._sequence_failure(ins, i, n, reason, done)
                self._status(turn, i, "failed", cause, reason, path)
                failed_reason = f"I stopped at step {i + 1}." if n > 1 else _lower_first(reason)

    def _sequence_failure(self, ins: Instruction, i: int, n: int, reason: str, done: list[str]) -> str:
        """The failure of step i of n: which step, why, what was done before and stays done."""
        text = f"I stopped at step {i + 1} of {n} ({_quoted(ins, i)}): {reason.rstrip('.')}."
        if done:
            text += f" I had done {_join(done)}."
        holding = self._state.robot.holding if self._state is not None else None
        if holding is not None:
            text += f" I'm holding the {self._name(holding)}."
        return text

    def _name(self, entity_id: str | None) -> str:
        if entity_id is None:
            return ""
        return self.base_scene.get(entity_id).name if self.base_scene.has(entity_id) else entity_id

    def _status(self, turn_id: str, index: int, status: P.Status, cause: P.TaskCause, reason: str | None = None,
                path=()) -> None:
        """A task's final report."""
        self.publish(P.TASK_STATUS, P.TaskStatus(turn_id=turn_id, index=index, status=status, cause=cause,
                                                 reason=reason, path=tuple(path), final=True))

    async def _run_instruction(self, turn: str, index: int, ins: Instruction, *,
                               in_sequence: bool) -> tuple[P.TaskCause, str | None, list]:
        """Plan and carry out one instruction, replanning around what blocks it: (cause, reason, path)."""
        obstacles: list[tuple[float, float, float]] = []
        executed: list[tuple[float, float]] = []
        for attempt in range(self.config.max_replans + 1):
            try:  # off the loop: dialogue keeps answering while a plan is computed
                plan, png = await self.run_in_thread(self._plan, ins, in_sequence, tuple(obstacles), self._state)
            except PlanningError as exc:
                return "cannot_plan", exc.reason, executed
            steps = tuple(to_bus_step(s) for s in plan.steps)
            self.publish(P.PLAN, P.TaskPlan(turn_id=turn, index=index, instruction=ins, steps=steps, attempt=attempt,
                                            summary=plan.summary, field_png=png))
            self.publish(P.TASK_STATUS, P.TaskStatus(turn_id=turn, index=index, status="running"))
            blocked = False
            for k, step in enumerate(steps):
                if step.kind == "pick":
                    self._remember_origin(step.object_id)
                res = await self._do(step)
                executed.extend(res.path)
                if res.ok:
                    if step.kind in ("pick", "place", "handover"):
                        held = step.object_id if step.kind == "pick" else None
                        await self._await_state(lambda st, held=held: st.robot.holding == held)
                    continue
                if res.code == "blocked" and self._arrived_touching(step, steps[k + 1:k + 2]):
                    # the bumper touched the furniture on the last centimetres to a manipulation
                    # spot: close enough for the arm; face the way the plan meant and go on
                    self.log.info("planning.touched_at_goal", turn=turn, index=index, goal=step.goal)
                    turn_res = await self._do(P.PlanStep(kind="turn", goal=step.goal))
                    if turn_res.ok:
                        continue
                if res.code == "blocked":
                    obstacles.extend(res.blocked_by or ())
                    blocked = True
                    break
                return "body_failed", res.reason or "something went wrong", executed
            if not blocked:
                return "done", self._success_report(ins, plan), executed
            self.log.info("planning.replan", turn=turn, index=index, attempt=attempt + 1, obstacles=obstacles)
        return "blocked", "My way is blocked and I could not find another way around.", executed

    def _arrived_touching(self, step: P.PlanStep, following, tolerance_m: float = 0.15) -> bool:
        """A drive stopped "blocked" this close to its goal, right before a gripper step."""
        if step.kind != "drive" or step.goal is None or not following or self._state is None:
            return False
        if following[0].kind not in ("pick", "place", "handover"):
            return False
        x, y, _ = self._state.robot.pose
        return math.dist((x, y), step.goal[:2]) <= tolerance_m

    def _remember_origin(self, object_id: str | None) -> None:
        s = self._state
        o = next((o for o in s.objects if o.id == object_id), None) if s is not None else None
        if o is not None and not o.held and o.held_by is None:
            self._origins[o.id] = (tuple(o.position), o.on or o.in_)

    def _success_report(self, ins: Instruction, plan) -> str | None:
        """Where a put-down or put-back left the object (other successes are just "Done.")."""
        place = next((st for st in reversed(plan.steps) if st.kind == "place"), None)
        if place is None or not ("put_back" in plan.variants or ins.command == "object_action"):
            return None
        f = place.target_furniture
        if f is None:
            where = "on the floor in front of me"
        else:
            e = self.base_scene.get(f)
            where = f"{'in' if e.receptacle and not e.surface else 'on'} the {e.name}"
        name = self._name(place.object_id)
        plural = name.endswith("s") and not name.endswith("ss")  # glasses, keys
        back = f" back where {'they were' if plural else 'it was'}," if "put_back" in plan.variants else ""
        return f"I put the {name}{back} {where}."

    async def _await_state(self, holds, timeout_s: float = 2.0) -> None:
        """Wait (bounded) for a world state that shows what a gripper step just did.

        The world reports on its own tick, so the state in hand can predate the gripper's result;
        planning the next instruction from it would, e.g., plan a second pick of the object held.
        """
        loop = asyncio.get_running_loop()
        end = loop.time() + timeout_s
        while self._state is None or not holds(self._state):
            self._state_changed.clear()
            try:
                await asyncio.wait_for(self._state_changed.wait(), max(0.0, end - loop.time()))
            except TimeoutError:
                return

    async def _do(self, step: P.PlanStep) -> A.ActionResult:
        rid = uuid.uuid4().hex
        fut = asyncio.get_running_loop().create_future()
        self._results[rid] = fut
        self.publish(P.ACTION_REQUEST, P.ActionRequest(request_id=rid, step=step))
        try:
            return await asyncio.wait_for(fut, self.config.step_timeout_s)
        except TimeoutError:
            self._results.pop(rid, None)
            return A.ActionResult(request_id=rid, ok=False, code="failed", reason="my body did not answer in time")
        except asyncio.CancelledError:  # the action agent hears the same CancelRequest and stops
            self._results.pop(rid, None)
            raise


def _hold_between(instructions):
    """"Take the plate off the counter and after that set it on the table": a step that moves an
    object away from somewhere and is followed by another step moving the same object keeps it in
    the gripper (a pick-up) instead of setting it down in between."""
    out = list(instructions)
    for k in range(len(out) - 1):
        ins, nxt = out[k], out[k + 1]
        if ins.command == "object_movement" and (ins.dsr or "") == "from" and ins.figure not in ("", "robot") \
                and nxt.figure in (ins.figure, "robot") and nxt.command in ("object_movement", "object_retrieval",
                                                                          "object_action"):
            out[k] = msgspec.structs.replace(ins, command="object_action", action="pick_up", dsr=None, ssr=None,
                                             reference=())
    return tuple(out)


def _quoted(ins: Instruction, i: int) -> str:
    return f'"{ins.text}"' if ins.text else f"step {i + 1}"


def _join(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _lower_first(text: str) -> str:
    text = text.rstrip(".")
    return text[:1].lower() + text[1:] + "." if text else "the step before failed."
