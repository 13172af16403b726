"""Step 2 of Fasola §4.5: find the user's face with OpenCV's frontal Haar cascade, and keep it.

"The most recent detected face location is used in the arm detection procedure if a face is not
found in the current frame" (seed §4.5). For speed we search, once a face is known, only a region
around the last face shrunk so the face is ≈ 30 px, at scales near the last one (vision-facts.md:
full-frame Haar costs 30–60 ms, such a region ≈ 1–4 ms).

Acquisition is the plain search the seed names: the frontal cascade on the whole frame at full
resolution, unblurred (a shrunk or blurred copy loses faces of ≈ 35 px: at half size they fall
below the cascade's 20 px window). When the region misses, a wider region is searched first (the
user shifted in the chair), and after ``roi_misses_before_full`` misses in a row the whole frame
again (the user moved further, or left and came back). The region is searched unblurred first and
blurred only when that misses, so noise does not hide a dim face and blur does not erase a small one.
"""
from __future__ import annotations

import os

import cv2
import numpy as np

from skills.activity.config import ArmPoseConfig, ArmPoseError

__all__ = ["FaceTracker", "load_cascade"]

Box = tuple[int, int, int, int]  # px, x, y, w, h


def load_cascade(name: str) -> cv2.CascadeClassifier:
    """One of OpenCV's bundled cascades by file name (``cv2.data.haarcascades``), or a path."""
    path = name if os.path.isabs(name) else os.path.join(cv2.data.haarcascades, name)
    if not os.path.exists(path):
        raise ArmPoseError(f"face cascade {name!r} not found (looked at {path}); opencv-python-headless>=4.8,<5 ships them")
    cascade = cv2.CascadeClassifier(path)
    if cascade.empty():
        raise ArmPoseError(f"face cascade {path} loaded empty")
    return cascade


def _pick_face(faces: np.ndarray) -> np.ndarray:
    """The nearest user's face: the largest box, unless it holds a smaller detection's centre.

    The frontal cascade also fires at a coarser scale on face plus hair and neck; such a box
    encloses the true face's box, so the inner one is taken. That outer box spans up to ≈ 2.3 face
    widths (head height ≈ 1.6 F plus the neck), so an inner box down to 0.4 of its width is the face.
    """
    faces = faces[np.argsort(-faces[:, 2])]
    best = faces[0]
    for f in faces[1:]:
        cx, cy = f[0] + f[2] / 2, f[1] + f[3] / 2
        if best[0] <= cx <= best[0] + best[2] and best[1] <= cy <= best[1] + best[3] and f[2] >= 0.4 * best[2]:
            best = f
    return best


class FaceTracker:
    """Holds the last face and finds the next one; ``update(gray)`` returns (box, detected)."""

    def __init__(self, config: ArmPoseConfig, cascade: cv2.CascadeClassifier | None = None) -> None:
        self.config = config
        self.cascade = cascade if cascade is not None else load_cascade(config.cascade)
        self.last: Box | None = None
        self.misses = 0
        self._recent: list[Box] = []

    def reset(self) -> None:
        self.last = None
        self.misses = 0
        self._recent = []

    @property
    def smoothed(self) -> Box | None:
        """Median of the last ``face_history`` detections: steadier landmarks than one box."""
        if not self._recent:
            return self.last
        m = np.median(np.asarray(self._recent, float), axis=0)
        return round(m[0]), round(m[1]), round(m[2]), round(m[3])

    def _search(self, img: np.ndarray, scale_factor: float, **sizes) -> np.ndarray:
        """The cascade on ``img`` as it is, then (if that finds nothing) on a lightly blurred copy.

        A dim, noisy face (grey ≈ 30 under noise σ 20) is found only once the noise is smoothed;
        a small sharp one only unblurred.
        """
        n = self.config.min_neighbors
        faces = self.cascade.detectMultiScale(img, scale_factor, n, **sizes)
        sigma = self.config.face_blur_px
        if len(faces) == 0 and sigma > 0:
            faces = self.cascade.detectMultiScale(cv2.GaussianBlur(img, (0, 0), sigma), scale_factor, n, **sizes)
        return np.asarray(faces)

    def detect_full(self, gray: np.ndarray) -> Box | None:
        """Whole-frame search (at full resolution unless ``full_search_scale`` < 1); the largest face wins."""
        s = self.config.full_search_scale
        img = gray if s == 1.0 else cv2.resize(gray, None, fx=s, fy=s, interpolation=cv2.INTER_AREA)
        faces = self._search(img, self.config.full_scale_factor, minSize=(20, 20))
        if len(faces) == 0:
            return None
        x, y, w, h = _pick_face(faces) / s
        return round(x), round(y), round(w), round(h)

    def detect_near(self, gray: np.ndarray, box: Box, margin: float | None = None) -> Box | None:
        """Search a region around ``box``, shrunk so the face is ``roi_face_px``, near its scale."""
        x, y, w, h = box
        m = (self.config.roi_margin if margin is None else margin) * w
        x0, y0 = max(0, int(x - m)), max(0, int(y - m))
        x1, y1 = min(gray.shape[1], int(x + w + m)), min(gray.shape[0], int(y + h + m))
        if x1 - x0 < w or y1 - y0 < h:
            return None
        s = min(1.0, self.config.roi_face_px / w)  # never enlarged: a small face is searched as it is
        crop = gray[y0:y1, x0:x1]
        roi = crop if s == 1.0 else cv2.resize(crop, None, fx=s, fy=s, interpolation=cv2.INTER_AREA)
        lo, hi = max(20, int(w * s * 0.75)), int(w * s * 1.35) + 1
        faces = self._search(roi, 1.1, minSize=(lo, lo), maxSize=(hi, hi))
        if len(faces) == 0:
            return None
        faces = np.asarray(faces, float)
        # the box most like the last one (in the region's pixels), so the size does not drift
        cost = np.abs(faces[:, 2] - w * s) + np.abs(faces[:, 0] + faces[:, 2] / 2 - (x - x0 + w / 2) * s)
        fx, fy, fw, fh = faces[int(np.argmin(cost))] / s
        return round(x0 + fx), round(y0 + fy), round(fw), round(fh)

    def update(self, gray: np.ndarray) -> tuple[Box | None, bool]:
        """The face for this frame and whether it was detected (False: the last one reused)."""
        found: Box | None
        found_full = False
        if self.last is None or not self.config.face_tracking:
            found = self.detect_full(gray)
            found_full = self.config.face_tracking
        else:
            found = self.detect_near(gray, self.last)
            if found is None and (self.misses + 1) % self.config.roi_misses_before_full == 0:
                found = self.detect_full(gray)
                found_full = True
            elif found is None:
                found = self.detect_near(gray, self.last, margin=self.config.roi_wide_margin)
        if found is None:
            self.misses += 1
            return self.last, False
        if found_full:
            # the full search's box is coarse (scale steps on a shrunk copy); a search around it
            # at the face's own scale measures it as the tracker will from now on
            found = self.detect_near(gray, found) or found
        self.last, self.misses = found, 0
        self._recent = (self._recent + [found])[-self.config.face_history:]
        return found, True
