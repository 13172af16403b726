"""Training data for the semantic interpreter and the seed's two-fold cross-validation (§8.1).

Each line of ``data/training.tsv`` is an instruction with its (command, DSR, SSR) label and the
kinds of its NP parameters. Observations are extracted by the real tagger and chart parser (the
longest sentence with that many NPs; among equals the one whose root preposition is rightmost,
i.e. parse (2) of "Put the cup on the bookcase in the kitchen"), with the annotated kinds standing
in for grounding, as the seed's database stored "a list of observations" per example.
"""
from __future__ import annotations

import random
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from dialogue.chart_parser import parse
from dialogue.naive_bayes import NaiveBayesModel, Observation, Label
from dialogue.pos_tagger import tag_assignments, tokenize
from dialogue.semantics import COMMANDS, lemma, root_preposition


class TrainingDataError(ValueError):
    """A training file line that cannot be used; the message names the line."""


@dataclass(frozen=True, slots=True)
class Example:
    text: str
    label: Label
    observation: Observation
    line: int


def default_path() -> Path:
    return Path(str(resources.files("dialogue") / "data" / "training.tsv"))


def extract_observation(text: str, kinds: Sequence[str]) -> Observation | None:
    """Observations of the sentence in ``text`` that has ``len(kinds)`` NP parameters."""
    toks = tokenize(text)
    want = len(kinds)
    for tags in tag_assignments(toks):
        chart = parse(tags)
        best = None
        for sents in chart.sentences:
            for s in sents:
                if len(s.nps) != want:
                    continue
                key = (s.length, s.root_prep if s.root_prep is not None else -1)
                if best is None or key > best[0]:
                    best = (key, s)
        if best is not None:
            s = best[1]
            prep = root_preposition(toks[s.root_prep].text) if s.root_prep is not None else "none"
            if want == 2:
                fig, ref = kinds
            elif want == 1:
                fig, ref = "none", kinds[0]
            else:
                fig, ref = "none", "none"
            return Observation(lemma(toks[s.verb].text), want, fig, ref, prep)
    return None


def load_examples(path: str | Path | None = None) -> list[Example]:
    """Read and parse a training file; raises ``TrainingDataError`` naming a bad line."""
    p = Path(path) if path is not None else default_path()
    out: list[Example] = []
    for n, raw in enumerate(p.read_text(encoding="utf-8").splitlines(), start=1):
        if not raw.strip() or raw.startswith("#"):
            continue
        cols = raw.split("\t")
        if len(cols) != 5:
            raise TrainingDataError(f"{p}:{n}: expected 5 tab-separated columns, got {len(cols)}")
        text, cmd, dsr, ssr, kinds = cols
        if cmd not in COMMANDS:
            raise TrainingDataError(f"{p}:{n}: unknown command {cmd!r} (one of {', '.join(COMMANDS)})")
        kind_list = [] if kinds.strip() == "-" else [k.strip() for k in kinds.split(",")]
        obs = extract_observation(text, kind_list)
        if obs is None:
            raise TrainingDataError(f"{p}:{n}: no sentence with {len(kind_list)} NP(s) parses in {text!r}")
        out.append(Example(text, Label(COMMANDS[cmd], dsr, ssr), obs, n))
    return out


def load_model(path: str | Path | None = None) -> NaiveBayesModel:
    """Train the interpreter on the bundled data (or ``path``). Never runs at import."""
    return NaiveBayesModel.fit((e.observation, e.label) for e in load_examples(path))


@dataclass(frozen=True, slots=True)
class CrossValidation:
    command: float
    dsr: float
    ssr: float
    examples: int
    folds: int = 2


def two_fold(examples: Iterable[Example], seed: int = 0, cascade: str = "focused") -> CrossValidation:
    """Randomised 50/50 split, train on one half and test on the other, swap, average (§8.1)."""
    data = list(examples)
    rng = random.Random(seed)
    rng.shuffle(data)
    half = len(data) // 2
    folds = (data[:half], data[half:])
    acc = [0.0, 0.0, 0.0]
    for k in range(2):
        train, test = folds[k], folds[1 - k]
        model = NaiveBayesModel.fit(((e.observation, e.label) for e in train), cascade=cascade)
        hits = [0, 0, 0]
        for e in test:
            got = model.infer(e.observation).label
            hits[0] += got.command == e.label.command
            hits[1] += got.dsr == e.label.dsr
            hits[2] += got.ssr == e.label.ssr
        for i in range(3):
            acc[i] += hits[i] / len(test) / 2
    return CrossValidation(acc[0], acc[1], acc[2], len(data))
