"""Arm-pose recognition (skills.activity, Fasola §4.5) on rendered frames with known angles."""
from __future__ import annotations

import cv2
import msgspec
import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from bus_schemas.perception import ArmAngles, UserArmState
from skills.activity import ARM_POSES, ArmPoseError
from world2d.camera import CameraSettings, UserAppearance, pose_is_clear, render_empty

LIBRARY = list(ARM_POSES.values())
PAIRS = [(LIBRARY[i], LIBRARY[(i * 3 + 2) % len(LIBRARY)]) for i in range(len(LIBRARY))]


@pytest.mark.parametrize("left,right", PAIRS, ids=lambda a: f"{a.shoulder_deg:.0f}/{a.elbow_deg:.0f}")
def test_library_poses_are_recovered_within_a_few_degrees(make_estimator, render, angle_errors, left, right):
    est = make_estimator()
    frame = render((left.shoulder_deg, left.elbow_deg), (right.shoulder_deg, right.elbow_deg), seed=7,
                   settings=CameraSettings(noise_sigma=10.0))
    result = est.process(frame.image)
    assert result.present and result.face_detected
    for err in angle_errors(result, (left.shoulder_deg, left.elbow_deg), (right.shoulder_deg, right.elbow_deg)):
        assert err is not None
        assert err[0] <= 5.0 and err[1] <= 8.0


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
# Regressions. CI (random seed): the straight right arm at 56° read as 74° with a 33° backwards
# bend — fingertip level sets made the straight-arm test fail, then average link lengths (the upper
# arm, cut by the torso box, was too short to fit) turned a 2 % kink into a large bend. The left arm,
# hanging beside the torso with a slight bend, is read within 2°: that pose is clear. The other two
# (found by sweeping) are bent arms whose length-based elbow fell off the silhouette.
@example(ls=0.0, le=11.0, rs=56.0, re=0.0, size=39.0, gain=1.0, seed=0)
@example(ls=65.51186454463323, le=46.59676524631698, rs=123.52408564344844, re=49.63244018256434,
         size=41.23569860486668, gain=1.1266146266627217, seed=999)
@example(ls=82.07092845858526, le=66.92728386807579, rs=25.365667219124933, re=38.96533287513598,
         size=39.53568000336291, gain=0.8122995721890598, seed=544)
@given(ls=st.floats(0, 180), le=st.floats(0, 120), rs=st.floats(0, 180), re=st.floats(0, 120),
       size=st.floats(38, 50), gain=st.floats(0.5, 1.3), seed=st.integers(0, 1000))
def test_random_clear_poses_are_recovered(make_estimator, render, angle_errors, ls, le, rs, re, size, gain, seed):
    app = UserAppearance(face_width_px=size, shoulder_y=5.45 * size)
    if not pose_is_clear(ArmAngles(ls, le), ArmAngles(rs, re), app):
        return
    frame = render((ls, le), (rs, re), seed=seed, appearance=app, settings=CameraSettings(gain=gain, noise_sigma=8.0))
    result = make_estimator().process(frame.image)
    for err in angle_errors(result, (ls, le), (rs, re)):
        assert err is not None
        assert err[0] <= 8.0 and err[1] <= 15.0  # bends under ~12° read as straight


@pytest.mark.parametrize("left,right", [((90, 0), (135, 0)), ((90, 90), (150, 60)), ((0, 0), (45, 0))])
def test_hands_and_elbows_are_found_where_the_arm_angles_put_them(make_estimator, render, left, right):
    frame = render(left, right, seed=2)
    result = make_estimator().process(frame.image)
    f = frame.truth.face_width_px
    for side in ("left", "right"):
        truth, est = getattr(frame.truth, side), result.arm(side)
        assert np.hypot(*np.subtract(est.points.hand, truth.hand)) < 0.25 * f
        assert np.hypot(*np.subtract(est.points.elbow, truth.elbow)) < 0.4 * f
        assert np.hypot(*np.subtract(est.points.shoulder, truth.shoulder)) < 0.3 * f
    # the user's left arm is the one on the image right
    assert result.left.points.hand[0] > result.face[0] > result.right.points.hand[0]


def test_geodesic_hand_beats_the_farthest_pixel_rule_on_a_sharply_bent_arm(make_estimator, render, angle_errors):
    # upper arm out, forearm folded back up: the elbow is farther from the shoulder than the hand
    frame = render((90, 130), (90, 0), seed=4)
    truth = frame.truth.left
    elbow_dist = np.hypot(*np.subtract(truth.elbow, truth.shoulder))
    assert np.hypot(*np.subtract(truth.hand, truth.shoulder)) < elbow_dist
    f = frame.truth.face_width_px
    ours = make_estimator().process(frame.image)
    farthest = make_estimator(hand_rule="farthest", elbow_rule="pixel").process(frame.image)
    extrema = make_estimator(hand_rule="extrema", elbow_rule="pixel").process(frame.image)
    assert np.hypot(*np.subtract(ours.left.points.hand, truth.hand)) < 0.3 * f
    assert np.hypot(*np.subtract(farthest.left.points.hand, truth.elbow)) < 0.5 * f  # it took the elbow
    # the seed's topmost-first extrema rule finds the hand's tip, half a hand from its centre
    assert np.hypot(*np.subtract(extrema.left.points.hand, truth.hand)) < 0.6 * f
    assert angle_errors(ours, (90, 130), (90, 0))[0][1] < 10.0
    assert angle_errors(farthest, (90, 130), (90, 0))[0][1] > 60.0


def test_last_face_is_reused_when_the_face_is_hidden(make_estimator, render, angle_errors):
    est = make_estimator()
    first = est.process(render((90, 0), (135, 0), seed=1).image)
    assert first.face_detected
    frame = render((135, 0), (90, 90), seed=2)
    hidden = frame.image.copy()
    x, y, w, h = frame.truth.face_box
    hidden[y + h // 5:y + h - h // 5, x + 2:x + w - 2] = 200  # a hand-sized blank over the face
    result = est.process(hidden)
    assert result.present and not result.face_detected
    assert result.face == first.face
    for err in angle_errors(result, (135, 0), (90, 90)):
        assert err[0] <= 5.0 and err[1] <= 8.0


def test_face_is_tracked_in_a_region_around_the_last_one(make_estimator, render):
    est = make_estimator()
    boxes = []
    for k, shift in enumerate((0.0, 6.0, 12.0, 18.0)):
        app = UserAppearance(center_x=320.0 + shift)
        boxes.append(est.process(render((90, 0), (90, 0), seed=k, appearance=app).image))
    assert all(r.face_detected for r in boxes)
    assert boxes[-1].face[0] - boxes[0].face[0] == pytest.approx(18, abs=4)
    near = est.faces.detect_near(render((90, 0), (90, 0), appearance=UserAppearance(center_x=338.0)).image,
                                 boxes[-1].face)
    assert near is not None and abs(near[0] - boxes[-1].face[0]) <= 3


def test_nobody_in_front_of_the_camera_is_not_present(make_estimator):
    est = make_estimator()
    result = est.process(render_empty(CameraSettings(noise_sigma=10.0), np.random.default_rng(0)).image)
    assert not result.present and result.left is None and result.right is None and result.face is None
    msg = result.to_message(frame_seq=3)
    assert msg.present is False and msg.frame_seq == 3


def test_a_user_who_leaves_is_no_longer_present(make_estimator, render):
    est = make_estimator()
    assert est.process(render((90, 0), (90, 0)).image).present
    gone = est.process(render_empty(CameraSettings(), np.random.default_rng(1)).image)
    assert not gone.present and est.faces.last is None


@pytest.mark.parametrize("gain", [0.45, 1.9])
def test_otsu_follows_lighting_that_a_fixed_threshold_does_not(make_estimator, render, angle_errors, gain):
    # the experimenter set 75 for normal light: curtain 40, dark shirt 110 at gain 1
    app = UserAppearance(clothing=110.0)
    room = CameraSettings(gain=gain, backdrop=40.0)
    frame = render((135, 0), (90, 90), seed=5, appearance=app, settings=room)
    otsu = make_estimator().process(frame.image)
    fixed = make_estimator(threshold=75).process(frame.image)
    for err in angle_errors(otsu, (135, 0), (90, 90)):
        assert err is not None and err[0] <= 5.0 and err[1] <= 8.0
    assert otsu.threshold is not None and gain * 40 < otsu.threshold < gain * 110
    broken = [e is None or e[0] > 20.0 or e[1] > 25.0 for e in angle_errors(fixed, (135, 0), (90, 90))]
    assert not fixed.present or any(broken)
    normal = make_estimator(threshold=75).process(render((135, 0), (90, 90), seed=5, appearance=app,
                                                         settings=CameraSettings(backdrop=40.0)).image)
    assert all(e is not None and e[0] <= 5.0 for e in angle_errors(normal, (135, 0), (90, 90)))


def test_fixed_threshold_works_when_set_for_the_light(make_estimator, render, angle_errors):
    frame = render((45, 0), (180, 0), seed=6)
    result = make_estimator(threshold=70).process(frame.image)
    assert result.threshold == 70.0
    for err in angle_errors(result, (45, 0), (180, 0)):
        assert err[0] <= 5.0 and err[1] <= 8.0


def test_bgr_frames_are_accepted_and_bad_frames_rejected(make_estimator, render, angle_errors):
    est = make_estimator()
    bgr = cv2.cvtColor(render((90, 0), (90, 0)).image, cv2.COLOR_GRAY2BGR)
    assert all(e[0] <= 5.0 for e in angle_errors(est.process(bgr), (90, 0), (90, 0)))
    with pytest.raises(ArmPoseError, match="uint8"):
        est.process(np.zeros((480, 640), np.float32))
    with pytest.raises(ArmPoseError, match="shape"):
        est.process(np.zeros((480, 640, 2), np.uint8))
    with pytest.raises(ArmPoseError, match="smaller"):
        est.process(np.zeros((20, 20), np.uint8))
    with pytest.raises(ArmPoseError, match="numpy"):
        est.process([[0]])


def test_bad_config_is_rejected_with_a_message(make_estimator):
    with pytest.raises(ArmPoseError, match="threshold"):
        make_estimator(threshold=300)
    with pytest.raises(ArmPoseError, match="hand_rule"):
        make_estimator(hand_rule="nearest")
    with pytest.raises(ArmPoseError, match="not found"):
        make_estimator(cascade="no_such_cascade.xml")


def test_result_becomes_a_bus_message_that_round_trips(make_estimator, render):
    result = make_estimator().process(render((90, 90), (0, 0)).image)
    msg = result.to_message(frame_seq=12)
    assert msg.left == result.left.angles and msg.right_points == result.right.points
    assert msg.face == result.face and msg.face_detected and msg.frame_seq == 12
    decoded = msgspec.msgpack.decode(msgspec.msgpack.encode(msg), type=UserArmState)
    assert decoded.left.shoulder_deg == pytest.approx(msg.left.shoulder_deg)


def test_a_user_who_moves_far_is_found_again_by_a_full_frame_search(make_estimator, render):
    # (a user who moves farther, out of the torso box, counts as gone and is searched for at once)
    est = make_estimator(roi_misses_before_full=4, roi_wide_margin=0.35)  # no wider region: the full search
    first = est.process(render((90, 0), (90, 0)).image)
    moved = UserAppearance(center_x=360.0)  # 40 px: out of the region searched around the last face
    results = [est.process(render((90, 0), (90, 0), seed=k, appearance=moved).image) for k in range(4)]
    assert [r.face_detected for r in results] == [False, False, False, True]
    assert all(r.present for r in results)  # the torso is still mostly where the last face says
    assert results[-1].face[0] - first.face[0] == pytest.approx(40, abs=5)
    after = est.process(render((135, 0), (45, 0), seed=9, appearance=moved).image)
    assert after.face_detected and abs(after.left.angles.shoulder_deg - 135) < 5


def test_motion_variant_reports_absence_after_a_long_loss_of_the_face(make_estimator, render):
    est = make_estimator(segmentation="motion", absent_after_misses=3)
    assert est.process(render((90, 0), (90, 0)).image).present
    empty = [est.process(render_empty(CameraSettings(), np.random.default_rng(k)).image) for k in range(6)]
    assert [r.present for r in empty][:3] == [True, True, True]  # the last face is reused for a while
    assert not empty[4].present and est.faces.last is None


@pytest.mark.parametrize("build", [1.2, 1.3])
def test_arms_hanging_against_a_broad_torso_read_as_down(make_estimator, render, build):
    from skills.activity import nearest_pose

    app = UserAppearance(face_width_px=48.0, build=build, shoulder_y=5.45 * 48.0)
    for seed in range(3):
        result = make_estimator().process(render((3, 0), (3, 0), seed=seed, appearance=app).image)
        for arm in (result.left, result.right):
            assert arm.angles.elbow_deg >= -15.0  # an elbow never bends backwards
            assert nearest_pose(arm.angles) == "down"


def test_a_user_who_shifts_is_found_at_once_in_a_wider_region(make_estimator, render):
    est = make_estimator()
    first = est.process(render((90, 0), (90, 0)).image)
    moved = UserAppearance(center_x=360.0)
    result = est.process(render((90, 0), (90, 0), seed=1, appearance=moved).image)
    assert result.face_detected and result.face[0] - first.face[0] == pytest.approx(40, abs=5)
