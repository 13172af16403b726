"""Faster formulations in skills/activity give exactly the results of the plain ones they replace.

Each reference below is the formulation the code used before it was made faster, kept here so
that the equality can be checked on random inputs (and so that a later change of either shows).
"""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from skills.activity.arms import _geodesic
from skills.activity.bitmask import BitMask
from skills.activity.quantiles import median, percentiles, small_median
from skills.activity.segment import border_levels, patterned


def _diamond(k: int) -> np.ndarray:
    r = np.arange(-k, k + 1)
    return (np.abs(r)[:, None] + np.abs(r)[None, :] <= k).astype(np.uint8)


def geodesic_by_dilation(comp: np.ndarray, seed: np.ndarray, step: int, max_iter: int) -> np.ndarray:
    """The wavefront as iterated OpenCV dilations inside ``comp``, 8 steps per convergence check."""
    kernels = (cv2.getStructuringElement(cv2.MORPH_RECT, (2 * step + 1, 2 * step + 1)), _diamond(step))
    vis = seed
    acc = np.zeros(comp.shape, np.uint8)
    last = cv2.countNonZero(vis)
    n = 0
    while n < max_iter:
        for _ in range(8):
            vis = cv2.bitwise_and(cv2.dilate(vis, kernels[n & 1]), comp)
            acc = cv2.add(acc, vis)
            n += 1
        count = cv2.countNonZero(vis)
        if count == last:
            break
        last = count
    dist = n - acc.astype(np.int32)
    dist[vis == 0] = -1
    return dist


def _random_case(rng: np.random.Generator):
    h, w = (int(v) for v in rng.integers(1, 70, 2))
    comp = (rng.random((h, w)) < rng.uniform(0.3, 1.0)).astype(np.uint8)
    if rng.random() < 0.5:  # blobs and corridors, like an arm's silhouette, as well as speckle
        comp = cv2.morphologyEx(comp, cv2.MORPH_OPEN, np.ones((2, 2), np.uint8))
    seed = (rng.random((h, w)) < rng.uniform(0.0, 0.05)).astype(np.uint8)
    if rng.random() < 0.7:
        seed &= comp  # as fit_arm hands it over; otherwise some seed pixels lie outside the arm
    return comp, seed, int(rng.integers(1, 4)), int(rng.integers(0, 70))


def test_geodesic_equals_iterated_dilation_on_random_masks():
    rng = np.random.default_rng(20141)
    for _ in range(400):
        comp, seed, step, max_iter = _random_case(rng)
        got, want = _geodesic(comp, seed, step, max_iter), geodesic_by_dilation(comp, seed, step, max_iter)
        assert got.dtype == want.dtype == np.int32
        np.testing.assert_array_equal(got, want, err_msg=f"{comp.shape} step {step} max_iter {max_iter}")


def test_geodesic_equals_iterated_dilation_on_a_long_bent_arm():
    comp = np.zeros((120, 90), np.uint8)
    cv2.line(comp, (10, 10), (70, 60), 1, 9)
    cv2.line(comp, (70, 60), (20, 110), 1, 7)
    seed = np.zeros_like(comp)
    seed[8:13, 8:13] = comp[8:13, 8:13]
    for step in (1, 2, 3):
        for max_iter in (16, 40, 240):  # cut off early, and run to the end of the arm
            np.testing.assert_array_equal(_geodesic(comp, seed, step, max_iter),
                                          geodesic_by_dilation(comp, seed, step, max_iter))


@pytest.mark.parametrize("radius", [1, 2, 3])
def test_bitmask_dilations_equal_opencv(radius):
    rng = np.random.default_rng(radius)
    for _ in range(50):
        h, w = (int(v) for v in rng.integers(1, 40, 2))
        mask = (rng.random((h, w)) < 0.1).astype(np.uint8)
        bits = BitMask((h, w), radius)
        square = cv2.dilate(mask, cv2.getStructuringElement(cv2.MORPH_RECT, (2 * radius + 1,) * 2),
                            borderType=cv2.BORDER_CONSTANT, borderValue=0)
        diamond = cv2.dilate(mask, _diamond(radius), borderType=cv2.BORDER_CONSTANT, borderValue=0)
        np.testing.assert_array_equal(bits.unpack(bits.dilate_square(bits.pack(mask), radius)), square)
        np.testing.assert_array_equal(bits.unpack(bits.dilate_diamond(bits.pack(mask), radius)), diamond)
        np.testing.assert_array_equal(bits.unpack(bits.pack(mask)), mask)


def _random_regions(rng: np.random.Generator, count: int):
    """uint8 regions of many sizes and shapes of histogram, some of them views into a larger frame."""
    for i in range(count):
        h, w = (int(v) for v in rng.integers(1, 60, 2))
        kind = i % 4
        if kind == 0:
            img = rng.integers(0, 256, (h, w), dtype=np.uint8)
        elif kind == 1:  # a few distinct levels: many ties
            img = rng.choice(np.array([0, 17, 18, 200, 255], np.uint8), (h, w))
        elif kind == 2:
            img = np.clip(rng.normal(120, 30, (h, w)), 0, 255).astype(np.uint8)
        else:
            frame = rng.integers(0, 256, (h + 10, w + 10), dtype=np.uint8)
            img = frame[3:3 + h, 5:5 + w]
        yield img


def test_histogram_percentiles_equal_numpy():
    rng = np.random.default_rng(7)
    for img in _random_regions(rng, 400):
        qs = (20, 50, 80, 90) + tuple(float(q) for q in rng.uniform(0, 100, 3)) + (0, 100)
        assert percentiles(img, qs) == [float(v) for v in np.percentile(img, qs)]
        assert median(img) == float(np.median(img))


def test_histogram_percentiles_of_strided_views_and_1d_arrays_equal_numpy():
    rng = np.random.default_rng(11)
    g = rng.integers(0, 256, (97, 131), dtype=np.uint8)
    for a in (g[::2, ::2], g[:30:2, -9::2], g.ravel()[:1001], g[5:40, 3:9].ravel(), g[:, 7], g[3:4, 5:6]):
        assert percentiles(a, (20, 50, 90)) == [float(v) for v in np.percentile(a, (20, 50, 90))], a.shape
        assert median(a) == float(np.median(a))


def test_histogram_percentiles_of_several_regions_equal_numpy_on_their_concatenation():
    rng = np.random.default_rng(8)
    regions = list(_random_regions(rng, 30))
    for i in range(0, 30, 3):
        parts = regions[i:i + 3]
        joined = np.concatenate([p.ravel() for p in parts])
        assert percentiles(parts, (50, 90)) == [float(v) for v in np.percentile(joined, (50, 90))]


def test_small_median_equals_numpy():
    rng = np.random.default_rng(9)
    for n in range(1, 8):
        for _ in range(50):
            values = [int(v) for v in rng.integers(0, 640, n)]
            assert small_median(values) == float(np.median(np.asarray(values, float)))


def test_region_statistics_equal_their_numpy_formulations():
    rng = np.random.default_rng(10)
    for img in _random_regions(rng, 60):
        gray = cv2.resize(img, (160, 120), interpolation=cv2.INTER_NEAREST)
        h, w = gray.shape
        bh, bw = int(0.06 * h), int(0.06 * w)
        levels = np.array([np.percentile(strip, (50, 90)) for strip in
                           (gray[:bh:2, ::2], gray[:int(0.75 * h):2, :bw:2], gray[:int(0.75 * h):2, -bw::2])])
        assert border_levels(gray) == tuple(float(v) for v in np.median(levels, axis=0))
        lo, hi = np.percentile(gray[40:90, 50:110], (20, 80))
        assert patterned(gray, (50, 40, 110, 90), spread=30.0) == (float(hi - lo) > 30.0)


def test_a_camera_reusing_its_buffers_renders_the_frames_a_fresh_render_does():
    """UserCamera keeps canvas and blur buffers (and may render into ``out``): same bytes as
    render_user/render_empty with fresh arrays, and frames already returned stay as they were."""
    from bus_schemas.perception import ArmAngles
    from world2d.camera import CameraSettings, UserCamera, render_empty, render_user

    poses = [(ArmAngles(90, 0), ArmAngles(45, 0), True), (ArmAngles(150, 60), ArmAngles(90, 90), True),
             (ArmAngles(0, 0), ArmAngles(0, 0), False), (ArmAngles(180, 0), ArmAngles(135, 10), True)]
    for settings in (CameraSettings(), CameraSettings(gain=0.7, gain_gradient=0.2, noise_sigma=12.0)):
        cam = UserCamera(settings=settings, seed=5)
        rng = np.random.default_rng(5)
        out = np.empty((settings.height, settings.width), np.uint8)
        kept, copies = [], []
        for i, (left, right, present) in enumerate(poses * 2):
            frame = cam.render(left, right, present=present, out=out if i % 2 else None)
            want = render_user(left, right, settings=settings, rng=rng).image if present else \
                render_empty(settings, rng).image
            np.testing.assert_array_equal(frame.image, want)
            if i % 2 == 0:
                kept.append(frame.image)
                copies.append(frame.image.copy())
        for image, copy in zip(kept, copies):
            np.testing.assert_array_equal(image, copy)
