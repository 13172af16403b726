"""The coach side of the ``action`` agent: one platform-independent command set, two bodies (ch. 6).

Seed §6.1.1: the Action module abstraction let the same coach drive "the physical Bandit and the
virtual Bandit" with no change elsewhere. ``CoachBody`` is mixed into ``agents.action.ActionAgent``
and listens to the coach's arm actions (``coach/gesture`` demonstrations and rests,
``coach/mirror`` the Imitation stream), faces (``coach/expression``) and the speech agent's lip
timing (``speech/mouth``). With ``embodiment``:

* ``physical`` — the simulated Bandit on its Pioneer: ``action/arms`` and ``action/face`` to the
  ``world`` agent (``arm_cmd`` / ``face_cmd``; the mouth opens and closes with speech);
* ``virtual`` — the on-screen Bandit: the same targets drive a ``world2d.robot.BanditTorso`` of
  its own (same joints and speed limits, so a gesture takes as long to show), stepped at
  ``view_hz`` and drawn by ``world2d.robot_view`` into ``action/robot_view`` frames (mono8), a
  frame whenever the pose or face visibly changed. Nothing is sent to the physical body.
"""
from __future__ import annotations

from bus_schemas import action as A
from bus_schemas import coach as C
from bus_schemas import speech as SP
from bus_schemas import world as W
from agents.runtime.agent import on

EYEBROWS = {"happy": 1.0, "concerned": -0.5, "neutral": 0.0}  # IMPL: seed-coach §2.4 face mapping


def arm_cmd(msg: C.GestureCmd):
    """The physical body's arm command for a coach gesture (for the ``action`` agent)."""
    return A.ArmCmd(left=msg.robot_left, right=msg.robot_right, duration_s=msg.duration_s)


def face_cmd(msg: C.ExpressionCmd):
    """The physical body's face command for a coach expression (eyebrows up with praise)."""
    return A.FaceCmd(eyebrows=EYEBROWS.get(msg.expression, 0.0))


EMBODIMENTS = ("physical", "virtual")


class CoachBody:
    """Mixin for the action agent (needs ``config.embodiment`` and ``config.view_hz``)."""

    def __init__(self, *args, **kw) -> None:
        super().__init__(*args, **kw)
        embodiment = getattr(self.config, "embodiment", "physical")
        if embodiment not in EMBODIMENTS:
            raise ValueError(f"embodiment must be one of {EMBODIMENTS}, got {embodiment!r}")
        view_hz = getattr(self.config, "view_hz", 10.0)
        if not 1.0 <= view_hz <= 60.0:
            raise ValueError(f"view_hz must be within 1..60, got {view_hz}")
        self.embodiment = embodiment
        self.view_frames = 0  # virtual: frames drawn
        self.body_commands = 0  # physical: arm and face commands sent to the world
        self._torso = None
        self._view = None
        if embodiment == "virtual":
            from world2d.robot import BanditTorso
            from world2d.robot_view import RobotView

            self._torso, self._view = BanditTorso(), RobotView()

    # -- coach inputs ----------------------------------------------------------------------------
    @on(C.GESTURE)
    async def on_coach_gesture(self, msg: C.GestureCmd) -> None:
        self._arms(msg)

    @on(C.MIRROR, maxsize=1)
    async def on_coach_mirror(self, msg: C.GestureCmd) -> None:
        self._arms(msg)

    @on(C.EXPRESSION)
    async def on_coach_expression(self, msg: C.ExpressionCmd) -> None:
        if self._torso is not None:
            self._torso.set_targets({"eyebrows": EYEBROWS.get(msg.expression, 0.0)})
        else:
            self.body_commands += 1
            self.publish(A.FACE, face_cmd(msg))

    @on(SP.MOUTH)
    async def on_mouth(self, msg: SP.MouthCmd) -> None:
        if self._torso is not None:
            self._torso.set_targets({"mouth": 1.0 if msg.open else 0.0})
        else:
            self.body_commands += 1
            self.publish(A.FACE, A.FaceCmd(mouth_open=msg.open))

    def _arms(self, msg: C.GestureCmd) -> None:
        cmd = arm_cmd(msg)
        if self._torso is None:
            self.body_commands += 1
            self.publish(A.ARMS, cmd)
            return
        targets = {}
        for side, arm in (("left", cmd.left), ("right", cmd.right)):
            if arm is not None:
                targets[f"{side}_shoulder"], targets[f"{side}_elbow"] = arm.shoulder_deg, arm.elbow_deg
        self._torso.set_targets(targets)

    # -- the on-screen robot ---------------------------------------------------------------------
    async def run(self) -> None:
        if self._torso is None:
            return
        dt = 1.0 / self.config.view_hz
        next_t = self.clock.now()
        while True:
            self.draw_view()
            next_t += dt
            await self.clock.sleep(max(0.0, next_t - self.clock.now()))
            self._torso.step(dt)

    def draw_view(self) -> None:
        """Publish a frame of the virtual Bandit if it looks different from the last one."""
        image = self._view.render_if_changed(self._torso.position)
        if image is None:
            return
        self.view_frames += 1
        h, w = image.shape
        self.publish(A.ROBOT_VIEW, W.CameraFrame(width=w, height=h, encoding="mono8", data=image.tobytes(),
                                                 frame_seq=self.view_frames))
