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

from skills.activity.quantiles import median, percentiles

__all__ = ["fill_holes", "motion_mask", "threshold_mask"]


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

    The seated user fills the lower middle of the frame; arms reaching a border cover a small part
    of it, which the percentiles ignore.
    """
    h, w = gray.shape
    bh, bw = max(2, int(band * h)), max(2, int(band * w))
    lo, hi = percentiles([gray[:bh], gray[:int(0.75 * h), :bw], gray[:int(0.75 * h), -bw:]], (50, 90))
    return lo, hi


def body_threshold(gray: np.ndarray, face_box, torso_box, min_step: float = 6.0) -> float | None:
    """The experimenter's threshold, set from the frame: just above the curtain, below the user.

    Seed §4.5 step 1: "the threshold is set by the experimenter to appropriately segment out the
    user from the background". An experimenter would put it above the curtain and below everything
    that is the user. We measure both: the curtain on the frame's borders (``border_levels``), the
    user on the face (its skin: median of the box's centre) and on the shirt below the chin (its
    darker stripes or checks: the 20th percentile). Otsu's single split fails exactly where this does
    not: a white shirt on darker skin puts Otsu's threshold between shirt and skin, and hands and
    face vanish. None when the user is not brighter than the curtain (no threshold separates them).
    """
    h, w = gray.shape
    x, y, bw, bh = face_box
    fx0, fx1 = int(max(0, x + 0.25 * bw)), int(min(w, x + 0.75 * bw))
    fy0, fy1 = int(max(0, y + 0.3 * bh)), int(min(h, y + 0.8 * bh))
    tx0, ty0, tx1, ty1 = (int(v) for v in torso_box)
    tx0, tx1, ty0, ty1 = max(0, tx0), min(w, tx1), max(0, ty0), min(h, ty1)
    if fx1 <= fx0 or fy1 <= fy0 or tx1 <= tx0 or ty1 <= ty0:
        return None
    skin = median(gray[fy0:fy1, fx0:fx1])
    shirt = percentiles(gray[ty0:ty1, tx0:tx1], (20,))[0]
    bg, bg_hi = border_levels(gray)
    body_lo = min(skin, shirt)
    if body_lo - bg_hi < min_step:
        return None
    # just above the curtain's brighter folds and noise (sleeves may be darker than face and shirt),
    # never past the midpoint to the darkest part of the user we measured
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
    lo, hi = percentiles(gray[y0:y1, x0:x1], (20, 80))
    return hi - lo > spread
