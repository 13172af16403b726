"""``hearth bench home`` rows (DESIGN.md benchmark format) from a short in-memory run."""
from __future__ import annotations

import argparse
import math

import pytest

from agents.tools.bench import home as bench


def _args(**kw):
    p = argparse.ArgumentParser()
    bench.add_arguments(p)
    return p.parse_args([f"--{k.replace('_', '-')}={v}" if v is not True else f"--{k.replace('_', '-')}"
                         for k, v in kw.items()])


@pytest.mark.slow
def test_memory_rows_time_each_utterance_to_its_plan_and_the_scenario_against_the_virtual_clock():
    rows = bench.run(_args(scenarios="t8_2_run1,ch10_which_table", no_zenoh=True))
    by = {r["name"]: r for r in rows}
    assert set(by) == {"utterance_to_plan_memory", "utterance_to_plan_memory_p99", "scenario_realtime_memory"}
    lat = by["utterance_to_plan_memory"]
    # two utterances asked for work (the question "Which table?" plans nothing)
    assert lat["n"] == 2 and lat["succeeded"] == lat["tasks"] == 2
    assert 0 < lat["utterance_to_interpretation_median_ms"] <= lat["ours"] <= lat["p99_ms"] < 10_000
    assert lat["better"] == "lower" and lat["target"] == 50.0 and lat["met"] is (lat["ours"] <= 50.0)
    rtf = by["scenario_realtime_memory"]
    assert rtf["sim_s"] > 5.0 and rtf["wall_s"] > 0  # the robot drove for simulated seconds
    assert math.isclose(rtf["ours"], rtf["sim_s"] / rtf["wall_s"])
    assert rtf["baseline"] is None and rtf["ratio"] is None  # no Zenoh side in this run


def test_unknown_scenarios_are_named():
    with pytest.raises(SystemExit, match="unknown scenario.*nope"):
        bench.run(_args(scenarios="t8_2_run1,nope", no_zenoh=True))
