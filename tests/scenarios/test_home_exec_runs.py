"""Spoken requests end to end (``hearth home`` in memory) in a flat drawn the way homes are
(tests/world2d/maps/exec_flat.toml): she sits in her armchair, the couch stands against the wall, the
glasses lie on the nightstand between bed and wall, every door is 0.8 m wide, a bag lies in the hall."""
from __future__ import annotations

import math
from pathlib import Path

from agents.systems.home import HomeOptions, run_home
from world2d import geometry
from world2d.layout import load_map

FLAT = str(Path(__file__).parents[1] / "world2d" / "maps" / "exec_flat.toml")


def _run(*lines, **kw):
    doc = run_home(list(lines), HomeOptions(map=FLAT, **kw))
    said = [s for t in doc["turns"] for s in t["said"]]
    return doc, said


def _in_furniture(pose) -> str | None:
    return geometry.furniture_at(load_map(FLAT), tuple(pose[:2]))


def test_bring_me_my_glasses_from_the_nightstand_to_my_armchair():
    doc, said = _run("bring me my glasses")
    assert [t["status"] for t in doc["final"]["tasks"]] == ["succeeded"], said
    assert doc["final"]["objects"]["G1"]["held_by"] == "user"
    pose = doc["final"]["robot"]["pose"]
    assert _in_furniture(pose) is None and math.dist(pose[:2], (0.7, 0.7)) <= 1.2


def test_pick_up_the_remote_go_to_the_kitchen_and_put_it_back():
    doc, said = _run("pick up the remote", "go to the kitchen", "put it back")
    assert [t["status"] for t in doc["final"]["tasks"]] == ["succeeded"] * 3, said
    remote = doc["final"]["objects"]["R1"]
    assert remote["on"] == "F-couch" and math.dist(remote["position"], (2.5, 0.5)) <= 0.05
    assert any("back where it was" in s for s in said), said


def test_leave_the_kitchen_ends_in_the_hallway_by_its_door():
    doc, said = _run("go to the kitchen", "leave the kitchen")
    assert [t["status"] for t in doc["final"]["tasks"]] == ["succeeded"] * 2, said
    robot = doc["final"]["robot"]
    assert robot["room"] == "hallway", robot
    assert math.dist(robot["pose"][:2], (7.4, 4.5)) <= 1.2
