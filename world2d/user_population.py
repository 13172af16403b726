"""Populations of simulated older adults, one coach session each, set beside Table 6.3.

Each seed is one person (``SimulatedUser(profile, seed)``) in one session with the same seed.
``SEED_SPLITS`` is the one place the seed ranges are written down: the spread between people in
``world2d.user_model`` was tuned on ``dev`` only; ``test`` and ``test2`` were measured once the
tuning was done, and are what the tests (``tests/coach/test_population.py``) and
``hearth eval coach`` judge. Do not tune on them.

Measured after tuning (``typical``, 20 min): mean (SD) per split, and the SD factors
(ours / table) dev, test, test2; every mean within one table SD and every factor within 0.5–2:

==============================  ==============  ==============  ==============  ==============  ================
measure                         Table 6.3       dev 0–39        test 100–119    test2 200–219   SD factors
==============================  ==============  ==============  ==============  ==============  ================
Workout completion (s)          2.18 (0.54)     2.27 (0.59)     2.62 (0.52)     2.33 (0.53)     1.10 0.96 0.97
Workout s per exercise          5.07 (0.58)     5.07 (0.81)     5.48 (0.65)     5.23 (0.72)     1.39 1.12 1.24
Workout feedback (%)            5.2 (4.9)       5.6 (4.9)       8.5 (4.2)       6.5 (4.7)       1.00 0.85 0.97
Workout failures, prompts       0, 0            0.03, 0         0, 0            0, 0            (SD < 0.5)
Sequence completion (s)         5.95 (1.26)     6.30 (1.32)     6.96 (1.36)     6.52 (1.49)     1.05 1.08 1.18
Sequences                       5.0 (1.41)      5.62 (1.41)     5.10 (1.30)     5.35 (1.65)     1.00 0.92 1.17
Sequence pairs                  15.1 (4.06)     18.0 (3.68)     16.2 (3.35)     17.3 (3.82)     0.91 0.82 0.94
Sequence feedback (%)           22.3 (11.8)     22.6 (11.4)     28.1 (14.6)     22.9 (13.2)     0.97 1.24 1.12
Memory best score               3.26 (1.31)     3.33 (1.01)     3.40 (0.80)     3.10 (1.18)     0.77 0.61 0.90
Memory s per attempt            7.64 (4.03)     7.58 (3.16)     7.11 (2.51)     7.07 (3.29)     0.78 0.62 0.82
Imitation prompts               0.64 (1.13)     0.95 (1.00)     0.95 (0.74)     0.60 (0.66)     0.88 0.66 0.59
Total exercises                 103.6 (27.3)    118.2 (20.7)    108.6 (15.9)    115.5 (21.2)    0.76 0.58 0.78
Breaks taken                    1.08 (1.23)     1.38 (0.91)     1.40 (1.16)     0.90 (1.04)     0.74 0.94 0.85
==============================  ==============  ==============  ==============  ==============  ================

Sequence pairs run about 0.5–0.7 SD high on every split: the Sequence game gets 5 of the 20
minutes (seed-coach §4.6.1 IMPL), more than the study's 15 pairs at 5.95 s a gesture imply.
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
