"""``hearth eval coach``: the population report's format, exit status and argument errors.

These tests check the report, not the population (that is tests/coach/test_population.py).
"""
from __future__ import annotations

import argparse
import json

import pytest

from agents.tools.bench import eval_coach
from skills.coach.measures import TABLE_6_3


def _run(argv, capsys):
    parser = argparse.ArgumentParser()
    eval_coach.register(parser.add_subparsers())
    args = parser.parse_args(["coach", *argv])
    code = args.func(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_json_has_a_mean_and_an_sd_result_per_table_measure_and_the_exit_status_follows_them(capsys):
    code, out, _ = _run(["--seeds", "0-1", "--minutes", "2", "--json"], capsys)
    doc = json.loads(out)
    assert doc["bench"] == "coach_population"
    names = [r["name"] for r in doc["results"]]
    assert names == [f"{n}_{kind}" for n, *_ in TABLE_6_3 for kind in ("mean", "sd")]
    for r in doc["results"]:
        assert {"metric", "ours", "baseline", "baseline_name", "ratio", "better", "target", "met"} <= set(r)
        assert r["seeds"] == "0-1" and r["sessions"] == 2
    sd = {r["name"]: r for r in doc["results"] if r["metric"] == "sd"}
    ct = sd["workout_time_to_completion_s_sd"]
    assert ct["baseline"] == 0.54 and ct["ratio"] == pytest.approx(ct["ours"] / 0.54, abs=1e-3)
    all_met = all(r["met"] for r in doc["results"])
    assert doc["passed"] is all_met and code == (0 if all_met else 1)


def test_the_table_names_each_measure_with_its_verdict(capsys):
    code, out, _ = _run(["--seeds", "3", "--minutes", "2"], capsys)
    lines = out.splitlines()
    assert len(lines) == 1 + len(TABLE_6_3) + 1
    for (name, *_), line in zip(TABLE_6_3, lines[1:]):
        assert line.startswith(name) and line.rstrip().endswith(("yes", "NO"))
    assert lines[-1].startswith(f"{sum(ln.endswith('yes') for ln in lines[1:-1])} of {len(TABLE_6_3)} measures pass")
    assert code in (0, 1)


@pytest.mark.parametrize("argv, says", [
    (["--seeds", "9-3"], "bad seeds"),
    (["--split", "training"], "bad seeds"),
    (["--profile", "athlete", "--seeds", "1"], "unknown user profile"),
    (["--minutes", "0", "--seeds", "1"], "--minutes"),
])
def test_bad_arguments_get_one_line_and_status_2(argv, says, capsys):
    code, out, err = _run(argv, capsys)
    assert code == 2 and out == ""
    assert err.startswith("hearth eval coach: ") and says in err and len(err.strip().splitlines()) == 1
