"""The coach's actions and the user's history as bus messages, and back.

The ``coach`` agent publishes its arm actions with ``gesture_cmd``; a simulated user (or any body)
reads them back with ``to_action`` and hears a spoken request with ``heard_say``; the database's
history reply becomes the coach's continuity ``History`` with ``history_from_reply`` (seed-coach §3.5).
Pure conversions: no bus, no clock.
"""
from __future__ import annotations

from bus_schemas import coach as C
from bus_schemas import speech as SP
from bus_schemas.database import HistoryResult
from bus_schemas.perception import ArmAngles
from skills.coach.config import GAMES, History
from skills.coach.types import Action, Demonstrate, MirrorUser, RestArms, Say

REST = ArmAngles(0.0, 0.0)


def gesture_cmd(a: Demonstrate | RestArms | MirrorUser) -> C.GestureCmd:
    """The bus form of an arm action."""
    if isinstance(a, Demonstrate):
        return C.GestureCmd(kind="demonstrate", robot_left=a.robot_left, robot_right=a.robot_right,
                            duration_s=a.duration_s, gesture=a.gesture, user_left=a.left, user_right=a.right,
                            game=a.game, position=a.position)
    if isinstance(a, RestArms):
        return C.GestureCmd(kind="rest", robot_left=REST, robot_right=REST, duration_s=a.duration_s)
    return C.GestureCmd(kind="mirror", robot_left=a.robot_left, robot_right=a.robot_right, duration_s=0.05)


def to_action(msg: C.GestureCmd) -> Action | None:
    """What a user sees: a demonstration or a rest, as the coach's own action (mirroring: None)."""
    if msg.kind == "demonstrate":
        return Demonstrate(msg.gesture, msg.user_left, msg.user_right, msg.robot_left or REST,
                           msg.robot_right or REST, msg.duration_s, msg.game, msg.position)
    if msg.kind == "rest":
        return RestArms(msg.duration_s)
    return None


def heard_say(msg: SP.SayRequest) -> Say:
    """What a user hears once the utterance has been spoken."""
    return Say(msg.text, msg.category, msg.utterance_id, msg.game, msg.count, msg.asks)


def history_from_reply(reply: HistoryResult) -> History:
    """The coach's ``skills.coach.config.History`` from a history reply (continuity, seed-coach §3.5)."""
    last = reply.last_session
    facts: dict[str, int] = {}
    if last is not None and last.ended_at:  # facts of a session that ended, for the greeting
        facts = {k: v for k, v in (("total_exercises", last.total_exercises), ("memory_max", last.memory_max),
                                   ("sequences", last.sequences)) if v}
    return History(user_name=reply.user, sessions_count=reply.sessions_count,
                   last_session_date=reply.last_session_date,
                   games_played=frozenset(g for g in reply.games_played if g in GAMES),
                   high_scores=dict(reply.high_scores), previous_orders=reply.previous_orders,
                   next_session=reply.next_session, last_session=facts,
                   last_workout_completion_s=None if last is None else last.workout_mean_completion_s)
