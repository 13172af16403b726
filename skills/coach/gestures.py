"""Gesture library: planar arm poses of one or both arms, matching and hold detection.

The dissertation gives no pose vocabulary, angles or tolerances (seed-coach §4.0, §12 #1–2); this
module implements the proposed library. Angles follow ``bus_schemas.perception``: shoulder 0° =
arm down at the side, 90° = out horizontally, 180° = straight up; elbow 0° = straight, +90° = forearm
bent inward toward the head. ``left``/``right`` are the *user's* arms.

Choices written down here (IMPL):
* Seven per-arm poses; a gesture constrains one arm (the other is free) or both; "both down" is
  rest, not an exercise.
* Bandit's arm limits are modelled as shoulder 0–180° and elbow 0–120° (planar abduction and
  inward bend); two-arm gestures whose forearms would cross over the head (both shoulders ≥ 135°
  with both elbows ≥ 60°) are excluded as a collision.
* A match needs |Δshoulder| ≤ 20° and |Δelbow| ≤ 25° on every constrained arm, held for the dwell
  (0.25 s ≈ 5 frames at 20 Hz) with at least ``min_frames`` observations.
* The robot demonstrates as a mirror by default: its right arm shows the user's left arm.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from bus_schemas.perception import ArmAngles
from skills.coach.config import Tolerance
from skills.coach.types import CoachError

SHOULDER_LIMITS = (0.0, 180.0)  # deg, Bandit planar shoulder (IMPL)
ELBOW_LIMITS = (0.0, 120.0)  # deg, Bandit planar elbow (IMPL)


@dataclass(frozen=True, slots=True)
class ArmPose:
    """A named target for one arm."""

    name: str
    shoulder_deg: float
    elbow_deg: float

    @property
    def angles(self) -> ArmAngles:
        return ArmAngles(self.shoulder_deg, self.elbow_deg)


DOWN = ArmPose("down", 0.0, 0.0)
DIAGONAL_DOWN = ArmPose("diagonal_down", 45.0, 0.0)
OUT = ArmPose("out", 90.0, 0.0)
GOALPOST = ArmPose("goalpost", 90.0, 90.0)
DIAGONAL_UP = ArmPose("diagonal_up", 135.0, 0.0)
UP = ArmPose("up", 180.0, 0.0)
UP_BENT = ArmPose("up_bent_inward", 150.0, 60.0)  # name shared with skills.activity.poses
ARM_POSES: tuple[ArmPose, ...] = (DOWN, DIAGONAL_DOWN, OUT, GOALPOST, DIAGONAL_UP, UP, UP_BENT)
ABOVE_HEAD_DEG = 160.0  # a target this high is "above your head" in corrections


@dataclass(frozen=True, slots=True)
class Gesture:
    """A target for one or both arms (``None``: that arm is free)."""

    name: str
    left: ArmPose | None
    right: ArmPose | None

    @property
    def two_arm(self) -> bool:
        return self.left is not None and self.right is not None

    def constrained(self) -> Iterable[tuple[str, ArmPose]]:
        if self.left is not None:
            yield "left", self.left
        if self.right is not None:
            yield "right", self.right


def _name(left: ArmPose | None, right: ArmPose | None) -> str:
    return f"L:{left.name if left else 'any'}/R:{right.name if right else 'any'}"


def make_gesture(left: ArmPose | None, right: ArmPose | None) -> Gesture:
    if left is None and right is None:
        raise CoachError("a gesture must constrain at least one arm")
    for pose in (left, right):
        if pose is not None and not within_limits(pose.angles):
            raise CoachError(f"pose {pose} is outside Bandit's joint limits")
    if left is not None and right is not None and _collides(left, right):
        raise CoachError(f"gesture {_name(left, right)} crosses the forearms over the head")
    return Gesture(_name(left, right), left, right)


def within_limits(a: ArmAngles) -> bool:
    return (SHOULDER_LIMITS[0] <= a.shoulder_deg <= SHOULDER_LIMITS[1]
            and ELBOW_LIMITS[0] <= a.elbow_deg <= ELBOW_LIMITS[1])


def _collides(left: ArmPose, right: ArmPose) -> bool:
    return min(left.shoulder_deg, right.shoulder_deg) >= 135.0 and min(left.elbow_deg, right.elbow_deg) >= 60.0


def _build_library() -> tuple[Gesture, ...]:
    out: list[Gesture] = []
    for lp in ARM_POSES:
        for rp in ARM_POSES:
            if lp is DOWN and rp is DOWN or _collides(lp, rp):
                continue
            out.append(make_gesture(lp, rp))
    for p in ARM_POSES[1:]:
        out.append(make_gesture(p, None))
        out.append(make_gesture(None, p))
    return tuple(out)


LIBRARY: tuple[Gesture, ...] = _build_library()
BY_NAME: dict[str, Gesture] = {g.name: g for g in LIBRARY}
# Memory poses: both arms placed and neither arm simply resting, so each is easy to name and see.
MEMORY_POOL: tuple[Gesture, ...] = tuple(g for g in LIBRARY if g.two_arm and g.left is not DOWN and g.right is not DOWN)


def gesture(name: str) -> Gesture:
    """Look a gesture up by name (``"L:up/R:out"``)."""
    try:
        return BY_NAME[name]
    except KeyError:
        raise CoachError(f"unknown gesture {name!r}; e.g. {LIBRARY[0].name!r}") from None


def matches(g: Gesture, left: ArmAngles | None, right: ArmAngles | None, tol: Tolerance = Tolerance()) -> bool:
    """True when every constrained arm is within tolerance (an unseen constrained arm fails)."""
    for pose, angles in ((g.left, left), (g.right, right)):
        if pose is None:
            continue
        if angles is None:
            return False
        if abs(pose.shoulder_deg - angles.shoulder_deg) > tol.shoulder_deg:
            return False
        if abs(pose.elbow_deg - angles.elbow_deg) > tol.elbow_deg:
            return False
    return True


def same_target(a: Gesture, b: Gesture, tol: Tolerance = Tolerance()) -> bool:
    """Two gestures a user could satisfy with one pose (too similar to follow each other)."""
    return matches(a, b.left.angles if b.left else None, b.right.angles if b.right else None, tol) or matches(
        b, a.left.angles if a.left else None, a.right.angles if a.right else None, tol)


class HoldDetector:
    """"Done" when a match holds for ``dwell_s`` over at least ``min_frames`` observations."""

    def __init__(self, dwell_s: float = 0.25, min_frames: int = 3) -> None:
        self.dwell_s, self.min_frames = dwell_s, min_frames
        self.since: float | None = None
        self.frames = 0

    def reset(self) -> None:
        self.since, self.frames = None, 0

    def update(self, now: float, matched: bool) -> bool:
        if not matched:
            self.reset()
            return False
        if self.since is None:
            self.since = now
        self.frames += 1
        return self.frames >= self.min_frames and now - self.since >= self.dwell_s - 1e-9


def clamp(a: ArmAngles) -> ArmAngles:
    """Clamp to Bandit's joint limits."""
    s = min(max(a.shoulder_deg, SHOULDER_LIMITS[0]), SHOULDER_LIMITS[1])
    e = min(max(a.elbow_deg, ELBOW_LIMITS[0]), ELBOW_LIMITS[1])
    return a if (s, e) == (a.shoulder_deg, a.elbow_deg) else ArmAngles(s, e)


REST = ArmAngles(0.0, 0.0)


def robot_targets(left: ArmAngles | None, right: ArmAngles | None, mirror: bool = True) -> tuple[ArmAngles, ArmAngles]:
    """User-frame arm targets → the robot's (left, right) joint targets (free arms rest)."""
    ul = clamp(left) if left is not None else REST
    ur = clamp(right) if right is not None else REST
    return (ur, ul) if mirror else (ul, ur)
