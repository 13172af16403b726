"""``hearth bench plan`` rows follow the DESIGN.md benchmark format and compare equal-cost searches."""
from __future__ import annotations

import argparse

import pytest


@pytest.mark.slow
def test_bench_plan_rows():
    from agents.tools.bench import plan

    rows = plan.run(argparse.Namespace(map="home", resolution=0.05, repeat=2, baseline_repeat=1))
    names = [r["name"] for r in rows]
    assert names == ["go_to_kitchen", "go_to_kitchen_search", "go_around_dining_table",
                     "go_around_dining_table_search", "take_cup_to_kitchen", "take_cup_to_kitchen_search"]
    for r in rows:
        assert {"ours", "baseline", "ratio", "better", "target", "met", "speedup"} <= set(r)
        assert r["ratio"] == pytest.approx(r["ours"] / r["baseline"])
        assert r["max_cost_gap"] < 1e-4  # the baseline A* finds paths of the same cost
        assert r["searches"] >= 1
    cup = next(r for r in rows if r["name"] == "take_cup_to_kitchen")
    assert cup["steps"] == ["drive", "pick", "drive", "place"]
