"""``hearth bench load --json``: 10 homes on one Zenoh router, each with a coach session.

A short run (4 s measured, 2 s baseline) through the real command line: one JSON document in the
DESIGN.md benchmark format, every home heard, no reliable message lost (``Header.seq`` gaps on
EVENT/COMMAND keys), every database record acknowledged, no decode error anywhere.
"""
from __future__ import annotations

import json
import math

import pytest

from agents.cli import main as hearth

pytestmark = [pytest.mark.zenoh, pytest.mark.slow]
FIELDS = {"name", "metric", "ours", "baseline", "baseline_name", "ratio", "better", "target", "met"}


@pytest.mark.timeout(120)
def test_ten_homes_on_one_router_lose_nothing_reliable(capsys):
    assert hearth(["bench", "load", "--json", "--seconds", "4", "--baseline-seconds", "2"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["bench"] == "load" and doc["python"] and doc["cpu"]
    rows = {r["name"]: r for r in doc["results"]}
    assert all(FIELDS <= set(r) for r in rows.values())
    rate = rows["load_message_rate"]
    assert rate["homes"] == 10 and rate["homes_seen"] == 10, "every home's coach session was heard"
    assert rate["ours"] > 100 and rate["ratio"] > 0.5, rate  # ≈ 20 arm states/s per home, at least
    for name in ("load_latency_p50", "load_latency_p99"):
        assert math.isfinite(rows[name]["ours"]) and 0 < rows[name]["ours"] < 1000, rows[name]
    assert rows["load_lost_reliable"]["ours"] == 0 and rows["load_lost_reliable"]["met"]
    assert rows["load_lost_reliable"]["expected"] > 0
    assert rows["load_records_unacknowledged"]["ours"] == 0 and rows["load_records_unacknowledged"]["records"] > 0
    assert rows["load_decode_errors"]["ours"] == 0 and rows["load_decode_errors"]["homes_reported"] == 10
    assert rows["load_handler_errors"]["ours"] == 0
    assert "router process" in rate["layout"]
