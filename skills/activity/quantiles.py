"""Percentiles and medians of 8-bit image regions from their histograms.

``np.percentile`` and ``np.median`` copy and partition the pixels and spend ≈ 30–40 µs in Python
per call, several times a frame. A 256-bin histogram (``cv2.calcHist`` reads a region in place)
gives the same order statistics, and the same linear interpolation between them gives the same
float: ``percentiles(img, qs) == list(np.percentile(img, qs))`` exactly (tests/vision/test_speedups.py).
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import cv2
import numpy as np

__all__ = ["median", "percentiles", "small_median"]


def _cumulative(images: Iterable[np.ndarray]) -> np.ndarray:
    counts = sum(cv2.calcHist([img], [0], None, [256], [0, 256])[:, 0] for img in images)
    return np.cumsum(counts.astype(np.int64))  # float32 counts are exact below 2**24 pixels


def _kth(cum: np.ndarray, k: int) -> int:
    """The k-th smallest value (0-based) of the histogrammed pixels."""
    return int(np.searchsorted(cum, k, side="right"))


def percentiles(img: np.ndarray | Sequence[np.ndarray], qs: Sequence[float]) -> list[float]:
    """``np.percentile`` (linear method) of the pixels of one uint8 image or of several together."""
    cum = _cumulative([img] if isinstance(img, np.ndarray) else img)
    n = int(cum[-1])
    if n == 0:
        raise ValueError("percentiles of an empty region")
    out = []
    for q in qs:
        index = (n - 1) * (q / 100)  # numpy's virtual index for the linear method
        lo = math.floor(index)
        if index >= n - 1:
            out.append(float(_kth(cum, n - 1)))
            continue
        a, b = _kth(cum, lo), _kth(cum, lo + 1)
        t = index - lo
        # numpy's _lerp: from the nearer end, so that t = 0 and t = 1 give a and b exactly
        out.append(a + (b - a) * t if t < 0.5 else b - (b - a) * (1 - t))
    return out


def median(img: np.ndarray) -> float:
    """``np.median`` of a uint8 image's pixels."""
    cum = _cumulative([img])
    n = int(cum[-1])
    if n == 0:
        raise ValueError("median of an empty region")
    if n % 2:
        return float(_kth(cum, n // 2))
    return (_kth(cum, n // 2 - 1) + _kth(cum, n // 2)) / 2


def small_median(values: Sequence[float]) -> float:
    """``np.median`` of a few numbers (a handful of face boxes' coordinates), without numpy."""
    s = sorted(values)
    n = len(s)
    if n == 0:
        raise ValueError("median of nothing")
    return float(s[n // 2]) if n % 2 else (s[n // 2 - 1] + s[n // 2]) / 2
