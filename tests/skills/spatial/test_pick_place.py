"""Pick-and-place with grasp and placement fields (seed-spatial §11, Figs. 7.11, 7.12)."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from bus_schemas.dialogue import Instruction
from skills.grid import Grid
from skills.manipulation import REACH_M, grasp_field
from skills.planning import PlanningError, plan_instruction
from skills.scene import Scene

HALL = (5.75, 5.75, -1.5708)


def move(obj, ssr, *refs):
    return Instruction(command="object_movement", dsr="to", ssr=ssr, figure=obj, reference=tuple(refs))


def _dist(a, b):
    return math.hypot(a[0] - b[0], a[1] - b[1])


def test_take_the_cup_to_the_kitchen_puts_it_on_a_kitchen_surface(home_scene, home_grid):
    p = plan_instruction(home_scene, home_grid, move("C2", "at", "kitchen"), robot_pose=HALL)
    kinds = [s.kind for s in p.steps]
    assert kinds == ["drive", "pick", "drive", "place"]
    pick, place = p.steps[1], p.steps[3]
    cup = home_scene.get("C2").position
    assert pick.object_id == "C2" and _dist(pick.goal, cup) <= REACH_M
    assert place.target_furniture is not None  # Fig. 7.12: not on the floor at the door
    surface = home_scene.get(place.target_furniture)
    assert surface.surface and surface.room == "kitchen"
    assert home_scene.room_at(place.place_point) == "kitchen"
    assert _dist(place.goal, place.place_point) <= REACH_M + 1e-9
    for s in p.drives():
        assert all(home_grid.free[home_grid.cell_of(q)] for q in s.path)


def test_put_it_on_the_dining_table_and_in_the_sink(home_scene, home_grid):
    on = plan_instruction(home_scene, home_grid, move("C1", "on", "F-dtable"), robot_pose=HALL, holding="C1")
    assert [s.kind for s in on.steps] == ["drive", "place"]  # already holding it: no pick
    assert on.steps[-1].target_furniture == "F-dtable"
    sink = plan_instruction(home_scene, home_grid, move("M2", "in", "F-ksink"), robot_pose=HALL)
    assert sink.steps[-1].target_furniture == "F-ksink"


def test_placement_stays_off_surface_edges_and_other_objects(home_scene, home_grid):
    p = plan_instruction(home_scene, home_grid, move("C2", "on", "F-kcounter"), robot_pose=HALL)
    point = p.steps[-1].place_point
    assert home_grid.depth_in("F-kcounter")[home_grid.cell_of(point)] >= 0.07
    for e in home_scene.of_kind("mobile"):
        if e.id != "C2":
            assert _dist(point, e.position) > 0.1


def test_hand_me_the_bottle_ends_with_a_handover(home_scene, home_grid):
    ins = Instruction(command="object_retrieval", dsr="to", figure="B1", reference=("user",))
    p = plan_instruction(home_scene, home_grid, ins, robot_pose=HALL)
    assert [s.kind for s in p.steps] == ["drive", "pick", "drive", "handover"]
    hand = p.steps[-1]
    assert hand.person_id == "user" and hand.object_id == "B1"
    assert 0.6 <= _dist(hand.goal, home_scene.get("user").position) <= 1.1


def test_pick_up_and_put_down_in_reach(home_scene, home_grid):
    pick = plan_instruction(home_scene, home_grid, Instruction(command="object_action", action="pick_up",
                                                               figure="R1"), robot_pose=HALL)
    assert [s.kind for s in pick.steps] == ["drive", "pick"]
    pose = pick.final_pose
    put = plan_instruction(home_scene, home_grid, Instruction(command="object_action", action="put_down",
                                                              figure="R1"), robot_pose=pose, holding="R1")
    assert put.steps[-1].kind == "place" and all(s.kind != "drive" for s in put.steps)
    assert _dist(put.steps[-1].place_point, pose) <= REACH_M
    with pytest.raises(PlanningError, match="not holding"):
        plan_instruction(home_scene, home_grid, Instruction(command="object_action", action="put_down",
                                                            figure="R1"), robot_pose=pose)


def test_orientation_based_grasp_field_prefers_the_handle_side(home_scene, home_grid):
    cup = replace(home_scene.get("C1"), handle=-math.pi / 2)  # handle towards the south (the kitchen)
    g = grasp_field(home_grid, cup)
    best = np.unravel_index(int(np.argmax(g)), g.shape)
    x, y = home_grid.point_of(best)
    assert y < cup.position[1] and g.max() > 0.5
    plain = grasp_field(home_grid, home_scene.get("C1"))
    assert np.all(g <= plain + 1e-12)


def test_pick_and_place_errors_are_spoken(home_scene, home_grid):
    with pytest.raises(PlanningError, match="can't move the kitchen"):
        plan_instruction(home_scene, home_grid, move("kitchen", "in", "bedroom"), robot_pose=HALL)
    with pytest.raises(PlanningError, match="hand is full"):
        plan_instruction(home_scene, home_grid, move("C2", "on", "F-dtable"), robot_pose=HALL, holding="C1")
    with pytest.raises(PlanningError, match="Where should I take"):
        plan_instruction(home_scene, home_grid, move("C2", "on"), robot_pose=HALL)
    far = replace(home_scene.get("C2"), position=(2.0, 8.4))  # in the middle of the bed, out of reach
    scene = Scene(home_scene.name, home_scene.size, home_scene.resolution,
                  tuple(far if e.id == "C2" else e for e in home_scene.entities), home_scene.doors,
                  home_scene.walls, home_scene.robot_pose, home_scene.robot_radius)
    grid = Grid(scene)
    with pytest.raises(PlanningError, match="can't reach the cup on the bed: from the") as err:
        plan_instruction(scene, grid, move("C2", "at", "kitchen"), robot_pose=HALL)
    assert "north side it is blocked by the wall" in err.value.reason, err.value.reason


def test_a_grid_serves_scenes_whose_objects_moved(home_scene, home_grid):
    moved = home_scene.with_positions({"C2": (9.0, 8.7)})  # the cup now on the kitchen counter
    p = plan_instruction(moved, home_grid, move("C2", "on", "F-dtable"), robot_pose=HALL)
    assert _dist(p.steps[1].goal, (9.0, 8.7)) <= REACH_M  # picked where it is now
    changed = Scene(home_scene.name, home_scene.size, home_scene.resolution,
                    tuple(e for e in home_scene.entities if e.id != "F-couch"), home_scene.doors,
                    home_scene.walls, home_scene.robot_pose, home_scene.robot_radius)
    with pytest.raises(PlanningError, match="map changed"):
        plan_instruction(changed, home_grid, move("C2", "on", "F-dtable"), robot_pose=HALL)


def test_table_8_7_pick_and_place_run(home_scene, home_grid):
    """Grab the medicine; drop it in the living room / between the couch and the tv; oil near the stove."""
    grab = plan_instruction(home_scene, home_grid, Instruction(command="object_action", action="grasp",
                                                               figure="M1"), robot_pose=HALL)
    pose = grab.final_pose
    living = plan_instruction(home_scene, home_grid, move("M1", "in", "living_room"), robot_pose=pose, holding="M1")
    place = living.steps[-1]
    assert home_scene.room_at(place.place_point) == "living_room"
    assert home_scene.get(place.target_furniture).surface
    between = plan_instruction(home_scene, home_grid, move("M1", "between", "F-couch", "F-tv"), robot_pose=pose,
                               holding="M1")
    assert between.steps[-1].target_furniture == "F-ctable"  # the coffee table stands between them
    oil = plan_instruction(home_scene, home_grid, move("OIL", "near", "F-stove"), robot_pose=HALL)
    point = oil.steps[-1].place_point
    stove = home_scene.get("F-stove").centroid
    assert _dist(point, stove) < 1.0 and home_scene.get(oil.steps[-1].target_furniture).room == "kitchen"
