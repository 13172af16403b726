"""``user_sim``: the simulated older adult in front of the coach (DESIGN.md "Agents").

Wraps ``world2d.user_model.SimulatedUser(profile, seed)``. Listens to what the robot does: its
demonstrations and rests (``coach/gesture``, turned back into the coach's own actions by
``skills.coach.messages.to_action``) the moment the arms start moving, and its utterances (``speech/say``)
once the speech agent reports them finished (``speech/state``) — the user reacts to what was
*heard*. Every ``1 / rate_hz`` s of clock time it steps the model and says:

* ``perception="camera"`` (the real path): the user's arm angles on ``user_sim/arms``
  (``UserArmsCmd``), which the ``world`` agent renders into camera frames for ``perception``;
  sent when they change, and at least once a second so a late camera still sees the user.
* ``perception="direct"`` (a fast stand-in, **camera and vision skipped**): ``UserArmState``
  straight on ``perception/arm_pose``, with ``frame_seq`` counting steps, no face box,
  ``face_detected=False`` and the header source ``user_sim`` — so anything reading the topic can
  tell these states from the perception agent's. The angles are the model's true ones, without
  vision error: a long session runs in seconds instead of minutes (see ``agents.systems.coach_run``).

Button presses the model decides on (yes / no / break / attempt) go to ``coach/button``.
``events`` (``"freeze@300-660,absent@700-760,press:break@900"``, seconds from the first step)
script what the person does on top of the model (``world2d.user_model.ScriptedUser``): freeze,
leave the chair, press a button.
"""
from __future__ import annotations

import msgspec

from bus_schemas import coach as C
from bus_schemas import perception as PER
from bus_schemas import speech as SP
from bus_schemas import world as W
from bus_schemas.perception import ArmAngles
from skills.coach.messages import heard_say, to_action
from agents.runtime.agent import Agent, on
from world2d.user_model import PROFILES, ScriptedUser, SimulatedUser, parse_user_events

PERCEPTION_MODES = ("camera", "direct")
RESEND_S = 1.0  # camera mode: unchanged arms are sent again after this long (a STATE refresh)


class UserSimConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    profile: str = "typical"  # world2d.user_model.PROFILES: typical | frail | fit
    seed: int = 0  # one seed is one person (their pace and memory span)
    perception: str = "camera"  # camera: arms to the world's camera; direct: arm states, camera skipped
    rate_hz: float = 20.0  # model steps per clock second (the seed's vision rate)
    user: str = "user"  # name carried on button presses
    present: bool = True  # the user sits in front of the camera
    events: str = ""  # scripted behaviour, e.g. "freeze@300-660,absent@700-760,press:break@900"

    def __post_init__(self) -> None:
        if self.profile not in PROFILES:
            raise ValueError(f"profile must be one of {sorted(PROFILES)}, got {self.profile!r}")
        if self.perception not in PERCEPTION_MODES:
            raise ValueError(f"perception must be one of {PERCEPTION_MODES}, got {self.perception!r}")
        if not 1.0 <= self.rate_hz <= 200.0:
            raise ValueError(f"rate_hz must be within 1..200, got {self.rate_hz}")
        parse_user_events(self.events)  # CoachError (a ValueError) with the bad item


class UserSimAgent(Agent):
    name = "user_sim"
    publishes = (W.USER_ARMS, PER.ARM_POSE, C.BUTTON)
    Config = UserSimConfig

    def __init__(self, bus, clock=None, config: UserSimConfig | None = None):
        super().__init__(bus, clock, config)
        self.user = SimulatedUser(self.config.profile, seed=self.config.seed)
        if self.config.events:
            self.user = ScriptedUser(self.user, parse_user_events(self.config.events))
        self._said: dict[int, SP.SayRequest] = {}
        self._last: tuple[ArmAngles, ArmAngles] | None = None
        self._last_sent = -1e9
        self.steps = 0
        self.presses: list[str] = []

    # -- what the user perceives ---------------------------------------------------------------
    @on(C.GESTURE)
    async def on_gesture(self, msg: C.GestureCmd) -> None:
        action = to_action(msg)
        if action is not None:
            self.user.observe(action, self.clock.now())

    @on(C.SESSION)
    async def on_session(self, msg: C.SessionEvent) -> None:
        if msg.kind == "started" and isinstance(self.user, ScriptedUser):
            self.user.start(self.clock.now())  # scripted event times are session seconds

    @on(SP.SAY)
    async def on_say(self, msg: SP.SayRequest) -> None:
        self._said[msg.utterance_id] = msg

    @on(SP.SPEECH_STATE)
    async def on_speech(self, msg: SP.SpeechState) -> None:
        if not msg.speaking and msg.utterance_id in self._said:
            self.user.observe(heard_say(self._said.pop(msg.utterance_id)), self.clock.now())

    # -- what the user does --------------------------------------------------------------------
    async def setup(self) -> None:
        if self.config.perception == "direct":
            self.log.info("user_sim.direct_perception",
                          note="arm states go straight to perception/arm_pose; camera and vision skipped")

    async def run(self) -> None:
        dt = 1.0 / self.config.rate_hz
        next_t = self.clock.now()
        while True:
            self.tick(dt)
            next_t += dt
            await self.clock.sleep(max(0.0, next_t - self.clock.now()))

    def tick(self, dt: float) -> None:
        """Advance the model by ``dt`` and publish the arms and any button presses."""
        now = self.clock.now()
        left, right, buttons = self.user.step(now, dt if self.steps else 0.0)
        self.steps += 1
        cfg = self.config
        present = cfg.present and left is not None and right is not None  # a scripted absence: no arms
        if cfg.perception == "direct":
            self.publish(PER.ARM_POSE, PER.UserArmState(
                present=present, left=left if present else None, right=right if present else None,
                face_detected=False, frame_seq=self.steps))
        elif (left, right) != self._last or now - self._last_sent >= RESEND_S:
            rest = ArmAngles(0.0, 0.0)
            self.publish(W.USER_ARMS, W.UserArmsCmd(left=left or rest, right=right or rest, present=present))
            self._last, self._last_sent = (left, right), now
        for b in buttons:
            self.presses.append(b.value)
            self.publish(C.BUTTON, C.ButtonEvent(button=b.value, user=cfg.user))
