"""Plan one interpreted instruction (``bus_schemas.dialogue.Instruction``) on a grid (seed-spatial §4).

Commands: robot_movement (every DSR), robot_orientation (face a reference / turn), object_movement
(pick + carry + place), object_retrieval (pick + drive to the person + handover), object_action
(pick up / put down in reach). Feedback (``Instruction.alteration``) alters the goal field of a
``to`` movement (Fig. 7.3). Every failure is a :class:`PlanningError` whose ``reason`` the robot
can say.
"""
from __future__ import annotations

import math

import numpy as np

from bus_schemas.dialogue import Instruction
from skills.fields import FieldError, field as make_field, normalise_ssr, reference_entity
from skills.fields.alter import alter
from skills.grid import Grid
from skills.planning import path_around, path_through, path_to
from skills.planning.context import PlanContext
from skills.planning.costs import build_costs, people_positions
from skills.planning.pick_place import plan_handover, plan_pick, plan_place, plan_put_back, plan_put_down
from skills.planning.leave import plan_leave
from skills.planning.person_spot import go_to_seated, is_seated
from skills.planning.search import graph_of
from skills.planning.types import PlanningError, TaskPlan
from skills.scene import Scene, SceneError

MOVERS = {
    "to": path_to.plan_to, "up": path_to.plan_to, "down": path_to.plan_to,
    "from": path_to.plan_from, "via": path_to.plan_via, "toward": path_to.plan_toward,
    "towards": path_to.plan_toward, "past": path_to.plan_past,
    "through": path_through.plan_through_2, "through_1": path_through.plan_through_1,
    "through_2": path_through.plan_through_2, "through_3": path_through.plan_through_3,
    "across": path_through.plan_across, "along": path_through.plan_along,
}
_TO_SSR = {"into": "in", "onto": "on", "out_of": "out", "out of": "out"}
PICK_ACTIONS = ("pick_up", "pick", "grasp", "grab", "lift")
PUT_ACTIONS = ("put_down", "put", "release", "drop", "place")


def plan_instruction(scene: Scene, grid: Grid, instruction: Instruction, *, robot_pose,
                     holding: str | None = None, in_sequence: bool = False, extra_obstacles=(),
                     people=None, return_field: bool = False, put_back=None) -> TaskPlan:
    """Plan one instruction from ``robot_pose`` (x, y, heading); raises :class:`PlanningError`.

    Args:
        holding: id of the object already in the gripper (no pick needed for it).
        in_sequence: the instruction is part of a sequence: expedient goals (§7.4.1, §7.4.2).
        extra_obstacles: (x, y, radius) discs seen by the laser, closed for this plan.
        people: current positions of people, ``{id: (x, y)}`` (or a sequence of (x, y)); default the
            scene's. They are obstacles, shape the person-safety field and the visibility rule.
        return_field: put the (H, W) goal field of the last leg in ``TaskPlan.field``.
        put_back: (x, y) the held object was picked up from: an object_movement or put-down of it
            returns it to that exact spot ("put it back").
    """
    try:
        return _plan(scene, grid, instruction, robot_pose=tuple(float(v) for v in robot_pose),
                     holding=holding, in_sequence=in_sequence, extra_obstacles=extra_obstacles,
                     people=people, return_field=return_field, put_back=put_back)
    except (FieldError, SceneError) as exc:
        raise PlanningError(getattr(exc, "reason", None) or str(exc)) from exc


def _plan(scene, grid, ins: Instruction, *, robot_pose, holding, in_sequence, extra_obstacles, people,
          return_field, put_back=None) -> TaskPlan:
    if grid.scene is not scene and grid.static_key != scene.static_key():
        # Objects and people may move between plans; walls and furniture may not.
        raise PlanningError("The map changed; I need a new grid.")
    positions = people_positions(scene, people)
    moved = {k: v for k, v in positions.items()
             if scene.has(k) and tuple(scene.get(k).position or ()) != tuple(v)}
    if moved:
        scene = scene.with_positions(moved)
    graph = graph_of(grid)
    costs = build_costs(scene, grid, graph, ins.constraints, robot_pose=robot_pose, people=positions,
                        extra_obstacles=extra_obstacles)
    ctx = PlanContext(scene, grid, graph, costs, robot_pose, in_sequence=in_sequence, people=positions)
    refs = tuple(ins.reference)
    cmd = ins.command
    if put_back is not None and holding is not None and ins.figure in (holding, "robot") and (
            cmd == "object_movement" or (cmd == "object_action" and (ins.action or "") in PUT_ACTIONS)):
        plan_put_back(ctx, holding, put_back)
    elif cmd == "robot_movement":
        _move(ctx, ins, refs)
    elif cmd == "robot_orientation":
        _orient(ctx, ins, refs)
    elif cmd == "object_movement":
        obj = _figure_object(ctx, ins, holding)
        if not refs:
            raise PlanningError(f"Where should I take the {scene.get(obj).name}?")
        if holding != obj:
            plan_pick(ctx, obj)
        plan_place(ctx, obj, _ssr(ins.ssr) or "at", refs)
    elif cmd == "object_retrieval":
        obj = _figure_object(ctx, ins, holding)
        person = ins.recipient or next((r for r in refs if scene.has(r) and scene.get(r).kind == "person"), None)
        if person is None:
            sp = scene.speaker()
            if sp is None:
                raise PlanningError("I don't know who to bring it to.")
            person = sp.id
        if holding != obj:
            plan_pick(ctx, obj)
        plan_handover(ctx, obj, person)
    elif cmd == "object_action":
        action = (ins.action or "pick_up").lower()
        if action in PUT_ACTIONS:
            obj = ins.figure if ins.figure != "robot" else holding
            if holding is None or obj != holding:
                raise PlanningError("I'm not holding that." if holding else "I'm not holding anything.")
            plan_put_down(ctx, obj)
        elif action in PICK_ACTIONS:
            plan_pick(ctx, _figure_object(ctx, ins, holding))
        else:
            raise PlanningError(f"I don't know how to {action.replace('_', ' ')} things.")
    else:
        raise PlanningError(f"I don't know how to carry out a {cmd} command.")
    return TaskPlan(steps=tuple(ctx.steps), summary=_summary(ctx, ins), variants=tuple(ctx.variants),
                    field=_as_field(ctx.goal_field) if return_field else None)


def _as_field(values):
    """The last leg's goal field as float values (around keeps its band as a mask)."""
    return None if values is None else np.asarray(values, dtype=float)


def _ssr(ssr):
    return None if ssr in (None, "", "-", "none") else normalise_ssr(ssr)


def _figure_object(ctx: PlanContext, ins: Instruction, holding) -> str:
    fig = ins.figure
    if fig in ("robot", "", None):
        raise PlanningError("Which object do you mean?")
    if not ctx.scene.has(fig):
        raise PlanningError(f"I don't know the object \"{fig}\".")
    e = ctx.scene.get(fig)
    if e.kind != "mobile":
        raise PlanningError(f"I can't move the {e.name}.")
    if holding is not None and holding != fig:
        held = ctx.scene.get(holding).name if ctx.scene.has(holding) else holding
        raise PlanningError(f"My hand is full; I'm holding the {held}.")
    return fig


def _move(ctx: PlanContext, ins: Instruction, refs) -> None:
    dsr = (ins.dsr or "to").lower().replace(" ", "_")
    ssr = _ssr(ins.ssr)
    if dsr in _TO_SSR:
        dsr, ssr = "to", _TO_SSR[dsr]
    if dsr.startswith("around"):
        variant = dsr if dsr != "around" else None
        if not refs:
            path_around.plan_around(ctx, ("robot",), variant=variant or "around_3")
        else:
            path_around.plan_around(ctx, refs, variant=variant)
        return
    if dsr == "along" and not refs:
        path_through.plan_along(ctx, ())
        return
    if dsr not in MOVERS:
        raise PlanningError(f"I don't know how to go \"{dsr.replace('_', ' ')}\" something.")
    if not refs:
        raise PlanningError(f"Where should I go {dsr.split('_')[0]}?")
    if dsr == "to" and ssr == "out" and len(refs) == 1 and ctx.scene.has(refs[0]) \
            and ctx.scene.get(refs[0]).kind == "room":
        plan_leave(ctx, refs[0])  # "leave the kitchen": just outside its nearest exit
        return
    if dsr == "to" and (ssr or "at") in ("at", "near") and len(refs) == 1 and is_seated(ctx, refs[0]) \
            and not ins.alteration:
        go_to_seated(ctx, refs[0])  # "come to me" with me in my armchair: in front of it, not into it
        return
    if dsr in ("to", "up", "down") and ins.alteration:
        _to_altered(ctx, ins, refs, ssr)
        return
    MOVERS[dsr](ctx, refs, ssr=ssr)


def _to_altered(ctx: PlanContext, ins: Instruction, refs, ssr) -> None:
    """to(x) with the goal field altered by feedback (Fig. 7.3b mean shift)."""
    f = make_field(ctx.scene, ssr or "near", refs, robot_pose=ctx.robot_pose)
    f = alter(f, ins.alteration, robot_pose=ctx.robot_pose, robot_width=ctx.scene.robot_width)
    values = f.on_grid(ctx.grid) * path_to.pragmatic_goal(ctx)
    ctx.goal_field = values
    path_to.goal_leg(ctx, values, what="there", variant="to")
    ctx.variants.append("to")


def _orient(ctx: PlanContext, ins: Instruction, refs) -> None:
    if refs:
        x = reference_entity(ctx.scene, refs[0], ctx.robot_pose)
        p = np.asarray(ctx.position)
        target = x.centroid
        if x.polygon is not None and x.kind != "room":
            from skills.geometry import polygon_edges

            edges = polygon_edges(x.poly)
            t = np.linspace(0, 1, 9)[None, :, None]
            samples = (edges[:, None, 0] + t * (edges[:, None, 1] - edges[:, None, 0])).reshape(-1, 2)
            target = samples[int(np.argmin(np.hypot(*(samples - p).T)))]
        ctx.turn_to(math.atan2(target[1] - p[1], target[0] - p[0]))
        ctx.variants.append("face")
        return
    turn = {"left_of": math.pi / 2, "right_of": -math.pi / 2, "behind": math.pi}.get(_ssr(ins.ssr) or "", None)
    if (ins.dsr or "").startswith("around"):
        turn = math.pi
    if turn is None:
        raise PlanningError("Which way should I turn?")
    ctx.turn_to(ctx.heading + turn)
    ctx.variants.append("turn")


def _summary(ctx: PlanContext, ins: Instruction) -> str:
    kinds = [s.kind for s in ctx.steps]
    return f"{ins.command} {ins.dsr or ''} {' '.join(ins.reference)}: {' → '.join(ctx.variants)}; " \
           f"{len(kinds)} steps ({', '.join(kinds)}), drive {ctx.drive_length:.1f} m".replace("  ", " ")
