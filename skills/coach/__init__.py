"""The exercise coach's brain: games, session flow and feedback as pure state machines.

Seed: Fasola 2014 ch. 3–6 (digest: ``shared/spec/seed-coach.md``). Nothing here reads a clock,
touches the bus or prints; time and observations are passed in, actions come out.

Driving a session (the coach agent and ``simulate_session`` do exactly this)::

    from skills.coach import CoachConfig, History, Observation, Session
    session = Session(CoachConfig(user_name="Alice"), History("Alice", sessions_count=2), rng=7)
    while not session.done:
        actions = session.step(now_s, Observation(left=..., right=..., buttons=(...),
                                                  speaking=..., finished_utterance=...))
        ...execute actions...
        # call again on every new observation, and no later than session.next_wakeup(now_s)

``Observation`` (``types.py``): the user's arm angles (``bus_schemas.perception.ArmAngles``
for the user's own left/right arm, ``None`` when unseen), ``Button`` presses since the last step
(yes/no/break/attempt), whether speech is playing, and the highest finished ``Say.utterance_id``.

Actions (frozen dataclasses, ``types.py``):

* ``Say(text, category, utterance_id, game)`` — speak; ids increase; the session waits for
  ``finished_utterance >= id`` (or its own duration estimate + 3 s) before it demonstrates next.
* ``Demonstrate(gesture, left, right, robot_left, robot_right, duration_s, game, position)`` —
  show a gesture; ``left``/``right`` in the user's frame, ``robot_*`` the robot's joint targets
  after the mirror mapping and joint limits.
* ``RestArms(duration_s)``, ``MirrorUser(robot_left, robot_right)`` (Imitation, every frame),
  ``FaceExpression(expression)`` (happy / concerned / neutral).
* ``Record(kind, t, data)`` — for the database; kinds in ``types.RECORD_KINDS``.
* ``Alert(reason, t, still_s)`` — someone should look in on the user (an unanswered check-in).
* ``SessionEnded(summary)`` — last action; ``summary`` is ``measures.compute(records)`` plus
  ``speech`` (``measures.speech_stats`` of everything said).

``Session`` also exposes ``done``, ``phase`` (intro, between, game, break, farewell, ended),
``current_game``, ``records`` (every ``Record`` so far), ``summary`` (after the end), ``plan`` (the
schedule in use) and ``tick_s`` (0.05 s).

Offline: ``simulate_session(config, user_model, history=None, seed=0, rate_hz=20.0, max_s=None)
-> SessionResult(trace, records, measures, sim_seconds, steps, transcript)`` with ``digest()``; a
user model is anything with ``observe(action, now)`` and ``step(now, dt) -> (left, right,
buttons)`` — ``world2d.user_model.SimulatedUser(profile, seed)`` is the simulated older adult.
``measures.versus_table_6_3(list_of_measures)`` sets a batch of sessions beside Table 6.3.

Modules: ``gestures`` (pose library, matching, hold), ``feedback``/``phrases`` (the feedback
procedure), ``games/`` (Workout, Sequence, Imitation, Memory), ``schedule`` (schedules, random
games), ``session`` (the main FSM), ``engine`` (the deterministic coroutine driver), ``measures``
(Table 6.3), ``simulate`` (offline loop).
"""
from __future__ import annotations

from skills.coach.config import GAMES, CoachConfig, History, Segment, Timing, Tolerance
from skills.coach.gestures import LIBRARY, ArmPose, Gesture, HoldDetector, gesture, matches
from skills.coach.measures import compute as compute_measures
from skills.coach.session import Session
from skills.coach.simulate import SessionResult, simulate_session
from skills.coach.types import (Action, Alert, Button, CoachError, Demonstrate, FaceExpression, MirrorUser,
                                Observation, Record, RestArms, Say, SessionEnded)

__all__ = [
    "GAMES", "LIBRARY", "Action", "Alert", "ArmPose", "Button", "CoachConfig", "CoachError", "Demonstrate",
    "FaceExpression", "Gesture", "History", "HoldDetector", "MirrorUser", "Observation", "Record",
    "RestArms", "Say", "Segment", "Session", "SessionEnded", "SessionResult", "Timing", "Tolerance",
    "compute_measures", "gesture", "matches", "simulate_session",
]
