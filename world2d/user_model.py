"""A simulated older adult for the exercise coach (seed-coach §9).

Pure and seeded: ``SimulatedUser(profile, seed)``; feed it what the robot does with
``observe(action, now)`` — a ``Say`` when the user has *heard* it (its playback ended), a
``Demonstrate``/``RestArms`` when the robot starts moving — and advance it with
``step(now, dt) -> (left, right, buttons)``: the user's arm angles (``ArmAngles``, the user's own
left/right) and the buttons pressed since the last step.

Behaviour: arms move toward a requested or self-chosen pose after a reaction time, at a limited
joint speed, with a small aiming error; occasionally the wrong arm or the wrong direction (fixed
after a correction); fatigue slows reactions and movements over the session (a break helps); a
memory span limits recall in the Memory game; Sequence poses are held a moment and sometimes
confused; Imitation poses are self-chosen with occasional pauses; yes/no/break/attempt presses
follow a policy (accept some break offers, ask for a break now and then, pick games).

Profiles: ``typical`` is calibrated so a 20-minute session lands near the older adults of
Table 6.3; ``frail`` is slower and forgets more; ``fit`` is quicker.

People differ (``draw_person``): each seed is one person around her profile, so a population of
seeds is as varied as the study's 33 older adults rather than 33 copies of its mean, and the spread
of the session measures comes from the people, not from noise added to a count. Her traits:

* a shared *frailty* (standard normal). Fasola tested whether his four session measures capture
  "a single underlying variable – user performance" and found them strongly intercorrelated
  (Table 6.4, sign-aligned: completion time–feedback .91, completion time–total exercises .78, Memory
  score–others .24–.50). Every trait below loads on it (``FRAILTY_LOADING``): a slow mover is also,
  more often than not, a slow recaller, less accurate, quicker to tire and readier to rest;
* pace (reaction, Sequence think, ÷ joint speed; Sequence holds by its square root, as a hold
  keeps time with the robot's count): lognormal, SD of log 0.24, within ``PACE_RANGE``,
  sized by Workout completion 2.18 s (SD 0.54, CV 25 %) and Sequence completion 5.95 s (1.26);
* accuracy (aim error, wrong arm / direction, forgetting a Sequence pose): lognormal, within
  ``SLOPPINESS_RANGE``, sized by Workout feedback 5.2 % (4.9) and Sequence feedback 22.3 % (11.8);
* memory span: normal, SD 1 item, sized by the average best Memory score 3.26 (1.31);
* Memory recall time: lognormal, SD of log 0.85 — time per attempt has the widest spread of the
  table, 7.64 s (4.03, CV 53 %) — with no single recall longer than ``RECALL_THINK_MAX_S``;
* tiring (fatigue per minute): lognormal, SD of log 0.4 (no figure in the seed; IMPL);
* readiness to accept a break offer (0.25 ± 0.25) and, a trait of its own, rest: how often she
  asks for a rest, how long her own rests last and how often she pauses in free movement
  (lognormal, SD of log 0.5); both sized by breaks taken 1.08 (1.23), three offers a session
  (seed-coach §4.6.1), and Imitation prompts 0.64 (1.13).

How long she dwells on feedback is not a trait of its own: after a correction she moves again
after her own reaction time, which scales with her pace. Total exercises (103.59, SD 27.3; 100,
SD 18.6 over all four sessions in Table 6.4) is not drawn at all: it follows from pace, recall time,
span, accuracy, tiring and rests together, which the shared frailty makes add up rather than cancel.

Calibration: tuned only on the dev seeds of ``world2d.user_population.SEED_SPLITS``, measured on
its test seeds afterwards (``hearth eval coach``); figures in that module's docstring.
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass, replace

from bus_schemas.perception import ArmAngles
from skills.coach.gestures import DOWN, LIBRARY, MEMORY_POOL, Gesture, clamp, matches
from skills.coach.gestures import gesture as lookup
from skills.coach.games.sequence import REPETITIONS as SEQUENCE_REPETITIONS
from skills.coach.types import Action, Button, CoachError, Demonstrate, Say


PACE_RANGE = (0.65, 1.3)  # fastest and slowest person relative to the profile
SLOPPINESS_RANGE = (0.4, 1.7)  # most and least accurate (at 1.7: Workout feedback ≈ 15–20 %, mean + 2–3 SD)
RECALL_THINK_MAX_S = 14.0  # nobody thinks longer than this about one Memory pose without moving


@dataclass(frozen=True)
class UserProfile:
    """Parameters of one kind of user (times in s, angles in deg, rates per minute)."""

    name: str
    reaction_s: float = 0.55  # median reaction after a demonstration is shown
    reaction_sigma: float = 0.3  # lognormal spread of reaction times
    speed_dps: float = 90.0  # joint speed at the start of the session
    angle_sd_deg: float = 7.0  # aiming error per joint per movement
    p_wrong_arm: float = 0.025
    p_wrong_direction: float = 0.02
    p_fix: float = 0.9  # a correction is followed
    fatigue_per_min: float = 0.012  # fractional slow-down per minute of exercise
    memory_span: float = 3.5  # items recalled reliably in the Memory game
    memory_span_sd: float = 0.8  # round-to-round variation of the span
    # How people of this kind differ from one another (``draw_person``; 1 SD of each trait):
    between_users: float = 0.24  # pace: reaction, Sequence think and hold, joint speed (log scale)
    span_between_users: float = 1.0  # memory span (items)
    think_between_users: float = 0.85  # Memory recall time (log scale)
    accept_between_users: float = 0.25  # readiness to accept a break offer (probability)
    accuracy_between_users: float = 0.6  # aim and share of mistakes (log scale)
    tiring_between_users: float = 0.4  # fatigue rate (log scale)
    rest_between_users: float = 0.5  # how often she asks for a rest and how long it lasts (log scale)
    p_recall_beyond: float = 0.3  # chance to get an item beyond the span right
    p_recall_helped: float = 0.6  # … an item the robot re-showed this game
    recall_think_s: float = 4.8  # to recall the next Memory pose
    press_delay_s: float = 1.0  # in the pose → press the attempt button
    sequence_hold_s: float = 2.7  # each pose of the periodic Sequence movement (keeping time with the count)
    sequence_think_s: float = 1.3
    p_sequence_forget: float = 0.08
    imitation_change_s: tuple[float, float] = (2.0, 4.5)
    p_imitation_pause: float = 0.02
    imitation_pause_s: tuple[float, float] = (5.5, 9.0)
    p_accept_break: float = 0.25
    rest_s: tuple[float, float] = (20.0, 60.0)  # a rest she asked for lasts this long
    break_request_per_min: float = 0.01
    p_switch_game: float = 0.5
    favourite_weights: tuple[tuple[str, float], ...] = (
        ("workout", 0.5), ("imitation", 0.2), ("memory", 0.1), ("sequence", 0.2))


PROFILES: dict[str, UserProfile] = {
    "typical": UserProfile("typical"),
    "frail": UserProfile("frail", reaction_s=1.3, speed_dps=45.0, angle_sd_deg=9.0, p_wrong_arm=0.05,
                         p_wrong_direction=0.04, p_fix=0.8, fatigue_per_min=0.025, memory_span=2.3,
                         p_recall_beyond=0.2, recall_think_s=3.0, press_delay_s=1.0, sequence_hold_s=2.5,
                         sequence_think_s=1.6, p_sequence_forget=0.12, p_imitation_pause=0.08,
                         p_accept_break=0.7, break_request_per_min=0.03),
    "fit": UserProfile("fit", reaction_s=0.55, speed_dps=110.0, angle_sd_deg=5.0, p_wrong_arm=0.01,
                       p_wrong_direction=0.01, p_fix=0.97, fatigue_per_min=0.005, memory_span=4.5,
                       p_recall_beyond=0.4, recall_think_s=1.4, press_delay_s=0.5, sequence_hold_s=1.5,
                       sequence_think_s=0.7, p_sequence_forget=0.04, p_accept_break=0.1,
                       break_request_per_min=0.0),
}


def profile(name: str) -> UserProfile:
    try:
        return PROFILES[name]
    except KeyError:
        raise CoachError(f"unknown user profile {name!r}; known: {sorted(PROFILES)}") from None


# How strongly each trait follows the person's shared frailty (0: independent of it, 1: fully).
# Fasola found the session measures to be largely one variable, "user performance" (Table 6.4,
# sign-aligned correlations: completion time–feedback .91, completion time–total exercises .78,
# max Memory score with the others .24–.50). Loadings as chosen give the simulated measures that
# pattern on the dev seeds: completion–total exercises -.88, completion–feedback .71, best Memory
# score–total .63 (tests/coach/test_population.py checks the first on held-out seeds).
FRAILTY_LOADING = {"pace": 0.8, "accuracy": 0.6, "span": 0.4, "think": 0.5, "tiring": 0.5, "accept": 0.5,
                   "rest": 0.5}


@dataclass(frozen=True)
class Person:
    """One simulated older adult: her traits as multiples of (or values beside) her profile's.

    ``frailty`` is the shared latent (SD 1, positive = frailer); each trait is its loading times
    ``frailty`` plus an independent part of its own, scaled by the profile's ``*_between_users``.
    """

    frailty: float
    pace: float  # × reaction and Sequence think times (holds × its square root), ÷ joint speed
    sloppiness: float  # × aim error (square root), wrong arm / direction / forgetting
    memory_span: float
    think: float  # × Memory recall time
    tiring: float  # × fatigue per minute
    p_accept_break: float
    rest: float  # × break requests per minute and × the length of her own rests

    def apply(self, p: UserProfile) -> UserProfile:
        """The profile of this person."""
        return replace(p, reaction_s=p.reaction_s * self.pace, speed_dps=p.speed_dps / self.pace,
                       sequence_think_s=p.sequence_think_s * self.pace,
                       sequence_hold_s=p.sequence_hold_s * self.pace ** 0.5,  # a hold keeps time: half as personal
                       memory_span=self.memory_span, recall_think_s=p.recall_think_s * self.think,
                       angle_sd_deg=p.angle_sd_deg * self.sloppiness ** 0.5,
                       p_wrong_arm=p.p_wrong_arm * self.sloppiness,
                       p_wrong_direction=p.p_wrong_direction * self.sloppiness,
                       p_sequence_forget=min(0.5, p.p_sequence_forget * self.sloppiness),
                       fatigue_per_min=p.fatigue_per_min * self.tiring, p_accept_break=self.p_accept_break,
                       break_request_per_min=p.break_request_per_min * self.rest,
                       p_imitation_pause=min(0.5, p.p_imitation_pause * self.rest),
                       rest_s=(p.rest_s[0] * self.rest ** 0.5, p.rest_s[1] * self.rest ** 0.5))


def draw_person(p: UserProfile, rng: random.Random) -> Person:
    """One person of kind ``p``: a shared frailty and, around it, traits of her own."""
    z = rng.gauss(0.0, 1.0)

    def trait(name: str) -> float:  # standard normal, correlated with z by its loading
        w = FRAILTY_LOADING[name]
        return w * z + math.sqrt(1.0 - w * w) * rng.gauss(0.0, 1.0)

    pace = min(max(math.exp(p.between_users * trait("pace")), PACE_RANGE[0]), PACE_RANGE[1])
    return Person(
        frailty=z, pace=pace,
        sloppiness=min(max(math.exp(p.accuracy_between_users * trait("accuracy")), SLOPPINESS_RANGE[0]),
                       SLOPPINESS_RANGE[1]),
        memory_span=max(1.5, p.memory_span - p.span_between_users * trait("span")),
        think=math.exp(p.think_between_users * trait("think")),
        tiring=math.exp(p.tiring_between_users * trait("tiring")),
        p_accept_break=min(0.95, max(0.0, p.p_accept_break + p.accept_between_users * trait("accept"))),
        rest=math.exp(p.rest_between_users * trait("rest")),
    )


class _Arm:
    """One planar arm: current and target angles, moving at a limited joint speed."""

    __slots__ = ("s", "e", "ts", "te", "start")

    def __init__(self) -> None:
        self.s = self.e = self.ts = self.te = 0.0
        self.start = 0.0

    def aim(self, s: float, e: float, start: float) -> None:
        a = clamp(ArmAngles(s, e))
        self.ts, self.te, self.start = a.shoulder_deg, a.elbow_deg, start

    def at_target(self) -> bool:
        return self.s == self.ts and self.e == self.te

    def step(self, now: float, max_step: float) -> None:
        if now < self.start:
            return
        ds, de = self.ts - self.s, self.te - self.e
        dist = max(abs(ds), abs(de))
        if dist <= max_step:
            self.s, self.e = self.ts, self.te
        else:
            f = max_step / dist
            self.s += ds * f
            self.e += de * f


class SimulatedUser:
    """See the module docstring."""

    def __init__(self, prof: UserProfile | str = "typical", seed: int = 0) -> None:
        p = profile(prof) if isinstance(prof, str) else prof
        self.rng = random.Random(seed)
        self.person = draw_person(p, self.rng)  # one seed is one person (see ``Person``)
        self.p = self.person.apply(p)
        self.profile = p
        self.left, self.right = _Arm(), _Arm()
        self.now = 0.0
        self._t0: float | None = None
        self.game: str | None = None
        self.mode = "idle"  # idle, workout, sequence, memory_show, memory_recall, imitation, break
        self._presses: list[tuple[float, Button]] = []
        self._gesture: Gesture | None = None  # what the robot asked for last (workout)
        self._fatigue_rest_min = 0.0
        # sequence
        self._pair: dict[int, Gesture] = {}
        self._seq_idx = 1
        self._phase = "wait"
        self._phase_t = 0.0
        # memory
        self._memory: dict[int, Gesture] = {}
        self._helped: set[int] = set()
        self._k = 1
        self._round_span = 0.0
        # game choice (Study 2)
        self._wanted: str | None = None
        self._wanted_epoch = -1.0
        self._offers_heard: list[str] = []

    # ---------------------------------------------------------------- timing helpers
    def _factor(self) -> float:
        minutes = max(0.0, (self.now - (self._t0 or 0.0)) / 60.0 - self._fatigue_rest_min)
        return 1.0 + self.p.fatigue_per_min * minutes

    def _reaction(self, base: float | None = None) -> float:
        median = (self.p.reaction_s if base is None else base) * self._factor()
        return median * math.exp(self.rng.gauss(0.0, self.p.reaction_sigma))

    def _press(self, button: Button, delay: float) -> None:
        self._presses.append((self.now + delay, button))

    def _aim(self, g: Gesture | None, start: float, sd: float | None = None, wrong: bool = False) -> None:
        """Aim both arms at ``g`` (free arms go down), with aiming error and optional mistakes."""
        sd = self.p.angle_sd_deg if sd is None else sd
        left = g.left if g is not None and g.left is not None else DOWN
        right = g.right if g is not None and g.right is not None else DOWN
        targets = [[left.shoulder_deg, left.elbow_deg], [right.shoulder_deg, right.elbow_deg]]
        if wrong and g is not None:
            r = self.rng.random()
            if r < self.p.p_wrong_arm:
                targets.reverse()
            elif r < self.p.p_wrong_arm + self.p.p_wrong_direction:
                arm = targets[self.rng.randrange(2)]
                if abs(arm[0] - 90.0) > 20.0:
                    arm[0] = 180.0 - arm[0]
                else:
                    arm[1] = 90.0 - arm[1] if arm[1] < 45.0 else 0.0
        g_ = self.rng.gauss
        self.left.aim(targets[0][0] + g_(0, sd), targets[0][1] + g_(0, sd), start)
        self.right.aim(targets[1][0] + g_(0, sd), targets[1][1] + g_(0, sd), start)

    def _aiming_at(self, g: Gesture) -> bool:
        """Already heading for a pose that satisfies ``g`` (a correction changes nothing)."""
        return matches(g, ArmAngles(self.left.ts, self.left.te), ArmAngles(self.right.ts, self.right.te))

    def _at_target(self) -> bool:
        return self.left.at_target() and self.right.at_target()

    # ---------------------------------------------------------------- perception of the robot
    def observe(self, action: Action, now: float) -> None:
        self.now = max(self.now, now)
        if isinstance(action, Demonstrate):
            self._on_demo(action)
        elif isinstance(action, Say):
            self._on_say(action)

    def _on_demo(self, d: Demonstrate) -> None:
        g = lookup(d.gesture)
        shown = self.now + d.duration_s
        if d.game == "workout":
            self.mode, self._gesture = "workout", g
            self._aim(g, shown + self._reaction(), wrong=True)
        elif d.game == "sequence":
            if self.mode == "sequence" and self._phase != "wait":  # a re-demonstration
                self._seq_idx = d.position or 1
                self._aim(g, shown + self._reaction(), sd=self.p.angle_sd_deg / 2)
                self._phase = "moving"
            else:
                self.mode = "sequence"
                if d.position == 1:
                    self._pair = {}
                self._pair[d.position or 1] = g
                self._phase = "wait"
        elif d.game == "memory":
            if self.mode == "memory_recall" and d.position == self._k:  # help: the pose again
                self._helped.add(self._k)
                self._aim(g, shown + self._reaction(), sd=self.p.angle_sd_deg / 2)
                self._phase = "moving"
            else:  # a new gesture to remember (a new game starts at gesture one)
                if d.position == 1:
                    self._memory, self._helped = {}, set()
                self.mode = "memory_show"
                self._memory[d.position or 1] = g

    def _on_say(self, s: Say) -> None:
        c, p = s.category, self.p
        if c == "game_intro":
            self.game = s.game
            self.mode = {"imitation": "imitation"}.get(s.game or "", "idle")
            self._phase = "holding" if self.mode == "imitation" else "wait"
            self._phase_t = self.now + self._reaction()
        elif c == "correction" or (c == "prompt" and self.mode in ("workout", "sequence")):
            wanted = self._gesture if self.mode == "workout" else self._pair.get(self._seq_idx)
            if self.mode == "sequence" and self._phase not in ("moving", "holding"):
                wanted = None
            if wanted is not None and not self._aiming_at(wanted) and self.rng.random() < p.p_fix:
                self._aim(wanted, self.now + self._reaction(), sd=p.angle_sd_deg / 2)
                if self.mode == "sequence":
                    self._phase = "moving"
        elif c == "your_turn" and s.game == "sequence" and len(self._pair) == 2:
            self._seq_idx, self._phase = 1, "think"
            self._phase_t = self.now + self._reaction(p.sequence_think_s)
        elif c == "your_turn" and s.game == "memory" and self._memory:
            self.mode, self._k = "memory_recall", 1
            self._round_span = self.rng.gauss(p.memory_span, p.memory_span_sd) / self._factor()
            self._next_recall()
        elif c == "count" and self.mode == "memory_recall":
            if self._k >= len(self._memory):
                self.mode = "memory_show"  # the round is over; wait for new gestures or a retry
            else:
                self._k += 1
                self._next_recall()
        elif c == "count" and self.mode == "sequence" and s.count == SEQUENCE_REPETITIONS:
            self._phase = "wait"
        elif c == "prompt" and self.mode == "imitation":
            self._phase, self._phase_t = "holding", self.now + self._reaction()
        elif c == "break_offer":
            accept = self.rng.random() < min(1.0, p.p_accept_break * self._factor())
            self._press(Button.YES if accept else Button.NO, self._reaction(1.2))
        elif c == "choice_question":
            self._press(Button.YES if self.rng.random() < p.p_switch_game else Button.NO, self._reaction(1.2))
        elif c == "choice_offer" and s.game is not None:
            if s.game == self._wanted_game(s.game):
                self._press(Button.YES, self._reaction(0.8))
        elif c == "break_start":
            if self.mode != "break":
                self._aim(None, self.now + self._reaction())
                self._fatigue_rest_min += 2.0
            self.mode, self._phase = "break", "wait"
            if s.asks == "yes":  # a rest until she is ready
                if not any(b is Button.YES for _, b in self._presses):
                    self._press(Button.YES, self.rng.uniform(*p.rest_s) * self._factor())
        elif c == "check_in":  # "Are you all right?" / "press Yes to go on": a user who is fine says so
            if s.asks in ("yes", "yes_or_break"):
                self._press(Button.YES, self._reaction(1.5))
        elif c == "farewell":
            self.mode = "idle"
            self._aim(None, self.now + self._reaction())

    def _wanted_game(self, offered: str) -> str:
        """The game the user wants at this choice prompt: a new wish per prompt (they are minutes
        apart); when the robot reads the list again, the wish is one of the games it offered."""
        if self._wanted is None or self.now - self._wanted_epoch > 30.0:
            games, weights = zip(*self.p.favourite_weights)
            self._wanted, self._offers_heard = self.rng.choices(games, weights)[0], []
        elif offered in self._offers_heard and self._wanted not in self._offers_heard:
            weights = dict(self.p.favourite_weights)
            heard = sorted(set(self._offers_heard))
            self._wanted = self.rng.choices(heard, [weights.get(g, 0.1) for g in heard])[0]
        self._wanted_epoch = self.now
        self._offers_heard.append(offered)
        return self._wanted

    # ---------------------------------------------------------------- memory recall
    def _next_recall(self) -> None:
        k, p = self._k, self.p
        if k not in self._memory:
            self._phase = "wait"
            return
        true = self._memory[k]
        if k in self._helped:
            ok = self.rng.random() < p.p_recall_helped
        elif k <= self._round_span:
            ok = self.rng.random() < 0.97
        else:
            ok = self.rng.random() < p.p_recall_beyond
        g = true if ok else self.rng.choice([m for m in MEMORY_POOL if m is not true])
        self._aim(g, self.now + min(self._reaction(p.recall_think_s), RECALL_THINK_MAX_S))
        self._phase = "moving"

    # ---------------------------------------------------------------- stepping
    def step(self, now: float, dt: float) -> tuple[ArmAngles, ArmAngles, tuple[Button, ...]]:
        if self._t0 is None:
            self._t0 = now  # fatigue counts from the first step
        self.now = now
        p = self.p
        if self.mode == "sequence":
            self._step_sequence()
        elif self.mode == "memory_recall" and self._phase == "moving" and self._at_target():
            self._press(Button.ATTEMPT, self._reaction(p.press_delay_s))
            self._phase = "await"
        elif self.mode == "imitation":
            self._step_imitation()
        if self.mode in ("workout", "sequence", "imitation", "memory_recall") and p.break_request_per_min > 0:
            if self.rng.random() < p.break_request_per_min * dt / 60.0:
                self._press(Button.BREAK, 0.0)
        step = p.speed_dps / self._factor() * dt
        self.left.step(now, step)
        self.right.step(now, step)
        due = tuple(b for t, b in self._presses if t <= now)
        if due:
            self._presses = [(t, b) for t, b in self._presses if t > now]
        return (ArmAngles(self.left.s, self.left.e), ArmAngles(self.right.s, self.right.e), due)

    def _step_sequence(self) -> None:
        p, now = self.p, self.now
        if self._phase == "think" and now >= self._phase_t:
            g = self._pair[self._seq_idx]
            if self.rng.random() < p.p_sequence_forget:
                g = self._pair[3 - self._seq_idx] if self.rng.random() < 0.5 else self.rng.choice(LIBRARY)
            self._aim(g, now, wrong=True)
            self._phase = "moving"
        elif self._phase == "moving" and self._at_target():
            self._phase, self._phase_t = "holding", now + p.sequence_hold_s * self._factor()
        elif self._phase == "holding" and now >= self._phase_t:
            self._seq_idx = 3 - self._seq_idx
            self._phase, self._phase_t = "think", now + self._reaction(p.sequence_think_s)

    def _step_imitation(self) -> None:
        p, now = self.p, self.now
        if self._phase == "holding" and now >= self._phase_t:
            self._aim(self.rng.choice(LIBRARY), now)
            self._phase = "moving"
        elif self._phase == "moving" and self._at_target():
            hold = (self.rng.uniform(*p.imitation_pause_s) if self.rng.random() < p.p_imitation_pause
                    else self.rng.uniform(*p.imitation_change_s))
            self._phase, self._phase_t = "holding", now + hold


# ---------------------------------------------------------------------------- scripted behaviours
@dataclass(frozen=True)
class UserEvent:
    """Something the person does at a session time: ``freeze`` (arms still, no presses) or
    ``absent`` (out of the camera's view) from ``start_s`` to ``end_s``; ``press`` of ``button``
    at ``start_s``."""

    kind: str
    start_s: float
    end_s: float
    button: str | None = None


EVENT_KINDS = ("freeze", "absent", "press")


def parse_user_events(text: str) -> tuple[UserEvent, ...]:
    """``"freeze@300-660,absent@700-760,press:break@900"`` → events (times in session seconds).

    Raises ``CoachError`` with the offending item for anything else.
    """
    events: list[UserEvent] = []
    for item in (part.strip() for part in text.split(",")):
        if not item:
            continue
        head, at, when = item.partition("@")
        kind, _, button = head.partition(":")
        try:
            if not at or kind not in EVENT_KINDS:
                raise ValueError
            if kind == "press":
                if button not in {b.value for b in Button}:
                    raise ValueError
                t = float(when)
                if not (math.isfinite(t) and t >= 0):
                    raise ValueError
                events.append(UserEvent("press", t, t, button))
            else:
                lo, dash, hi = when.partition("-")
                start, end = float(lo), float(hi)
                if button or not dash or not (math.isfinite(start) and math.isfinite(end) and 0 <= start < end):
                    raise ValueError
                events.append(UserEvent(kind, start, end))
        except ValueError:
            raise CoachError(
                f"bad user event {item!r}: expected freeze@START-END, absent@START-END or "
                f"press:BUTTON@T (buttons {', '.join(b.value for b in Button)}; seconds from the session start)"
            ) from None
    return tuple(sorted(events, key=lambda e: e.start_s))


class ScriptedUser:
    """A user model that follows ``events`` on top of another (e.g. ``SimulatedUser``).

    While frozen the arms stay where they were and nothing is pressed; while absent no arms are
    seen (``None``) and nothing is pressed; a ``press`` event adds that button. The inner model keeps
    hearing the robot, so she carries on sensibly afterwards. Times are relative to ``start(t)``
    (the session's start), else to the first step.
    """

    def __init__(self, inner, events: tuple[UserEvent, ...]) -> None:
        self.inner, self.events = inner, tuple(events)
        self._t0: float | None = None
        self._held: tuple[ArmAngles | None, ArmAngles | None] | None = None
        self._pressed: set[int] = set()

    def start(self, now: float) -> None:
        """Session time 0 is ``now`` (clock time)."""
        self._t0 = now

    def observe(self, action: Action, now: float) -> None:
        self.inner.observe(action, now)

    def active(self, t: float, kind: str) -> bool:
        return any(e.kind == kind and e.start_s <= t < e.end_s for e in self.events)

    def step(self, now: float, dt: float):
        if self._t0 is None:
            self._t0 = now
        t = now - self._t0
        left, right, buttons = self.inner.step(now, dt)
        if self.active(t, "absent"):
            self._held = None
            left, right, buttons = None, None, ()
        elif self.active(t, "freeze"):
            if self._held is None:
                self._held = (left, right)
            left, right = self._held
            buttons = ()
        else:
            self._held = None
        extra = [Button(e.button) for i, e in enumerate(self.events)
                 if e.kind == "press" and e.start_s <= t and i not in self._pressed]
        self._pressed |= {i for i, e in enumerate(self.events) if e.kind == "press" and e.start_s <= t}
        return left, right, tuple(buttons) + tuple(extra)
