"""The room path forgets the arms' resting place (``skills.activity.room.drop_resting_arms``).

Constructed arm regions: a "ghost" where the arm hung while the background was learned, and the
arm itself, now held out.
"""
from __future__ import annotations

import cv2
import numpy as np

from skills.activity import ArmPoseConfig
from skills.activity.arms import arm_angles, fit_arm
from skills.activity.body import body_from_face
from skills.activity.room import drop_resting_arms

CFG = ArmPoseConfig(vision="room")
BODY = body_from_face((300, 100, 40, 40), CFG.body, 480)
F = BODY.face_width


def _region(ghost: bool, arm_out: bool) -> np.ndarray:
    region = np.zeros((480, 640), np.uint8)
    sx, sy = BODY.left_shoulder
    if ghost:  # the wall where the arm hung: straight down from the shoulder
        cv2.line(region, (int(sx), int(sy + 0.2 * F)), (int(sx), int(sy + 4.5 * F)), 1, int(0.6 * F))
    if arm_out:  # the arm itself, held straight out to the side
        cv2.line(region, (int(sx + 0.3 * F), int(sy)), (int(sx + 4.5 * F), int(sy)), 1, int(0.6 * F))
    return region


def _shoulder_deg(region: np.ndarray) -> float | None:
    fit = fit_arm(region, BODY, "left", CFG, faint_root=CFG.room_seed_radius)
    return None if fit is None else arm_angles(fit.shoulder, fit.elbow, fit.hand, "left").shoulder_deg


def test_the_ghost_of_a_resting_arm_leads_the_search_down_until_dropped():
    region = _region(ghost=True, arm_out=True)
    kept = _shoulder_deg(region)
    dropped = _shoulder_deg(drop_resting_arms(region, BODY))
    assert kept is not None and abs(kept - 90.0) > 20.0  # the ghost is the longer way from the shoulder
    assert dropped is not None and abs(dropped - 90.0) < 10.0


def test_an_arm_held_out_keeps_its_pixels():
    region = _region(ghost=False, arm_out=True)
    dropped = drop_resting_arms(region, BODY)
    assert cv2.countNonZero(dropped) > 0.9 * cv2.countNonZero(region)


def test_an_arm_at_rest_leaves_nothing_and_is_not_found():
    region = _region(ghost=True, arm_out=False)
    dropped = drop_resting_arms(region, BODY)
    assert cv2.countNonZero(dropped) < 0.15 * cv2.countNonZero(region)  # at most a stub under the shoulder
    assert fit_arm(dropped, BODY, "left", CFG, faint_root=CFG.room_seed_radius) is None


def _stub(direction_deg: float, length_f: float) -> np.ndarray:
    """A piece of arm from the left shoulder, ``direction_deg`` off straight down, outward."""
    region = np.zeros((480, 640), np.uint8)
    sx, sy = BODY.left_shoulder
    a = np.radians(direction_deg)
    end = (int(sx + length_f * F * np.sin(a)), int(sy + length_f * F * np.cos(a)))
    cv2.line(region, (int(sx), int(sy)), end, 1, int(0.6 * F))
    return region


def test_a_short_piece_hanging_down_is_no_arm_held_out():
    cfg = ArmPoseConfig(vision="seed")
    assert fit_arm(_stub(5.0, 1.6), BODY, "left", cfg) is None  # the flank of an arm against the torso


def test_a_short_sleeve_held_out_is_still_an_arm():
    cfg = ArmPoseConfig(vision="seed")
    fit = fit_arm(_stub(90.0, 1.6), BODY, "left", cfg)  # a short sleeve, the dark forearm unseen
    assert fit is not None
    assert abs(arm_angles(fit.shoulder, fit.elbow, fit.hand, "left").shoulder_deg - 90.0) < 10.0
