"""The exercise coach as one system in one process (seed ch. 3–6; DESIGN.md ``hearth coach``).

``run_coach(CoachOptions(user="Alice"), say=print)`` starts, on an in-memory bus with the virtual
clock: ``world`` (the Bandit body and the camera), ``user_sim`` (the simulated older adult),
``perception`` (camera frames → arm angles), ``coach``, ``speech``, ``database`` and ``action``
(the physical or the on-screen Bandit); runs one session to its end and returns the ``--json``
document (``run_summary``). ``play_coach(bus, clock, opts, say)`` is the same on a caller's bus
and clock (``hearth demo``).

Perception (``CoachOptions.perception``) — the vision pipeline is what costs time. Measured here
(CPU seconds of the one process, ≈ wall time on an idle core; this machine's 2 shared cores were
often 3–6× slower in wall time):

* ``camera``: user_sim's arm angles → the world renders 640×480 frames at ``camera_hz`` (raw
  ``mono8`` in process, no PNG) → the perception agent recognises them → the coach; ≈ 5 ms CPU
  per frame in all (render ≈ 1, recognition ≈ 4; recognition runs on a second thread, overlapping
  the next frame, when a core is free). A 2-minute session: ≈ 5.5 s at 10 Hz; 20 minutes: ≈ 65 s
  CPU at 10 Hz.
* ``direct``: user_sim publishes its true angles as the arm state, camera and vision skipped
  (labelled: header source ``user_sim``, ``face_detected`` False). 20 minutes ≈ 2.6 s.
* ``auto`` (default): ``camera`` for sessions up to ``CAMERA_AUTO_MAX_MIN`` minutes (≤ 30 s at
  10 Hz), else ``direct``; the document says which ran.

The coach's world has no laser and steps its physics once per tick (the robot never drives; the
Bandit's speed-limited joints are exact at any step), 10 Hz without a camera, 20 Hz with one.
The database commits each record with SQLite ``synchronous=NORMAL`` in WAL mode: a killed process
loses nothing committed (a power cut may lose the last records); FULL's fsync per record cost
≈ 7 s of waiting in a 20-minute session.

Speech uses the estimated timing by default (``speech="estimate"``): on the virtual clock nothing
is heard, and espeak-ng (≈ 50 ms per new utterance, on a thread that stops virtual time) would
add ≈ 10 s to a 20-minute session; ``speech="auto"`` uses espeak-ng when installed.
"""
from __future__ import annotations

import asyncio
import contextlib
import random
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass

from agents.runtime.clock import run_virtual
from agents.runtime.memory_bus import MemoryBus
from agents.runtime.runner import Runner

PERCEPTION = ("auto", "camera", "direct")
CAMERA_AUTO_MAX_MIN = 5.0  # auto: sessions up to this long go through the camera
SPEECH_ENGINES = ("estimate", "auto")
STEP_HZ = 20.0  # world ticks per clock second with a camera: it renders every round(STEP_HZ / camera_hz) ticks
DIRECT_STEP_HZ = 10.0  # … and without one (the Bandit's joints need no more)


class CoachRunError(ValueError):
    """Bad options for a coaching run, or a session that did not end."""


@dataclass(frozen=True)
class CoachOptions:
    user: str = "friend"
    minutes: float = 20.0
    profile: str = "typical"  # simulated user: typical | frail | fit
    condition: str = "relational"  # relational | plain (Study 1)
    choice: bool = False  # the user picks the games by yes/no prompts (Study 2)
    virtual: bool = False  # the on-screen Bandit instead of the physical one (ch. 6)
    seed: int | None = None  # the session's and the simulated user's seed; None: drawn (see ``seed_drawn``)
    perception: str = "auto"  # auto | camera | direct (see the module docstring)
    camera_hz: float = 10.0  # camera frames per clock second (a divisor of 20 Hz is exact)
    data: str | None = None  # data folder (--data), else $HEARTH_DATA, else the per-user folder
    speech: str = "estimate"  # estimate | auto (espeak-ng when installed)
    record: str | None = None  # MCAP file to record the bus into
    rerun_save: str | None = None  # a rerun recording of the session (camera, arm skeleton, transcript)
    rerun_connect: str | None = None  # or stream to a running rerun viewer
    home: str = "coach1"  # the bus's {home} segment
    map: str = "apartment"  # the world the robot stands in (the coach never drives)
    game_selection: str | None = None  # override: schedule | random | user_choice | fixed_cycle
    vision: str = "auto"  # perception's path: seed (dark curtain) | room (learned background) | auto per session
    user_events: str = ""  # the simulated person's scripted behaviour (world2d.user_model.parse_user_events)
    next_session: str | None = None  # the next planned session, named in the farewell
    seed_drawn: bool = False  # set when no seed was given and one was drawn for this session

    def __post_init__(self) -> None:
        from skills.coach.types import CoachError
        from world2d.user_model import parse_user_events

        if self.seed is None:  # every session different by default; the seed is printed and stored
            object.__setattr__(self, "seed", random.SystemRandom().randrange(2**31))
            object.__setattr__(self, "seed_drawn", True)
        try:
            parse_user_events(self.user_events)
        except CoachError as exc:
            raise CoachRunError(str(exc)) from None
        self._check()

    def _check(self) -> None:
        from agents.coach import CONDITIONS
        from skills.coach.config import GAME_SELECTIONS
        from world2d.user_model import PROFILES

        if not self.user.strip():
            raise CoachRunError("user name must not be empty")
        if not 1.0 <= self.minutes <= 180.0:
            raise CoachRunError(f"minutes must be within 1..180, got {self.minutes}")
        if self.profile not in PROFILES:
            raise CoachRunError(f"profile must be one of {sorted(PROFILES)}, got {self.profile!r}")
        if self.condition not in CONDITIONS:
            raise CoachRunError(f"condition must be one of {sorted(CONDITIONS)}, got {self.condition!r}")
        if self.perception not in PERCEPTION:
            raise CoachRunError(f"perception must be one of {PERCEPTION}, got {self.perception!r}")
        if not 0.5 <= self.camera_hz <= STEP_HZ:
            raise CoachRunError(f"camera_hz must be within 0.5..{STEP_HZ:g}, got {self.camera_hz}")
        if self.speech not in SPEECH_ENGINES:
            raise CoachRunError(f"speech must be one of {SPEECH_ENGINES}, got {self.speech!r}")
        if self.vision not in ("seed", "room", "auto"):
            raise CoachRunError(f"vision must be seed, room or auto, got {self.vision!r}")
        if self.game_selection is not None and self.game_selection not in GAME_SELECTIONS:
            raise CoachRunError(f"game_selection must be one of {GAME_SELECTIONS}, got {self.game_selection!r}")

    @property
    def perception_mode(self) -> str:
        """``camera`` or ``direct``: what ``auto`` resolves to for this session length."""
        if self.perception != "auto":
            return self.perception
        return "camera" if self.minutes <= CAMERA_AUTO_MAX_MIN else "direct"

    @property
    def selection(self) -> str:
        return self.game_selection or ("user_choice" if self.choice else "schedule")

    @property
    def embodiment(self) -> str:
        return "virtual" if self.virtual else "physical"

    @property
    def effective_camera_hz(self) -> float:
        return STEP_HZ / max(1, round(STEP_HZ / self.camera_hz))


def coach_agents(bus, clock, opts: CoachOptions) -> dict:
    """The agents of one coaching system, by name (not started)."""
    from agents.action import ActionAgent, ActionConfig
    from agents.coach import CoachAgent, CoachAgentConfig
    from agents.database import DatabaseAgent, DatabaseConfig
    from agents.perception import PerceptionAgent, PerceptionAgentConfig
    from agents.speech import SpeechAgent, SpeechConfig
    from agents.user_sim import UserSimAgent, UserSimConfig
    from agents.world import WorldAgent, WorldAgentConfig
    from world2d.layout import load_map
    from world2d.world import World, WorldConfig

    camera = opts.perception_mode == "camera"
    step_hz = STEP_HZ if camera else DIRECT_STEP_HZ
    world_cfg = WorldAgentConfig(map=opts.map, seed=opts.seed, step_hz=step_hz, state_hz=step_hz / 4,
                                 camera_hz=opts.camera_hz if camera else 0.0, camera_encoding="mono8")
    # The coach never drives: no laser, and one physics step per world tick (the Bandit's joints are
    # speed-limited per step, exact at any step size; nothing else moves) — 5-10× less physics than 10 ms.
    physics = World(load_map(opts.map), WorldConfig(seed=opts.seed, laser_enabled=False, substep_s=1.0 / step_hz))
    agents = {
        "world": WorldAgent(bus, clock, world_cfg, world=physics),
        "user_sim": UserSimAgent(bus, clock, UserSimConfig(profile=opts.profile, seed=opts.seed, user=opts.user,
                                                           perception=opts.perception_mode,
                                                           events=opts.user_events)),
        "coach": CoachAgent(bus, clock, CoachAgentConfig(
            user=opts.user, minutes=opts.minutes, condition=opts.condition, game_selection=opts.selection,
            embodiment=opts.embodiment, seed=opts.seed, autostart=True, next_session=opts.next_session)),
        "speech": SpeechAgent(bus, clock, SpeechConfig(engine=opts.speech)),
        "database": DatabaseAgent(bus, clock, DatabaseConfig(data_dir=opts.data, synchronous="NORMAL")),
        "action": ActionAgent(bus, clock, ActionConfig(embodiment=opts.embodiment, watch_obstacles=False)),
    }
    if camera:
        agents["perception"] = PerceptionAgent(bus, clock, PerceptionAgentConfig(vision=opts.vision, body="renderer",
                                                                                overlap=True))
    if opts.rerun_save or opts.rerun_connect:
        from agents.inspector import InspectorAgent, InspectorConfig

        agents["inspector"] = InspectorAgent(bus, clock, InspectorConfig(save=opts.rerun_save,
                                                                         connect=opts.rerun_connect))
    return agents


def run_summary(opts: CoachOptions, agents: dict, watch, ended) -> dict:
    """The ``hearth coach --json`` document."""
    from skills.coach.measures import speech_stats
    from world2d.user_model import parse_user_events

    world, action = agents["world"], agents["action"]
    perception = agents.get("perception")
    freezes = [e.start_s for e in parse_user_events(opts.user_events) if e.kind == "freeze"]
    first_check_in = watch.check_ins[0] if watch.check_ins else None
    after = [first_check_in - f for f in freezes if first_check_in is not None and f <= first_check_in]
    return {
        "user": opts.user,
        "session": ended.session,
        "minutes": opts.minutes,
        "sim_seconds": round(ended.t_s, 2),
        "profile": opts.profile,
        "seed": opts.seed,
        "seed_drawn": opts.seed_drawn,
        "user_events": opts.user_events,
        "condition": opts.condition,
        "game_selection": opts.selection,
        "embodiment": opts.embodiment,
        "perception": opts.perception_mode,
        "camera_hz": opts.effective_camera_hz if perception is not None else None,
        "speech": {"engine": opts.speech, **speech_stats(watch.said)},
        "safety": {"check_ins": len(watch.check_ins), "alerts": len(watch.alerts),
                   "first_check_in_after_s": round(after[0], 2) if after else None,
                   "alert_reasons": [a.reason for a in watch.alerts]},
        "greeting": watch.greeting,
        "measures": dict(ended.summary),
        "pipeline": {
            "camera_frames": world._frame_seq,
            "perception_frames": perception.frames if perception is not None else 0,
            "perception_in_flight": perception.in_flight if perception is not None else 0,  # the last frame
            "perception_bad_frames": perception.bad_frames if perception is not None else 0,
            "user_steps": agents["user_sim"].steps,
            "button_presses": len(agents["user_sim"].presses),
            "demonstrations": watch.demonstrations,
            "demonstrations_reached_on_body": watch.reached if opts.embodiment == "physical" else None,
            "body_commands": action.body_commands,
            "robot_view_frames": action.view_frames,
        },
        "database": str(agents["database"].path),
        "summary_stored": watch.summary_stored.done() and watch.summary_stored.result(),
        "records_refused": watch.records_refused,
        "record": opts.record,
        "options": asdict(opts),
    }


async def play_coach(bus, clock, opts: CoachOptions, say: Callable[[str], None] = lambda s: None) -> dict:
    """Run one session on ``bus``/``clock`` (virtual or wall) and return ``run_summary``."""
    from agents.systems.coach_transcript import SessionWatch
    from agents.database.store import data_dir

    data_dir(opts.data)  # DataDirError now, before anything starts, if the folder is unusable
    agents = coach_agents(bus, clock, opts)
    say(f"coach: {opts.user}, {opts.minutes:g} min, {opts.condition}, {opts.selection}, {opts.embodiment} robot, "
        f"profile {opts.profile}, perception {opts.perception_mode}"
        + (f" at {opts.effective_camera_hz:g} Hz" if opts.perception_mode == "camera" else " (camera skipped)"))
    async with contextlib.AsyncExitStack() as stack:
        if opts.record:
            from agents.tools.recording import record_bus

            await stack.enter_async_context(record_bus(bus, opts.record, clock, threaded=True))  # raw frames
        watch = SessionWatch(bus, clock, say, watch_body=not opts.virtual)
        stack.push_async_callback(watch.close)
        runner = await stack.enter_async_context(Runner(bus, clock))
        await runner.start(*agents.values())
        limit = opts.minutes * 60.0 + 900.0
        try:
            ended = await asyncio.wait_for(asyncio.shield(watch.ended), limit)
        except TimeoutError:
            raise CoachRunError(f"the session did not end within {limit:.0f} s of clock time") from None
        with contextlib.suppress(TimeoutError):  # the database commits the summary record it was sent
            await asyncio.wait_for(asyncio.shield(watch.summary_stored), 10.0)
        doc = run_summary(opts, agents, watch, ended)
    say(f"database: {doc['database']}")
    return doc


def run_coach(opts: CoachOptions, *, say: Callable[[str], None] = lambda s: None) -> dict:
    """``play_coach`` on a fresh in-memory bus and virtual clock; adds ``wall_seconds``."""
    t0 = time.perf_counter()

    async def main(clock):
        bus = MemoryBus(opts.home)
        try:
            return await play_coach(bus, clock, opts, say)
        finally:
            await bus.close()

    doc = run_virtual(main)
    doc["wall_seconds"] = round(time.perf_counter() - t0, 2)
    return doc
