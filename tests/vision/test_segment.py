"""Step 1's threshold from the user's own grey levels (``skills.activity.segment``), on constructed frames.

A frame here is a dark curtain with a face patch, a shirt box and a sleeve beside one shoulder,
so each test controls exactly the grey levels the threshold must fall between.
"""
from __future__ import annotations

import numpy as np

from skills.activity.segment import body_threshold, sleeve_level

CURTAIN = 25  # mean grey of the curtain; its folds reach CURTAIN + FOLD
FOLD = 12
FACE_BOX = (300, 100, 40, 40)  # x, y, w, h
CHEST = (300, 180, 340, 230)  # x0, y0, x1, y1
SHOULDER = (364.0, 170.0)


def _frame(face=150, shirt=(200, 200), sleeve=None) -> np.ndarray:
    folds = CURTAIN + FOLD * np.sin(np.arange(640) / 10.0)  # a hanging curtain's vertical folds
    img = np.broadcast_to(np.round(folds).astype(np.uint8), (480, 640)).copy()
    x, y, w, h = FACE_BOX
    img[y:y + h, x:x + w] = face
    x0, y0, x1, y1 = CHEST
    img[160:480, 290:350] = shirt[0]
    img[y0:y1:8, 290:350] = shirt[1]  # every eighth row a stripe of the second level
    img[y0 + 1:y1:8, 290:350] = shirt[1]
    if sleeve is not None:  # the upper arm held out from the shoulder
        img[160:180, 350:460] = sleeve
    return img


def test_the_sleeve_beside_the_shoulder_is_measured():
    level = sleeve_level(_frame(sleeve=55), SHOULDER, 40.0, 1.0, floor=CURTAIN + FOLD + 6)
    assert level is not None and abs(level - 55) <= 2


def test_no_sleeve_beside_the_shoulder_measures_nothing():
    assert sleeve_level(_frame(), SHOULDER, 40.0, 1.0, floor=CURTAIN + FOLD + 6) is None


def test_a_dark_sleeve_keeps_the_threshold_below_it():
    img = _frame(sleeve=45)
    t = body_threshold(img, FACE_BOX, CHEST, sleeves=((SHOULDER, 40.0, 1.0),))
    assert t is not None and CURTAIN + FOLD < t < 45
    # without the sleeve measured, the threshold only has to stay below face and shirt
    assert body_threshold(img, FACE_BOX, CHEST) > t


def test_stripes_as_dark_as_the_curtain_do_not_disable_the_threshold():
    # the stripes cover over a fifth of the chest box, so its 20th percentile is the curtain's level:
    # no threshold separates them, and the rest of the user still sets one
    img = _frame(shirt=(210, CURTAIN), sleeve=60)
    t = body_threshold(img, FACE_BOX, CHEST, sleeves=((SHOULDER, 40.0, 1.0),))
    assert t is not None and CURTAIN + FOLD < t < 60


def test_a_user_no_brighter_than_the_curtain_gives_no_threshold():
    assert body_threshold(_frame(face=CURTAIN, shirt=(CURTAIN, CURTAIN)), FACE_BOX, CHEST) is None


def test_the_face_inside_a_face_and_hair_box_is_picked():
    from skills.activity.face import _pick_face

    # the frontal cascade on one LFW face: a box on face, hair and neck, and the face itself
    faces = np.array([[293, 118, 92, 92], [314, 176, 40, 40]])
    assert _pick_face(faces).tolist() == [314, 176, 40, 40]


def test_an_arm_along_a_side_border_does_not_lift_the_curtain_level():
    from skills.activity.segment import border_levels

    img = _frame()
    img[20:360, 0:40] = 200  # an arm raised beside a close user, along the frame's left edge
    lo, hi = border_levels(img)
    assert hi < CURTAIN + FOLD + 2
    t = body_threshold(img, FACE_BOX, CHEST)
    assert t is not None and t < 150  # between the curtain and the face, not above the face
