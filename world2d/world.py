"""``World``: the pymunk home built from a ``HomeLayout``, stepped at a fixed rate (STYLE R18).

One ``World`` holds the static walls and furniture, the mobile objects, the people, the Pioneer base
with the Bandit torso, and the laser. ``step(dt)`` advances whole fixed sub-steps (``substep_s``,
default 10 ms) and carries any remainder to the next call, so the same calls with the same seed
give identical snapshots. Nothing here reads a clock or prints.

Manipulation (seed-spatial §11): ``pick_up`` attaches an object within ``reach_m`` of the base centre
and within ``reach_half_angle_rad`` of straight ahead; ``put_down`` releases the held object at a
reachable point on the floor or on/in furniture (which it then records); ``hand_over`` gives it to a
person within ``handover_reach_m``. All three return a ``GripResult`` that says honestly why they
failed. They act at once; the gripper joint is also sent closed/open so the motion shows.
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass, field

import numpy as np
import pymunk

from skills import geometry as pg
from world2d import geometry
from world2d.frames import to_local, wrap_angle
from world2d.laser import LaserConfig, LaserScan, StaticScene, cast_pymunk, finish
from world2d.layout import HomeLayout
from world2d.people import PERSON_RADIUS_M, PersonBody, add_person
from world2d.physics import (ALL, CAT_ROBOT, CT_ROBOT, KIND_OF_CT, ObjectBody, add_furniture, add_object,
                             add_walls, make_space)
from world2d.robot import BanditTorso, Pioneer, PioneerSpec
from world2d.state import (BumpEvent, GripFailure, GripResult, ObjectSnapshot, PersonSnapshot,
                           RobotSnapshot, WorldSnapshot)

HANDS = ("left", "right")


@dataclass(frozen=True)
class WorldConfig:
    substep_s: float = 0.01  # fixed physics step
    seed: int = 0
    pioneer: PioneerSpec = field(default_factory=PioneerSpec)
    laser: LaserConfig = field(default_factory=LaserConfig)
    laser_enabled: bool = True  # scan at laser.rate_hz while stepping
    laser_caster: str = "numpy"  # "numpy" (vectorised) or "pymunk" (segment_query_first per beam)
    reach_m: float = 0.6  # gripper reach from the base's centre of rotation
    reach_half_angle_rad: float = math.radians(70)  # objects must be in front of the robot
    handover_reach_m: float = 1.35  # base centre to person centre: a 1.0 m arm plus ~0.35 m she reaches out
    carry_offset_m: float = 0.35  # where a held object rides, ahead of the centre
    place_offset_m: float = 0.45  # default put-down point, ahead of the centre


class World:
    """The simulated home. Drive with ``command``, move joints with ``set_joint_targets``."""

    def __init__(self, layout: HomeLayout, config: WorldConfig | None = None, *,
                 start_pose: tuple[float, float, float] | None = None):
        self.layout = layout
        self.config = cfg = config or WorldConfig()
        if cfg.laser_caster not in ("numpy", "pymunk"):
            raise ValueError(f"laser_caster must be 'numpy' or 'pymunk', not {cfg.laser_caster!r}")
        self._rng = random.Random(cfg.seed)
        self._np_rng = np.random.default_rng(cfg.seed)
        self.space = make_space()
        walls = geometry.wall_segments(layout)
        add_walls(self.space, walls)
        self._furniture_of = add_furniture(self.space, layout.furniture)
        self.objects: dict[str, ObjectBody] = {o.id: add_object(self.space, o) for o in layout.objects}
        self._object_of = {ob.shape: ob.id for ob in self.objects.values()}
        self.people: dict[str, PersonBody] = {p.id: add_person(self.space, p) for p in layout.people}
        self._person_of = {pb.shape: pb.id for pb in self.people.values()}
        pose = tuple(start_pose) if start_pose is not None else layout.robot.pose
        self.base = Pioneer(self.space, pose, cfg.pioneer, self._rng)
        self.torso = BanditTorso()
        self.hands: dict[str, str | None] = {h: None for h in HANDS}
        self._ticks = 0
        self._acc = 0.0
        self._contacts = 0
        self._bumps: list[BumpEvent] = []
        self._scans: list[LaserScan] = []
        self._next_scan_tick = 0
        self.last_scan: LaserScan | None = None
        static = list(walls)
        for f in layout.furniture:
            if f.parent is None:
                n = len(f.polygon)
                static += [(f.polygon[i], f.polygon[(i + 1) % n]) for i in range(n)]
        self._scene = StaticScene(np.array(static, dtype=float))
        self._beam_angles = cfg.laser.angles()
        self.space.on_collision(CT_ROBOT, None, begin=_bump_begin, separate=_bump_end, data=self)

    # ------------------------------------------------------------ time

    @property
    def time(self) -> float:
        return self._ticks * self.config.substep_s

    def step(self, dt: float) -> None:
        """Advance ``dt`` seconds in whole fixed sub-steps (a remainder carries over)."""
        if not (dt >= 0 and math.isfinite(dt)):
            raise ValueError(f"dt must be a finite non-negative number, got {dt}")
        h = self.config.substep_s
        self._acc += dt
        n = int(self._acc / h + 1e-9)
        self._acc -= n * h
        for _ in range(n):
            self._substep(h)

    def _substep(self, h: float) -> None:
        base = self.base
        base.pre_step(h)
        bx, by, _ = base.pose
        for p in self.people.values():
            p.pre_step(h, (bx, by))
        self.space.step(h)
        base.post_step(h)
        self.torso.step(h)
        self._ticks += 1
        self._carry()
        cfg = self.config
        if cfg.laser_enabled and self._ticks >= self._next_scan_tick:
            self.last_scan = self.scan()
            self._scans.append(self.last_scan)
            self._next_scan_tick = self._ticks + max(1, round(1.0 / (cfg.laser.rate_hz * h)))

    def _carry(self) -> None:
        x, y, th = self.base.pose
        d = self.config.carry_offset_m
        for obj_id in self.hands.values():
            if obj_id is not None:
                self.objects[obj_id].move_to(self.space, (x + d * math.cos(th), y + d * math.sin(th)))
        for ob in self.objects.values():
            if ob.held_by is not None:
                ob.move_to(self.space, self.people[ob.held_by].position)

    # ------------------------------------------------------------ commands

    def command(self, v: float, w: float) -> None:
        """Drive the base: forward speed [m/s], turn rate [rad/s] (clipped to the Pioneer limits)."""
        self.base.command(v, w)

    def set_joint_targets(self, targets: dict[str, float]) -> None:
        self.torso.set_targets(targets)

    def set_robot_pose(self, pose: tuple[float, float, float]) -> None:
        """Teleport the robot (``--start``); raises ValueError if the pose is outside every room."""
        if geometry.room_at(self.layout, pose[:2]) is None:
            raise ValueError(f"robot pose {pose} is outside every room")
        self.base.teleport(self.space, pose)
        self._carry()

    def give_robot(self, object_id: str, hand: str = "right") -> GripResult:
        """Put an object straight into a gripper (``--holding``), wherever it is."""
        self._check_hand(hand)
        ob = self.objects.get(object_id)
        if ob is None:
            return GripResult(False, "pick_up", object_id, GripFailure.UNKNOWN_OBJECT, f"no object {object_id!r}")
        if self.hands[hand] is not None:
            return GripResult(False, "pick_up", object_id, GripFailure.HAND_FULL, f"holding {self.hands[hand]}")
        self._attach(ob, hand)
        return GripResult(True, "pick_up", object_id, position=ob.position)

    # ------------------------------------------------------------ manipulation

    def _check_hand(self, hand: str) -> None:
        if hand not in self.hands:
            raise ValueError(f"hand must be one of {HANDS}, not {hand!r}")

    def _reach(self, point: tuple[float, float], limit: float) -> tuple[bool, str]:
        pose = self.base.pose
        lx, ly = to_local(pose, point)
        d = math.hypot(lx, ly)
        bearing = math.degrees(math.atan2(ly, lx))
        if d > limit:
            return False, f"{d:.2f} m from the base centre (reach {limit:.2f} m)"
        if abs(math.atan2(ly, lx)) > self.config.reach_half_angle_rad and d > 1e-6:
            return False, f"at bearing {bearing:.0f} deg, not in front of the robot"
        return True, ""

    def _attach(self, ob: ObjectBody, hand: str) -> None:
        ob.held, ob.held_by, ob.on, ob.in_ = True, None, None, None
        ob.apply_filter()
        self.hands[hand] = ob.id
        self.torso.set_targets({f"{hand}_gripper": 0.0})
        self._carry()

    def pick_up(self, object_id: str | None = None, hand: str = "right") -> GripResult:
        """Grasp ``object_id`` (or the nearest reachable free object) with one gripper."""
        self._check_hand(hand)
        if self.hands[hand] is not None:
            return GripResult(False, "pick_up", object_id, GripFailure.HAND_FULL,
                              f"the {hand} gripper already holds {self.hands[hand]}")
        if object_id is None:
            cands = [(pg.dist(ob.position, self.base.pose[:2]), oid) for oid, ob in self.objects.items()
                     if not ob.held and ob.held_by is None and self._reach(ob.position, self.config.reach_m)[0]]
            if not cands:
                return GripResult(False, "pick_up", None, GripFailure.NOTHING_THERE,
                                  "no free object within reach in front of the robot")
            object_id = min(cands)[1]
        ob = self.objects.get(object_id)
        if ob is None:
            return GripResult(False, "pick_up", object_id, GripFailure.UNKNOWN_OBJECT, f"no object {object_id!r}")
        if ob.held or ob.held_by is not None:
            who = "the robot" if ob.held else ob.held_by
            return GripResult(False, "pick_up", object_id, GripFailure.ALREADY_HELD, f"held by {who}")
        ok, why = self._reach(ob.position, self.config.reach_m)
        if not ok:
            return GripResult(False, "pick_up", object_id, GripFailure.OUT_OF_REACH, f"{object_id} is {why}")
        start = ob.position
        self._attach(ob, hand)
        return GripResult(True, "pick_up", object_id, position=start)

    def put_down(self, point: tuple[float, float] | None = None, hand: str = "right") -> GripResult:
        """Release the held object at ``point`` (default: just ahead), on the floor or on/in furniture."""
        self._check_hand(hand)
        oid = self.hands[hand]
        if oid is None:
            return GripResult(False, "put_down", None, GripFailure.HAND_EMPTY, f"the {hand} gripper is empty")
        if point is None:
            x, y, th = self.base.pose
            d = self.config.place_offset_m
            point = (x + d * math.cos(th), y + d * math.sin(th))
        point = (float(point[0]), float(point[1]))
        ok, why = self._reach(point, self.config.reach_m)
        if not ok:
            return GripResult(False, "put_down", oid, GripFailure.OUT_OF_REACH, f"the point is {why}")
        if geometry.room_at(self.layout, point) is None:
            return GripResult(False, "put_down", oid, GripFailure.BAD_PLACE, "the point is outside every room")
        ob = self.objects[oid]
        on = in_ = None
        fid = geometry.furniture_at(self.layout, point)
        if fid is not None:
            f = self.layout.furniture_by_id(fid)
            if f.receptacle and not f.surface:
                in_ = fid
            elif f.surface:
                on = fid
            elif f.receptacle:
                in_ = fid
            else:
                return GripResult(False, "put_down", oid, GripFailure.BAD_PLACE,
                                  f"{fid} is neither a surface nor a receptacle")
        else:
            blocker = self._floor_blocker(point, ob)
            if blocker is not None:
                return GripResult(False, "put_down", oid, GripFailure.BAD_PLACE, f"the floor there is blocked by {blocker}")
        self.hands[hand] = None
        ob.held, ob.on, ob.in_ = False, on, in_
        ob.apply_filter()
        ob.move_to(self.space, point)
        self.torso.set_targets({f"{hand}_gripper": 1.0})
        return GripResult(True, "put_down", oid, on=on, in_=in_, position=point)

    def _floor_blocker(self, point: tuple[float, float], ob: ObjectBody) -> str | None:
        flt = pymunk.ShapeFilter(mask=ALL ^ CAT_ROBOT)
        for q in self.space.point_query(point, ob.radius, flt):
            if q.shape is ob.shape:
                continue
            return self._name_of(q.shape)
        return None

    def hand_over(self, person_id: str, hand: str = "right") -> GripResult:
        """Give the held object to a person within ``handover_reach_m`` in front of the robot."""
        self._check_hand(hand)
        oid = self.hands[hand]
        if oid is None:
            return GripResult(False, "hand_over", None, GripFailure.HAND_EMPTY, f"the {hand} gripper is empty")
        person = self.people.get(person_id)
        if person is None:
            return GripResult(False, "hand_over", oid, GripFailure.UNKNOWN_PERSON, f"no person {person_id!r}")
        ok, why = self._reach(person.position, self.config.handover_reach_m)
        if not ok:
            return GripResult(False, "hand_over", oid, GripFailure.OUT_OF_REACH, f"{person_id} is {why}")
        ob = self.objects[oid]
        self.hands[hand] = None
        ob.held, ob.held_by = False, person_id
        ob.apply_filter()
        self.torso.set_targets({f"{hand}_gripper": 1.0})
        self._carry()
        return GripResult(True, "hand_over", oid, held_by=person_id, position=person.position)

    # ------------------------------------------------------------ sensing

    def scan(self) -> LaserScan:
        """One laser scan now (also taken automatically at ``laser.rate_hz`` while stepping)."""
        cfg = self.config.laser
        x, y, th = self.base.pose
        ox, oy = x + cfg.mount_x_m * math.cos(th), y + cfg.mount_x_m * math.sin(th)
        a = self._beam_angles + th
        dirs = np.stack([np.cos(a), np.sin(a)], axis=1)
        if self.config.laser_caster == "pymunk":
            ranges = cast_pymunk(self.space, (ox, oy), dirs, cfg.max_range_m)
        else:
            ranges = self._scene.cast((ox, oy), dirs, cfg.max_range_m, self._dynamic_circles())
        return LaserScan(self.time, (ox, oy, th), self._beam_angles, finish(ranges, cfg, self._np_rng))

    def _dynamic_circles(self) -> np.ndarray:
        rows = [(*ob.position, ob.radius) for ob in self.objects.values() if not ob.raised]
        rows += [(*p.position, PERSON_RADIUS_M) for p in self.people.values()]
        return np.array(rows, dtype=float).reshape(-1, 3)

    def drain_scans(self) -> list[LaserScan]:
        out, self._scans = self._scans, []
        return out

    def drain_bumps(self) -> list[BumpEvent]:
        out, self._bumps = self._bumps, []
        return out

    def _name_of(self, shape: pymunk.Shape) -> str:
        for table in (self._furniture_of, self._object_of, self._person_of):
            if shape in table:
                return table[shape]
        if shape is self.base.shape:
            return "robot"
        return "a wall"

    # ------------------------------------------------------------ state

    def snapshot(self) -> WorldSnapshot:
        base = self.base
        pose = base.pose
        robot = RobotSnapshot(pose=pose, velocity=base.measured_velocity(), command=(base.cmd_v, base.cmd_w),
                              odometry=tuple(base.odom), distance_m=base.distance_m,
                              room=geometry.room_at(self.layout, pose[:2]),
                              hands=tuple(self.hands.items()), bumper=self._contacts > 0)
        objects = tuple(
            ObjectSnapshot(oid, ob.position, tuple(ob.body.velocity), geometry.room_at(self.layout, ob.position),
                           ob.on, ob.in_, ob.held, ob.held_by) for oid, ob in self.objects.items())
        people = tuple(
            PersonSnapshot(pid, p.position, wrap_angle(p.heading), p.velocity, geometry.room_at(self.layout, p.position),
                           tuple(oid for oid, ob in self.objects.items() if ob.held_by == pid))
            for pid, p in self.people.items())
        return WorldSnapshot(self.time, robot, tuple(self.torso.position.items()), tuple(self.torso.target.items()),
                             objects, people)

    def final_state(self) -> dict:
        """The ``final`` document of ``hearth home --json`` (DESIGN.md), without ``tasks``."""
        s = self.snapshot()
        return {
            "robot": {"pose": [round(v, 4) for v in s.robot.pose], "room": s.robot.room, "holding": s.robot.holding},
            "objects": {o.id: {"position": [round(o.position[0], 4), round(o.position[1], 4)], "room": o.room,
                               "on": o.on, "in": o.in_, "held": o.held, "held_by": o.held_by} for o in s.objects},
        }


def _bump_begin(arbiter: pymunk.Arbiter, space: pymunk.Space, world: World) -> None:
    other = arbiter.shapes[1] if arbiter.shapes[0] is world.base.shape else arbiter.shapes[0]
    world._contacts += 1
    kind = KIND_OF_CT.get(other.collision_type, "wall")
    pts = arbiter.contact_point_set.points
    p = pts[0].point_a if pts else world.base.body.position
    world._bumps.append(BumpEvent(world.time, kind, None if kind == "wall" else world._name_of(other),
                                  (float(p.x), float(p.y))))


def _bump_end(arbiter: pymunk.Arbiter, space: pymunk.Space, world: World) -> None:
    world._contacts = max(0, world._contacts - 1)
