"""Step 1 for an ordinary room: the user's moving arms against a background learned from the fixed camera.

The seed's threshold needs a black curtain. In a room with a light or patterned wall and furniture
no grey level separates the user from the background, but the camera does not move and the user
stays seated: a per-pixel median over frames spread through the session is the room as it looks
behind wherever the arms are *not* most of the time. The arms, wherever they are now, differ from
it; the torso and head are part of the median and are not searched anyway (step 3 subtracts them).
This is the seed's own remark carried further — its algorithm "does not rely on equipping the
environment, but only on a binary user segmented image" (§4.5: a motion frame served as that
image); here the binary image is the difference from the learned room.

An arm at rest at the side is part of the median too: no arm pixels leave the torso, and the arm
is reported down (seed-coach §6.2 rule 4). An arm held in one pose for over half the buffer's span
joins the median and is read as down until it moves: the buffer spans ``room_bg_frames`` samples
taken every ``room_bg_every`` frames (31 × 10 frames ≈ 31 s at 10 Hz).
"""
from __future__ import annotations

import cv2
import numpy as np

from skills.activity.segment import repair

__all__ = ["RoomModel", "dark_background", "drop_resting_arms"]


def dark_background(gray: np.ndarray, max_level: float = 60.0, max_spread: float = 30.0) -> bool:
    """Whether the frame's borders are a dark, even backdrop: the seed's curtain setting."""
    from skills.activity.segment import border_levels

    lo, hi = border_levels(gray)
    return lo <= max_level and hi - lo <= max_spread


def drop_resting_arms(region: np.ndarray, body, inward_deg: float = 12.0, outward_deg: float = 16.0,
                      half_width: float = 0.45, outer_width: float = 0.75, below: float = 0.35) -> np.ndarray:
    """The arm region without the wedges where the arms hang at rest beside the torso.

    The background learned from the fixed camera holds the arms where they rest most: hanging at
    the sides (the coach greets with the arms at rest, and users rest between exercises). When an
    arm lifts, the wall seen where it hung differs from that background too, and leaves an arm-shaped
    "ghost" that a search from the shoulder follows down. A wedge from each shoulder, ``inward_deg``
    toward the torso to ``outward_deg`` away from it off the vertical, ``half_width`` F wide beside its
    inner ray and ``outer_width`` F beside its outer one (the face-based shoulder lies at the inner
    end of people's range, 1.1 of 1.1–1.4 F from the midline), starting ``below`` F under the
    shoulder line, is cleared: what lies there is the ghost or
    the arm at rest, and an arm that leaves no pixels outside it is reported down at the side
    (seed-coach §6.2 rule 4) either way. Arms held out or raised leave the wedge within about one
    face width of the shoulder; the room path seeds its search up to ``room_seed_radius`` out.
    """
    out = region.copy()
    h, w = region.shape
    f = body.face_width
    for side_sign, (sx, sy) in ((1.0, body.left_shoulder), (-1.0, body.right_shoulder)):
        top = sy + below * f
        depth = max(h - top, 1.0)
        a_in, a_out = np.radians(inward_deg), np.radians(outward_deg)
        x_in = sx - side_sign * (half_width * f + depth * np.tan(a_in))
        x_out = sx + side_sign * (outer_width * f + depth * np.tan(a_out))
        poly = np.array([[sx - side_sign * half_width * f, top], [sx + side_sign * outer_width * f, top],
                         [x_out, h], [x_in, h]], np.float64)
        cv2.fillConvexPoly(out, np.round(poly).astype(np.int32), 0)
    return out


class RoomModel:
    """Median background of a fixed camera and the foreground mask of a frame against it."""

    def __init__(self, frames: int = 31, every: int = 10, min_diff: float = 14.0, warmup: int = 3) -> None:
        self.frames, self.every, self.min_diff, self.warmup = frames, every, min_diff, warmup
        self._buffer: list[np.ndarray] = []
        self._count = 0
        self.background: np.ndarray | None = None

    def reset(self) -> None:
        self._buffer, self._count, self.background = [], 0, None

    @property
    def ready(self) -> bool:
        return len(self._buffer) >= self.warmup

    def observe(self, small: np.ndarray) -> None:
        """Take every ``every``-th frame into the buffer and recompute the median when it changes."""
        if self.background is not None and self.background.shape != small.shape:
            self.reset()
        take = self._count % self.every == 0
        self._count += 1
        if not take:
            return
        self._buffer = (self._buffer + [small.copy()])[-self.frames:]
        self.background = np.median(np.stack(self._buffer), axis=0).astype(np.uint8) if len(self._buffer) > 1 \
            else self._buffer[0]

    def mask(self, small: np.ndarray, face_width: float) -> np.ndarray | None:
        """Pixels that differ from the room (uint8 0/1), repaired like a silhouette; None before warm-up."""
        if not self.ready:
            return None
        diff = cv2.absdiff(small, self.background)
        diff = cv2.blur(diff, (3, 3))
        # the typical difference is sensor noise and JPEG (most of the frame is the room)
        t = max(self.min_diff, 4.0 * float(np.median(diff)))
        _, m = cv2.threshold(diff, int(t), 1, cv2.THRESH_BINARY)
        return repair(m, int(round(0.2 * face_width)) | 1, 3)
