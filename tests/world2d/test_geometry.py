"""Derived geometry: rooms at points, walls with door gaps, adjacency, entrances."""
from __future__ import annotations

import math

import pytest
from hypothesis import given, strategies as st

from skills import geometry as pg
from world2d import geometry as g
from world2d.layout import load_map, parse_map

TWO_ROOMS = """
[map]
name = "t"
size = [10.0, 6.0]
[[rooms]]
id = "a"
names = ["a"]
polygon = [[0, 0], [5, 0], [5, 6], [0, 6]]
[[rooms]]
id = "b"
names = ["b"]
polygon = [[5, 0], [10, 0], [10, 6], [5, 6]]
[[doors]]
id = "d1"
rooms = ["a", "b"]
segment = [[5, 2], [5, 3]]
closed = CLOSED
[robot]
pose = [1, 1, 0]
"""


def _length(segs):
    return sum(math.dist(a, b) for a, b in segs)


def test_shared_wall_listed_once_with_door_gap():
    lay = parse_map(TWO_ROOMS.replace("CLOSED", "false"))
    segs = g.wall_segments(lay)
    assert _length(segs) == pytest.approx(2 * (10 + 6) + 6 - 1)
    on_shared = sorted(s for s in segs if s[0][0] == 5 and s[1][0] == 5)
    assert on_shared == [((5, 0), (5, 2)), ((5, 3), (5, 6))]


def test_closed_door_is_a_wall_and_not_an_entrance():
    lay = parse_map(TWO_ROOMS.replace("CLOSED", "true"))
    assert _length(g.wall_segments(lay)) == pytest.approx(2 * (10 + 6) + 6)
    assert _length(g.wall_segments(lay, closed_doors_as_walls=False)) == pytest.approx(2 * 16 + 5)
    assert g.room_adjacency(lay) == {"a": set(), "b": set()}
    assert g.room_adjacency(lay, include_closed=True) == {"a": {"b"}, "b": {"a"}}
    assert g.entrances(lay, "a") == [] and len(g.entrances(lay, "a", include_closed=True)) == 1


def test_home_walls_and_rooms():
    lay = load_map("home")
    segs = g.wall_segments(lay)
    total_edges = sum(_length(list(zip(r.polygon, r.polygon[1:] + r.polygon[:1]))) for r in lay.rooms)
    outer = 2 * (12 + 9)
    door_total = sum(d.width for d in lay.doors)
    # each interior wall is shared by two rooms, so it appears twice in the room edges
    assert _length(segs) == pytest.approx((total_edges + outer) / 2 - door_total)
    assert g.room_at(lay, (1.0, 1.0)) == "living_room"
    assert g.room_at(lay, (11.0, 7.5)) == "entryway"
    assert g.room_at(lay, (11.0, 5.0)) == "kitchen"
    assert g.room_at(lay, (20.0, 5.0)) is None
    assert g.furniture_at(lay, (8.0, 8.7)) == "F-ksink"  # innermost: the sink, not the counter
    assert g.furniture_at(lay, (9.8, 8.7)) == "F-kcounter"
    assert g.furniture_at(lay, (5.0, 1.0)) is None
    with pytest.raises(KeyError):
        g.entrances(lay, "garage")


HOME = load_map("home")


@given(st.floats(0.01, 11.99), st.floats(0.01, 8.99))
def test_every_point_of_the_home_is_in_exactly_one_room_interior_or_a_boundary(x, y):
    lay = HOME
    rid = g.room_at(lay, (x, y))
    assert rid is not None
    assert pg.polygon_distance(lay.room(rid).polygon, (x, y)) == 0.0


def test_layout_and_geometry_import_without_pymunk():
    import subprocess
    import sys
    code = ("import sys, world2d, world2d.layout, world2d.geometry, world2d.frames; "
            "assert 'pymunk' not in sys.modules and 'cv2' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)
