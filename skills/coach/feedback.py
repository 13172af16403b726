"""The feedback procedure (seed-coach §4.6.2, §7.3–7.4): corrections, phrase choice, fillers.

* Corrections compare each constrained arm with its target and name the arm and the direction of
  its dominant error: "Raise your left arm and lower your right arm", "Bend your left forearm
  inward a little", "Stretch out your right arm", "Now raise your left arm above your head".
  Both arms needing the same change become "Raise both arms a little"; each correction comes in
  several wordings (raise/lift, a little/a bit), and the one said least this session is used.
* Every other comment is drawn at random from its bank among the phrasings said least often this
  session (then avoiding the last three picks of that bank), so a 20-minute session repeats itself
  rarely (``measures.speech_stats``).
* When the *same* correction must be repeated, the filler procedure chooses at random the user's
  name (relational only), a filler word ("try to", "just"), or both.
* No utterance is ever the same text as the one just before it.
* Praise follows ``PraiseSchedule``: not after every success (seed-coach §1 says after every one;
  we depart because an older adult hears that as a slot machine within minutes) but on a variable
  schedule, always after effort (success after a correction) or improvement (quicker than her own
  recent times), with her name now and then and "both arms" for a two-arm gesture.
"""
from __future__ import annotations

import random
from collections import Counter, deque
from itertools import product
from dataclasses import dataclass

from bus_schemas.perception import ArmAngles
from skills.coach import phrases as P
from skills.coach.config import CoachConfig, Tolerance
from skills.coach.gestures import ABOVE_HEAD_DEG, Gesture
from skills.coach.types import Action, FaceExpression, Record, Say

WORDS_PER_S = 150.0 / 60.0  # TEXT-era TTS pace, ≈150 words per minute
PAUSE_S = 0.3  # per sentence or clause break
BASE_S = 0.2  # start-up latency


def estimate_speech_s(text: str) -> float:
    """Speaking time of ``text`` at ≈150 words/min plus pauses (used when no TTS reports)."""
    words = len(text.split())
    pauses = sum(text.count(c) for c in ",.;:!?")
    return BASE_S + words / WORDS_PER_S + PAUSE_S * max(1, pauses)


@dataclass(frozen=True, slots=True)
class Correction:
    """A corrective comment; ``key`` names which arm errors it addresses (repeat detection).

    ``text`` is the canonical wording; ``variants`` every wording of the same comment (``text`` first).
    """

    key: tuple[tuple[str, str, int], ...]
    text: str
    variants: tuple[str, ...] = ()


_LITTLE = ("a little", "a bit", "slightly")
_SHOULDER_VERBS = {1: ("raise", "lift"), -1: ("lower", "bring down")}


def _arm_phrases(side: str, joint: str, sign: int, little: bool, above: bool) -> list[str]:
    """Every wording of one arm's correction (the first is the canonical one); side "both" names
    both arms at once."""
    arm = "both arms" if side == "both" else f"your {side} arm"
    if joint == "shoulder":
        words = [f"{verb} {arm}" for verb in _SHOULDER_VERBS[sign]]
        if above:
            return [f"{w} above your head" for w in words]
    elif sign > 0:
        fore, elbow = (("both forearms", "both elbows") if side == "both"
                       else (f"your {side} forearm", f"your {side} elbow"))
        words = [f"bend {fore} inward", f"bend {elbow} in"]
    else:
        words = [f"stretch out {arm}", f"straighten {arm}"]
    return [f"{w} {m}" for w in words for m in _LITTLE] if little else words


def correction(g: Gesture, left: ArmAngles | None, right: ArmAngles | None, tol: Tolerance = Tolerance(),
               previous: Correction | None = None) -> Correction | None:
    """The comment that moves the user toward ``g``, or ``None`` when every arm is within tolerance.

    Per arm the dominant error wins: the shoulder when out of tolerance ("raise"/"lower your left
    arm", "… above your head" for a target above 160°), else the elbow ("bend your left forearm
    inward" / "stretch out your left arm"); "a little" when the error is under twice the tolerance.
    Both arms with the same change are named together ("raise both arms a little").
    "Now …" opens a comment that follows a different one for the same gesture.
    """
    arms: list[tuple[str, str, int, bool, bool]] = []
    for side, pose, angles in (("left", g.left, left), ("right", g.right, right)):
        if pose is None or angles is None:
            continue
        ds = pose.shoulder_deg - angles.shoulder_deg
        de = pose.elbow_deg - angles.elbow_deg
        if abs(ds) > tol.shoulder_deg:
            up = ds > 0
            above = up and pose.shoulder_deg >= ABOVE_HEAD_DEG
            arms.append((side, "shoulder", 1 if up else -1, abs(ds) < 2 * tol.shoulder_deg, above))
        elif abs(de) > tol.elbow_deg:
            arms.append((side, "elbow", 1 if de > 0 else -1, abs(de) < 2 * tol.elbow_deg, False))
    if not arms:
        return None
    key = tuple((side, joint, sign) for side, joint, sign, _, _ in arms)
    if len(arms) == 2 and arms[0][1:] == arms[1][1:]:  # both arms need the same change
        options = [_arm_phrases("both", *arms[0][1:])]
    else:
        options = [_arm_phrases(*a) for a in arms]
    variants = []
    for combo in product(*options):
        body = " and ".join(combo)
        if previous is not None and previous.key != key:
            body = "now " + body
        variants.append(body[0].upper() + body[1:] + ".")
    return Correction(key, variants[0], tuple(variants))


class PhrasePicker:
    """Random choice from a bank: among the phrasings said least often this session (``said``,
    shared with the ``Voice``), avoiding the last ``k`` picks of that bank (§7.3)."""

    def __init__(self, rng: random.Random, k: int = 3, said: Counter | None = None) -> None:
        self.rng, self.k = rng, k
        self.said: Counter = Counter() if said is None else said
        self._recent: dict[int, deque[str]] = {}

    def pick(self, bank: tuple[str, ...], avoid: str | None = None, **fmt: object) -> str:
        """A raw entry of ``bank``; ``fmt`` fills placeholders when counting what was said."""
        recent = self._recent.setdefault(id(bank), deque(maxlen=min(self.k, max(0, len(bank) - 1))))
        options = [p for p in bank if p not in recent and p != avoid] or [p for p in bank if p != avoid] or list(bank)
        uses = {p: self.said[p.format(**fmt) if fmt else p] for p in options}
        fewest = min(uses.values())
        choice = self.rng.choice([p for p in options if uses[p] == fewest])
        recent.append(choice)
        return choice

    def fresh(self, texts: tuple[str, ...] | list[str]) -> str:
        """The least-said of finished ``texts`` (random among ties)."""
        fewest = min(self.said[t] for t in texts)
        return self.rng.choice([t for t in texts if self.said[t] == fewest])


class PraiseSchedule:
    """When to praise and with what (IMPL; see the module docstring).

    ``after_success`` returns the bank to draw from, or ``None`` for no praise this time. Effort
    and improvement are always praised; otherwise praise comes after a variable number of
    successes (2–4, drawn anew each time), like a person's, not after every one.
    """

    GAPS = (2, 3, 3, 4)

    def __init__(self, rng: random.Random) -> None:
        self.rng = rng
        self.since = 0
        self.gap = rng.choice(self.GAPS)
        self.streak = 0
        self.since_improved = 3

    def after_success(self, *, effort: bool = False, improved: bool = False, both: bool = False) -> tuple[str, ...] | None:
        self.since += 1
        self.streak += 1
        self.since_improved += 1
        if effort:
            bank = P.PRAISE_EFFORT
        elif improved and self.since_improved >= 3:  # "quicker!" now and then, not at every quick one
            bank = P.PRAISE_IMPROVED
            self.since_improved = 0
        elif self.since >= self.gap:
            bank = (P.PRAISE_BOTH if both and self.rng.random() < 0.5
                    else P.PRAISE_STEADY if self.streak >= 6 and self.rng.random() < 0.3 else P.PRAISE)
        else:
            return None
        self.since, self.gap = 0, self.rng.choice(self.GAPS)
        return bank

    def after_failure(self) -> None:
        self.streak = 0


class Speaker:
    """Utterance ids and whether the robot is still talking (from the speech state, else an estimate)."""

    def __init__(self, timeout_pad_s: float = 3.0) -> None:
        self.next_id = 1
        self.last_said = 0
        self.finished = 0
        self.expected_end = 0.0
        self.pad = timeout_pad_s

    def said(self, now: float, text: str) -> int:
        uid = self.next_id
        self.next_id += 1
        self.last_said = uid
        self.expected_end = max(now, self.expected_end) + estimate_speech_s(text)
        return uid

    def update(self, finished_utterance: int | None) -> None:
        if finished_utterance is not None and finished_utterance > self.finished:
            self.finished = finished_utterance

    def busy(self, now: float) -> bool:
        if self.finished >= self.last_said:
            return False
        return now < self.expected_end + self.pad  # speech never reported done: assume it ended


class Voice:
    """Everything the robot says goes through here: ids, variety rules, feedback records."""

    def __init__(self, config: CoachConfig, rng: random.Random) -> None:
        self.config, self.rng = config, rng
        self.said: Counter = Counter()  # every text said this session
        self.log: list[str] = []
        self.picker = PhrasePicker(rng, said=self.said)
        self.schedule = PraiseSchedule(rng)
        self._praise_count = 0
        self._name_at = -10  # praise number that last carried the user's name
        self.speaker = Speaker(config.timing.speech_timeout_pad_s)
        self.last_text: str | None = None
        self.last_correction: Correction | None = None
        self.now = 0.0
        self.game: str | None = None
        self.expression = "neutral"

    @property
    def name(self) -> str:
        return self.config.user_name

    def busy(self) -> bool:
        return self.speaker.busy(self.now)

    def say(self, text: str, category: str, record: bool | None = None, *, count: int = 0,
            asks: str = "") -> list[Action]:
        if text == self.last_text:  # never the same words back-to-back
            text = self._vary(text)
        self.last_text = text
        self.said[text] += 1
        self.log.append(text)
        uid = self.speaker.said(self.now, text)
        out: list[Action] = [Say(text, category, uid, self.game, count, asks)]
        if record if record is not None else category in P.FEEDBACK_CATEGORIES:
            out.append(Record("feedback", self.now, {"game": self.game, "category": category, "text": text}))
        return out

    def bank(self, bank: tuple[str, ...], category: str, **fmt: object) -> list[Action]:
        fmt = {"name": self.name, **fmt}
        text = self.picker.pick(bank, avoid=None, **fmt).format(**fmt)
        return self.say(text, category)

    def _vary(self, text: str) -> str:
        """The filler procedure: name (relational only), a filler word, or both (§4.6.2)."""
        modes = ["filler", "name", "both"] if self.config.use_name else ["filler"]
        mode = self.rng.choice(modes)
        body = text[0].lower() + text[1:]
        if body.startswith("now "):
            body = body[4:]
        if mode in ("filler", "both"):
            body = f"{self.rng.choice(P.FILLERS)} {body}"
        if mode in ("name", "both"):
            return f"{self.name}, {body}"
        return body[0].upper() + body[1:]

    # ------------------------------------------------------------------ feedback helpers
    def correct(self, c: Correction) -> list[Action]:
        text = self.picker.fresh(c.variants or (c.text,))
        if self.last_correction is not None and self.last_correction.key == c.key:
            base = text
            text = self._vary(base)
            for _ in range(6):  # a fresh or at least a different wording
                if text != self.last_text and not self.said[text]:
                    break
                text = self._vary(base)
        self.last_correction = c
        return self.say(text, "correction")

    def new_item(self) -> None:
        """A new gesture is pending: its first correction is fresh, not a repeat."""
        self.last_correction = None

    def relax_face(self) -> list[Action]:
        """Back to a neutral face after praise or empathy (at the next demonstration)."""
        if self.expression == "neutral":
            return []
        self.expression = "neutral"
        return [FaceExpression("neutral")]

    def praise(self, *, effort: bool = False, improved: bool = False, both: bool = False,
               always: bool = False) -> list[Action]:
        """Praise after a success when the schedule says so (``always``: a milestone, e.g. a
        completed Memory round); the user's name now and then (relational only)."""
        if not self.config.praise:
            return []
        bank = self.schedule.after_success(effort=effort, improved=improved, both=both)
        if bank is None and not always:
            return []
        text = self.picker.pick(bank or P.PRAISE)
        self._praise_count += 1
        if (self.config.use_name and self._praise_count - self._name_at >= 3 and self.rng.random() < 0.3):
            self._name_at = self._praise_count
            text = f"{text[:-1]}, {self.name}{text[-1]}" if text[-1] in "!." else f"{text}, {self.name}"
        self.expression = "happy"
        return [FaceExpression("happy"), *self.say(text, "praise")]

    def empathy(self, then: str = "") -> list[Action]:
        """Empathy (relational) followed by an instruction ``then`` (both conditions)."""
        self.schedule.after_failure()
        if self.config.empathy:
            text = self.picker.fresh([f"{lead} {then}".strip() for lead in P.EMPATHY])
            self.expression = "concerned"
            return [FaceExpression("concerned"), *self.say(text, "empathy")]
        return self.say(then, "redemo") if then else []
