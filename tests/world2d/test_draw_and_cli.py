"""Map drawing and the ``hearth map`` / ``hearth bench sim`` commands."""
from __future__ import annotations

import argparse
import json

import cv2
import numpy as np
import pytest

from agents.cli import main
from world2d.draw import BGR, PERSON, ROBOT, draw_layout
from world2d.layout import load_map

BAD_MAP = """
[map]
name = "bad"
size = [4.0, 4.0]
[[rooms]]
id = "r"
names = ["room"]
polygon = [[0, 0], [4, 0], [4, 4], [0, 4]]
[[objects]]
id = "C1"
names = ["cup"]
type = "cup"
position = [9, 9]
[robot]
pose = [1, 1, 0]
"""


def _px(layout, p, s=60.0, m=20):
    return int(round(m + (layout.map.size[1] - p[1]) * s)), int(round(m + p[0] * s))  # row, col


def test_drawing_puts_robot_people_objects_and_walls_where_they_are():
    lay = load_map("home")
    img = draw_layout(lay)
    assert img.shape == (9 * 60 + 40, 12 * 60 + 40, 3)
    rx, ry, _ = lay.robot.pose
    assert tuple(img[_px(lay, (rx - 0.1, ry))]) == ROBOT
    user = lay.people[0].position
    assert tuple(img[_px(lay, (user[0] + 0.1, user[1] - 0.1))]) == PERSON
    b1 = next(o for o in lay.objects if o.id == "B1")
    assert tuple(img[_px(lay, b1.position)]) == BGR["blue"]
    assert img[_px(lay, (3.0, 0.0))].max() < 60  # the south wall is dark
    assert img[_px(lay, (5.75, 5.0))].tolist() != img[_px(lay, (3.0, 5.0))].tolist()  # a door, not a wall


def test_map_check_summarises_a_good_map(capsys):
    assert main(["map", "check", "lab", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["rooms"]) == {"entryway", "lab", "pen"}
    assert doc["people"]["juan"] == {"gender": "male", "room": "pen"}
    assert doc["objects"]["B1"]["on"] == "F-dtable"
    assert main(["map", "check", "home"]) == 0
    out = capsys.readouterr().out
    assert "map 'home' is valid" in out and "rooms (7)" in out and "hallway" in out


def test_map_check_rejects_a_bad_map_without_a_traceback(tmp_path, capsys):
    f = tmp_path / "bad.toml"
    f.write_text(BAD_MAP)
    assert main(["map", "check", str(f)]) == 1
    err = capsys.readouterr().err
    assert 'object "C1": position (9.0, 9.0) is outside every room' in err and "Traceback" not in err


def test_map_draw_writes_a_png(tmp_path, capsys):
    out = tmp_path / "apt.png"
    assert main(["map", "draw", "apartment", "--png", str(out)]) == 0
    img = cv2.imread(str(out))
    assert img is not None and img.shape[:2] == (7 * 60 + 40, 10 * 60 + 40)
    assert main(["map", "draw", "apartment", "--png", str(tmp_path / "no" / "x.png")]) == 1


def test_bench_sim_reports_both_rows():
    from agents.tools.bench import sim

    rows = sim.run(argparse.Namespace(sim_seconds=5.0, repeats=1, seed=0))
    assert [r["name"] for r in rows] == ["home_drive_laser_10hz", "laser_scan_181_beams"]
    drive = rows[0]
    assert drive["better"] == "higher" and drive["target"] == 50.0
    assert drive["ratio"] == pytest.approx(drive["ours"] / drive["baseline"])
    assert drive["distance_driven_m"] > 0.2  # the robot really drove
    assert np.isfinite(rows[1]["ours"]) and rows[1]["baseline"] > 0


def test_drawing_a_snapshot_and_a_path():
    from world2d.world import World, WorldConfig

    lay = load_map("home")
    w = World(lay, WorldConfig(laser_enabled=False), start_pose=(3.0, 6.0, 0.0))
    img = draw_layout(lay, w.snapshot(), path=[(5.5, 0.5), (6.5, 0.5)])
    assert tuple(img[_px(lay, (2.9, 6.05))]) == ROBOT
    assert tuple(img[_px(lay, (6.0, 0.5))]) == (200, 80, 20)  # the path colour
