"""Naive Bayes semantic interpreter, Eq. (2) of seed §7.2.3 (seed-spatial §8).

Five observations — verb, number of NP parameters, figure type, reference type, root
preposition — give the command; the command is added as an observation for the path type (DSR),
and command + DSR for the static relation (SSR):

    Cmd* = argmax_C P(C) Π P(o_i|C);   DSR* = argmax_D P(D) Π P(o_i|D) P(Cmd*|D);
    SSR* = argmax_S P(S) Π P(o_i|S) P(Cmd*|S) P(DSR*|S)

Smoothing (our choice within §8.3; seed-spatial §18.8 only suggests add-one): an m-estimate
with a total pseudo-count weight of 1 per class and observation, spread evenly over the values
seen in training,

    P(v | C) = (count(v, C) + 1/V) / (count(C) + 1),   V = number of values the observation took,

instead of add-one's one pseudo-count *per value* — (count + 1) / (count(C) + V), which with ~80
verbs gives a class with 10 examples eight times more pseudo-counts than data, so its own verbs
barely count. A value never seen in training (an unknown verb, a new preposition) has the same
likelihood under every class, as §18.8 asks, so it is left out of the product rather than taxing
the small classes. Class priors stay add-one (5 commands, a dozen relations). Two-fold CV over our
766 rows: command / path / static relation 96.6 / 90.9 / 84.6 % with add-one, 98.7 / 96.3 /
92.0 % with this (``hearth eval nlu``). ``smoothing="laplace"`` keeps the seed's suggestion for
comparison. Posteriors are normalised and reported; the model learns online from corrections
(``learn``), as the seed allows ("gathered incrementally").

Expert choice (the seed says only "similarly"): in the DSR and SSR stages the NP count and the
figure type are left out by default (``cascade="focused"``). Given the command they are nearly
determined by its parameter frame, so counting them again multiplies the command's evidence and
drowns the preposition: on our data the literal five-observation cascade (``cascade="all"``)
reads "Put the Tylenol between the couch and the tv" as *on*. ``hearth eval nlu`` reports both.
"""
from __future__ import annotations

import math
from collections import Counter, defaultdict
from collections.abc import Iterable
from dataclasses import dataclass, field

NONE = "none"  # the SSR/DSR label for "no relation" (JSON null)
CASCADES = {"all": (0, 1, 2, 3, 4), "focused": (0, 3, 4)}  # observation indices used by DSR/SSR stages


@dataclass(frozen=True, slots=True)
class Observation:
    verb: str
    nps: int  # number of NP parameters, 0..2
    figure_type: str  # "none" | "room" | "static" | "mobile" | "person" | "robot" | "direction"
    reference_type: str
    preposition: str  # root preposition surface form, or "none"

    def values(self) -> tuple[str, ...]:
        return (self.verb, str(self.nps), self.figure_type, self.reference_type, self.preposition)


@dataclass(frozen=True, slots=True)
class Label:
    command: str  # robot_movement | robot_orientation | object_movement | object_retrieval | object_action
    dsr: str  # DESIGN.md path relation, or "none"
    ssr: str  # DESIGN.md static relation, or "none"


@dataclass(frozen=True, slots=True)
class Inference:
    """The cascade's answer with normalised posteriors (confidence weights, seed §10.4.4)."""

    label: Label
    p_command: float
    p_dsr: float
    p_ssr: float
    command_posterior: dict[str, float]

    @property
    def probability(self) -> float:
        return self.p_command * self.p_dsr * self.p_ssr


SMOOTHINGS = ("m_estimate", "laplace")


@dataclass
class _Classifier:
    """Naive Bayes over categorical features, smoothed as the module docstring says."""

    class_counts: Counter = field(default_factory=Counter)
    feature_counts: list[defaultdict] = field(default_factory=list)  # per feature: class -> Counter
    feature_values: list[set] = field(default_factory=list)
    total: int = 0
    smoothing: str = "m_estimate"

    def add(self, features: tuple[str, ...], cls: str, weight: int = 1) -> None:
        if not self.feature_counts:
            self.feature_counts = [defaultdict(Counter) for _ in features]
            self.feature_values = [set() for _ in features]
        self.class_counts[cls] += weight
        self.total += weight
        for i, v in enumerate(features):
            self.feature_counts[i][cls][v] += weight
            self.feature_values[i].add(v)

    def posterior(self, features: tuple[str, ...]) -> dict[str, float]:
        if not self.class_counts:
            return {}
        k = len(self.class_counts)
        laplace = self.smoothing == "laplace"
        logs: dict[str, float] = {}
        for cls, n in self.class_counts.items():
            lp = math.log((n + 1) / (self.total + k))
            for i, v in enumerate(features):
                values = self.feature_values[i]
                if laplace:
                    vocab = len(values) + 1  # +1: the unseen value
                    lp += math.log((self.feature_counts[i][cls][v] + 1) / (n + vocab))
                elif v in values:  # an unseen value is equally likely under every class: no factor
                    lp += math.log((self.feature_counts[i][cls][v] + 1 / len(values)) / (n + 1))
            logs[cls] = lp
        top = max(logs.values())
        exp = {c: math.exp(lp - top) for c, lp in logs.items()}
        z = sum(exp.values())
        return {c: e / z for c, e in exp.items()}


def _argmax(post: dict[str, float]) -> tuple[str, float]:
    cls = max(sorted(post), key=lambda c: post[c])
    return cls, post[cls]


@dataclass
class NaiveBayesModel:
    """The three-stage cascade of Eq. (2). Train with ``learn`` or ``NaiveBayesModel.fit``."""

    command: _Classifier = field(default_factory=_Classifier)
    dsr: _Classifier = field(default_factory=_Classifier)
    ssr: _Classifier = field(default_factory=_Classifier)
    examples: int = 0
    verb_counts: Counter = field(default_factory=Counter)
    cascade: str = "focused"
    smoothing: str = "m_estimate"
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.smoothing not in SMOOTHINGS:
            raise ValueError(f"smoothing must be one of {SMOOTHINGS}, not {self.smoothing!r}")
        for c in (self.command, self.dsr, self.ssr):
            c.smoothing = self.smoothing

    def _later(self, obs: Observation) -> tuple[str, ...]:
        v = obs.values()
        return tuple(v[i] for i in CASCADES[self.cascade])

    @classmethod
    def fit(cls, data: Iterable[tuple[Observation, Label]], cascade: str = "focused",
            smoothing: str = "m_estimate") -> NaiveBayesModel:
        if cascade not in CASCADES:
            raise ValueError(f"cascade must be one of {sorted(CASCADES)}, not {cascade!r}")
        model = cls(cascade=cascade, smoothing=smoothing)
        for obs, label in data:
            model.learn(obs, label)
        return model

    def learn(self, obs: Observation, label: Label, weight: int = 1) -> None:
        """Add one labelled example (training data, or a user's correction)."""
        v, w = obs.values(), self._later(obs)
        self.command.add(v, label.command, weight)
        self.dsr.add(w + (label.command,), label.dsr, weight)
        self.ssr.add(w + (label.command, label.dsr), label.ssr, weight)
        self.examples += weight
        self.verb_counts[obs.verb] += weight
        self._cache.clear()

    def infer(self, obs: Observation) -> Inference:
        if not self.examples:
            raise ValueError("the Naive Bayes model has no training data (use dialogue.load_model())")
        hit = self._cache.get(obs)
        if hit is not None:
            return hit
        v, w = obs.values(), self._later(obs)
        cpost = self.command.posterior(v)
        cmd, pc = _argmax(cpost)
        dsr, pd = _argmax(self.dsr.posterior(w + (cmd,)))
        ssr, ps = _argmax(self.ssr.posterior(w + (cmd, dsr)))
        inf = self._cache[obs] = Inference(Label(cmd, dsr, ssr), pc, pd, ps, cpost)
        return inf

    def known_verb(self, verb: str) -> bool:
        return self.verb_counts[verb] > 0

    def verb_support(self, verb: str) -> int:
        """How many training examples used this verb (few means a low-confidence inference)."""
        return self.verb_counts[verb]
