"""Configuration of the arm-pose recogniser (Fasola §4.5, seed-coach §6).

The seed gives the four steps but no numbers; every ratio below is ours [IMPL] and is stated in
units of the face box width ``F`` that step 2 measures. The body-model ratios come from adult
anthropometry (sources in ``BodyRatios``), not from our renderer.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

__all__ = ["RENDERER_BODY", "ArmPoseConfig", "ArmPoseError", "BodyRatios", "SEED_BASELINE"]


class ArmPoseError(ValueError):
    """Bad input to the recogniser: a frame of the wrong shape or type, or a bad setting."""


@dataclass(frozen=True)
class BodyRatios:
    """Where the body is, relative to the detected face box, in units of the box width F.

    A frontal Haar box on a real face spans about cheek to cheek and brow to chin (measured on
    scikit-image's bundled photographs: LFW crops and the astronaut), so F ≈ the bizygomatic breadth,
    ≈ 14 cm for adults, ≈ 0.08 of stature H. The body follows from adult anthropometry, NASA-STD-3000
    Vol. I §3 (50th percentile) and Drillis & Contini's segment lengths as fractions of H: chin to
    shoulder joints 0.052 H, shoulder joints 1.0–1.15 F from the midline (biacromial breadth 0.259 H,
    the joint centre ≈ 4 cm inside the acromion), upper arm 0.186 H, forearm 0.146 H, hand 0.108 H.
    ``world2d.camera`` draws a head about 1.4× too large for its body; the search windows in
    ``arms`` are wide enough for both it and people (limbs 0.65–1.15 of these lengths).
    """

    box_per_face: float = 1.0  # detector box width / F (F is the box itself: ≈ face breadth)
    box_centre_dy: float = 0.0  # F, reference point below the box centre
    shoulder_dx: float = 1.1  # F, shoulder joints beside the midline
    shoulder_dy: float = 1.15  # F, shoulder line below the box centre (box centre ≈ 0.5 F above the chin)
    chest_dy: float = 0.45  # F, chest line below the shoulder line (the seed's "chest line")
    torso_half: float = 0.85  # F, torso box half-width excluded from the arm search (chest half-breadth
    #   ≈ 1.15 F, narrower at the armpits, where an arm leaves it)
    head_half: float = 0.6  # F, head box half-width (head breadth ≈ 1.1 F, plus hair)
    head_top: float = 1.25  # F, top of the head box above the box centre (vertex ≈ 1.13 F above)
    upper_arm: float = 2.3  # F, shoulder to elbow
    forearm: float = 2.4  # F, elbow to hand centre (forearm + half a loosely closed hand)
    hand_length: float = 0.9  # F
    arm_width_min: float = 0.22  # F, slivers thinner than this are not arms (opening kernel)

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not 0.0 <= value <= 10.0:
                raise ArmPoseError(f"BodyRatios.{name} = {value} outside 0–10")


@dataclass(frozen=True)
class ArmPoseConfig:
    """Every knob of ``ArmPoseEstimator``; the defaults are our fast, accurate pipeline."""

    vision: Literal["seed", "room", "auto"] = "auto"  # step 1: the seed's threshold (dark curtain), the
    #   learned room background (``room``), or chosen per session from the first frame's borders
    room_bg_frames: int = 31  # room path: frames in the median background
    room_bg_every: int = 10  # room path: one frame in this many joins the background
    room_min_diff: float = 14.0  # room path: grey levels from the background that count as the user
    room_seed_radius: float = 1.6  # F, room path: arm pixels this close to the shoulder start the arm
    threshold: int | None = None  # step 1: fixed grey threshold 0–255, None = from the face (or Otsu)
    segmentation: Literal["threshold", "motion"] = "threshold"  # seed §4.5 "motion frame" variant
    motion_threshold: int | None = None  # grey levels of frame difference that count as motion
    #   (None: adapted to the sensor noise on each frame)
    motion_history: int = 1  # motion frames OR-ed together (2+ fills slow limbs in but lags a frame)
    min_contrast: float = 25.0  # grey levels between Otsu's two classes below which nobody is in view
    open_px: int = 3  # step 1: opening kernel (px at work scale) against sensor noise
    face_threshold: bool = True  # step 1: threshold from the face's and shirt's grey levels (else Otsu)
    close_f: float = 0.2  # F, closing kernel that rejoins an arm cut by dark stripes or checks
    measure_torso: bool = True  # fit the torso box to the silhouette's flanks (else the ratios' box)
    min_arm_reach: float = 1.2  # F, an arm's far end must be this far from the shoulder to be an arm
    min_free_arm_reach: float = 0.87  # upper-arm lengths, ... this far unless the frame's edge cuts it:
    #   every pose held away from the body reaches ≥ 1.3 upper arms (upper arm 2.3 F, forearm and hand
    #   2.4 F, elbow bent ≤ 100°); a shorter piece ending inside the frame is the flank of an arm
    #   hanging against the torso, when it points down within ``hanging_stub_deg`` of the vertical
    hanging_stub_deg: float = 35.0
    arm_down_when_unseen: bool = True  # no arm pixels beside the torso: report the arm down at the side
    work_scale: float = 0.5  # steps 1, 3, 4 run on a copy shrunk by this factor
    cascade: str = "haarcascade_frontalface_alt2.xml"  # step 2: OpenCV's bundled frontal cascade
    face_tracking: bool = True  # step 2: search a shrunk region around the last face
    roi_face_px: float = 28.0  # px, face-box size the region of interest is shrunk to
    roi_margin: float = 0.35  # region = last box grown by this fraction of its width on every side
    roi_wide_margin: float = 1.5  # after a miss, a region this much wider (the user shifted)
    roi_misses_before_full: int = 3  # every this many region misses in a row, one full-frame search
    face_blur_px: float = 1.0  # Gaussian σ (px at search scale) of the retry when the sharp search misses
    face_history: int = 5  # detections whose median box gives the body landmarks (1 = last only)
    full_scale_factor: float = 1.1  # detectMultiScale scaleFactor for full-frame searches
    full_search_scale: float = 1.0  # full-frame search on a copy shrunk by this factor (1: full size)
    min_neighbors: int = 3
    hand_rule: Literal["geodesic", "extrema", "farthest"] = "geodesic"  # step 3: ours, the seed's
    #   extrema rules, or the plain farthest-from-shoulder pixel
    elbow_rule: Literal["axes", "pixel"] = "axes"  # step 4: ours (link axes), or the seed's raw pixel
    seed_radius: float | None = None  # F, arm pixels this close to the shoulder start the wavefront
    #   (None: 0.52 F on a silhouette; 1.6 F on a motion frame, where the slow-moving root is faint)
    geodesic_step_px: int = 2  # wavefront step (px at work scale); 1 is finer and twice the cost
    min_elbow_deg: float = -15.0  # a bend below this (backwards) is an artefact: the arm is straight
    straight_ratio: float = 0.02  # elbow offset / shoulder–hand distance below which the arm is straight
    present_torso_fill: float = 0.35  # fraction of the torso box that must be body for "present"
    absent_after_misses: int = 100  # motion variant: frames without a face before "not present"
    kalman: bool = False  # filter hands and elbows (seed §4.5, motion variant)
    kalman_process_noise: float = 4.0  # px² per frame², constant-velocity model
    kalman_measurement_noise: float = 4.0  # px²
    kalman_max_missed: int = 15  # frames a filtered point may coast without a measurement
    body: BodyRatios = BodyRatios()

    def __post_init__(self) -> None:
        if self.threshold is not None and not 0 <= self.threshold <= 255:
            raise ArmPoseError(f"threshold {self.threshold} outside 0–255 (None selects Otsu)")
        if self.vision not in ("seed", "room", "auto"):
            raise ArmPoseError(f"vision must be 'seed', 'room' or 'auto', not {self.vision!r}")
        if self.room_bg_frames < 1 or self.room_bg_every < 1:
            raise ArmPoseError("room_bg_frames and room_bg_every must be at least 1")
        if self.segmentation not in ("threshold", "motion"):
            raise ArmPoseError(f"segmentation must be 'threshold' or 'motion', not {self.segmentation!r}")
        if self.hand_rule not in ("geodesic", "extrema", "farthest"):
            raise ArmPoseError(f"hand_rule must be 'geodesic', 'extrema' or 'farthest', not {self.hand_rule!r}")
        if self.elbow_rule not in ("axes", "pixel"):
            raise ArmPoseError(f"elbow_rule must be 'axes' or 'pixel', not {self.elbow_rule!r}")
        if not 0.1 <= self.work_scale <= 1.0 or not 0.1 <= self.full_search_scale <= 1.0:
            raise ArmPoseError("work_scale and full_search_scale must be in 0.1–1")
        if self.open_px < 0 or self.open_px > 15:
            raise ArmPoseError(f"open_px {self.open_px} outside 0–15")
        if not 1.01 <= self.full_scale_factor <= 2.0:
            raise ArmPoseError(f"full_scale_factor {self.full_scale_factor} outside 1.01–2")
        if self.geodesic_step_px not in (1, 2, 3):
            raise ArmPoseError(f"geodesic_step_px must be 1, 2 or 3, not {self.geodesic_step_px}")
        if not 1 <= self.motion_history <= 30:
            raise ArmPoseError(f"motion_history {self.motion_history} outside 1–30")
        if self.motion_threshold is not None and not 1 <= self.motion_threshold <= 255:
            raise ArmPoseError(f"motion_threshold {self.motion_threshold} outside 1–255")
        if self.seed_radius is not None and not 0.2 <= self.seed_radius <= 3.0:
            raise ArmPoseError(f"seed_radius {self.seed_radius} outside 0.2–3 face widths")
        if not 1 <= self.face_history <= 100:
            raise ArmPoseError(f"face_history {self.face_history} outside 1–100")
        if self.roi_face_px < 20:
            raise ArmPoseError("roi_face_px below the cascades' 20–24 px window")


    @property
    def seed_radius_f(self) -> float:
        if self.seed_radius is not None:
            return self.seed_radius
        return 1.6 if self.segmentation == "motion" else 0.52


# ``world2d.camera``'s figure in the same units: its head is ≈ 1.4× too large for its body (shoulders
# 0.89 F out, upper arm 1.56 F where people have 1.1 F and 2.3 F), so frames it draws are read with
# its own proportions (tests of the renderer, the simulated coach's camera); people with BodyRatios().
RENDERER_BODY = BodyRatios(shoulder_dx=0.889, shoulder_dy=1.0, chest_dy=0.444, torso_half=0.741, head_half=0.481,
                           head_top=0.674, upper_arm=1.556, forearm=1.704, hand_length=0.556, arm_width_min=0.222)

# The seed-style pipeline as the text describes it: full-resolution frames, the frontal cascade on
# the whole frame every frame (scaleFactor 1.1), the extrema heuristics for the hands and the raw
# farthest-from-line pixel for the elbows, a straight arm when that pixel is within 0.15 of the
# shoulder–hand distance of the line (seed-coach §6.2 [IMPL]). Used as the benchmark baseline.
SEED_BASELINE = ArmPoseConfig(work_scale=1.0, face_tracking=False, full_search_scale=1.0, hand_rule="extrema",
                              elbow_rule="pixel", straight_ratio=0.15, face_history=1, vision="seed",
                              face_threshold=False, measure_torso=False, arm_down_when_unseen=False, close_f=0.0,
                              min_arm_reach=0.0, min_free_arm_reach=0.0)
