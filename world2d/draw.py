"""Draw a home layout (and optionally a world snapshot and a path) as an image with OpenCV.

Colours follow the seed's virtual-robot display (study §1.4): the robot green, the user purple,
mobile objects as small circles in their own colour. North is up. ``cv2`` is imported here only, so
the rest of world2d stays light.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from skills import geometry as pg
from world2d import geometry
from world2d.frames import to_world
from world2d.layout import HomeLayout
from world2d.state import WorldSnapshot

BGR = {  # named colours for objects (BGR)
    "red": (40, 40, 220), "blue": (200, 90, 30), "green": (60, 160, 40), "pink": (180, 120, 255),
    "white": (235, 235, 235), "black": (30, 30, 30), "yellow": (40, 210, 230), "brown": (40, 80, 140),
    "gray": (140, 140, 140), "grey": (140, 140, 140), "orange": (30, 140, 255), "purple": (150, 50, 130),
}
ROOM_FILLS = [(235, 245, 250), (230, 240, 230), (245, 235, 230), (235, 230, 245), (225, 240, 245),
              (240, 240, 225), (230, 235, 240)]
FURNITURE = (150, 175, 200)
ROBOT = (60, 170, 60)
PERSON = (160, 60, 140)


class _Canvas:
    def __init__(self, layout: HomeLayout, px_per_m: float, margin_px: int):
        w, h = layout.map.size
        self.s = px_per_m
        self.m = margin_px
        self.h = h
        self.img = np.full((int(h * px_per_m) + 2 * margin_px, int(w * px_per_m) + 2 * margin_px, 3), 255,
                           np.uint8)

    def px(self, p: Sequence[float]) -> tuple[int, int]:
        return (int(round(self.m + p[0] * self.s)), int(round(self.m + (self.h - p[1]) * self.s)))

    def poly(self, pts) -> np.ndarray:
        return np.array([self.px(p) for p in pts], np.int32)

    def text(self, label: str, at: Sequence[float], scale: float, color=(40, 40, 40), thick: int = 1) -> None:
        (tw, th), _ = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, scale, thick)
        x, y = self.px(at)
        x = min(max(x - tw // 2, 1), self.img.shape[1] - tw - 1)  # keep labels inside the image
        cv2.putText(self.img, label, (x, y + th // 2), cv2.FONT_HERSHEY_SIMPLEX, scale, color, thick,
                    cv2.LINE_AA)


def draw_layout(layout: HomeLayout, snapshot: WorldSnapshot | None = None,
                path: Sequence[Sequence[float]] | None = None, *, px_per_m: float = 60.0,
                margin_px: int = 20) -> np.ndarray:
    """A BGR image of the home: rooms labelled, walls, doors, furniture, objects, people, robot."""
    c = _Canvas(layout, px_per_m, margin_px)
    fs = px_per_m / 120.0
    for i, room in enumerate(layout.rooms):
        cv2.fillPoly(c.img, [c.poly(room.polygon)], ROOM_FILLS[i % len(ROOM_FILLS)])
    for f in layout.furniture:
        fill = BGR.get(f.color or "", FURNITURE) if f.parent is None else (210, 200, 170)
        cv2.fillPoly(c.img, [c.poly(f.polygon)], _lighten(fill))
        cv2.polylines(c.img, [c.poly(f.polygon)], True, (90, 90, 90), 1, cv2.LINE_AA)
    for a, b in geometry.wall_segments(layout):
        cv2.line(c.img, c.px(a), c.px(b), (20, 20, 20), max(2, int(px_per_m / 20)), cv2.LINE_AA)
    for d in layout.doors:
        color = (40, 40, 200) if d.closed else (80, 180, 80)
        cv2.line(c.img, c.px(d.segment[0]), c.px(d.segment[1]), color, max(1, int(px_per_m / 30)), cv2.LINE_AA)
    for room in layout.rooms:
        c.text(room.names[0], _label_point(room.polygon), fs * 1.1, (90, 60, 30), 2)
    for f in layout.furniture:
        c.text(f.names[0], pg.centroid(f.polygon), fs * 0.7)
    positions = {o.id: o.position for o in layout.objects}
    people = {p.id: (p.position, p.heading) for p in layout.people}
    robot = layout.robot.pose
    if snapshot is not None:
        positions = {o.id: o.position for o in snapshot.objects}
        people = {p.id: (p.position, p.heading) for p in snapshot.people}
        robot = snapshot.robot.pose
    r_obj = max(3, int(0.07 * px_per_m))
    for o in layout.objects:
        p = positions[o.id]
        cv2.circle(c.img, c.px(p), r_obj, BGR.get(o.color or "", (120, 120, 120)), -1, cv2.LINE_AA)
        cv2.circle(c.img, c.px(p), r_obj, (30, 30, 30), 1, cv2.LINE_AA)
        c.text(o.id, (p[0], p[1] - 0.17), fs * 0.55, (60, 60, 60))
    for pid, (p, heading) in people.items():
        cv2.circle(c.img, c.px(p), int(0.25 * px_per_m), PERSON, -1, cv2.LINE_AA)
        tip = (p[0] + 0.35 * math.cos(heading), p[1] + 0.35 * math.sin(heading))
        cv2.line(c.img, c.px(p), c.px(tip), PERSON, 2, cv2.LINE_AA)
        c.text(pid, (p[0], p[1] + 0.4), fs * 0.7, PERSON, 1)
    if path is not None and len(path) > 1:
        cv2.polylines(c.img, [c.poly(path)], False, (200, 80, 20), 2, cv2.LINE_AA)
    _robot(c, robot, px_per_m)
    return c.img


def _robot(c: _Canvas, pose: Sequence[float], px_per_m: float) -> None:
    from world2d.robot import PioneerSpec  # pymunk only when a robot is drawn

    spec = PioneerSpec()
    outline = [to_world(tuple(pose), p) for p in spec.footprint()]
    cv2.fillPoly(c.img, [c.poly(outline)], ROBOT)
    nose = spec.length_m / 2 + spec.axle_offset_m + 0.1
    cv2.line(c.img, c.px(pose[:2]), c.px(to_world(tuple(pose), (nose, 0.0))), (20, 90, 20), 2, cv2.LINE_AA)


def _lighten(bgr: tuple[int, int, int]) -> tuple[int, int, int]:
    return tuple(int(v + (255 - v) * 0.45) for v in bgr)


def _label_point(poly) -> tuple[float, float]:
    """The centroid, or for a non-convex room whose centroid falls outside, its largest convex piece's."""
    cx, cy = pg.centroid(poly)
    if pg.strictly_inside(poly, (cx, cy)):
        return (cx, cy)
    return pg.centroid(max(pg.convex_pieces(poly), key=pg.area))


def save_png(image: np.ndarray, path: str | Path) -> Path:
    """Write an image; raises OSError if OpenCV cannot write the file."""
    p = Path(path)
    if not cv2.imwrite(str(p), image):
        raise OSError(f"could not write image to {p}")
    return p
