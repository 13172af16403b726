"""Imitation game (seed-coach §4.3; Fasola §4.3.3): the user leads, the robot mirrors in real time.

Every frame the user's arm angles become the robot's joint targets (mirror mapping, exponential
smoothing α = 0.3, clamped to Bandit's limits). No corrections; a movement prompt when the arms
have not changed by more than 8° for 5 s; commentary every 10–20 s — encouragement and humor in
the relational condition, plain instructions otherwise. The measure is the number of prompts.
Commentary is made only while the user moves, and praise-like remarks ("You make this look
easy") only when she has changed pose at least twice in the last ``LIVELY_S``; a still user gets
at most ``MAX_STILL_PROMPTS`` prompts in a row (then the session's safety check-in takes over).
"""
from __future__ import annotations

from bus_schemas.perception import ArmAngles
from skills.coach import phrases as P
from skills.coach.config import IMITATION
from skills.coach.engine import FRAME, Behaviour
from skills.coach.games.base import Game, MotionTracker
from skills.coach.gestures import robot_targets
from skills.coach.types import MirrorUser, RestArms

LIVELY_S = 10.0  # IMPL
MAX_STILL_PROMPTS = 2  # IMPL


def _ema(prev: ArmAngles | None, cur: ArmAngles, alpha: float) -> ArmAngles:
    if prev is None:
        return cur
    return ArmAngles(prev.shoulder_deg + alpha * (cur.shoulder_deg - prev.shoulder_deg),
                     prev.elbow_deg + alpha * (cur.elbow_deg - prev.elbow_deg))


class Imitation(Game):
    name = IMITATION

    def play(self, intro: str) -> Behaviour:
        ctx, t = self.ctx, self.ctx.config.timing
        yield from self.introduce(intro)
        motion = MotionTracker(ctx.now, t.imitation_move_deg)
        smooth_l: ArmAngles | None = None
        smooth_r: ArmAngles | None = None
        next_comment = ctx.now + ctx.rng.uniform(*t.imitation_comment_s)
        moves: list[float] = []
        still_prompts = 0
        ctx.expect()
        while not self.time_up:
            yield FRAME
            obs, now = ctx.obs, ctx.now
            if obs.user_present:
                rl, rr = robot_targets(obs.left, obs.right, ctx.config.mirror_demo)
                smooth_l = _ema(smooth_l, rl, t.imitation_alpha)
                smooth_r = _ema(smooth_r, rr, t.imitation_alpha)
                ctx.emit(MirrorUser(smooth_l, smooth_r))
            before = motion.last_move
            motion.update(now, obs)
            if motion.last_move > before and obs.user_present:
                moves.append(now)
                still_prompts = 0
            if ctx.voice.busy():
                continue
            if motion.still_for(now) >= t.imitation_prompt_s:
                if still_prompts < MAX_STILL_PROMPTS:
                    ctx.emit(ctx.voice.bank(P.PROMPT_IMITATION, "prompt"))
                    still_prompts += 1
                motion.last_move = now
            elif now >= next_comment and moves and now - moves[-1] < 3.0:
                lively = sum(1 for m in moves if now - m <= LIVELY_S) >= 2
                if not ctx.config.humor:
                    bank = P.IMITATION_PLAIN
                else:
                    bank = P.IMITATION_COMMENT_MOVING if lively and ctx.rng.random() < 0.4 else P.IMITATION_COMMENT
                ctx.emit(ctx.voice.bank(bank, "commentary"))
                next_comment = now + ctx.rng.uniform(*t.imitation_comment_s)
        ctx.expect_nothing()
        ctx.emit(RestArms())
