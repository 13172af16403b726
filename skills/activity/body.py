"""Step 2 (second half) of Fasola §4.5: body landmarks estimated from the face's size and position.

"With these values, an estimate for the shoulder positions on both sides of the body is made."
The head and torso boxes are the seed's green and blue boxes that step 3 subtracts; the ratios live
in ``BodyRatios`` (units of the face width F).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from skills.activity.config import BodyRatios

__all__ = ["BodyFrame", "body_from_face", "torso_from_mask"]


@dataclass(frozen=True)
class BodyFrame:
    """Landmarks in image pixels (x right, y down); "left" is the user's left = image right."""

    face_width: float  # F, px
    centre_x: float  # body midline
    face_centre_y: float
    shoulder_y: float
    chest_y: float
    left_shoulder: tuple[float, float]
    right_shoulder: tuple[float, float]
    head_box: tuple[float, float, float, float]  # x0, y0, x1, y1 (excluded from the arm search)
    torso_box: tuple[float, float, float, float]  # x0, y0, x1, y1 (y1 = frame bottom)

    def scaled(self, s: float) -> BodyFrame:
        """The same landmarks in an image resized by ``s``."""
        def pt(p):
            return (p[0] * s, p[1] * s)

        def box(b):
            return tuple(v * s for v in b)

        return BodyFrame(self.face_width * s, self.centre_x * s, self.face_centre_y * s, self.shoulder_y * s,
                         self.chest_y * s, pt(self.left_shoulder), pt(self.right_shoulder), box(self.head_box),
                         box(self.torso_box))

    def shoulder(self, side: str) -> tuple[float, float]:
        return self.left_shoulder if side == "left" else self.right_shoulder


def body_from_face(face: tuple[int, int, int, int], ratios: BodyRatios, frame_height: float) -> BodyFrame:
    """Shoulders, chest line, head and torso boxes from a detector box (x, y, w, h)."""
    x, y, w, h = face
    f = w / ratios.box_per_face
    cx = x + w / 2.0
    cy = y + h / 2.0 - ratios.box_centre_dy * f
    sy = cy + ratios.shoulder_dy * f
    head_top = cy - ratios.head_top * f  # above the hair line
    head = (cx - ratios.head_half * f, head_top, cx + ratios.head_half * f, sy - 0.3 * f)
    torso = (cx - ratios.torso_half * f, sy - 0.3 * f, cx + ratios.torso_half * f, float(frame_height))
    return BodyFrame(face_width=f, centre_x=cx, face_centre_y=cy, shoulder_y=sy, chest_y=sy + ratios.chest_dy * f,
                     left_shoulder=(cx + ratios.shoulder_dx * f, sy), right_shoulder=(cx - ratios.shoulder_dx * f, sy),
                     head_box=head, torso_box=torso)



def torso_from_mask(mask: np.ndarray, body: BodyFrame, lo: float = 0.6, hi: float = 1.5) -> BodyFrame:
    """The torso box widened or narrowed to the silhouette's own flanks, each side on its own.

    People's chests differ (and the anthropometric mean is only a mean): the box must cover the
    torso, or its flanks stay in the arm search and lead the hand search down to the frame's bottom.
    Measured in the rows just below the armpits (0.8–1.6 F under the shoulder line), where an arm
    held out or up is not: the run of body pixels through the midline, median edge over the rows,
    clamped to ``lo``–``hi`` F. An arm hanging against the torso joins that run and is removed with
    it; the arm is then reported down at the side.
    """
    f = body.face_width
    h, w = mask.shape
    y0, y1 = int(body.shoulder_y + 0.8 * f), int(body.shoulder_y + 1.6 * f)
    y0, y1 = max(0, y0), min(h, y1)
    cx = int(round(body.centre_x))
    if y1 <= y0 or not 0 <= cx < w:
        return body
    rows = mask[y0:y1] > 0
    lefts, rights = [], []
    for r in rows:
        if not r[cx]:
            continue
        gaps_r = np.flatnonzero(~r[cx:])
        gaps_l = np.flatnonzero(~r[:cx][::-1])
        rights.append(gaps_r[0] if len(gaps_r) else w - cx)
        lefts.append(gaps_l[0] if len(gaps_l) else cx)
    if len(rights) < 0.5 * len(rows):
        return body
    r_half = min(max(float(np.median(rights)) + 0.05 * f, lo * f), hi * f)
    l_half = min(max(float(np.median(lefts)) + 0.05 * f, lo * f), hi * f)
    x0, ty0, x1, ty1 = body.torso_box
    return replace(body, torso_box=(body.centre_x - l_half, ty0, body.centre_x + r_half, ty1))
