"""Language understanding latency: text → Interpretation on the ``home`` map (targets ≤ 5 ms for one
instruction, ≤ 20 ms for three).

Median and p99 over repeated runs, for single instructions and for three-instruction utterances.
Every run is cold (fresh knowledge base, empty chart and inference caches). Baseline, measured
in the same run: the same pipeline with an exhaustive unpruned search — no
chart memoisation and every sentence at every word index grounded and interpreted, instead of
only the longest ones (the §9.1.1 step-3 heuristic) — so the ratio shows what the pruning and
memoisation buy. The seed reports no latency figure.
"""
from __future__ import annotations

import copy
import statistics
import time

SINGLE = [
    "Go to the table by the kitchen", "Put the cup on the coffee table", "Pick up the medicine in the bathroom",
    "Stand between the tv and the bookcase", "Take the olive oil to the kitchen", "Go around the bed",
    "Bring me the remote", "Walk through the hallway", "Stand away from the sink in the bathroom",
    "Place the oil near the stove",
]
TRIPLE = [
    "Go to the kitchen and pick up the olive oil and take it to the dining table",
    "PR2 please go into my room and pick up the medicine and bring it to me thank you",
    "Go to the living room then grab the remote and put it on the coffee table",
    "Walk to the bathroom and pick up the vitamins and put them in the kitchen sink",
    "Can you go to the couch and pick up the remote and give it to me",
]


def add_arguments(parser) -> None:
    parser.add_argument("--repeats", type=int, default=30, help="runs of each utterance (default 30)")
    parser.add_argument("--map", default="home", help="map to ground against (default home)")


def _latencies(scene, model, texts, repeats, exhaustive) -> list[float]:
    """Cold runs: a fresh knowledge base, an empty chart cache and NB cache for every utterance, so
    repeating an utterance measures the pipeline, not the caches."""
    from dialogue import Dialogue
    from dialogue.chart_parser import parse
    from dialogue.scene_kb import SceneKnowledgeBase

    out = []
    for _ in range(repeats):
        for text in texts:
            d = Dialogue(SceneKnowledgeBase(scene), model, exhaustive=exhaustive)
            parse.cache_clear()
            model._cache.clear()
            t = time.perf_counter()
            d.interpret(text)
            out.append((time.perf_counter() - t) * 1000.0)
    return out


def _p99(xs: list[float]) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, int(round(0.99 * (len(s) - 1))))]


def run(args) -> list[dict]:
    from agents.tools.bench.rows import result
    from dialogue import load_model
    from skills.scene import Scene
    from world2d.layout import load_map

    scene = Scene.from_layout(load_map(getattr(args, "map", "home")))
    model = copy.deepcopy(load_model())
    repeats = max(1, getattr(args, "repeats", 30))
    rows = []
    base_name = "same pipeline, exhaustive unpruned search (no chart memo, every S evaluated)"
    for label, texts, target in (("single_instruction", SINGLE, 5.0), ("three_instructions", TRIPLE, 20.0)):
        _latencies(scene, model, texts, 1, False)  # warm-up (imports, first parses)
        ours = _latencies(scene, model, texts, repeats, False)
        base = _latencies(scene, model, texts, max(1, repeats // 3), True)
        rows.append(result(f"{label}_median", "median_ms", round(statistics.median(ours), 3),
                           round(statistics.median(base), 3), base_name, "lower", target=target,
                           samples=len(ours)))
        rows.append(result(f"{label}_p99", "p99_ms", round(_p99(ours), 3), round(_p99(base), 3), base_name,
                           "lower", samples=len(ours)))
    return rows
