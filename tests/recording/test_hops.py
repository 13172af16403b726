"""The per-utterance message counter (``agents.tools.recording.hops``) and what it shows: an
utterance costs no query — the dialogue grounds in the scene it keeps from world."""
from __future__ import annotations

from bus_schemas.dialogue import UtteranceEvent
from agents.tools.recording.hops import count_hops, measure_home


def test_messages_are_counted_per_utterance_with_ticks_apart_and_queries_as_two():
    rows = [("world/state", None), ("dialogue/utterance", UtteranceEvent(text="one")), ("world/state", None),
            ("dialogue/interpretation", None), ("world/laser", None), ("dialogue/utterance", UtteranceEvent(text="two")),
            ("dialogue/reply", None)]
    queries = [(0, "world/map"), (3, "grounding/ground"), (6, "grounding/ground")]
    one, two = count_hops(rows, queries)
    assert one.utterance == "one" and dict(one.by_key) == {
        "dialogue/utterance": 1, "dialogue/interpretation": 1, "grounding/ground (query)": 2}
    assert dict(one.periodic) == {"world/state": 1, "world/laser": 1}
    assert dict(two.by_key) == {"dialogue/utterance": 1, "dialogue/reply": 1, "grounding/ground (query)": 2}
    assert one.total == 4 and two.to_json()["periodic_total"] == 0  # the query before any utterance counts for none


def test_an_utterance_of_the_home_system_costs_no_query():
    (turn,) = measure_home(["go to the kitchen"])
    assert turn.utterance == "go to the kitchen"
    assert not [k for k in turn.by_key if k.endswith("(query)")]
    assert turn.by_key["dialogue/interpretation"] == 1 and turn.by_key["dialogue/turn"] == 1
    assert turn.by_key["planning/plan"] == 1 and turn.by_key["action/drive"] > 10
    assert set(turn.periodic) == {"world/state", "world/laser", "world/clock"} and not set(turn.periodic) & set(turn.by_key)
