"""The seed's runs end to end in one process (seed ch. 8-10).

Each script of ``world2d/scenarios`` runs through ``agents.systems.home.run_home`` (all five agents on the
in-memory bus, virtual clock) and its outcome is checked against ``index.toml``: the seed's
printed semantics per instruction, the questions asked and answered, every task succeeded and
ended within 0.2 m of its planned goal, the robot in the room the text says, objects on/in the
furniture meant and handed objects with the right person, and nothing put down through a wall.

A run that cannot pass yet is listed in ``KNOWN_FAILURES`` and marked ``xfail`` with its reason.
"""
from __future__ import annotations

import numpy as np
import pytest

from world2d import geometry
from world2d.layout import load_map
from world2d.scenarios import SCENARIOS_DIR, ScenarioError, load_index, matches, read_lines, read_options, scenarios

from .conftest import check_outcome, path_mean_distance, run_in_process, scenario

KNOWN_FAILURES: dict[str, str] = {}  # scenario id -> reason, for a run that cannot pass yet


def _params():
    out = []
    for sc in scenarios():
        marks = [pytest.mark.slow] if sc.expect.slow else []
        if sc.id in KNOWN_FAILURES:
            marks.append(pytest.mark.xfail(reason=KNOWN_FAILURES[sc.id], strict=True))
        out.append(pytest.param(sc.id, marks=marks, id=sc.id))
    return out


@pytest.mark.parametrize("sid", _params())
def test_seed_run(sid):
    sc = scenario(sid)
    doc, _ = run_in_process(sc)
    check_outcome(sc, doc)


# -- constraints change the path the way the seed describes ------------------------------------
@pytest.mark.slow
def test_walk_along_the_wall_keeps_the_path_closer_to_the_walls():
    """Table 8.2 run 2 vs run 1: the along field in the A* cost pulls the path to the walls."""
    layout = load_map("home")
    walls = np.asarray(geometry.wall_segments(layout), dtype=float).reshape(-1, 2, 2)
    free, _ = run_in_process(scenario("t8_2_run1"))
    along, _ = run_in_process(scenario("t8_2_run2"))
    d_free = path_mean_distance(free["final"]["tasks"][-1]["path"], walls)
    d_along = path_mean_distance(along["final"]["tasks"][-1]["path"], walls)
    assert d_along < d_free - 0.05, (d_free, d_along)


@pytest.mark.slow
def test_stay_close_to_the_bed_runs_along_its_border():
    """Table 8.3 run #2, instruction 1: "the execution path runs along the border of the bed"."""
    layout = load_map("home")
    bed = next(f for f in layout.furniture if f.id == "F-bed").polygon
    edges = np.asarray([(bed[i], bed[(i + 1) % len(bed)]) for i in range(len(bed))], dtype=float)
    runs = [run_in_process(scenario(s))[0] for s in ("t8_3_run1", "t8_3_run2")]
    first = [doc["turns"][0]["tasks"][0] for doc in runs]
    assert all(t["status"] == "succeeded" for t in first), [t["reason"] for t in first]
    d_free, d_close = (path_mean_distance(t["path"], edges) for t in first)
    assert d_close < d_free, (d_free, d_close)


# -- the scenario files themselves ---------------------------------------------------------------
def test_every_script_is_indexed_once_and_every_index_entry_loads():
    listed = [e.script for e in load_index()]
    assert len(listed) == len(set(listed))
    assert sorted(listed) == sorted(p.name for p in SCENARIOS_DIR.glob("*.txt"))
    for sc in scenarios():
        load_map(sc.map)  # the header names a shipped map or a map file beside the script
        assert sc.lines and all(not ln.startswith("#") for ln in sc.lines)


def test_header_options_and_comments():
    text = "# Seed: somewhere\n# map: lab\n# start: 1.0, 2.5, -1.57\n# holding: B1\nGo to the pen\n# map: home\nstop\n"
    assert read_lines(text) == ("Go to the pen", "stop")
    assert read_options(text) == {"map": "lab", "start": (1.0, 2.5, -1.57), "holding": "B1"}  # only the header counts
    assert read_options("Go\n") == {"map": "home", "start": None, "holding": None}
    with pytest.raises(ScenarioError, match="start wants x, y, heading"):
        read_options("# start: 1, 2\nGo\n", source="bad.txt")


def test_a_relative_map_file_is_found_beside_the_script(tmp_path):
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "m.toml").write_text("")
    script = tmp_path / "s.txt"
    assert read_options("# map: maps/m.toml\nGo\n", source=str(script))["map"] == str(tmp_path / "maps" / "m.toml")
    assert read_options("# map: nowhere.toml\nGo\n", source=str(script))["map"] == "nowhere.toml"  # left for load_map to reject


def test_index_rejects_unknown_fields_and_mismatched_turns(tmp_path):
    (tmp_path / "a.txt").write_text("Go to the kitchen\n")
    (tmp_path / "index.toml").write_text('[[scenario]]\nid = "a"\nscript = "a.txt"\nsource = "x"\nbogus = 1\n'
                                         '[[scenario.turns]]\n')
    with pytest.raises(ScenarioError, match="bogus"):
        scenarios(tmp_path)
    (tmp_path / "index.toml").write_text('[[scenario]]\nid = "a"\nscript = "a.txt"\nsource = "x"\n'
                                         '[[scenario.turns]]\n[[scenario.turns]]\n')
    with pytest.raises(ScenarioError, match="1 utterances but 2 turns"):
        scenarios(tmp_path)


def test_subset_matching():
    assert matches(None, "anything")
    assert matches(["kitchen", "entryway"], "entryway") and not matches(["kitchen"], "hallway")
    assert matches(["F-tv", "F-bookcase"], ("F-tv", "F-bookcase"))
    assert not matches(["F-tv", "F-bookcase"], ("F-bookcase", "F-tv"))
    assert matches("kitchen", "kitchen") and not matches("kitchen", None)
