"""Step 1 of Fasola §4.5: the segmented (binary) image of the user.

"The original grayscale camera frame is converted into a black/white image by applying a single
threshold over the image." The threshold is the experimenter's (``threshold=int``) or, our
addition for a newcomer, Otsu's choice on each frame. A 3×3 opening (not in the seed) removes the
isolated pixels sensor noise leaves; without it noise σ 12 broke 78 % of frames (vision-facts.md).
The motion variant (seed §4.5, last paragraph) thresholds the difference of consecutive frames.
"""
from __future__ import annotations

import cv2
import numpy as np

__all__ = ["body_threshold", "fill_holes", "motion_mask", "repair", "sleeve_level", "threshold_mask"]


def _open(mask: np.ndarray, open_px: int) -> np.ndarray:
    if open_px <= 1:
        return mask
    kernel = cv2.getStructuringElement(cv2.MORPH_RECT, (open_px, open_px))
    return cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel)


def threshold_mask(gray: np.ndarray, threshold: int | None, open_px: int = 3,
                   min_contrast: float = 25.0) -> tuple[np.ndarray, float]:
    """Body mask (uint8 0/1) and the threshold used: fixed when given, else Otsu's.

    Otsu always splits the histogram in two, even of an empty curtain; when the two classes' means
    are less than ``min_contrast`` grey levels apart there is no body in view and the mask is empty.
    """
    if threshold is None:
        used, mask = cv2.threshold(gray, 0, 1, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
        bright = cv2.mean(gray, mask)[0]
        dark = cv2.mean(gray, 1 - mask)[0]
        if bright - dark < min_contrast:
            return np.zeros_like(mask), float(used)
    else:
        # "All pixels below the threshold are set to black, and the rest to white."
        used, mask = cv2.threshold(gray, threshold - 1, 1, cv2.THRESH_BINARY)
        used = float(threshold)
    return _open(mask, open_px), float(used)


def motion_mask(gray: np.ndarray, previous: np.ndarray, threshold: int | None) -> np.ndarray:
    """Thresholded frame difference, box-smoothed first: that removes sensor noise but keeps the
    thin bands a moving edge leaves (a 3×3 opening would erase them).

    ``threshold`` None adapts to the sensor: almost every pixel is still, so the mean smoothed
    difference measures the noise; twice it plus 4 grey levels lies ≈ 5 noise deviations out.
    """
    diff = cv2.blur(cv2.absdiff(gray, previous), (3, 3))
    if threshold is None:
        threshold = int(2.0 * cv2.mean(diff)[0] + 4.0)
    _, mask = cv2.threshold(diff, threshold - 1, 1, cv2.THRESH_BINARY)
    return mask


def fill_holes(mask: np.ndarray, fill_px: int) -> np.ndarray:
    """Close the hollow a uniform moving limb leaves between its leading and trailing edges."""
    if fill_px <= 1:
        return mask
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (fill_px, fill_px))
    return cv2.morphologyEx(mask, cv2.MORPH_CLOSE, kernel)


def border_levels(gray: np.ndarray, band: float = 0.06) -> tuple[float, float]:
    """Median and 90th percentile grey of the frame's top, left and right borders: the background.

    The seated user fills the lower middle of the frame; an arm may still reach a border and cover
    much of it (an arm raised beside a close user runs along the side border), so each border is
    measured on its own and the middle of the three is the background: one border covered by an
    arm does not lift the curtain's level to the arm's.
    """
    h, w = gray.shape
    bh, bw = max(2, int(band * h)), max(2, int(band * w))
    # every second row and column: as good a measure of a background, a quarter of the cost
    levels = np.array([np.percentile(strip, (50, 90)) for strip in
                       (gray[:bh:2, ::2], gray[:int(0.75 * h):2, :bw:2], gray[:int(0.75 * h):2, -bw::2])])
    lo, hi = np.median(levels, axis=0)
    return float(lo), float(hi)


def sleeve_level(gray: np.ndarray, shoulder, face_width: float, side_sign: float, floor: float) -> float | None:
    """Grey level of the upper arm just outside one shoulder (a sleeve, or the bare arm), or None.

    Every arm pose passes through the shoulder, so a half-ring around the shoulder point (0.35–0.7 F,
    on the side away from the torso) always holds a piece of the upper arm, with the curtain around
    it; the deltoid cap inside 0.35 F is shirt, not sleeve. Otsu's split of the ring's pixels
    separates the two; the arm is the brighter class, measured by its median. None when the brighter
    class is not above ``floor`` (no arm there, or an arm as dark as the curtain).
    """
    h, w = gray.shape
    sx, sy = shoulder
    r0, r1 = 0.35 * face_width, 0.7 * face_width
    x0, x1 = int(max(0, sx - r1)), int(min(w, sx + r1 + 1))
    y0, y1 = int(max(0, sy - r1)), int(min(h, sy + r1 + 1))
    if x1 - x0 < 2 or y1 - y0 < 2:
        return None
    yy, xx = np.ogrid[y0:y1, x0:x1]
    d2 = (xx - sx) ** 2 + (yy - sy) ** 2
    ring = (d2 >= r0 * r0) & (d2 <= r1 * r1) & (side_sign * (xx - sx) >= 0)
    pixels = gray[y0:y1, x0:x1][ring]
    if pixels.size < 8:
        return None
    split, _ = cv2.threshold(pixels.reshape(1, -1), 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
    arm = pixels[pixels > split]
    if arm.size < 4:
        return None
    level = float(np.median(arm))
    return level if level > floor else None


def body_threshold(gray: np.ndarray, face_box, torso_box, min_step: float = 6.0,
                   sleeves: tuple = ()) -> float | None:
    """The experimenter's threshold, set from the frame: just above the curtain, below the user.

    Seed §4.5 step 1: "the threshold is set by the experimenter to appropriately segment out the
    user from the background". An experimenter would put it above the curtain and below everything
    that is the user. We measure both: the curtain on the frame's borders (``border_levels``), the
    user on the face (its skin: median of the box's centre), on the shirt below the chin (its
    darker stripes or checks: the 20th percentile) and on the upper arms beside the shoulders
    (``sleeves``: (shoulder, face width, side sign) per arm, measured by ``sleeve_level``: dark
    sleeves are often the darkest part of the user). Otsu's single split fails exactly where this
    does not: a white shirt on darker skin puts Otsu's threshold between shirt and skin, and hands
    and face vanish. A part no brighter than the curtain (a stripe as dark as it) cannot be
    separated by any threshold and is left to the closing of ``repair``; it does not pull the
    threshold down into the curtain. None when nothing of the user is brighter than the curtain.
    """
    h, w = gray.shape
    x, y, bw, bh = face_box
    fx0, fx1 = int(max(0, x + 0.25 * bw)), int(min(w, x + 0.75 * bw))
    fy0, fy1 = int(max(0, y + 0.3 * bh)), int(min(h, y + 0.8 * bh))
    tx0, ty0, tx1, ty1 = (int(v) for v in torso_box)
    tx0, tx1, ty0, ty1 = max(0, tx0), min(w, tx1), max(0, ty0), min(h, ty1)
    if fx1 <= fx0 or fy1 <= fy0 or tx1 <= tx0 or ty1 <= ty0:
        return None
    bg, bg_hi = border_levels(gray)
    floor = bg_hi + min_step
    shirt = gray[ty0:ty1, tx0:tx1]
    levels = [float(np.median(gray[fy0:fy1, fx0:fx1])), *map(float, np.percentile(shirt, (20, 80)))]
    levels += [lv for lv in (sleeve_level(gray, *arm, floor=floor) for arm in sleeves) if lv is not None]
    above = [lv for lv in levels if lv >= floor]
    if not above:
        return None
    body_lo = min(above)
    # just above the curtain's brighter folds and noise, never past the midpoint to the darkest
    # part of the user we measured
    return bg_hi + min(max(2.0 * (bg_hi - bg), min_step), 0.5 * (body_lo - bg_hi))


def repair(mask: np.ndarray, close_px: int, open_px: int) -> np.ndarray:
    """Close gaps narrower than ``close_px`` (a dark stripe or check across an arm), then open noise away.

    Not in the seed: its users wore plain clothes in front of a black curtain. A striped sleeve
    thresholded between the curtain and the dark stripes keeps every stripe, but blur and noise
    still nick it; the closing rejoins the pieces so the arm stays one component from shoulder to hand.
    """
    if close_px > 1:
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (close_px, close_px))
        mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, kernel)
    return _open(mask, open_px)


def patterned(gray: np.ndarray, box, spread: float = 40.0) -> bool:
    """Whether the shirt in ``box`` is striped or checked: its 20th and 80th grey percentiles far apart.

    Only then is the closing of ``repair`` needed; on a plain shirt it would only bridge the narrow
    gap between a hanging forearm and the torso.
    """
    h, w = gray.shape
    x0, y0, x1, y1 = (int(v) for v in box)
    x0, x1, y0, y1 = max(0, x0), min(w, x1), max(0, y0), min(h, y1)
    if x1 <= x0 or y1 <= y0:
        return False
    lo, hi = np.percentile(gray[y0:y1, x0:x1], (20, 80))
    return float(hi - lo) > spread
