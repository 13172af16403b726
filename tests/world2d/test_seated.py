"""People who sit or lie on furniture: the map check accepts them, the world holds them, hand-over
reaches them (DESIGN.md map format ``seated_on``)."""
from __future__ import annotations

import json
import math
from pathlib import Path

from agents.cli import main
from world2d.layout import load_map
from world2d.world import World

FLAT = Path(__file__).parent / "maps" / "exec_flat.toml"


def test_map_check_accepts_a_person_on_a_seat_and_names_the_seat(capsys):
    assert main(["map", "check", str(FLAT), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["people"]["user"] == {"gender": "female", "room": "living", "seated_on": "F-armchair"}
    assert doc["people"]["tom"]["seated_on"] == "F-bed"
    assert main(["map", "check", str(FLAT)]) == 0
    assert "user (female, living, seated on F-armchair)" in capsys.readouterr().out


def test_map_check_rejects_a_person_inside_a_table_naming_the_entry(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(FLAT.read_text().replace('position = [0.7, 0.7]\nheading = 0.785\nseated_on = "F-armchair"',
                                            "position = [2.6, 1.9]"))
    assert main(["map", "check", str(bad)]) == 1
    err = capsys.readouterr().err
    assert 'person "user": stands inside furniture "F-ctable"' in err and "Traceback" not in err
    bad.write_text(FLAT.read_text().replace('seated_on = "F-armchair"', 'seated_on = "F-ctable"'))
    assert main(["map", "check", str(bad)]) == 1
    assert 'seated_on "F-ctable" is a table, not a seat' in capsys.readouterr().err


def test_the_world_holds_a_seated_person_and_hands_over_within_reach():
    layout = load_map(FLAT)
    world = World(layout, start_pose=(0.95, 1.65, -1.75))  # in front of the armchair, facing her
    world.step(0.5)
    assert math.dist(world.people["user"].position, (0.7, 0.7)) < 1e-6  # she stays in her chair
    assert world.give_robot("R1").ok
    res = world.hand_over("user")
    assert res.ok, res.detail
    far = World(layout, start_pose=(2.4, 1.65, -2.6))  # 1.9 m away
    assert far.give_robot("R1").ok
    assert not far.hand_over("user").ok
