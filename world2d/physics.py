"""pymunk building blocks for the top-down home: space, static walls and furniture, mobile objects.

Conventions (STYLE R18; measured facts in ecosystem.md §4): gravity 0, metres, ``collision_slop``
0.005. Walls are zero-radius segments on the room boundaries (door gaps cut, closed doors kept),
so laser ranges equal the map geometry. Furniture is static: only top-level pieces become shapes
(a sink inside a counter is part of the counter for physics). Non-convex outlines are ear-clipped
into convex pieces.

Mobile objects are small dynamic circles. On the floor they collide with everything and feel floor
friction through a PivotJoint + GearJoint to the static body whose ``max_force`` is the Coulomb
friction force mu*m*g. When they rest on/in furniture or are carried they are "raised": their
shape's filter collides with nothing and the laser (mounted low on the base) does not see them.
"""
from __future__ import annotations

from dataclasses import dataclass

import pymunk

from skills import geometry as pg
from world2d.layout import Furniture, MobileObject

CAT_WALL, CAT_FURNITURE, CAT_ROBOT, CAT_OBJECT, CAT_PERSON, CAT_RAISED = 1, 2, 4, 8, 16, 32
CT_WALL, CT_FURNITURE, CT_ROBOT, CT_OBJECT, CT_PERSON = 1, 2, 3, 4, 5
KIND_OF_CT = {CT_WALL: "wall", CT_FURNITURE: "furniture", CT_ROBOT: "robot", CT_OBJECT: "object",
              CT_PERSON: "person"}
ALL = pymunk.ShapeFilter.ALL_MASKS()
GRAVITY = 9.81  # m/s^2, for floor friction only (the plane of the world is horizontal)

# radius [m], mass [kg] of mobile objects by type; anything else gets the default
OBJECT_SIZE: dict[str, tuple[float, float]] = {
    "cup": (0.045, 0.3), "bottle": (0.04, 0.6), "book": (0.1, 0.5), "medicine": (0.03, 0.1),
    "shoes": (0.15, 0.8), "remote": (0.05, 0.15), "oil": (0.045, 0.9), "can": (0.035, 0.35),
}
DEFAULT_SIZE = (0.05, 0.4)
FLOOR_FRICTION = 0.5  # Coulomb coefficient object/floor


def make_space() -> pymunk.Space:
    space = pymunk.Space()
    space.gravity = (0, 0)
    space.collision_slop = 0.005  # the default 0.1 is tuned for pixels
    space.iterations = 10
    return space


def robot_filter() -> pymunk.ShapeFilter:
    return pymunk.ShapeFilter(categories=CAT_ROBOT)


def sensor_filter() -> pymunk.ShapeFilter:
    """Query filter for the robot's own sensors: everything solid except the robot."""
    return pymunk.ShapeFilter(categories=CAT_ROBOT,
                              mask=CAT_WALL | CAT_FURNITURE | CAT_OBJECT | CAT_PERSON)


def add_walls(space: pymunk.Space, segments) -> list[pymunk.Segment]:
    shapes = []
    for a, b in segments:
        s = pymunk.Segment(space.static_body, a, b, 0.0)
        s.friction = 0.8
        s.collision_type = CT_WALL
        s.filter = pymunk.ShapeFilter(categories=CAT_WALL)
        shapes.append(s)
    space.add(*shapes)
    return shapes


def add_furniture(space: pymunk.Space, furniture: tuple[Furniture, ...]) -> dict[pymunk.Shape, str]:
    """Static shapes for every top-level piece; returns shape -> furniture id."""
    owner: dict[pymunk.Shape, str] = {}
    for f in furniture:
        if f.parent is not None:
            continue
        pieces = [f.polygon] if _is_convex(f.polygon) else pg.convex_pieces(f.polygon)
        for piece in pieces:
            s = pymunk.Poly(space.static_body, list(piece))
            s.friction = 0.8
            s.collision_type = CT_FURNITURE
            s.filter = pymunk.ShapeFilter(categories=CAT_FURNITURE)
            space.add(s)
            owner[s] = f.id
    return owner


def _is_convex(poly) -> bool:
    n = len(poly)
    for i in range(n):
        (x0, y0), (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n], poly[(i + 2) % n]
        if (x1 - x0) * (y2 - y1) - (y1 - y0) * (x2 - x1) < -1e-12:
            return False
    return True


@dataclass
class ObjectBody:
    """A mobile object's pymunk body and its resting state."""

    id: str
    body: pymunk.Body
    shape: pymunk.Circle
    radius: float
    on: str | None = None
    in_: str | None = None
    held: bool = False  # in the robot's gripper
    held_by: str | None = None  # person id after a hand-over

    @property
    def raised(self) -> bool:
        return self.held or self.held_by is not None or self.on is not None or self.in_ is not None

    @property
    def position(self) -> tuple[float, float]:
        p = self.body.position
        return (p.x, p.y)

    def apply_filter(self) -> None:
        if self.raised:
            self.shape.filter = pymunk.ShapeFilter(categories=CAT_RAISED, mask=0)
        else:
            self.shape.filter = pymunk.ShapeFilter(categories=CAT_OBJECT)

    def move_to(self, space: pymunk.Space, p: tuple[float, float]) -> None:
        self.body.position = p
        self.body.velocity = (0, 0)
        self.body.angular_velocity = 0
        space.reindex_shapes_for_body(self.body)


def add_object(space: pymunk.Space, obj: MobileObject) -> ObjectBody:
    radius, mass = OBJECT_SIZE.get(obj.type, DEFAULT_SIZE)
    body = pymunk.Body()
    body.position = obj.position
    shape = pymunk.Circle(body, radius)
    shape.mass = mass
    shape.friction = 0.5
    shape.collision_type = CT_OBJECT
    fric = pymunk.PivotJoint(space.static_body, body, (0, 0), (0, 0))
    fric.max_bias = 0
    fric.max_force = FLOOR_FRICTION * mass * GRAVITY
    spin = pymunk.GearJoint(space.static_body, body, 0.0, 1.0)
    spin.max_bias = 0
    spin.max_force = FLOOR_FRICTION * mass * GRAVITY * radius
    space.add(body, shape, fric, spin)
    ob = ObjectBody(obj.id, body, shape, radius, on=obj.on, in_=obj.in_)
    ob.apply_filter()
    return ob
