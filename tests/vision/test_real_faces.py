"""The arm-pose recogniser on real photographed faces (scikit-image's bundled photos on our own body drawing).

Each test names one behaviour and checks it on a handful of generated frames; the accuracy figures
live in ``hearth bench vision``.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("skimage")

from agents.tools.bench.vision_set import one_session  # noqa: E402
from skills.activity import ArmPoseConfig, ArmPoseEstimator, nearest_pose  # noqa: E402
from skills.activity.arms import fit_arm  # noqa: E402
from skills.activity.body import body_from_face  # noqa: E402


def _centred(box, truth, tol=0.3) -> bool:
    x, y, w, h = truth
    return abs(box[0] + box[2] / 2 - x - w / 2) < tol * w and abs(box[1] + box[3] / 2 - y - h / 2) < tol * w


def _right_arms(est, frames) -> tuple[int, int]:
    right = total = 0
    for fr in frames:
        res = est.process(fr.image)
        for side, truth in (("left", fr.left), ("right", fr.right)):
            e = res.arm(side)
            right += nearest_pose(e.angles if e else None) == nearest_pose(truth)
            total += 1
    return right, total


def test_a_35_px_face_is_found_on_the_first_frame(cascade):
    session = one_session("lfw-03", "curtain", face_px=35.0, frames=1, seed=3)
    fr = session.frames[0]
    est = ArmPoseEstimator(ArmPoseConfig(vision="seed"), cascade=cascade)
    res = est.process(fr.image)
    assert res.face_detected and res.face is not None
    assert _centred(res.face, fr.face_box)


def test_the_face_is_reacquired_after_the_user_moves(cascade):
    here = one_session("lfw-10", "curtain", face_px=42.0, frames=2, seed=1, cx=250.0, rest_frames=0)
    there = one_session("lfw-10", "curtain", face_px=42.0, frames=6, seed=1, cx=400.0, rest_frames=0)
    est = ArmPoseEstimator(ArmPoseConfig(vision="seed"), cascade=cascade)
    for fr in here.frames:
        est.process(fr.image)
    assert _centred(est.faces.last, here.frames[0].face_box)
    found_at = None
    for i, fr in enumerate(there.frames):
        est.process(fr.image)
        if est.faces.last is not None and _centred(est.faces.last, fr.face_box):
            found_at = i
            break
    assert found_at is not None and found_at <= est.config.roi_misses_before_full


def test_no_angle_is_ever_nan_even_on_frames_without_a_body(cascade):
    rng = np.random.default_rng(0)
    est = ArmPoseEstimator(ArmPoseConfig(vision="seed"), cascade=cascade)
    session = one_session("lfw-20", "curtain", face_px=45.0, frames=3, seed=2)
    frames = [fr.image for fr in session.frames]
    frames += [rng.integers(0, 256, (480, 640), dtype=np.uint8), np.zeros((480, 640), np.uint8)]
    blank = session.frames[0].image.copy()
    x, y, w, h = session.frames[0].face_box
    blank[y + h + 2:] = 0  # the face, and nothing below it
    frames.append(blank)
    for img in frames:
        res = est.process(img)
        for side in ("left", "right"):
            e = res.arm(side)
            if e is not None:
                assert math.isfinite(e.angles.shoulder_deg) and math.isfinite(e.angles.elbow_deg)


@pytest.mark.parametrize("pixels", [[], [(0, 0)], [(5, 3), (6, 3)]])
def test_fit_arm_on_an_almost_empty_region_is_not_found_or_finite(pixels):
    cfg = ArmPoseConfig()
    body = body_from_face((140, 60, 40, 40), cfg.body, 240)
    region = np.zeros((240, 320), np.uint8)
    sx, sy = body.left_shoulder
    for dx, dy in pixels:
        region[int(sy) + dy, int(sx) + dx] = 1
    fit = fit_arm(region, body, "left", cfg)
    if fit is not None:
        assert all(math.isfinite(v) for p in (fit.shoulder, fit.elbow, fit.hand) for v in p)


def test_white_shirt_on_dark_skin_keeps_the_hands(cascade):
    session = one_session("lfw-07", "curtain", sleeve="short", shirt="white", face_px=42.0, frames=5, seed=0,
                          skin=70.0)
    right, total = _right_arms(ArmPoseEstimator(ArmPoseConfig(vision="seed"), cascade=cascade), session.frames)
    assert right >= total - 1
    # Otsu's one split of the same frames falls between the white shirt and the dark skin
    otsu, _ = _right_arms(ArmPoseEstimator(ArmPoseConfig(vision="seed", face_threshold=False), cascade=cascade),
                          session.frames)
    assert otsu < right


def test_room_path_reads_arms_in_front_of_a_light_wall(cascade):
    session = one_session("lfw-12", "light_wall", sleeve="long", shirt="dark", face_px=40.0, frames=5, seed=2)
    est = ArmPoseEstimator(ArmPoseConfig(vision="room", room_bg_every=1), cascade=cascade)
    for fr in session.frames[:3]:  # the rest frames: the room is learned
        est.process(fr.image)
    right, total = _right_arms(est, session.frames[3:])
    assert right >= 0.8 * total
    seed, _ = _right_arms(ArmPoseEstimator(ArmPoseConfig(vision="seed"), cascade=cascade), session.frames[3:])
    assert seed < right  # no grey threshold separates a dark shirt from a light wall and a light hand


@pytest.mark.parametrize("background,path", [("curtain", "seed"), ("light_wall", "room"), ("furniture", "room")])
def test_auto_chooses_the_path_from_the_room(cascade, background, path):
    session = one_session("lfw-12", background, face_px=44.0, frames=1, seed=6)
    est = ArmPoseEstimator(ArmPoseConfig(vision="auto"), cascade=cascade)
    est.process(session.frames[0].image)
    assert est.vision == path


def test_dark_sleeves_on_a_large_real_face_resolve_both_arms(cascade):
    # sleeves a little brighter than the curtain, a white shirt and a 70 px face: the threshold must
    # stay below the sleeves (measured beside the shoulders), not only below face and shirt
    session = one_session("lfw-05", "curtain", sleeve="dark", shirt="white", face_px=70.0, frames=5, seed=4)
    right, total = _right_arms(ArmPoseEstimator(ArmPoseConfig(vision="seed"), cascade=cascade), session.frames)
    assert right >= total - 1
