"""Populations of simulated older adults, one coach session each, set beside Table 6.3.

Each seed is one person (``SimulatedUser(profile, seed)``) in one session with the same seed.
``SEED_SPLITS`` is the one place the seed ranges are written down: the spread between people in
``world2d.user_model`` was tuned on ``dev`` only; ``test`` and ``test2`` were measured once the
tuning was done, and are what the tests (``tests/coach/test_population.py``) and
``hearth eval coach`` judge. Do not tune on them.

Measured after tuning (``typical``, 20 min; mean (SD); ``hearth eval coach --split NAME``):

=============================  ==============  ==============  ==============  ==============
measure                        Table 6.3       dev 0–39        test 100–119    test2 200–219
=============================  ==============  ==============  ==============  ==============
FILLED IN AFTER EVALUATION
=============================  ==============  ==============  ==============  ==============
"""
from __future__ import annotations

from typing import Any

from skills.coach import CoachConfig, CoachError, simulate_session
from skills.coach.measures import versus_table_6_3
from world2d.user_model import SimulatedUser, profile

SEED_SPLITS: dict[str, range] = {
    "dev": range(0, 40),  # tune on these
    "test": range(100, 120),  # held out: the tests judge these
    "test2": range(200, 220),  # held out, a second sample of 20
}
MAX_SEEDS = 500  # a population larger than this is a typo, not an evaluation


def parse_seeds(text: str) -> range:
    """``"dev"`` / ``"test"`` / ``"test2"`` or ``"A-B"`` (inclusive) or ``"N"`` → a range of seeds.

    Raises ``CoachError`` naming the accepted forms for anything else.
    """
    text = text.strip()
    if text in SEED_SPLITS:
        return SEED_SPLITS[text]
    lo, dash, hi = text.partition("-")
    try:
        a = int(lo)
        b = int(hi) if dash else a
    except ValueError:
        a = b = -1
    if a < 0 or b < a or b - a + 1 > MAX_SEEDS:
        raise CoachError(f"bad seeds {text!r}: expected A-B with 0 <= A <= B (at most {MAX_SEEDS} seeds), "
                         f"a single seed N, or a split name ({', '.join(SEED_SPLITS)})")
    return range(a, b + 1)


def simulate_population(seeds: range | list[int], profile_name: str = "typical",
                        minutes: float = 20.0) -> list[dict[str, Any]]:
    """The measures (``skills.coach.measures.compute``) of one session per seed."""
    profile(profile_name)  # an unknown profile fails here, with the known ones named
    cfg = CoachConfig(user_name="Alice", session_minutes=minutes)
    return [simulate_session(cfg, SimulatedUser(profile_name, seed=s), seed=s).measures for s in seeds]


def compare(measures: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per Table 6.3 measure: table and simulated mean and SD, the SD factor and whether both hold."""
    rows = versus_table_6_3(measures)
    for r in rows:
        r["passed"] = bool(r["within_sd"]) and bool(r["within_spread"])
    return rows
