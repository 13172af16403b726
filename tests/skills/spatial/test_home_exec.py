"""Execution in a home drawn the way homes are (tests/world2d/maps/exec_flat.toml): seated people, reach
from any free side, leaving rooms, putting back, region constraints, clutter and narrow passages."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bus_schemas.dialogue import Constraint, Instruction
from skills.grid import Grid
from skills.manipulation import REACH_M
from skills.planning import PlanningError, plan_instruction, prepare
from skills.planning.costs import build_costs
from skills.planning.person_spot import HANDOVER_REACH_M
from skills.planning.search import graph_of
from skills.scene import Scene
from world2d.layout import parse_map
from world2d.robot import PioneerSpec

FLAT = Path(__file__).parents[2] / "world2d" / "maps" / "exec_flat.toml"
RADIUS = PioneerSpec().radius_m  # the planning agent's robot circle


def _scene(text: str | None = None) -> Scene:
    return Scene.from_layout(parse_map(text or FLAT.read_text(), source="flat"), robot_radius=RADIUS)


@pytest.fixture(scope="module")
def flat():
    scene = _scene()
    grid = Grid(scene)
    prepare(grid)
    return scene, grid


def _variant(old: str, new: str) -> tuple[Scene, Grid]:
    text = FLAT.read_text()
    assert old in text, old
    scene = _scene(text.replace(old, new))
    return scene, Grid(scene)


def pick(obj):
    return Instruction(command="object_action", action="pick_up", figure=obj)


def go(ssr, ref, **kw):
    return Instruction(command="robot_movement", dsr="to", ssr=ssr, reference=(ref,), **kw)


def _free_and_outside_furniture(scene, grid, xy):
    assert grid.free[grid.cell_of(xy)], xy
    for f in scene.of_kind("static"):
        if f.polygon is not None and f.type != "door":
            assert not grid.inside(f)[grid.cell_of(xy)], (f.id, xy)


# ----- seated people ---------------------------------------------------------------------------
def test_come_to_me_stops_in_front_of_the_armchair_facing_her(flat):
    scene, grid = flat
    p = plan_instruction(scene, grid, go("at", "user"), robot_pose=(4.0, 3.0, 0.0))
    x, y, th = p.final_pose
    user = scene.get("user").position
    _free_and_outside_furniture(scene, grid, (x, y))
    assert math.dist((x, y), user) <= HANDOVER_REACH_M - 0.05
    assert abs(math.remainder(math.atan2(user[1] - y, user[0] - x) - th, 2 * math.pi)) < 0.2
    # she faces north-east (heading 0.785): the robot stands on her front half, not behind the chair
    assert math.cos(math.atan2(y - user[1], x - user[0]) - scene.get("user").heading) > 0


def test_bring_the_remote_to_tom_lying_on_the_bed(flat):
    scene, grid = flat
    ins = Instruction(command="object_retrieval", dsr="to", figure="R1", reference=("tom",), recipient="tom")
    p = plan_instruction(scene, grid, ins, robot_pose=(4.0, 3.0, 0.0))
    assert [s.kind for s in p.steps] == ["drive", "pick", "drive", "handover"]
    hand = p.steps[-1]
    assert hand.person_id == "tom"
    assert math.dist(hand.goal[:2], scene.get("tom").position) <= HANDOVER_REACH_M - 0.05
    _free_and_outside_furniture(scene, grid, hand.goal[:2])


def test_a_standing_person_is_still_approached_with_the_at_field(flat):
    scene, grid = _variant('position = [1.8, 7.2]\nseated_on = "F-bed"', "position = [3.5, 7.0]")
    p = plan_instruction(scene, grid, go("at", "tom"), robot_pose=(2.4, 6.0, 0.0))
    assert "to" in p.variants
    assert 0.5 <= math.dist(p.final_pose[:2], (3.5, 7.0)) <= 1.2


# ----- reach -------------------------------------------------------------------------------------
def test_the_remote_on_a_couch_against_the_wall_is_picked_from_its_free_side(flat):
    scene, grid = flat
    p = plan_instruction(scene, grid, pick("R1"), robot_pose=(4.0, 3.0, 0.0))
    x, y, _ = p.steps[-1].goal
    assert p.steps[-1].kind == "pick"
    assert y > 0.95  # in front of the couch (its back is the wall)
    assert math.dist((x, y), (2.5, 0.5)) <= REACH_M
    assert grid.dist_obstacle[grid.cell_of((x, y))] > RADIUS + 0.04  # not touching the couch


def test_the_glasses_on_the_nightstand_between_bed_and_wall_are_reached_from_the_front(flat):
    scene, grid = flat
    p = plan_instruction(scene, grid, pick("G1"), robot_pose=(2.4, 6.0, 1.57))
    x, y, _ = p.steps[-1].goal
    assert y < 7.45 and math.dist((x, y), (0.7, 7.7)) <= REACH_M


def test_the_middle_of_a_table_is_reached_from_the_nearer_long_side():
    scene, grid = _variant('box = [7.0, 0.55, 7.45, 1.0]', 'box = [5.1, 3.9, 5.5, 4.3]')  # chair tucked away
    north = plan_instruction(scene, grid, pick("P1"), robot_pose=(7.3, 3.5, 0.0)).steps[-1].goal
    south = plan_instruction(scene, grid, pick("P1"), robot_pose=(7.3, 0.4, 0.0)).steps[-1].goal
    assert north[1] > 2.1 and south[1] < 1.2
    for g in (north, south):
        assert math.dist(g[:2], (7.3, 1.65)) <= REACH_M


def test_an_unreachable_object_names_the_sides_tried_and_what_blocked_them(flat):
    scene, grid = flat
    bag = scene.with_positions({"BAG": (0.7, 6.95)})  # the bag dropped in front of the nightstand
    with pytest.raises(PlanningError) as err:
        plan_instruction(bag, grid, pick("G1"), robot_pose=(2.4, 6.0, 1.57),
                         extra_obstacles=((0.7, 6.95, 0.15),))
    msg = err.value.reason
    assert msg.startswith("I can't reach the glasses on the nightstand:"), msg
    assert "from the south side the bag on the floor is in the way" in msg, msg
    assert "east side" in msg and "bed" in msg, msg
    assert "north and west sides it is blocked by the wall" in msg, msg
    assert f"I can reach {REACH_M:.2f} m" in msg


def test_too_far_in_the_middle_of_a_deep_table_says_how_far(flat):
    text = FLAT.read_text().replace("box = [6.5, 1.2, 8.1, 2.1]", "box = [6.0, 0.6, 8.6, 3.1]")  # 2.5 m deep
    scene = _scene(text.replace("box = [7.0, 0.55, 7.45, 1.0]", "box = [5.1, 3.9, 5.5, 4.3]"))
    grid = Grid(scene)
    with pytest.raises(PlanningError) as err:
        plan_instruction(scene, grid, pick("P1"), robot_pose=(7.3, 3.8, 0.0))
    msg = err.value.reason
    assert "plate on the kitchen table" in msg and "m away" in msg, msg


def test_the_arm_does_not_reach_through_other_furniture(flat):
    scene, grid = flat
    from skills.manipulation import arm_clear
    from skills.planning.context import PlanContext
    from skills.planning.reach import allowed_mask

    costs = build_costs(scene, grid, graph_of(grid), (), robot_pose=(4, 3, 0))
    ctx = PlanContext(scene, grid, graph_of(grid), costs, (4.0, 3.0, 0.0))
    clear = arm_clear(grid, (0.7, 7.7), allowed_mask(ctx, scene.get("G1")))
    assert not clear[grid.cell_of((1.8, 7.2))]  # across the bed
    assert clear[grid.cell_of((0.7, 7.0))]  # straight from the front


# ----- leaving a room ----------------------------------------------------------------------------
@pytest.mark.parametrize("start,room,door_mid", [
    ((7.4, 3.3, 0.0), "kitchen", (7.4, 4.5)),  # kitchen -> hallway (nearest exit), not into the study
    ((4.0, 3.0, 0.0), "living", (5.0, 2.0)),  # living room -> kitchen through the side door
    ((1.0, 6.2, 0.0), "bedroom", (2.4, 5.5)),
])
def test_leaving_a_room_ends_just_outside_its_nearest_exit(flat, start, room, door_mid):
    scene, grid = flat
    p = plan_instruction(scene, grid, go("out", room), robot_pose=start)
    end = p.final_pose[:2]
    assert grid.room_of(end) != room
    assert math.dist(end, door_mid) <= 1.2, end
    assert grid.distance_to(room)[grid.cell_of(end)] >= RADIUS + 0.2


def test_leaving_a_room_one_is_not_in_does_nothing(flat):
    scene, grid = flat
    p = plan_instruction(scene, grid, go("out", "study"), robot_pose=(4.0, 3.0, 0.0))
    assert p.steps == ()


# ----- putting back --------------------------------------------------------------------------------
def test_put_it_back_returns_it_to_the_spot_it_came_from(flat):
    scene, grid = flat
    held = scene.with_positions({"R1": (7.6, 3.3)})
    ins = Instruction(command="object_movement", dsr="to", ssr="on", figure="R1", reference=("F-couch",),
                      text="put it back")
    p = plan_instruction(held, grid, ins, robot_pose=(7.4, 3.3, 0.0), holding="R1", put_back=(2.5, 0.5))
    place = p.steps[-1]
    assert place.kind == "place" and place.place_point == (2.5, 0.5) and place.target_furniture == "F-couch"
    assert "put_back" in p.variants and math.dist(place.goal[:2], (2.5, 0.5)) <= REACH_M


def test_put_it_down_sets_it_within_reach_in_front(flat):
    scene, grid = flat
    ins = Instruction(command="object_action", action="put_down", figure="R1")
    p = plan_instruction(scene, grid, ins, robot_pose=(4.0, 3.0, 0.0), holding="R1")
    place = p.steps[-1]
    assert all(s.kind != "drive" for s in p.steps)
    assert math.dist(place.place_point, (4.0, 3.0)) <= REACH_M
    heading = p.steps[-2].goal[2] if len(p.steps) > 1 else 0.0
    bearing = math.atan2(place.place_point[1] - 3.0, place.place_point[0] - 4.0)
    assert abs(math.remainder(bearing - heading, 2 * math.pi)) < math.radians(70)


# ----- constraints in one region -------------------------------------------------------------------
def test_a_constraint_within_a_region_costs_nothing_outside_it(flat):
    scene, grid = flat
    graph = graph_of(grid)
    away = Constraint(polarity="prefer", ssr="away_from", reference=("F-stove",))
    scoped = Constraint(polarity="prefer", ssr="away_from", reference=("F-stove",), within=("kitchen",))
    everywhere = build_costs(scene, grid, graph, (away,), robot_pose=(4, 3, 0)).cell_cost
    in_kitchen = build_costs(scene, grid, graph, (scoped,), robot_pose=(4, 3, 0)).cell_cost
    none = build_costs(scene, grid, graph, (Constraint(polarity="prefer", ssr="near", reference=("F-stove",),
                                                       within=("study",)),), robot_pose=(4, 3, 0)).cell_cost
    kitchen = grid.inside("kitchen")
    assert np.allclose(in_kitchen[kitchen], everywhere[kitchen])
    assert np.all(in_kitchen[~kitchen] < everywhere[~kitchen] + 1e-12)
    assert np.allclose(in_kitchen[grid.inside("living")], none[grid.inside("living")])


def test_stay_away_from_the_stove_while_in_the_kitchen_keeps_the_path_clear_of_it(flat):
    scene, grid = flat
    scoped = Constraint(polarity="prefer", ssr="away_from", reference=("F-stove",), within=("kitchen",))
    plain = plan_instruction(scene, grid, pick("M1"), robot_pose=(8.8, 0.5, 1.57))
    kept = plan_instruction(scene, grid, Instruction(command="object_action", action="pick_up", figure="M1",
                                                     constraints=(scoped,)), robot_pose=(8.8, 0.5, 1.57))
    stove = scene.get("F-stove")
    d = lambda path: min(float(grid.distance_to(stove)[grid.cell_of(q)]) for q in path)  # noqa: E731
    assert d(kept.path) > d(plain.path) + 0.1
    assert d(kept.path) >= 0.6
    with pytest.raises(PlanningError, match="don't know the place"):
        plan_instruction(scene, grid, Instruction(command="object_action", action="pick_up", figure="M1",
                         constraints=(Constraint(polarity="prefer", ssr="away_from", reference=("F-stove",),
                                                 within=("garage",)),)), robot_pose=(8.8, 0.5, 1.57))


# ----- clutter and narrow passages ----------------------------------------------------------------
def test_the_plan_goes_around_a_bag_through_0_8_m_doors(flat):
    scene, grid = flat
    p = plan_instruction(scene, grid, go("in", "study"), robot_pose=(2.4, 6.0, 0.0),
                         extra_obstacles=((4.5, 5.0, 0.15),))  # the bag closes the hallway
    assert grid.room_of(p.final_pose[:2]) == "study"
    assert all(math.dist(q, (4.5, 5.0)) > 0.15 + RADIUS for q in p.path)
    rooms = {grid.room_of(q) for q in p.path}
    assert {"living", "kitchen"} <= rooms  # round by the living room and the kitchen


def test_when_no_way_exists_the_plan_says_what_is_in_the_way(flat):
    scene, grid = flat
    with pytest.raises(PlanningError) as err:
        plan_instruction(scene.with_positions({"BAG": (4.5, 5.0)}), grid, go("in", "study"),
                         robot_pose=(2.4, 6.0, 0.0), extra_obstacles=((4.5, 5.0, 0.15), (5.0, 2.0, 0.15)))
    assert "I can't get into the study from here" in err.value.reason
    assert "the bag on the floor in the hallway" in err.value.reason, err.value.reason


def test_a_walker_left_in_the_only_doorway_leaves_no_passage():
    scene, grid = _variant("box = [5.8, 6.4, 6.4, 6.9]", "box = [7.05, 5.55, 7.75, 6.1]")  # walker in the door
    with pytest.raises(PlanningError) as err:
        plan_instruction(scene, grid, go("in", "study"), robot_pose=(2.4, 5.0, 0.0))
    assert "the walker blocks the door to the study" in err.value.reason, err.value.reason


def test_put_it_down_never_reaches_through_a_wall(flat):
    scene, grid = flat
    # in the kitchen 0.4 m from the living-room wall, the living-room floor within reach behind it
    ins = Instruction(command="object_action", action="put_down", figure="R1")
    p = plan_instruction(scene, grid, ins, robot_pose=(5.4, 3.0, 3.14), holding="R1")  # facing the living room wall
    point = p.steps[-1].place_point
    from skills.manipulation.grasp import wall_cells
    t = np.linspace(0, 1, 50)[:, None]
    line = np.asarray((5.4, 3.0)) + t * (np.asarray(point) - (5.4, 3.0))
    assert not any(wall_cells(grid)[grid.cell_of(q)] for q in line), point
