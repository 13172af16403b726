"""The ``hearth eval home`` harness itself: loading, validation, judging and the report format.

Nothing here asserts how many tasks the robot currently gets right; that is the eval's figure.
"""
from __future__ import annotations

import tomllib

import msgspec
import pytest

from agents.tools.bench import eval_home as H
from world2d.layout import MAPS_DIR, load_map


def _task(**expect) -> H.Task:
    return msgspec.convert({"id": "tiny", "kind": "ordinary", "map": "home", "say": ["go to the kitchen"],
                            "expect": expect}, H.Task)


def _map_ids(name: str) -> set[str]:
    """Ids declared in a shipped map file, read as plain TOML (so a map the loader rejects still counts)."""
    raw = tomllib.loads((MAPS_DIR / f"{name}.toml").read_text())
    return {e["id"] for section in ("rooms", "doors", "furniture", "objects", "people") for e in raw.get(section, [])}


def test_both_splits_load_with_every_kind_in_each():
    tasks = H.load_split("all")
    assert len(tasks) >= 150
    kinds = {split: {t.kind for s, t in tasks if s == split} for split in H.SPLITS}
    assert kinds["dev"] == kinds["test"]
    assert {"seated_person", "reach", "leave_room", "put_down_back", "sequence", "region_constraint", "clutter",
            "ordinary"} <= kinds["dev"]
    assert len({t.map for _, t in tasks}) >= 4


def test_every_task_names_ids_that_exist_in_its_map():
    problems = []
    for _, t in H.load_split("all"):
        assert (MAPS_DIR / f"{t.map}.toml").exists(), f"task {t.id}: no map {t.map}"
        missing = H.referenced_ids(t) - _map_ids(t.map)
        if missing:
            problems.append(f"{t.id}: {sorted(missing)}")
    assert not problems


def test_a_malformed_task_is_reported_with_its_id(tmp_path):
    bad = tmp_path / "dev.toml"
    bad.write_text('[[task]]\nid = "ok-one"\nkind = "ordinary"\nmap = "home"\nsay = ["go to the kitchen"]\n'
                   '[task.expect]\nrobot_room = "kitchen"\n\n'
                   '[[task]]\nid = "broken-one"\nkind = "ordinary"\nmap = "home"\nsay = ["go to the kitchen"]\n'
                   '[task.expect]\nrobot_rooom = "kitchen"\n')
    with pytest.raises(H.TaskError, match="broken-one"):
        H.load_tasks(bad)


def test_an_unknown_status_and_an_empty_script_are_rejected(tmp_path):
    f = tmp_path / "dev.toml"
    f.write_text('[[task]]\nid = "odd"\nkind = "k"\nmap = "home"\nsay = ["hi"]\n[task.expect]\nstatus = "done"\n')
    with pytest.raises(H.TaskError, match="odd.*status"):
        H.load_tasks(f)
    f.write_text('[[task]]\nid = "mute"\nkind = "k"\nmap = "home"\nsay = []\n[task.expect]\n')
    with pytest.raises(H.TaskError, match="mute"):
        H.load_tasks(f)


def test_a_task_that_must_succeed_on_the_home_map_passes():
    out = H.run_task(_task(robot_room="kitchen", robot_holding=""))
    assert out.ok, out.failed_facts
    assert out.statuses == ["succeeded"]


def test_a_deliberately_wrong_fact_fails_and_names_the_fact():
    out = H.run_task(_task(robot_room="bedroom"))
    assert not out.ok
    assert any("robot room 'kitchen', expected 'bedroom'" in f for f in out.failed_facts)


def _doc(moved: float = 0.0, statuses=("succeeded",), reason=None) -> dict:
    """A hand-written ``hearth home --json`` document on the home map: robot in the kitchen."""
    layout = load_map("home")
    objects = {o.id: {"position": list(o.position), "room": o.room, "on": o.on, "in": o.in_, "held": False,
                      "held_by": None} for o in layout.objects}
    objects["R1"]["position"][0] += moved
    tasks = [{"status": s, "reason": reason if s != "succeeded" else None, "path": [[8.0, 5.0], [8.5, 5.0]]}
             for s in statuses]
    return {"turns": [{"said": ["Okay."], "tasks": tasks}],
            "final": {"robot": {"pose": [8.5, 5.0, 0.0], "room": "kitchen", "holding": None}, "objects": objects}}


def test_an_object_nobody_asked_about_that_moved_is_a_failed_fact():
    layout = load_map("home")
    assert H.check(_task(robot_room="kitchen"), _doc(), layout) == []
    bad = H.check(_task(robot_room="kitchen"), _doc(moved=0.3), layout)
    assert any(f.startswith("R1 was disturbed") for f in bad)
    assert H.check(_task(robot_room="kitchen", may_move=["R1"]), _doc(moved=0.3), layout) == []


def test_statuses_and_reason_keywords_are_checked():
    layout = load_map("home")
    seq = _task(statuses=["succeeded", "failed"], reason=["balcony"])
    assert H.check(seq, _doc(statuses=("succeeded", "failed"), reason="I can't get to the balcony."), layout) == []
    bad = H.check(seq, _doc(statuses=("succeeded", "failed"), reason="Something else."), layout)
    assert any(f.startswith("reason") for f in bad)
    bad = H.check(seq, _doc(statuses=("failed", "failed"), reason="balcony"), layout)
    assert any(f.startswith("statuses") for f in bad)


def test_path_constraints_count_only_points_inside_their_room():
    layout = load_map("home")
    near_stove = _doc()
    near_stove["turns"][0]["tasks"][0]["path"] = [[9.25, 8.0], [9.25, 6.0]]  # 0.45 m below the stove, in the kitchen
    kitchen = _task(path_avoids=[{"ref": "F-stove", "min": 1.0, "in_room": "kitchen"}])
    elsewhere = _task(path_avoids=[{"ref": "F-stove", "min": 1.0, "in_room": "dining_room"}])
    assert any(f.startswith("path came 0.45 m from F-stove") for f in H.check(kitchen, near_stove, layout))
    assert H.check(elsewhere, near_stove, layout) == []


def test_summary_rows_follow_the_benchmark_format():
    t = _task(robot_room="kitchen")
    rows = H.summarise([H.Outcome(t, "dev", True), H.Outcome(t, "dev", False), H.Outcome(t, "test", True)])
    by = {r["name"]: r for r in rows}
    assert by["dev_all_success"]["ours"] == 50.0 and by["test_all_success"]["ours"] == 100.0
    for r in rows:
        assert {"name", "metric", "ours", "baseline", "better", "target", "met"} <= set(r)
        assert r["metric"] == "percent" and r["baseline"] is None and r["better"] == "higher" and r["target"] == 95.0
    assert by["dev_ordinary_success"]["met"] is False and by["test_ordinary_success"]["met"] is True
