"""Shared helpers: run a shipped scenario once per test session, and check its outcome.

``check_outcome`` asserts what a seed run must show, reading the expectations
from ``world2d/scenarios/index.toml``; the in-process and the distributed tests share it.
"""
from __future__ import annotations

import math
import re
import time

import numpy as np

from skills import geometry as sk_geometry
from world2d import geometry
from world2d.layout import load_map
from world2d.scenarios import Scenario, matches, scenarios

GOAL_TOLERANCE_M = 0.2  # the seed's ROS goal threshold; Table 9.3: 0.19 m mean end error

_RUNS: dict[str, tuple[dict, float]] = {}


def scenario(sid: str) -> Scenario:
    return next(s for s in scenarios() if s.id == sid)


def run_in_process(sc: Scenario) -> tuple[dict, float]:
    """``run_home`` on the scenario (memoised per session): (document, wall seconds)."""
    if sc.id not in _RUNS:
        from agents.systems.home import HomeOptions, run_home

        t0 = time.perf_counter()
        doc = run_home(list(sc.lines), HomeOptions(map=sc.map, start=sc.start, holding=sc.holding))
        _RUNS[sc.id] = (doc, time.perf_counter() - t0)
    return _RUNS[sc.id]


def _place_distance(layout, ident: str, point) -> float:
    for f in layout.furniture:
        if f.id == ident:
            return sk_geometry.polygon_distance(f.polygon, tuple(point))
    for p in layout.people:
        if p.id == ident:
            return math.dist(p.position, point)
    for r in layout.rooms:
        if r.id == ident:
            return sk_geometry.polygon_distance(r.polygon, tuple(point))
    raise AssertionError(f"no furniture, person or room {ident!r} in map {layout.map.name}")


def start_pose(sc: Scenario) -> tuple[float, float, float]:
    return tuple(sc.start) if sc.start is not None else tuple(load_map(sc.map).robot.pose)


def check_turns(sc: Scenario, turns: list[dict]) -> None:
    """Per utterance: the interpretation, the question asked (or not), the replies and the tasks."""
    assert len(turns) == len(sc.lines), f"{len(turns)} turns for {len(sc.lines)} lines"
    for k, (turn, want) in enumerate(zip(turns, sc.expect.turns)):
        where = f"line {k + 1} {turn['utterance']!r}"
        said = " | ".join(turn["said"])
        clar = turn["clarification"]
        if want.question == "none":
            assert clar is None, f"{where}: unexpected question {clar}"
        elif want.question in ("which", "confirm"):
            assert clar is not None and clar["kind"] == want.question, f"{where}: wanted a {want.question} question, got {clar} / {said}"
        if clar is not None:
            assert turn["tasks"] == [], f"{where}: a question was asked but tasks ran"
            assert clar["text"] and clar["text"] in turn["said"], f"{where}: the question was not said"
        if want.said is not None:
            assert re.search(want.said, said, re.I), f"{where}: no reply matches /{want.said}/: {said!r}"
        if want.instructions is not None:
            got = turn["instructions"]
            assert len(got) == len(want.instructions), f"{where}: {len(got)} instructions, wanted {len(want.instructions)}: {got}"
            for i, (g, w) in enumerate(zip(got, want.instructions)):
                for field in ("command", "dsr", "ssr", "figure", "reference", "recipient"):
                    assert matches(getattr(w, field), g[field]), f"{where} instruction {i + 1}: {field} {g[field]!r}, wanted {getattr(w, field)!r}"
                if w.constraints is not None:
                    gc = g["constraints"]
                    assert len(gc) == len(w.constraints), f"{where} instruction {i + 1}: constraints {gc}"
                    for c, wc in zip(gc, w.constraints):
                        for field in ("polarity", "dsr", "ssr", "reference"):
                            assert matches(getattr(wc, field), c[field]), f"{where} instruction {i + 1}: constraint {c}"
        if want.pragmatics is not None:
            got_v = [_variants(t.get("plan")) for t in turn["tasks"]]
            assert got_v == want.pragmatics, f"{where}: pragmatics {got_v}, wanted {want.pragmatics}"
        if want.replanned is not None:
            replans = [t.get("attempts", 0) for t in turn["tasks"]]
            assert any(a > 1 for a in replans) is want.replanned, f"{where}: plan attempts per task {replans}"
        if want.tasks == "none":
            assert turn["tasks"] == [], f"{where}: wanted no task, got {turn['tasks']}"
        elif want.tasks == "succeeded":
            tasks = turn["tasks"]
            assert tasks and len(tasks) == len(turn["instructions"]), f"{where}: {len(tasks)} tasks for {len(turn['instructions'])} instructions ({said})"
            for t in tasks:
                assert t["status"] == "succeeded", f"{where} task {t['instruction'] + 1}: {t['status']}: {t['reason']}"


def _variants(summary: str | None) -> list[str]:
    """DSR variants from a plan summary, e.g. 'robot_movement through hallway: through_2 → through_1; ...'."""
    m = re.search(r":\s*([^;]+);", summary or "")
    return [v.strip() for v in m.group(1).split("→")] if m else []


def check_goals(turns: list[dict], final: dict) -> None:
    """Every succeeded task ends within 0.2 m of its planned goal, and so does the robot at the end."""
    last = None
    for turn in turns:
        for t in turn["tasks"]:
            if t["status"] != "succeeded" or t["goal"] is None:
                continue
            last = t
            if t["path"]:
                d = math.dist(t["path"][-1], t["goal"][:2])
                assert d <= GOAL_TOLERANCE_M, f"task {t['turn']}.{t['instruction']} ended {d:.2f} m from its goal"
    if last is not None:
        d = math.dist(final["robot"]["pose"][:2], last["goal"][:2])
        assert d <= GOAL_TOLERANCE_M, f"the robot ended {d:.2f} m from the last planned goal {last['goal']}"


def check_placements_reachable(sc: Scenario, turns: list[dict], final: dict) -> None:
    """An object a task put down ends in the room the robot stood in to put it there (no reaching
    through walls): checked for the last task that moved each object."""
    layout = load_map(sc.map)
    last_move: dict[str, dict] = {}
    for turn in turns:
        for t in turn["tasks"]:
            ins = turn["instructions"][t["instruction"]]
            if ins["command"] == "object_movement" and t["status"] == "succeeded" and t["path"]:
                last_move[ins["figure"]] = t
    for oid, t in last_move.items():
        obj = final["objects"].get(oid)
        if obj is None or obj["held"] or obj["held_by"]:
            continue
        stood = geometry.room_at(layout, tuple(t["path"][-1]))
        assert stood == obj["room"], f"{oid} was put down in the {obj['room']} from the {stood}"


def check_final(sc: Scenario, final: dict) -> None:
    want = sc.expect.final
    layout = load_map(sc.map)
    robot = final["robot"]
    assert matches(want.robot_room, robot["room"]), f"robot ended in {robot['room']}, wanted {want.robot_room}"
    if want.holding is not None:
        assert robot["holding"] == (want.holding or None), f"robot holds {robot['holding']!r}"
    start = start_pose(sc)
    if want.robot_unmoved:
        assert math.dist(robot["pose"][:2], start[:2]) < 0.05, f"the robot moved to {robot['pose']}"
    if want.robot_near is not None:
        ident, metres = want.robot_near
        d = _place_distance(layout, ident, robot["pose"][:2])
        assert d <= metres, f"robot ended {d:.2f} m from {ident}"
    if want.robot_farther_from is not None:
        d0 = _place_distance(layout, want.robot_farther_from, start[:2])
        d1 = _place_distance(layout, want.robot_farther_from, robot["pose"][:2])
        assert d1 > d0, f"robot ended {d1:.2f} m from {want.robot_farther_from}, started {d0:.2f} m"
    for oid, w in want.objects.items():
        obj = final["objects"][oid]
        for field, key in (("room", "room"), ("on", "on"), ("in_", "in"), ("held_by", "held_by")):
            assert matches(getattr(w, field), obj[key]), f"{oid}: {key} = {obj[key]!r}, wanted {getattr(w, field)!r} ({obj})"
        if w.held is not None:
            assert obj["held"] is w.held, f"{oid}: held = {obj['held']}"
        if w.near is not None:
            ident, metres = w.near
            d = _place_distance(layout, ident, obj["position"])
            assert d <= metres, f"{oid} ended {d:.2f} m from {ident}"
        if w.box is not None:
            x0, y0, x1, y1 = w.box
            x, y = obj["position"]
            assert x0 <= x <= x1 and y0 <= y <= y1, f"{oid} at {obj['position']} is outside {w.box}"


def check_outcome(sc: Scenario, doc: dict) -> None:
    check_turns(sc, doc["turns"])
    check_goals(doc["turns"], doc["final"])
    check_placements_reachable(sc, doc["turns"], doc["final"])
    check_final(sc, doc["final"])


def path_mean_distance(path, segments: np.ndarray) -> float:
    """Mean distance of a path's points to a set of segments (N,2,2)."""
    from skills.control.obstacles import segment_distances

    return float(np.mean(segment_distances(np.asarray(path, dtype=float), segments)))
