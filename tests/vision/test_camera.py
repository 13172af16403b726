"""The coach's camera renderer (world2d.camera): geometry, determinism, a face Haar can find."""
from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from bus_schemas.perception import ArmAngles
from world2d.camera import (FOREARM, SHOULDER_HALF_WIDTH, UPPER_ARM, CameraError, CameraSettings, UserAppearance,
                            UserCamera, arm_geometry, pose_is_clear, render_empty, render_user)


def test_out_and_up_arms_put_hands_where_the_angles_say():
    app = UserAppearance(face_width_px=40.0, center_x=320.0, shoulder_y=250.0)
    f = 40.0
    reach = (UPPER_ARM + FOREARM) * f
    left_out = arm_geometry(ArmAngles(90.0, 0.0), "left", app)
    assert left_out.shoulder == pytest.approx((320.0 + SHOULDER_HALF_WIDTH * f, 250.0))
    # the user's left arm appears on the image right
    assert left_out.hand == pytest.approx((left_out.shoulder[0] + reach, 250.0))
    right_up = arm_geometry(ArmAngles(180.0, 0.0), "right", app)
    assert right_up.hand == pytest.approx((320.0 - SHOULDER_HALF_WIDTH * f, 250.0 - reach))
    goal = arm_geometry(ArmAngles(90.0, 90.0), "right", app)  # goalpost: forearm straight up
    assert goal.elbow == pytest.approx((goal.shoulder[0] - UPPER_ARM * f, 250.0))
    assert goal.hand == pytest.approx((goal.elbow[0], 250.0 - FOREARM * f))


@pytest.mark.parametrize("left,right", [((90, 0), (135, 0)), ((0, 0), (45, 0)), ((90, 90), (150, 60)),
                                        ((180, 0), (30, 100))])
def test_rendered_hands_are_bright_skin_on_the_dark_curtain(render, left, right):
    frame = render(left, right, settings=CameraSettings(noise_sigma=0.0))
    img = frame.image
    for geo in (frame.truth.left, frame.truth.right):
        hx, hy = (round(v) for v in geo.hand)
        if 0 <= hy < img.shape[0]:
            assert img[hy, hx] > 150  # skin 190 under gain 1
        ex, ey = (round(v) for v in geo.elbow)
        assert img[ey, ex] > 150  # sleeve
    # far beyond the reach of either arm is curtain
    assert img[5, 5] < 40 and img[470, 630] < 40


def test_same_seed_same_frame_and_noise_differs_between_seeds(render):
    a = render((90, 0), (90, 0), seed=1).image
    b = render((90, 0), (90, 0), seed=1).image
    c = render((90, 0), (90, 0), seed=2).image
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert np.abs(a.astype(int) - c.astype(int)).mean() < 10  # only noise (and curtain folds) differ


def test_camera_draws_fresh_noise_each_frame_but_is_reproducible():
    first = [UserCamera(seed=5).render(ArmAngles(0, 0), ArmAngles(0, 0)).image for _ in range(2)]
    cam = UserCamera(seed=5)
    seq = [cam.render(ArmAngles(0, 0), ArmAngles(0, 0)).image for _ in range(2)]
    assert np.array_equal(first[0], seq[0]) and not np.array_equal(seq[0], seq[1])
    assert cam.render(ArmAngles(0, 0), ArmAngles(0, 0), present=False).truth is None


@pytest.mark.parametrize("face_width", [38.0, 44.0, 50.0])
@pytest.mark.parametrize("gain,noise", [(0.5, 15.0), (1.0, 6.0), (1.3, 15.0)])
def test_real_haar_cascade_finds_the_drawn_face(cascade, render, face_width, gain, noise):
    app = UserAppearance(face_width_px=face_width, shoulder_y=5.45 * face_width)
    frame = render((90, 0), (135, 0), seed=3, appearance=app, settings=CameraSettings(gain=gain, noise_sigma=noise))
    half = cv2.resize(frame.image, None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)  # as the pipeline does
    faces = cascade.detectMultiScale(half, 1.1, 3, minSize=(20, 20))
    assert len(faces) == 1
    x, y, w, h = faces[0] * 2
    fx, fy, fw, fh = frame.truth.face_box
    assert abs((x + w / 2) - (fx + fw / 2)) < 0.15 * fw and abs((y + h / 2) - (fy + fh / 2)) < 0.2 * fh
    # the cascade's box is 1.2–1.65 face widths: it grows in 1.1× scale steps, so the noise sample
    # moves it by a step or two (over 30 seeds: 1.23–1.63 at widths 38–50 px)
    assert 1.2 < w / fw < 1.65


def test_no_face_on_the_empty_curtain(cascade):
    frame = render_empty(CameraSettings(noise_sigma=15.0), np.random.default_rng(0))
    assert frame.truth is None
    assert len(cascade.detectMultiScale(frame.image, 1.1, 3)) == 0


def test_composited_face_patch_replaces_the_drawn_face(cascade, render):
    # a real photo would be pasted the same way; here the patch is a flipped, brightened drawn face
    base = render((90, 0), (90, 0), settings=CameraSettings(noise_sigma=0.0))
    x, y, w, h = base.truth.face_box
    patch = np.clip(base.image[y:y + h, x:x + w].astype(int) + 20, 0, 255).astype(np.uint8)[:, ::-1]
    app = UserAppearance(face_patch=patch)
    frame = render((90, 0), (90, 0), appearance=app, settings=CameraSettings(noise_sigma=0.0, blur_sigma_px=0.0))
    region = frame.image[y + 5:y + h - 5, x + 5:x + w - 5].astype(int)
    assert abs(region.mean() - patch[5:-5, 5:-5].mean()) < 12
    assert len(cascade.detectMultiScale(frame.image, 1.1, 3, minSize=(20, 20))) == 1


def test_pose_is_clear_rejects_forearms_over_the_face_or_chest():
    app = UserAppearance()
    assert pose_is_clear(ArmAngles(90, 0), ArmAngles(135, 0), app)
    assert not pose_is_clear(ArmAngles(100, 150), ArmAngles(90, 0), app)  # hand over the face
    assert not pose_is_clear(ArmAngles(30, -110), ArmAngles(90, 0), app)  # forearm across the chest


@pytest.mark.parametrize("kwargs", [dict(face_width_px=5.0), dict(build=3.0), dict(skin=300.0), dict(arm_length=2.0),
                                    dict(face_patch=np.zeros((3, 3), np.uint8))])
def test_bad_appearance_is_rejected_with_a_message(kwargs):
    with pytest.raises(CameraError, match=next(iter(kwargs)).split("_")[0]):
        UserAppearance(**kwargs)


def test_bad_settings_and_angles_are_rejected():
    with pytest.raises(CameraError, match="gain"):
        CameraSettings(gain=0.0)
    with pytest.raises(CameraError, match="finite"):
        render_user(ArmAngles(math.nan, 0.0), ArmAngles(0.0, 0.0))
    with pytest.raises(CameraError, match="side"):
        arm_geometry(ArmAngles(0, 0), "middle", UserAppearance())


def test_frame_is_640x480_uint8_grayscale(render):
    img = render((0, 0), (0, 0)).image
    assert img.shape == (480, 640) and img.dtype == np.uint8
    assert cv2.mean(img)[0] < 80  # mostly curtain


def test_seeded_camera_repeats_its_frames_and_seeds_differ():
    from world2d.camera import UserCamera as Cam

    first, again, other = Cam(seed=3), Cam(seed=3), Cam(seed=4)
    for present in (True, True, False, True):
        a = first.render(ArmAngles(90, 0), ArmAngles(45, 30), present=present).image
        b = again.render(ArmAngles(90, 0), ArmAngles(45, 30), present=present).image
        c = other.render(ArmAngles(90, 0), ArmAngles(45, 30), present=present).image
        assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_sensor_noise_has_the_set_sigma_and_is_fresh_every_frame():
    import world2d.camera as cam

    settings = CameraSettings(backdrop=100.0, blur_sigma_px=0.0, noise_sigma=6.0)
    rng = np.random.default_rng(5)
    clean = cam._backdrop(settings, np.random.default_rng(0)).astype(np.float64)
    noises = []
    for _ in range(3):
        canvas = cam._backdrop(settings, np.random.default_rng(0))  # same curtain, fresh noise
        noises.append(cam._finish(canvas, settings, rng).astype(np.float64) - clean)
    for n in noises:
        assert abs(n.mean()) < 0.1 and abs(n.std() - 6.0) < 0.15
        # neighbouring pixels independent: no spatial correlation in one frame
        assert abs(np.corrcoef(n[:, :-1].ravel(), n[:, 1:].ravel())[0, 1]) < 0.02
    # consecutive frames do not repeat one noise pattern
    assert abs(np.corrcoef(noises[0].ravel(), noises[1].ravel())[0, 1]) < 0.02
