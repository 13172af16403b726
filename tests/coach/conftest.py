"""Scripted drivers for the coach's Session: arm states and buttons chosen by the test."""
from __future__ import annotations

import sys
from typing import Callable

import pytest

from bus_schemas.perception import ArmAngles
from skills.coach import Action, CoachConfig, Demonstrate, History, Observation, Record, Say, Segment, Session
from skills.coach.gestures import DOWN, Gesture, gesture
from skills.coach.simulate import SimulatedSpeech

DT = 0.05
REST = ArmAngles(0.0, 0.0)


def pose_of(g: Gesture) -> tuple[ArmAngles, ArmAngles]:
    """The user pose that satisfies ``g`` exactly (free arms down)."""
    return ((g.left or DOWN).angles, (g.right or DOWN).angles)


class Driver:
    """Steps a Session at 20 Hz with a scripted user and simulated speech."""

    def __init__(self, session: Session, fidget: bool = False) -> None:
        self.session = session
        self.fidget = fidget  # a user who is fine: her elbow shifts 8° every 3 s (never "still")
        self.speech = SimulatedSpeech()
        self.t = 0.0
        self.steps = 0
        self.left: ArmAngles | None = REST
        self.right: ArmAngles | None = REST
        self.pending: list = []
        self.trace: list[tuple[float, Action]] = []
        self.unread: list[Action] = []

    def pose(self, left: ArmAngles | None, right: ArmAngles | None) -> None:
        self.left, self.right = left, right

    def press(self, *buttons) -> None:
        self.pending.extend(buttons)

    def step(self) -> list[Action]:
        self.speech.advance(self.t)
        right = self.right
        if self.fidget and right is not None and int(self.t / 3.0) % 2:
            right = ArmAngles(right.shoulder_deg, right.elbow_deg + 8.0)
        obs = Observation(self.left, right, tuple(self.pending), self.speech.speaking, self.speech.finished)
        self.pending = []
        out = self.session.step(self.t, obs)
        for a in out:
            self.trace.append((self.t, a))
            if isinstance(a, Say):
                self.speech.submit(a, self.t)
        self.steps += 1
        self.t = self.steps * DT
        return out

    def run_until(self, pred: Callable[[Action], bool], max_s: float = 120.0) -> Action:
        """Step until an action matches (actions of the step that matched stay readable)."""
        end = self.t + max_s
        while True:
            while self.unread:
                a = self.unread.pop(0)
                if pred(a):
                    return a
            if self.t >= end or self.session.done:
                break
            self.unread.extend(self.step())
        raise AssertionError(f"no matching action within {max_s} s (t={self.t:.2f})")

    def run_for(self, seconds: float) -> list[Action]:
        out, self.unread = self.unread, []
        end = self.t + seconds
        while self.t < end and not self.session.done:
            out.extend(self.step())
        return out

    def quiet(self, max_s: float = 30.0) -> list[Action]:
        """Step until the robot has finished speaking."""
        out, self.unread = self.unread, []
        out.extend(self.step())
        end = self.t + max_s
        while (self.speech.speaking or self.speech.queue) and self.t < end:
            out.extend(self.step())
        return out

    def says(self, since: float = 0.0, category: str | None = None) -> list[Say]:
        return [a for t, a in self.trace if isinstance(a, Say) and t >= since
                and (category is None or a.category == category)]

    def demos(self, since: float = 0.0) -> list[Demonstrate]:
        return [a for t, a in self.trace if isinstance(a, Demonstrate) and t >= since]

    def records(self, kind: str) -> list[Record]:
        return [a for _, a in self.trace if isinstance(a, Record) and a.kind == kind]


def game_session(game: str, seconds: float = 300.0, **kw) -> Session:
    minutes, history, seed = kw.pop("minutes", 10.0), kw.pop("history", None), kw.pop("seed", 3)
    cfg = CoachConfig(user_name="Alice", session_minutes=minutes, schedule=(Segment(game, seconds),), **kw)
    return Session(cfg, history, rng=seed)


def is_demo(game: str | None = None, position: int | None = None) -> Callable[[Action], bool]:
    return lambda a: (isinstance(a, Demonstrate) and (game is None or a.game == game)
                      and (position is None or a.position == position))


def is_say(category: str) -> Callable[[Action], bool]:
    return lambda a: isinstance(a, Say) and a.category == category


@pytest.fixture
def alice_history() -> History:
    return History("Alice", sessions_count=3, last_session_date="2026-12-10",
                   games_played=frozenset({"workout", "memory"}), high_scores={"memory": 4, "workout": 40},
                   next_session="Tuesday", last_session={"memory_max": 2})


@pytest.fixture
def kit():
    """This module's helpers (importlib mode cannot import conftest by name)."""
    return sys.modules[__name__]
