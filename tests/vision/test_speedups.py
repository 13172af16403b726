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
