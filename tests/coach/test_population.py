"""A population of simulated older adults, one 20-minute session each, against Table 6.3.

The user model was tuned on ``SEED_SPLITS["dev"]`` (seeds 0–39) only. These tests judge the held-out
``test`` seeds (100–119; ``test2``, 200–219, in the slow selection): each measure's mean within one
of the table's SDs, its SD within a factor 2 of the table's, every session a plausible older adult,
and the spread coming from the people (their frailty), not from noise.
"""
from __future__ import annotations

from statistics import correlation

import pytest

from skills.coach import CoachError
from skills.coach.measures import TABLE_6_3
from world2d.user_model import SimulatedUser
from world2d.user_population import SEED_SPLITS, compare, parse_seeds, simulate_population

TEST_SEEDS = SEED_SPLITS["test"]  # range(100, 120): not tuned on
TEST2_SEEDS = SEED_SPLITS["test2"]  # range(200, 220): not tuned on


@pytest.fixture(scope="module")
def population():
    return simulate_population(TEST_SEEDS)


def test_the_seed_splits_are_disjoint_and_the_tests_use_the_held_out_ones():
    dev, test, test2 = (set(SEED_SPLITS[k]) for k in ("dev", "test", "test2"))
    assert not (dev & test or dev & test2 or test & test2)
    assert TEST_SEEDS == range(100, 120) and TEST2_SEEDS == range(200, 220) and len(dev) == 40


def _judge(measures):
    rows = {r["name"]: r for r in compare(measures)}
    assert set(rows) == {name for name, *_ in TABLE_6_3}
    assert all(r["sessions"] == len(measures) for r in rows.values())
    missed = {n: (r["ours"], r["paper"], r["paper_sd"]) for n, r in rows.items() if not r["within_sd"]}
    spread = {n: (r["ours_sd"], r["paper_sd"], r["sd_factor"]) for n, r in rows.items() if not r["within_spread"]}
    return missed, spread


def test_each_mean_is_within_one_table_sd_and_each_sd_within_a_factor_two(population):
    missed, spread = _judge(population)
    assert missed == {}, "mean further than one Table 6.3 SD from the table's"
    assert spread == {}, "SD outside a factor 2 of Table 6.3's"


@pytest.mark.slow  # a second held-out sample of 20 (another ~15 s)
def test_a_second_held_out_population_passes_too():
    missed, spread = _judge(simulate_population(TEST2_SEEDS))
    assert missed == {} and spread == {}


MIN_GESTURES_FOR_A_PERCENTAGE = 20  # over fewer, a feedback percentage is mostly chance (binomial SD ≳ 10 points)


def test_every_simulated_session_is_a_plausible_older_adult(population):
    """Each session within 3.5 of the table's SDs of its mean (the slowest and quickest of a
    33-person study sit about 2.5 SD out; a 0 ± 0 count: at most 2), a full 20 minutes, no alert.
    A game's feedback percentage is judged only over at least ``MIN_GESTURES_FOR_A_PERCENTAGE``
    gestures of that game (a rest can cut a game short)."""
    for seed, m in zip(TEST_SEEDS, population):
        for name, (group, key), mean, sd in TABLE_6_3:
            v = m[group][key]
            assert v is not None, (seed, name)
            if key == "feedback_pct" and m[group]["gestures_given"] < MIN_GESTURES_FOR_A_PERCENTAGE:
                continue
            assert (abs(v - mean) <= 3.5 * sd) if sd else v <= 2, (seed, name, v, mean, sd)
        assert 1150.0 <= m["session"]["duration_s"] <= 1205.0, seed
        assert m["session"]["total_exercises"] >= 40, "every simulated person keeps exercising"
        assert m["safety"]["alerts"] == 0, "a typical user who is fine never raises an alert"


def test_two_seeds_are_two_different_people(population):
    a, b = SimulatedUser("typical", seed=TEST_SEEDS[0]), SimulatedUser("typical", seed=TEST_SEEDS[1])
    assert a.person != b.person and a.p != b.p
    assert population[0] != population[1]
    totals = [m["session"]["total_exercises"] for m in population]
    assert len(set(totals)) >= len(totals) // 2, totals


def test_the_spread_comes_from_the_people(population):
    """Frailer people complete fewer exercises, and slower movers fewer too (Table 6.4: completion
    time–total exercises .78, sign-aligned): the spread follows the person, it is not noise."""
    totals = [m["session"]["total_exercises"] for m in population]
    frailty = [SimulatedUser("typical", seed=s).person.frailty for s in TEST_SEEDS]
    completion = [m["workout"]["time_to_completion_s"] for m in population]
    assert correlation(frailty, totals) <= -0.5
    assert correlation(completion, totals) <= -0.4


def test_a_twenty_minute_session_repeats_itself_rarely(population):
    fractions = [m["speech"]["exact_repeat_fraction"] for m in population]
    assert max(fractions) <= 0.15, fractions
    assert all(m["speech"]["utterances"] >= 100 for m in population), "and it still talks"


def test_seed_ranges_are_read_strictly():
    assert parse_seeds("test") == TEST_SEEDS and parse_seeds("3-5") == range(3, 6) and parse_seeds("7") == range(7, 8)
    for bad in ("5-3", "a-b", "-1", "1-", "0-100000", ""):
        with pytest.raises(CoachError, match="bad seeds"):
            parse_seeds(bad)
    with pytest.raises(CoachError, match="unknown user profile"):
        simulate_population(range(1), "athlete")


def test_people_are_drawn_around_their_profile_with_one_shared_frailty():
    """Traits follow the shared frailty by their loadings and stay within the stated ranges."""
    import math
    import random

    from world2d.user_model import FRAILTY_LOADING, PACE_RANGE, PROFILES, SLOPPINESS_RANGE, draw_person

    rng = random.Random(7)
    people = [draw_person(PROFILES["typical"], rng) for _ in range(2000)]
    z = [p.frailty for p in people]
    assert all(PACE_RANGE[0] <= p.pace <= PACE_RANGE[1] for p in people)
    assert all(SLOPPINESS_RANGE[0] <= p.sloppiness <= SLOPPINESS_RANGE[1] for p in people)
    assert all(0.0 <= p.p_accept_break <= 0.95 and p.memory_span >= 1.5 for p in people)
    think = correlation(z, [math.log(p.think) for p in people])
    assert abs(think - FRAILTY_LOADING["think"]) < 0.06, "an uncapped trait correlates with frailty by its loading"
    assert correlation(z, [math.log(p.pace) for p in people]) > 0.6
    assert correlation(z, [p.memory_span for p in people]) < -0.25, "frailer people remember less"
    assert correlation(z, [math.log(p.rest) for p in people]) > 0.35, "... and rest more"
    frail = SimulatedUser("frail", seed=5).p
    fit = SimulatedUser("fit", seed=5).p  # the same person drawn around each profile
    assert frail.reaction_s > fit.reaction_s and frail.speed_dps < fit.speed_dps
