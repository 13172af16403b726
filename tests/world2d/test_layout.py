"""Map loading and validation (DESIGN.md map format)."""
from __future__ import annotations

import pytest

from skills import geometry as pg
from world2d import geometry as g
from world2d.layout import MAPS_DIR, Furniture, HomeLayout, MapError, load_map, parse_map

BASE = """
[map]
name = "t"
size = [10.0, 6.0]

[[rooms]]
id = "a"
names = ["room a"]
polygon = [[0, 0], [5, 0], [5, 6], [0, 6]]

[[rooms]]
id = "b"
names = ["room b"]
polygon = [[5, 0], [10, 0], [10, 6], [5, 6]]

[[doors]]
id = "d1"
rooms = ["a", "b"]
segment = [[5, 2], [5, 3]]

[[furniture]]
id = "F-counter"
names = ["counter"]
type = "counter"
box = [6, 5, 9, 6]
surface = true

[[furniture]]
id = "F-sink"
names = ["sink"]
type = "sink"
box = [7, 5.1, 8, 5.9]
receptacle = true

[[furniture]]
id = "F-bed"
names = ["bed"]
type = "bed"
box = [1, 1, 3, 3]

[[objects]]
id = "C1"
names = ["cup"]
type = "cup"
color = "red"
position = [6.5, 5.5]
on = "F-counter"

[[people]]
id = "p"
names = ["juan"]
gender = "male"
position = [4, 4]

[robot]
pose = [2, 4.5, 0.0]
"""


def test_base_map_is_valid_and_detects_nesting():
    lay = parse_map(BASE)
    assert isinstance(lay, HomeLayout)
    assert lay.furniture_by_id("F-sink").parent == "F-counter"
    assert lay.furniture_by_id("F-counter").parent is None
    assert lay.entity("C1").on == "F-counter" and lay.entity("C1").room == "b"
    assert lay.all_ids() == ("a", "b", "d1", "F-counter", "F-sink", "F-bed", "C1", "p")
    assert lay.furniture_by_id("F-bed").polygon == ((1, 1), (3, 1), (3, 3), (1, 3))


def test_a_person_may_sit_or_lie_on_a_seat():
    declared = parse_map(_edit("position = [4, 4]", 'position = [2, 2]\nseated_on = "F-bed"'))
    assert declared.entity("p").seated_on == "F-bed" and declared.entity("p").room == "a"
    detected = parse_map(_edit("position = [4, 4]", "position = [2, 2]"))  # inside the bed: lies on it
    assert detected.entity("p").seated_on == "F-bed"
    assert parse_map(BASE).entity("p").seated_on is None  # standing


def _edit(old: str, new: str) -> str:
    assert old in BASE, old
    return BASE.replace(old, new, 1)


BAD = [
    ("unknown key", _edit('type = "bed"', 'type = "bed"\nsize = 3'), 'furniture "F-bed"', "unknown field"),
    ("unknown top key", BASE + "\n[extra]\nx = 1\n", "extra", "unknown top-level key"),
    ("duplicate id", _edit('id = "F-bed"', 'id = "F-sink"'), 'furniture "F-sink"', "duplicate id"),
    ("duplicate across kinds", _edit('id = "p"', 'id = "a"'), 'person "a"', "duplicate id"),
    ("reserved robot id", _edit('id = "C1"', 'id = "robot"'), 'object "robot"', "reserved"),
    ("polygon not closed", _edit("[[0, 0], [5, 0], [5, 6], [0, 6]]", "[[0, 0], [5, 0]]"),
     'room "a"', "not closed"),
    ("degenerate polygon", _edit("[[0, 0], [5, 0], [5, 6], [0, 6]]", "[[0, 0], [5, 0], [2, 0]]"),
     'room "a"', "degenerate"),
    ("self-intersecting", _edit("[[0, 0], [5, 0], [5, 6], [0, 6]]", "[[0, 0], [5, 6], [5, 0], [0, 6]]"),
     'room "a"', "intersects itself"),
    ("rooms overlap", _edit("[[5, 0], [10, 0], [10, 6], [5, 6]]", "[[4, 0], [10, 0], [10, 6], [4, 6]]"),
     'room "b"', 'overlaps room "a"'),
    ("room outside map", _edit("[[5, 0], [10, 0], [10, 6], [5, 6]]", "[[5, 0], [11, 0], [11, 6], [5, 6]]"),
     'room "b"', "outside the map"),
    ("object outside rooms", _edit("position = [6.5, 5.5]\non", "position = [16.5, 5.5]\non"),
     'object "C1"', "outside every room"),
    ("person outside rooms", _edit("position = [4, 4]", "position = [-1, 4]"),
     'person "p"', "outside every room"),
    ("person inside furniture", _edit("position = [4, 4]", "position = [6.3, 5.5]"),
     'person "p"', 'inside furniture "F-counter"'),
    ("person inside a wall", _edit("position = [4, 4]", "position = [5.02, 4]"),
     'person "p"', "inside the wall"),
    ("seated on a table", _edit("position = [4, 4]", 'position = [6.3, 5.5]\nseated_on = "F-counter"'),
     'person "p"', 'seated_on "F-counter" is a counter, not a seat'),
    ("seated off the seat", _edit("position = [4, 4]", 'position = [4, 4]\nseated_on = "F-bed"'),
     'person "p"', 'not on its seat "F-bed"'),
    ("seated on nothing", _edit("position = [4, 4]", 'position = [2, 2]\nseated_on = "F-chair"'),
     'person "p"', 'unknown furniture "F-chair"'),
    ("seated and walking", _edit("position = [4, 4]", 'position = [2, 2]\nroute = [[4, 4]]'),
     'person "p"', 'cannot also walk a route'),
    ("robot outside rooms", _edit("pose = [2, 4.5, 0.0]", "pose = [20, 4.5, 0.0]"),
     "[robot]", "outside every room"),
    ("robot inside furniture", _edit("pose = [2, 4.5, 0.0]", "pose = [2, 2, 0.0]"),
     "[robot]", 'inside furniture "F-bed"'),
    ("door not on wall", _edit("segment = [[5, 2], [5, 3]]", "segment = [[4, 2], [4, 3]]"),
     'door "d1"', "does not lie on a wall shared"),
    ("door unknown room", _edit('rooms = ["a", "b"]', 'rooms = ["a", "zz"]'), 'door "d1"', 'unknown room "zz"'),
    ("door same room", _edit('rooms = ["a", "b"]', 'rooms = ["a", "a"]'), 'door "d1"', "two different rooms"),
    ("on unknown", _edit('on = "F-counter"', 'on = "F-nope"'), 'object "C1"', 'unknown furniture "F-nope"'),
    ("on non-surface", _edit('on = "F-counter"', 'on = "F-sink"'), 'object "C1"', "is not a surface"),
    ("on but elsewhere", _edit('on = "F-counter"', 'on = "F-counter"\n[[objects]]\nid = "C2"\nnames = ["cup"]\n'
                                'type = "cup"\nposition = [1, 5]\non = "F-counter"'),
     'object "C2"', 'not within its on "F-counter"'),
    ("object inside plain furniture", _edit("position = [6.5, 5.5]\non = \"F-counter\"", "position = [2, 2]"),
     'object "C1"', "neither a surface nor a receptacle"),
    ("furniture across rooms", _edit("box = [1, 1, 3, 3]", "box = [4, 1, 6, 3]"),
     'furniture "F-bed"', "not inside any single room"),
    ("furniture overlap", _edit("box = [1, 1, 3, 3]", "box = [1, 1, 3, 3]\n[[furniture]]\nid = \"F-x\"\n"
                                 "names = [\"x\"]\ntype = \"x\"\nbox = [2, 2, 4, 4]"),
     'furniture "F-bed"', 'overlaps furniture "F-x"'),
    ("bad parent", _edit('receptacle = true', 'receptacle = true\nparent = "F-bed"'),
     'furniture "F-sink"', 'parent "F-bed" does not contain it'),
    ("box and polygon", _edit("box = [1, 1, 3, 3]", "box = [1, 1, 3, 3]\npolygon = [[1, 1], [2, 1], [2, 2]]"),
     'furniture "F-bed"', "exactly one of box or polygon"),
    ("route through a wall", _edit('position = [4, 4]', 'position = [4, 4]\nroute = [[7, 4]]'),
     'person "p" route leg 1', "crosses a wall"),
    ("route through furniture", _edit('position = [4, 4]', 'position = [4, 4]\nroute = [[4, 2], [0.5, 2]]'),
     'person "p" route leg 2', 'walks through furniture "F-bed"'),
    ("route point outside", _edit('position = [4, 4]', 'position = [4, 4]\nroute = [[4, 14]]'),
     'person "p" route point 1', "outside every room"),
    ("bad gender", _edit('gender = "male"', 'gender = "robotic"'), 'person "p"', "gender"),
    ("missing names", _edit('names = ["juan"]\n', ''), 'person "p"', "names"),
    ("missing robot", BASE.split("[robot]")[0], "", "missing [robot]"),
    ("not toml", BASE + "\n[[rooms]\n", "", "not valid TOML"),
]


@pytest.mark.parametrize("text,entry,rule", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_map_is_rejected_naming_entry_and_rule(text, entry, rule):
    with pytest.raises(MapError) as err:
        parse_map(text, source="bad.toml")
    msg = str(err.value)
    assert msg.startswith("bad.toml: ")
    assert entry in msg and rule in msg, msg


def test_closing_vertex_may_repeat_and_orientation_is_normalised():
    text = _edit("[[0, 0], [5, 0], [5, 6], [0, 6]]", "[[0, 0], [0, 6], [5, 6], [5, 0], [0, 0]]")
    poly = parse_map(text).room("a").polygon
    assert len(poly) == 4 and pg.signed_area(poly) > 0


def test_route_through_the_open_door_is_fine():
    lay = parse_map(_edit('position = [4, 4]', 'position = [4, 2.5]\nroute = [[7, 2.5]]'))
    assert lay.entity("p").route == ((7.0, 2.5),)


def test_object_in_a_receptacle_is_detected():
    text = _edit('position = [6.5, 5.5]\non = "F-counter"', "position = [7.5, 5.5]")
    c1 = parse_map(text).entity("C1")
    assert (c1.on, c1.in_) == (None, "F-sink")


def test_missing_file_is_a_map_error(tmp_path):
    with pytest.raises(MapError, match="cannot read"):
        load_map(tmp_path / "nope.toml")


# ---------------------------------------------------------------- the shipped maps

@pytest.mark.parametrize("name", ["home", "apartment", "lab"])
def test_shipped_maps_load_by_name_and_path(name):
    assert load_map(name) == load_map(MAPS_DIR / f"{name}.toml")


@pytest.mark.parametrize("name", ["home", "apartment", "lab"])
def test_shipped_map_doors_are_wide_enough(name):
    assert all(d.width >= 0.9 for d in load_map(name).doors)


def _tables(lay) -> list[Furniture]:
    return [f for f in lay.furniture if "table" in f.names]


def test_home_matches_the_seed_environment():
    lay = load_map("home")
    rooms = {r.id for r in lay.rooms}
    assert {"kitchen", "living_room", "bedroom", "bathroom", "dining_room", "hallway", "entryway"} <= rooms
    assert "my room" in lay.room("bedroom").names
    assert len(g.entrances(lay, "hallway")) == 3  # Fig. 7.7
    assert g.room_adjacency(lay)["entryway"] == {"kitchen"}  # "the room by the entryway"
    tables = _tables(lay)
    assert len(tables) == 5
    assert all(f.room != "kitchen" for f in tables)
    kitchen = lay.room("kitchen").polygon
    d = [min(pg.polygon_distance(kitchen, p) for p in f.polygon) for f in tables]
    assert min(range(5), key=d.__getitem__) == 3  # Table 7.1: candidate 4 wins
    sinks = [f for f in lay.furniture if f.type == "sink"]
    assert sorted(f.room for f in sinks) == ["bathroom", "kitchen"]
    assert all(f.parent is not None and lay.furniture_by_id(f.parent).type == "counter" for f in sinks)
    types = {f.type for f in lay.furniture}
    assert {"tv", "bed", "nightstand", "couch", "bookcase", "counter", "desk", "stove"} <= types
    assert {"bottle", "cup", "book", "medicine", "shoes", "remote"} <= {o.type for o in lay.objects}
    assert [p.id for p in lay.people] == ["user"]


def test_apartment_supports_parse_pruning_example():
    lay = load_map("apartment")
    cups = [o for o in lay.objects if o.type == "cup"]
    assert len(cups) == 3
    bookcases = [f for f in lay.furniture if f.type == "bookcase"]
    assert len(bookcases) == 1 and bookcases[0].room != "kitchen"
    assert sum(c.on == bookcases[0].id for c in cups) == 1


def test_lab_matches_chapter_9():
    lay = load_map("lab")
    names = {n for f in lay.furniture for n in f.names}
    assert {"printer desk", "whiteboard", "dinner table", "my desk", "kitchen counter"} <= names
    assert {r.id for r in lay.rooms} >= {"pen", "entryway"}
    people = {p.id: p for p in lay.people}
    assert people["juan"].gender == "male" and people["juan"].room == "pen"
    assert people["mary"].gender == "female"
    assert any("water bottle" in o.names for o in lay.objects)
    assert any(o.type == "cup" for o in lay.objects)
