"""The coach's camera: 640×480 grayscale frames of the seated user in front of a black curtain.

Fasola §4.5 / seed-coach §6: a monocular USB camera at the robot's waist looks at the seated user,
who sits in front of a black curtain so that one threshold separates body from background. This
module draws that scene from the user's planar arm angles (convention in ``bus_schemas.perception``:
shoulder 0 = down at the side, 90 = out, 180 = up; elbow 0 = straight, +90 = bent inward toward the
head) and returns the ground-truth geometry with every frame, for tests and benchmarks.

Face: **procedural by default**. A drawn skin ellipse with dark eye sockets and eyes, brows, a
shaded nose and a mouth, lightly blurred, is found by OpenCV's real Haar frontal-face cascades
(vision-facts.md: 100 % at face widths 40–140 px, noise σ 15, gain 0.5–1.3). It needs no data files,
is deterministic for a seed, and follows skin brightness and lighting like the rest of the body.
``UserAppearance.face_patch`` composites a real photographed face (any grayscale array) instead,
for callers that have one; none ships offline in this environment's packages, so it is optional.

Speed (≈ 1 ms a frame, see below): the scene is drawn and blurred on an 8-bit canvas, and the sensor noise
is a window, at a seeded offset, of one fixed bank of Gaussian samples (``_noise_bank``) instead of
a fresh 640×480 draw (≈ 3 ms); noise, rounding and saturation take one pass. A ``UserCamera``
reuses its canvas and blur buffer (≈ 0.8 ms a frame instead of ≈ 1.3: fresh 300 kB arrays fault
their pages in every frame).

Body proportions are in units of the drawn face width ``F`` and follow adult anthropometry loosely
(shoulder joints 1.2 F from the midline, upper arm 2.1 F, elbow to hand centre 2.3 F). A seated
user with arms spread fits the frame up to F ≈ 50 px (vision-facts: ≈ 56 px); ``face_width_px``
stands for body size, ``build`` for girth.

"Left" is the user's own left arm: the camera faces the user, so it appears on the IMAGE RIGHT.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import cv2
import numpy as np

from bus_schemas.perception import ArmAngles, ArmPoints

__all__ = [
    "ArmGeometry",
    "CameraSettings",
    "CameraTruth",
    "RenderedFrame",
    "UserAppearance",
    "UserCamera",
    "arm_geometry",
    "pose_is_clear",
    "render_empty",
    "render_user",
]

# Body proportions in units of the face width F (see module docstring).
SHOULDER_HALF_WIDTH = 1.2  # F, shoulder joint from the midline (scaled by build)
UPPER_ARM = 2.1  # F, shoulder joint to elbow
FOREARM = 2.3  # F, elbow to the centre of the hand
UPPER_ARM_THICK = 0.6  # F, sleeve width (scaled by build)
FOREARM_THICK = 0.5  # F
HAND_LENGTH = 0.75  # F, hand ellipse, long axis along the forearm
HAND_WIDTH = 0.5  # F
TORSO_HALF_WIDTH = 0.95  # F, chest half-width below the armpits (scaled by build)
NECK_LENGTH = 0.75  # F, chin to the shoulder line
HEAD_HALF_HEIGHT = 0.66  # F, drawn face ellipse semi-axis (semi-width is 0.5 F)
# 8-connected edges: OpenCV anti-aliases only on 8-bit canvases, and the scene was first drawn on a
# float one, so the detectors' figures were measured on these edges; the blur softens them anyway
_LINE = cv2.LINE_8


class CameraError(ValueError):
    """A camera or appearance parameter is out of its valid range."""


@dataclass(frozen=True)
class UserAppearance:
    """How the seated user looks: size, girth, brightness of clothes, skin and hair (0–255)."""

    face_width_px: float = 44.0  # px, drawn face width F; body size
    build: float = 1.0  # girth factor: torso, shoulders and sleeves (0.8–1.3)
    arm_length: float = 1.0  # factor on upper arm and forearm: proportions differ between people
    clothing: float = 170.0  # grey level of the shirt under gain 1
    skin: float = 190.0  # grey level of face, neck and hands
    hair: float = 200.0  # grey level of the hair cap (grey/white for older adults)
    center_x: float = 320.0  # px, body midline
    shoulder_y: float = 270.0  # px, shoulder line
    face_patch: np.ndarray | None = field(default=None, compare=False)  # grayscale face to composite

    def __post_init__(self) -> None:
        if not 16.0 <= self.face_width_px <= 140.0:
            raise CameraError(f"face_width_px {self.face_width_px} outside 16–140 px")
        if not 0.6 <= self.build <= 1.6:
            raise CameraError(f"build {self.build} outside 0.6–1.6")
        if not 0.7 <= self.arm_length <= 1.3:
            raise CameraError(f"arm_length {self.arm_length} outside 0.7–1.3")
        for name in ("clothing", "skin", "hair"):
            if not 0.0 <= getattr(self, name) <= 255.0:
                raise CameraError(f"{name} {getattr(self, name)} outside 0–255")
        if self.face_patch is not None and (self.face_patch.ndim != 2 or min(self.face_patch.shape) < 8):
            raise CameraError("face_patch must be a 2-D grayscale array of at least 8×8 px")


@dataclass(frozen=True)
class CameraSettings:
    """The camera and the room: frame size, curtain level, lighting and sensor noise."""

    width: int = 640  # px
    height: int = 480  # px
    backdrop: float = 22.0  # grey level of the black curtain under gain 1
    gain: float = 1.0  # lighting level, multiplies every grey level
    gain_gradient: float = 0.0  # relative lighting change from image left to right (−0.5–0.5)
    noise_sigma: float = 6.0  # grey levels, Gaussian sensor noise
    blur_sigma_px: float = 1.0  # px, optics blur

    def __post_init__(self) -> None:
        if not (32 <= self.width <= 4096 and 32 <= self.height <= 4096):
            raise CameraError(f"frame size {self.width}×{self.height} outside 32–4096 px")
        if not 0.05 <= self.gain <= 4.0:
            raise CameraError(f"gain {self.gain} outside 0.05–4")
        if not -0.5 <= self.gain_gradient <= 0.5:
            raise CameraError(f"gain_gradient {self.gain_gradient} outside −0.5–0.5")
        if not (0.0 <= self.noise_sigma <= 80.0 and 0.0 <= self.blur_sigma_px <= 10.0):
            raise CameraError("noise_sigma must be 0–80 and blur_sigma_px 0–10")


@dataclass(frozen=True)
class ArmGeometry:
    """Joint positions of one arm in image pixels (x right, y down)."""

    shoulder: tuple[float, float]
    elbow: tuple[float, float]
    hand: tuple[float, float]  # centre of the hand

    def as_points(self) -> ArmPoints:
        return ArmPoints(shoulder=self.shoulder, elbow=self.elbow, hand=self.hand)


@dataclass(frozen=True)
class CameraTruth:
    """Ground truth of a rendered frame."""

    left: ArmGeometry  # the user's left arm (image right)
    right: ArmGeometry
    left_angles: ArmAngles
    right_angles: ArmAngles
    face_box: tuple[int, int, int, int]  # px, x, y, w, h of the drawn face ellipse
    face_width_px: float


@dataclass(frozen=True)
class RenderedFrame:
    image: np.ndarray  # (height, width) uint8
    truth: CameraTruth | None  # None when no user is in view


def _direction(angle_deg: float, side_sign: float) -> np.ndarray:
    """Unit vector of a limb at ``angle_deg`` from straight down, rotating outward then up."""
    a = math.radians(angle_deg)
    return np.array([side_sign * math.sin(a), math.cos(a)])


def arm_geometry(angles: ArmAngles, side: str, appearance: UserAppearance) -> ArmGeometry:
    """Shoulder, elbow and hand pixels of one arm (``side`` is "left" or "right", the user's own)."""
    if side not in ("left", "right"):
        raise CameraError(f"side must be 'left' or 'right', not {side!r}")
    f = appearance.face_width_px
    sign = 1.0 if side == "left" else -1.0  # the user's left appears on the image right
    half = SHOULDER_HALF_WIDTH * f * (1.0 + 0.5 * (appearance.build - 1.0))
    s = np.array([appearance.center_x + sign * half, appearance.shoulder_y])
    arm = f * appearance.arm_length
    e = s + UPPER_ARM * arm * _direction(angles.shoulder_deg, sign)
    h = e + FOREARM * arm * _direction(angles.shoulder_deg + angles.elbow_deg, sign)
    return ArmGeometry(tuple(map(float, s)), tuple(map(float, e)), tuple(map(float, h)))


def _head_centre(appearance: UserAppearance) -> tuple[float, float]:
    f = appearance.face_width_px
    return appearance.center_x, appearance.shoulder_y - (NECK_LENGTH + HEAD_HALF_HEIGHT) * f


def _face_box(appearance: UserAppearance) -> tuple[int, int, int, int]:
    f = appearance.face_width_px
    hx, hy = _head_centre(appearance)
    return (round(hx - 0.5 * f), round(hy - HEAD_HALF_HEIGHT * f), round(f), round(2 * HEAD_HALF_HEIGHT * f))


def _segment_points(geo: ArmGeometry, n: int = 24) -> np.ndarray:
    """Points along the forearm and hand (upper arm excluded: it may touch the torso)."""
    e, h = np.array(geo.elbow), np.array(geo.hand)
    t = np.linspace(0.25, 1.15, n)[:, None]
    return e + t * (h - e)


def pose_is_clear(left: ArmAngles, right: ArmAngles, appearance: UserAppearance,
                  settings: CameraSettings = CameraSettings(), margin_f: float = 0.35) -> bool:
    """Whether both arms are seen as planar side poses: forearms clear of head, torso and each other.

    The silhouette method cannot see an arm in front of the body (seed-coach §6.2: planar two-link
    poses "restricted to the sides of the body"); benchmarks draw random poses and keep clear ones.
    """
    f = appearance.face_width_px
    hx, hy = _head_centre(appearance)
    torso_half = TORSO_HALF_WIDTH * f * appearance.build
    geos = [arm_geometry(left, "left", appearance), arm_geometry(right, "right", appearance)]
    for geo in geos:
        pts = _segment_points(geo)
        head = ((pts[:, 0] - hx) / (0.5 * f + margin_f * f)) ** 2 + ((pts[:, 1] - hy) / ((HEAD_HALF_HEIGHT + margin_f) * f)) ** 2
        if np.any(head < 1.0):
            return False
        below = pts[:, 1] > appearance.shoulder_y - 0.2 * f
        inside = np.abs(pts[:, 0] - appearance.center_x) < torso_half + margin_f * f
        if np.any(below & inside):
            return False
        neck = (np.abs(pts[:, 0] - appearance.center_x) < 0.6 * f) & (pts[:, 1] > hy)
        if np.any(neck):
            return False
        if np.any((pts[:, 0] < 0) | (pts[:, 0] >= settings.width) | (pts[:, 1] < 0.3 * f)):
            return False
        if np.any(np.sign(pts[:, 0] - appearance.center_x) != np.sign(geo.shoulder[0] - appearance.center_x)):
            return False  # crossed the midline
    return True


def _draw_face(canvas: np.ndarray, appearance: UserAppearance) -> None:
    """Procedural frontal face: skin ellipse, eye sockets, eyes, brows, nose shading, mouth."""
    f = appearance.face_width_px
    hx, hy = _head_centre(appearance)
    skin = appearance.skin

    def ell(cx, cy, ax, ay, level, angle=0.0):
        cv2.ellipse(canvas, (round(hx + cx * f), round(hy + cy * f)), (max(1, round(ax * f)), max(1, round(ay * f))),
                    angle, 0, 360, float(level), -1, _LINE)

    ell(0, -0.12, 0.55, 0.62, appearance.hair)  # hair cap, the face ellipse covers its lower part
    ell(0, 0.0, 0.5, HEAD_HALF_HEIGHT, skin)
    if appearance.face_patch is not None:
        x0, y0 = round(hx - 0.5 * f), round(hy - HEAD_HALF_HEIGHT * f)
        w, h = round(f), round(2 * HEAD_HALF_HEIGHT * f)
        patch = cv2.resize(appearance.face_patch.astype(np.float32), (w, h), interpolation=cv2.INTER_AREA)
        mask = np.zeros((h, w), np.float32)
        cv2.ellipse(mask, (w // 2, h // 2), (w // 2, h // 2), 0, 0, 360, 1.0, -1)
        y1, x1 = y0 + h, x0 + w
        if y0 >= 0 and x0 >= 0 and y1 <= canvas.shape[0] and x1 <= canvas.shape[1]:
            region = canvas[y0:y1, x0:x1]
            region[:] = np.clip(mask * patch + (1 - mask) * region + 0.5, 0, 255)
        return
    for sx in (-1, 1):
        ell(sx * 0.2, -0.06, 0.16, 0.09, skin * 0.62)  # eye socket shading
        ell(sx * 0.2, -0.06, 0.09, 0.045, skin * 0.2)  # eye
        cv2.line(canvas, (round(hx + sx * 0.08 * f), round(hy - 0.2 * f)), (round(hx + sx * 0.32 * f), round(hy - 0.22 * f)),
                 float(skin * 0.3), max(1, round(0.045 * f)), _LINE)  # brow
    ell(0, 0.1, 0.06, 0.13, skin * 0.8)  # nose shading
    ell(0, 0.2, 0.09, 0.035, skin * 0.55)  # nostrils
    ell(0, 0.36, 0.17, 0.045, skin * 0.35)  # mouth


def _draw_user(canvas: np.ndarray, left: ArmAngles, right: ArmAngles,
               appearance: UserAppearance) -> tuple[ArmGeometry, ArmGeometry]:
    f = appearance.face_width_px
    cx, sy = appearance.center_x, appearance.shoulder_y
    b = appearance.build

    def p(x, y):
        return (round(x), round(y))

    torso_half = TORSO_HALF_WIDTH * f * b
    sh_half = SHOULDER_HALF_WIDTH * f * (1.0 + 0.5 * (b - 1.0))
    bottom = canvas.shape[0] + f
    torso = np.array([p(cx - 0.42 * f, sy - 0.45 * f), p(cx + 0.42 * f, sy - 0.45 * f),
                      p(cx + sh_half, sy - 0.28 * f * b), p(cx + torso_half, sy + 0.5 * f),
                      p(cx + torso_half * 1.12, bottom), p(cx - torso_half * 1.12, bottom),
                      p(cx - torso_half, sy + 0.5 * f), p(cx - sh_half, sy - 0.28 * f * b)], np.int32)
    cv2.fillPoly(canvas, [torso], float(appearance.clothing), _LINE)
    cv2.rectangle(canvas, p(cx - 0.3 * f, sy - (NECK_LENGTH + 0.4) * f), p(cx + 0.3 * f, sy - 0.35 * f),
                  float(appearance.skin * 0.92), -1)  # neck
    geos = (arm_geometry(left, "left", appearance), arm_geometry(right, "right", appearance))
    for geo in geos:
        sh, el, ha = geo.shoulder, geo.elbow, geo.hand
        cv2.line(canvas, p(*sh), p(*el), float(appearance.clothing), max(1, round(UPPER_ARM_THICK * f * b)), _LINE)
        # forearm ends at the wrist; the hand ellipse is centred on the hand point
        wrist = np.array(el) + (np.array(ha) - np.array(el)) * (1.0 - 0.5 * HAND_LENGTH / FOREARM)
        cv2.line(canvas, p(*el), p(*wrist), float(appearance.clothing * 0.97), max(1, round(FOREARM_THICK * f * b)),
                 _LINE)
        ang = math.degrees(math.atan2(ha[1] - el[1], ha[0] - el[0]))
        cv2.ellipse(canvas, p(*ha), (max(1, round(0.5 * HAND_LENGTH * f)), max(1, round(0.5 * HAND_WIDTH * f))),
                    ang, 0, 360, float(appearance.skin), -1, _LINE)
    _draw_face(canvas, appearance)
    return geos


NOISE_BANK_SEED = 20141  # the fixed sample of sensor noise every camera reads from (see _noise_bank)


@lru_cache(maxsize=4)
def _noise_bank(height: int, width: int) -> np.ndarray:
    """Unit Gaussian noise, twice the frame in each direction, drawn once per frame size.

    A fresh 640×480 Gaussian field costs ≈ 3 ms, half of a frame; a frame instead reads a window
    at an offset drawn from its own generator (≈ 0.3 million distinct windows). Within a frame the
    pixels stay independent N(0, 1) samples; consecutive frames read different, unrelated windows.
    The bank is the same for every camera: a seed picks the windows (and the curtain's folds).
    """
    bank = np.random.default_rng(NOISE_BANK_SEED).standard_normal((2 * height, 2 * width), dtype=np.float32)
    bank.setflags(write=False)
    return bank


def _finish(canvas: np.ndarray, settings: CameraSettings, rng: np.random.Generator,
            blurred: np.ndarray | None = None, out: np.ndarray | None = None) -> np.ndarray:
    """Optics blur, lighting (gain and a left–right gradient), sensor noise, 8-bit quantisation.

    The scene is drawn and blurred in 8 bits (a quantisation step of ½ grey level under noise of
    σ ≈ 6); lighting, noise, rounding and saturation then take one or two passes over the frame.
    ``blurred`` and ``out`` are buffers of the frame's shape to reuse (see ``UserCamera``).
    """
    img = cv2.GaussianBlur(canvas, (0, 0), settings.blur_sigma_px, dst=blurred) if settings.blur_sigma_px > 0 \
        else canvas
    if settings.gain != 1.0 or settings.gain_gradient != 0.0:
        gain = settings.gain * (1.0 + settings.gain_gradient * np.linspace(-1.0, 1.0, settings.width, dtype=np.float32))
        img = np.multiply(img, gain[None, :], dtype=np.float32)
    if settings.noise_sigma <= 0:
        return img.copy() if img.dtype == np.uint8 else cv2.add(img, 0.0, dtype=cv2.CV_8U)
    h, w = img.shape
    dy, dx = rng.integers(0, h + 1), rng.integers(0, w + 1)
    noise = _noise_bank(h, w)[dy:dy + h, dx:dx + w]
    return cv2.addWeighted(img, 1.0, noise, float(settings.noise_sigma), 0.0, dst=out,
                           dtype=cv2.CV_8U)  # rounds, saturates


def _backdrop(settings: CameraSettings, rng: np.random.Generator, canvas: np.ndarray | None = None) -> np.ndarray:
    """Black curtain: a dark level with soft vertical folds (an 8-bit canvas to draw on, or ``canvas`` reused)."""
    x = np.arange(settings.width, dtype=np.float32)
    phase = rng.uniform(0, 2 * np.pi)
    folds = 1.0 + 0.25 * np.sin(x / 23.0 + phase) * np.sin(x / 71.0 + 2 * phase)
    if canvas is None:
        canvas = np.empty((settings.height, settings.width), np.uint8)
    canvas[:] = np.clip(np.rint(settings.backdrop * folds), 0, 255).astype(np.uint8)
    return canvas


def render_user(left: ArmAngles, right: ArmAngles, *, appearance: UserAppearance = UserAppearance(),
                settings: CameraSettings = CameraSettings(),
                rng: np.random.Generator | None = None) -> RenderedFrame:
    """One frame of the seated user with the given arm angles, and its ground truth."""
    return _render_user(left, right, appearance, settings, rng if rng is not None else np.random.default_rng(0))


def render_empty(settings: CameraSettings = CameraSettings(), rng: np.random.Generator | None = None) -> RenderedFrame:
    """The curtain with nobody in front of it."""
    return _render_empty(settings, rng if rng is not None else np.random.default_rng(0))


def _render_user(left: ArmAngles, right: ArmAngles, appearance: UserAppearance, settings: CameraSettings,
                 rng: np.random.Generator, scratch: tuple[np.ndarray, np.ndarray] | None = None,
                 out: np.ndarray | None = None) -> RenderedFrame:
    for name, a in (("left", left), ("right", right)):
        if not (math.isfinite(a.shoulder_deg) and math.isfinite(a.elbow_deg)):
            raise CameraError(f"{name} arm angles must be finite, got {a}")
    canvas, blurred = scratch if scratch is not None else (None, None)
    canvas = _backdrop(settings, rng, canvas)
    geos = _draw_user(canvas, left, right, appearance)
    truth = CameraTruth(left=geos[0], right=geos[1], left_angles=left, right_angles=right,
                        face_box=_face_box(appearance), face_width_px=appearance.face_width_px)
    return RenderedFrame(image=_finish(canvas, settings, rng, blurred, out), truth=truth)


def _render_empty(settings: CameraSettings, rng: np.random.Generator,
                  scratch: tuple[np.ndarray, np.ndarray] | None = None, out: np.ndarray | None = None) -> RenderedFrame:
    canvas, blurred = scratch if scratch is not None else (None, None)
    return RenderedFrame(image=_finish(_backdrop(settings, rng, canvas), settings, rng, blurred, out), truth=None)


class UserCamera:
    """A seeded camera on one user: each ``render`` call reads a fresh window of sensor noise.

    The camera keeps its drawing canvas and blur buffer from frame to frame: two fresh 300 kB
    arrays a frame cost ≈ 0.35 ms in page faults, a third of the render. ``out`` (a uint8 array of
    the frame's shape) receives the frame instead of a new array, for a caller that copies it away
    at once (the world agent's bus message); the bytes are the same either way.
    """

    def __init__(self, appearance: UserAppearance = UserAppearance(), settings: CameraSettings = CameraSettings(),
                 seed: int = 0) -> None:
        self.appearance = appearance
        self.settings = settings
        self._rng = np.random.default_rng(seed)
        shape = (settings.height, settings.width)
        self._scratch = (np.empty(shape, np.uint8), np.empty(shape, np.uint8))  # canvas, blurred canvas

    def render(self, left: ArmAngles, right: ArmAngles, *, present: bool = True,
               out: np.ndarray | None = None) -> RenderedFrame:
        if not present:
            return _render_empty(self.settings, self._rng, self._scratch, out)
        return _render_user(left, right, self.appearance, self.settings, self._rng, self._scratch, out)
