"""Naive Bayes interpreter, Eq. (2) with Laplace smoothing, and its training data (seed §7.2.3, §8.1)."""
from __future__ import annotations

import math

import pytest

from dialogue.naive_bayes import Label, NaiveBayesModel, Observation
from dialogue.training import TrainingDataError, load_examples, two_fold

DSRS = {"to", "from", "through", "around", "along", "across", "past", "toward", "via", "up", "down"}
SSRS = {"at", "near", "away_from", "between", "in", "on", "out", "left_of", "right_of", "in_front_of",
        "behind", "none"}
COMMANDS = {"robot_movement", "robot_orientation", "object_movement", "object_retrieval", "object_action"}


@pytest.fixture(scope="module")
def examples():
    return load_examples()


def test_training_data_covers_the_vocabulary(examples):
    assert len(examples) >= 300
    assert len({e.observation.verb for e in examples}) >= 30
    assert {e.label.dsr for e in examples} == DSRS
    assert {e.label.ssr for e in examples} == SSRS
    assert {e.label.command for e in examples} == COMMANDS


def test_two_fold_cross_validation_accuracy(examples):
    cv = two_fold(examples, seed=0)
    assert cv.examples == len(examples)
    # Table 8.1: 99.2 / 87.8 / 80.7 % on the seed's 128 examples; ours is a regression floor.
    assert cv.command >= 0.90 and cv.dsr >= 0.80 and cv.ssr >= 0.60


_TWO = [
    (Observation("go", 1, "none", "room", "to"), Label("robot_movement", "to", "at")),
    (Observation("put", 2, "mobile", "static", "on"), Label("object_movement", "to", "on")),
]


def test_m_estimate_smoothing_and_normalised_posteriors():
    m = NaiveBayesModel.fit(_TWO)
    inf = m.infer(Observation("go", 1, "none", "room", "to"))
    post = inf.command_posterior
    assert math.isclose(sum(post.values()), 1.0)
    # Hand-computed Eq. (2): priors (1+1)/(2+2); each feature (1 + 1/2)/(1+1) vs (0 + 1/2)/(1+1)
    # (one pseudo-count per class and feature, spread over the 2 values seen).
    ratio = (0.5 * (1.5 / 2) ** 5) / (0.5 * (0.5 / 2) ** 5)
    assert math.isclose(post["robot_movement"], ratio / (ratio + 1))
    assert inf.label == Label("robot_movement", "to", "at")


def test_laplace_smoothing_is_kept_for_comparison():
    m = NaiveBayesModel.fit(_TWO, smoothing="laplace")
    post = m.infer(Observation("go", 1, "none", "room", "to")).command_posterior
    # Each feature (1+1)/(1+3) vs (0+1)/(1+3) (vocab 2 + the unseen value).
    ratio = (0.5 * (2 / 4) ** 5) / (0.5 * (1 / 4) ** 5)
    assert math.isclose(post["robot_movement"], ratio / (ratio + 1))


def test_an_unseen_value_is_equally_likely_under_every_class():
    # Classes of different sizes: add-one would give the unseen verb 1/(n + V), favouring the
    # small class; §18.8 asks for a uniform likelihood, so only the known observations decide.
    data = [(Observation("go", 1, "none", "room", "to"), Label("robot_movement", "to", "at"))] * 9 + [
        (Observation("put", 1, "none", "room", "to"), Label("object_movement", "to", "at"))]
    m = NaiveBayesModel.fit(data)
    unknown = m.infer(Observation("zorch", 1, "none", "room", "to")).command_posterior
    prior = {"robot_movement": 10 / 12, "object_movement": 2 / 12}  # add-one priors
    # The other four observations have the same counts per class relative to the class size.
    assert math.isclose(unknown["robot_movement"] / unknown["object_movement"],
                        prior["robot_movement"] / prior["object_movement"])


def test_unknown_verb_gets_a_uniform_likelihood():
    m = NaiveBayesModel.fit([
        (Observation("go", 1, "none", "room", "to"), Label("robot_movement", "to", "at")),
        (Observation("put", 1, "none", "room", "to"), Label("object_movement", "to", "at")),
    ])
    post = m.infer(Observation("zorch", 1, "none", "room", "to")).command_posterior
    assert math.isclose(post["robot_movement"], post["object_movement"])
    assert not m.known_verb("zorch") and m.known_verb("go")


def test_cascade_feeds_the_inferred_command_to_path_and_static():
    m = NaiveBayesModel.fit([
        (Observation("take", 2, "mobile", "room", "to"), Label("object_movement", "to", "at")),
        (Observation("go", 1, "none", "room", "through"), Label("robot_movement", "through", "none")),
    ])
    inf = m.infer(Observation("take", 2, "mobile", "room", "through"))
    assert inf.label.command == "object_movement"
    assert 0 < inf.probability <= inf.p_command


def test_online_learning_from_a_correction(model):
    m = NaiveBayesModel.fit([])
    with pytest.raises(ValueError, match="no training data"):
        m.infer(Observation("go", 1, "none", "room", "to"))
    obs = Observation("scoot", 1, "none", "room", "to")
    m.learn(Observation("go", 1, "none", "room", "to"), Label("robot_movement", "to", "at"))
    m.learn(Observation("put", 2, "mobile", "static", "on"), Label("object_movement", "to", "on"))
    before = m.infer(obs).command_posterior["robot_movement"]
    m.learn(obs, Label("robot_movement", "to", "at"))
    assert m.infer(obs).command_posterior["robot_movement"] > before


def test_bad_training_line_is_named(tmp_path):
    bad = tmp_path / "t.tsv"
    bad.write_text("Go to the kitchen\tXX\tto\tat\troom\n")
    with pytest.raises(TrainingDataError, match=r"t.tsv:1: unknown command 'XX'"):
        load_examples(bad)
    bad.write_text("Go to the kitchen\tRM\tto\n")
    with pytest.raises(TrainingDataError, match="expected 5 tab-separated columns"):
        load_examples(bad)
