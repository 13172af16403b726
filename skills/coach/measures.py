"""The objective performance measures of Table 6.3 (seed-coach §9.1, §9.3), from Records.

Definitions (TEXT where the dissertation gives them, IMPL otherwise):
* time to gesture completion — mean ``completion_s`` of successful gestures (Workout, Sequence);
* seconds per exercise — Workout active time divided by Workout completions (includes praise,
  feedback and score reporting, TEXT);
* feedback percentage — gestures that needed at least one corrective comment (or a re-shown
  gesture) out of all gestures given, in percent;
* failures — gestures that timed out; movement prompts per game;
* Sequence: sequences (3 pairs) and pairs completed;
* Memory: best score of the session and mean time per attempt (interval between attempt presses);
* total exercises — Workout and Sequence completions plus correct Memory gestures (IMPL);
* breaks taken (accepted offers, unanswered offers and break-button rests);
* safety: check-ins ("Are you all right?") and alerts raised;
* speech (``speech_stats``): utterances and the share that repeat, word for word, something said
  earlier in the session (counting words and "Gesture N." announcements left out).
"""
from __future__ import annotations

import re
from statistics import fmean, pstdev
from typing import Any, Iterable

from skills.coach.phrases import COUNT_WORDS, ORDINALS
from skills.coach.types import Record


def _mean(xs: list[float]) -> float | None:
    return round(fmean(xs), 3) if xs else None


def _pct(part: int, whole: int) -> float | None:
    return round(100.0 * part / whole, 2) if whole else None


def compute(records: Iterable[Record]) -> dict[str, Any]:
    recs = list(records)
    by = lambda kind: [r for r in recs if r.kind == kind]  # noqa: E731
    ex = [r.data for r in by("exercise") if r.data.get("outcome") in ("success", "fail")]
    fb = [r.data for r in by("feedback")]
    games = by("game_end")
    active = {}
    for r in games:
        active[r.data["game"]] = active.get(r.data["game"], 0.0) + r.data["active_s"]
    prompts = lambda game: sum(1 for d in fb if d.get("category") == "prompt" and d.get("game") == game)  # noqa: E731

    def gesture_stats(game: str) -> dict[str, Any]:
        given = [d for d in ex if d["game"] == game]
        ok = [d for d in given if d["outcome"] == "success"]
        return {
            "time_to_completion_s": _mean([d["completion_s"] for d in ok]),
            "gestures_given": len(given),
            "completed": len(ok),
            "failures": len(given) - len(ok),
            "feedback_pct": _pct(sum(1 for d in given if d["feedback"] > 0), len(given)),
            "prompts": prompts(game),
            "active_s": round(active.get(game, 0.0), 2),
        }

    workout = gesture_stats("workout")
    workout["seconds_per_exercise"] = (round(active.get("workout", 0.0) / workout["completed"], 3)
                                       if workout["completed"] else None)
    sequence = gesture_stats("sequence")
    sequence["pairs"] = len(by("sequence_pair"))
    sequence["sequences"] = len(by("sequence_done"))
    attempts = [r.data for r in by("memory_attempt")]
    rounds = [r.data for r in by("memory_round")]
    memory = {
        "max_score": max((d["score"] for d in rounds), default=0),
        "time_per_attempt_s": _mean([d["interval_s"] for d in attempts]),
        "attempts": len(attempts),
        "correct": sum(1 for d in attempts if d["correct"]),
        "rounds": len(rounds),
        "active_s": round(active.get("memory", 0.0), 2),
    }
    imitation = {"prompts": prompts("imitation"), "active_s": round(active.get("imitation", 0.0), 2)}
    pauses = [r for r in by("break") if r.data.get("requested_by") == "presence"]  # user out of sight
    check_ins = by("check_in")
    alerts = by("alert")
    breaks = [r for r in by("break") if r.data.get("requested_by") != "presence"]
    offers = by("break_offer")
    start = next((r.t for r in recs if r.kind == "session_start"), None)
    end = next((r.t for r in recs if r.kind == "session_end"), recs[-1].t if recs else None)
    return {
        "workout": workout,
        "sequence": sequence,
        "memory": memory,
        "imitation": imitation,
        "session": {
            "total_exercises": workout["completed"] + sequence["completed"] + memory["correct"],
            "breaks_taken": len(breaks),
            "breaks_offered": len(offers),
            "breaks_accepted": sum(1 for r in offers if r.data["accepted"]),
            "break_button": sum(1 for r in breaks if r.data["requested_by"] == "button"),
            "presence_pauses": len(pauses),
            "games_played": len(games),
            "duration_s": round(end - start, 2) if start is not None and end is not None else None,
            "feedback_given": len(fb),
        },
        "safety": {
            "check_ins": len(check_ins),
            "alerts": len(alerts),
            "first_check_in_s": check_ins[0].t - start if check_ins and start is not None else None,
        },
    }


# Utterances a person does not hear as repetition: counting ("One!", "Two!") and numbering the
# gestures of a sequence ("Gesture three.").
_NOT_REPEATS = re.compile(r"^(?:%s|\d+)!$|^Gesture (?:%s|\d+)\.$" % ("|".join(COUNT_WORDS), "|".join(ORDINALS)))


def speech_stats(texts: Iterable[str]) -> dict[str, Any]:
    """How often the robot repeats itself: ``exact_repeat_fraction`` is the share of counted
    utterances whose exact text was already said earlier (counts and "Gesture N." excluded)."""
    seen: set[str] = set()
    counted = repeats = 0
    for text in texts:
        if _NOT_REPEATS.match(text.strip()):
            continue
        counted += 1
        repeats += text in seen
        seen.add(text)
    return {"utterances": counted, "exact_repeats": repeats, "distinct": len(seen),
            "exact_repeat_fraction": round(repeats / counted, 4) if counted else 0.0}


# Table 6.3 (Fasola ch. 6, n = 33 older adults, session 4): mean and SD of each measure, with the
# path of the same measure in ``compute``'s output (seed-coach §9.3).
TABLE_6_3: tuple[tuple[str, tuple[str, str], float, float], ...] = (
    ("workout_time_to_completion_s", ("workout", "time_to_completion_s"), 2.18, 0.54),
    ("workout_seconds_per_exercise", ("workout", "seconds_per_exercise"), 5.07, 0.58),
    ("workout_feedback_pct", ("workout", "feedback_pct"), 5.2, 4.9),
    ("workout_failures", ("workout", "failures"), 0.0, 0.0),
    ("workout_prompts", ("workout", "prompts"), 0.0, 0.0),
    ("sequence_time_to_completion_s", ("sequence", "time_to_completion_s"), 5.95, 1.26),
    ("sequence_sequences", ("sequence", "sequences"), 5.0, 1.41),
    ("sequence_pairs", ("sequence", "pairs"), 15.1, 4.06),
    ("sequence_feedback_pct", ("sequence", "feedback_pct"), 22.3, 11.8),
    ("memory_max_score", ("memory", "max_score"), 3.26, 1.31),
    ("memory_time_per_attempt_s", ("memory", "time_per_attempt_s"), 7.64, 4.03),
    ("imitation_prompts", ("imitation", "prompts"), 0.64, 1.13),
    ("total_exercises", ("session", "total_exercises"), 103.59, 27.3),
    ("breaks_taken", ("session", "breaks_taken"), 1.08, 1.23),
)


SPREAD_FACTOR = 2.0  # a population's SD of a measure counts as the study's if within this factor of it
ZERO_SD_TOL = 0.5  # for the counts the table has at 0 ± 0: mean and SD below this


def versus_table_6_3(sessions: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per measure: mean and SD over ``sessions`` (each a ``compute`` result) beside Table 6.3.

    ``within_sd``: our mean lies within one of the paper's SDs of its mean; ``sd_factor``: our SD
    over the paper's; ``within_spread``: that factor lies within ``1/SPREAD_FACTOR..SPREAD_FACTOR``
    (for the zero-SD counts both tests are against ``ZERO_SD_TOL``).
    """
    runs = list(sessions)
    rows = []
    for name, (group, key), mean, sd in TABLE_6_3:
        xs = [r[group][key] for r in runs if r[group][key] is not None]
        ours = round(fmean(xs), 3) if xs else None
        spread = round(pstdev(xs), 3) if len(xs) > 1 else 0.0
        ok = None if ours is None else abs(ours - mean) <= (sd if sd > 0 else ZERO_SD_TOL)
        factor = round(spread / sd, 3) if sd > 0 else None
        spread_ok = (1 / SPREAD_FACTOR <= factor <= SPREAD_FACTOR) if factor is not None else spread < ZERO_SD_TOL
        rows.append({"name": name, "ours": ours, "ours_sd": spread, "paper": mean, "paper_sd": sd,
                     "sessions": len(xs), "within_sd": ok, "sd_factor": factor,
                     "within_spread": spread_ok if len(xs) > 1 else None})
    return rows
