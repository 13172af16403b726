"""The arm-pose recogniser of Fasola §4.5 as one stateful object: frame in, arm angles out.

``ArmPoseEstimator(config).process(frame)`` runs the four steps — segmentation, face and shoulders,
hands, elbows and angles — and keeps what the seed keeps between frames: the last face (reused when a
frame has none), the previous frame (motion variant) and the Kalman filters of hands and elbows.
Speed (vision-facts.md): steps 1, 3 and 4 run on a half-size copy, and the face is searched in a
shrunk region around the last one; ``agents/tools/bench/vision.py`` measures both against the seed-style
pipeline (``config.SEED_BASELINE``).

Step 1 has two paths behind the same output (``ArmPoseConfig.vision``): ``seed`` — the seed's
single threshold in front of a dark curtain, set from the face's and shirt's grey levels
(``segment.body_threshold``), stripes and checks closed (``segment.repair``), the torso box fitted
to the silhouette (``body.torso_from_mask``); ``room`` — the difference from a median background
of the fixed camera (``room.RoomModel``). ``auto`` picks one on the first frame with a face, by
whether the frame's borders are a dark, even backdrop, and keeps it for the session.

Where we go beyond §4.5, and why: the threshold is measured rather than set by an experimenter
(a newcomer has none; Otsu's split lands between a white shirt and darker skin); the closing
repairs patterned clothes the seed's users did not wear; an arm that leaves no pixels beside the
torso is reported down at the side (seed-coach §6.2 rule 4 allows "down or unknown"); an arm whose
far end is within ``min_arm_reach`` of the shoulder is a stub, not an arm; an angle that cannot be
measured is "not found", never NaN. The threshold also stays below the upper arms' grey level
measured beside each shoulder (``segment.sleeve_level``: dark sleeves are often the darkest part of
the user), and ignores stripes as dark as the curtain, which no threshold can separate; the curtain
is measured on each frame border apart, so an arm along one border does not lift it. A piece of
arm shorter than any arm held away from the body, pointing down and not cut by the frame's edge, is
an arm hanging against the torso (``ArmPoseConfig.min_free_arm_reach``). On the room path the
wedges where the arms rest are cleared before the search (``room.drop_resting_arms``): the learned
background holds the resting arms, and their "ghost" would lead the search down.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from bus_schemas.perception import ArmAngles, ArmPoints, UserArmState
from skills.activity.arms import SIDES, ArmFit, arm_angles, arm_region, fit_arm
from skills.activity.body import BodyFrame, body_from_face, torso_from_mask
from skills.activity.config import ArmPoseConfig, ArmPoseError
from skills.activity.face import FaceTracker
from skills.activity.kalman import PointKalman
from skills.activity.room import RoomModel, dark_background, drop_resting_arms
from skills.activity.segment import body_threshold, fill_holes, motion_mask, patterned, repair, threshold_mask

__all__ = ["ArmEstimate", "ArmPoseEstimator", "ArmPoseResult"]


@dataclass(frozen=True)
class ArmEstimate:
    angles: ArmAngles
    points: ArmPoints  # px, full-frame image coordinates
    straight: bool  # no elbow bend was seen


@dataclass(frozen=True)
class ArmPoseResult:
    """What one frame shows; ``left`` is the user's own left arm (image right)."""

    present: bool
    left: ArmEstimate | None = None
    right: ArmEstimate | None = None
    face: tuple[int, int, int, int] | None = None  # px, x, y, w, h
    face_detected: bool = False  # False when the last face was reused
    threshold: float | None = None  # grey threshold used by step 1 (Otsu's choice when automatic)
    body: BodyFrame | None = None  # the landmarks estimated from the face (full-frame px)

    def arm(self, side: str) -> ArmEstimate | None:
        return self.left if side == "left" else self.right

    def to_message(self, frame_seq: int = 0) -> UserArmState:
        """The bus message for this frame (``bus_schemas.perception.UserArmState``)."""
        return UserArmState(present=self.present, left=self.left.angles if self.left else None,
                            right=self.right.angles if self.right else None,
                            left_points=self.left.points if self.left else None,
                            right_points=self.right.points if self.right else None,
                            face=self.face, face_detected=self.face_detected, frame_seq=frame_seq)


def as_gray(frame: np.ndarray) -> np.ndarray:
    """Validate a camera frame and return it as 8-bit grayscale (BGR and BGRA are converted)."""
    if not isinstance(frame, np.ndarray):
        raise ArmPoseError(f"frame must be a numpy array, not {type(frame).__name__}")
    if frame.dtype != np.uint8:
        raise ArmPoseError(f"frame must be uint8, not {frame.dtype}")
    if frame.ndim == 3 and frame.shape[2] in (3, 4):
        frame = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY if frame.shape[2] == 3 else cv2.COLOR_BGRA2GRAY)
    elif frame.ndim == 3 and frame.shape[2] == 1:
        frame = frame[:, :, 0]
    elif frame.ndim != 2:
        raise ArmPoseError(f"frame must be (H, W) grayscale or (H, W, 3) BGR, got shape {frame.shape}")
    if frame.shape[0] < 48 or frame.shape[1] < 64:
        raise ArmPoseError(f"frame {frame.shape[1]}×{frame.shape[0]} is smaller than 64×48")
    return frame


class ArmPoseEstimator:
    """Recognises the seated user's planar arm pose in successive frames of one camera."""

    def __init__(self, config: ArmPoseConfig = ArmPoseConfig(), cascade: cv2.CascadeClassifier | None = None) -> None:
        self.config = config
        self.faces = FaceTracker(config, cascade)
        self.room = RoomModel(config.room_bg_frames, config.room_bg_every, config.room_min_diff)
        self.vision: str | None = None if config.vision == "auto" else config.vision  # the path in use
        self._previous: np.ndarray | None = None
        self._history: list[np.ndarray] = []  # the last motion masks (motion variant)
        self._filters = {(side, joint): PointKalman(config.kalman_process_noise, config.kalman_measurement_noise,
                                                    config.kalman_max_missed)
                         for side in SIDES for joint in ("shoulder", "elbow", "hand")}

    def reset(self) -> None:
        """Forget the last face, the previous frame and the filters (a new user or camera)."""
        self.faces.reset()
        self.room.reset()
        self.vision = None if self.config.vision == "auto" else self.config.vision
        self._previous = None
        self._history = []
        for f in self._filters.values():
            f.reset()

    def process(self, frame: np.ndarray) -> ArmPoseResult:
        """Run the four steps on one frame (grayscale or BGR, uint8)."""
        gray = as_gray(frame)
        cfg = self.config
        s = cfg.work_scale
        small = gray if s == 1.0 else cv2.resize(gray, None, fx=s, fy=s, interpolation=cv2.INTER_AREA)
        if self._previous is not None and self._previous.shape != small.shape:
            self.reset()
        face, detected = self.faces.update(gray)
        used = None
        if self.vision is None and cfg.vision == "auto" and face is not None:
            self.vision = "seed" if dark_background(small) else "room"  # once per session
        room = cfg.segmentation == "threshold" and self.vision == "room"
        if room:
            self.room.observe(small)
            mask = self.room.mask(small, face[2] / cfg.body.box_per_face * s) if face is not None else None
        elif cfg.segmentation == "threshold":
            mask, used = self._silhouette(small, s, face)
        else:
            previous, self._previous = self._previous, small
            mask = None
            if previous is not None and face is not None:
                self._history.append(motion_mask(small, previous, cfg.motion_threshold))
                self._history = self._history[-cfg.motion_history:]
                mask = self._history[0] if len(self._history) == 1 else np.bitwise_or.reduce(self._history)
                mask = fill_holes(mask, int(round(0.5 * face[2] / cfg.body.box_per_face * s)) | 1)
        if face is None:
            return ArmPoseResult(present=False, threshold=used)
        if cfg.segmentation == "motion" and self.faces.misses > cfg.absent_after_misses:
            self.reset()  # no silhouette to check on a motion frame: a long-lost face means nobody there
            return ArmPoseResult(present=False)
        body_full = body_from_face(self.faces.smoothed, cfg.body, gray.shape[0])
        body = body_full.scaled(s)
        if cfg.segmentation == "threshold" and not room and not self._torso_filled(mask, body):
            self.reset()  # the user left: the next arrival is searched for on the whole frame
            return ArmPoseResult(present=False, threshold=used)
        fits: dict[str, ArmFit | None] = {side: None for side in SIDES}
        if mask is not None:
            if cfg.segmentation == "threshold" and cfg.measure_torso and not room:
                body = torso_from_mask(mask, body)
            region = arm_region(mask, body, cfg)
            if room:
                region = drop_resting_arms(region, body)
            for side in SIDES:
                fit = fit_arm(region, body, side, cfg, faint_root=cfg.room_seed_radius if room else None)
                fits[side] = fit.scaled(1.0 / s) if fit is not None else None
        arms = {side: self._estimate(side, fits[side], body_full, unseen_down=mask is not None) for side in SIDES}
        return ArmPoseResult(present=True, left=arms["left"], right=arms["right"], face=tuple(int(v) for v in face),
                             face_detected=detected, threshold=used, body=body_full)

    def _silhouette(self, small: np.ndarray, s: float, face) -> tuple[np.ndarray, float]:
        """Step 1: the body mask, thresholded where the face says the user's grey levels are."""
        cfg = self.config
        if cfg.threshold is not None or face is None or not cfg.face_threshold:
            return threshold_mask(small, cfg.threshold, cfg.open_px, cfg.min_contrast)
        body = body_from_face(self.faces.smoothed, cfg.body, small.shape[0] / s).scaled(s)
        f = body.face_width
        chest = (body.centre_x - 0.5 * f, body.shoulder_y + 0.2 * f, body.centre_x + 0.5 * f, body.shoulder_y + 1.2 * f)
        box = tuple(v * s for v in face)
        sleeves = tuple((body.shoulder(side), f, 1.0 if side == "left" else -1.0) for side in SIDES)
        t = body_threshold(small, box, chest, sleeves=sleeves)
        if t is None:
            return threshold_mask(small, None, cfg.open_px, cfg.min_contrast)
        _, mask = cv2.threshold(small, int(t), 1, cv2.THRESH_BINARY)
        close = int(round(cfg.close_f * f)) | 1 if patterned(small, chest) else 0
        return repair(mask, close, cfg.open_px), float(t)

    def _torso_filled(self, mask: np.ndarray, body: BodyFrame) -> bool:
        x0, y0, x1, y1 = body.torso_box
        h, w = mask.shape
        ya, yb = max(0, int(body.shoulder_y)), min(h, int(y1))
        xa, xb = max(0, int(x0)), min(w, int(x1))
        if yb <= ya or xb <= xa:
            return False
        return cv2.countNonZero(mask[ya:yb, xa:xb]) >= self.config.present_torso_fill * (yb - ya) * (xb - xa)

    def _estimate(self, side: str, fit: ArmFit | None, body: BodyFrame, unseen_down: bool = True) -> ArmEstimate | None:
        est = self._estimate_fit(side, fit, body, unseen_down)
        if est is not None and not (math.isfinite(est.angles.shoulder_deg) and math.isfinite(est.angles.elbow_deg)):
            return None  # never a NaN angle: an arm that cannot be measured is not found
        return est

    def _estimate_fit(self, side: str, fit: ArmFit | None, body: BodyFrame, unseen_down: bool) -> ArmEstimate | None:
        if fit is None and unseen_down and self.config.segmentation == "threshold" and self.config.arm_down_when_unseen:
            # seed-coach §6.2 rule 4: no body pixels beside the torso — the arm hangs at the side,
            # against the torso (a silhouette cannot tell it from the shirt)
            r, f = self.config.body, body.face_width
            s = body.shoulder(side)
            e = (s[0], s[1] + r.upper_arm * f)
            h = (s[0], e[1] + r.forearm * f)
            return ArmEstimate(ArmAngles(0.0, 0.0), ArmPoints(shoulder=_pt(s), elbow=_pt(e), hand=_pt(h)), True)
        if not self.config.kalman:
            if fit is None:
                return None
            shoulder, elbow, hand = fit.shoulder, fit.elbow, fit.hand
        else:
            # hands and elbows as the seed says; the shoulder too, since step 4 moves it onto the arm
            shoulder = self._filters[(side, "shoulder")].step(fit.shoulder if fit else None) or body.shoulder(side)
            elbow = self._filters[(side, "elbow")].step(fit.elbow if fit else None)
            hand = self._filters[(side, "hand")].step(fit.hand if fit else None)
            if elbow is None or hand is None:
                return None
        points = ArmPoints(shoulder=_pt(shoulder), elbow=_pt(elbow), hand=_pt(hand))
        return ArmEstimate(arm_angles(points.shoulder, points.elbow, points.hand, side), points,
                           fit.straight if fit else False)


def _pt(p) -> tuple[float, float]:
    return float(p[0]), float(p[1])
