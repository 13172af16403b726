"""A real-face arm-pose test set that is not our renderer: photographed faces on a body of our own drawing.

Faces are real photographs bundled in scikit-image's wheel (no download): the 100 faces of
``data.lfw_subset()`` (Labeled Faces in the Wild crops, 25×25) and the astronaut of
``data.astronaut()``. Each is composited onto a seated body drawn here, **not** by
``world2d.camera``: other proportions (anthropometric, see ``ANTHRO``, varied per person), sleeves
(short, long, dark), shirts (white, dark, striped, checked), skin tones (the face photo's grey
levels remapped, hands and neck to match), backgrounds (a dark curtain, a light wall, patterned
wallpaper from real textures, a room with furniture and a framed photo), lighting (gain and a
gradient), optics blur, sensor noise and JPEG compression, face sizes 35–80 px.

Labels are the estimator's angle convention (``bus_schemas.perception``: shoulder 0 down, 90 out,
180 up; elbow 0 straight, +90 bent inward toward the head). "Left" is the user's own left, drawn on
the image right.

Split once, by identity and seed: LFW faces 0–49 and the astronaut are ``dev`` (tuning), 50–99
``test`` (reporting); dev and test sessions also draw their rooms from different seeds. Frames are
generated in memory (or written to a folder by ``write_set``), never committed.

Body proportions, in units of the face breadth B (bizygomatic breadth ≈ 14 cm for adults, ≈ the
width of the LFW crop and of a frontal Haar box), from adult anthropometry: NASA-STD-3000 Vol. I
§3 (anthropometric data, 50th percentile) and Drillis & Contini's segment lengths as fractions of
stature H (head height 0.130 H, chin to shoulder 0.052 H, upper arm 0.186 H, forearm 0.146 H, hand
0.108 H, shoulder breadth 0.259 H), with B ≈ 0.08 H. People vary: each session scales limbs and
girth independently by ±10 %.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass

import cv2
import numpy as np

from bus_schemas.perception import ArmAngles
from skills.activity.poses import ARM_POSES

__all__ = ["ANTHRO", "BACKGROUNDS", "SHIRTS", "SLEEVES", "RealFrame", "RealSession", "make_set", "one_session",
           "write_set"]

# Adult proportions in face breadths B (see the module docstring for the sources).
ANTHRO = {
    "head_height": 1.63,  # vertex to chin (0.130 H / 0.08 H)
    "head_breadth": 1.1,  # 15.5 cm / 14 cm
    "chin_to_shoulder": 0.65,  # chin to the shoulder joints' line (0.052 H)
    "shoulder_half": 1.3,  # shoulder joint centre from the midline (≈ 0.8 × biacromial / 2)
    "upper_arm": 2.33,  # shoulder joint to elbow (0.186 H)
    "forearm": 1.83,  # elbow to wrist (0.146 H)
    "hand_length": 1.1,  # wrist to fingertips, a loosely closed hand (0.108 H × 0.8)
    "hand_width": 0.6,
    "upper_arm_thick": 0.72,  # sleeve breadth at the biceps
    "forearm_thick": 0.55,
    "neck_breadth": 0.8,
    "chest_half": 1.15,  # chest breadth / 2
}
BACKGROUNDS = ("curtain", "light_wall", "wallpaper", "furniture")
DARK_BACKGROUNDS = ("curtain",)
SLEEVES = ("short", "long", "dark")
SHIRTS = ("white", "dark", "striped", "checked")
FACE_BINS = ((35, 45), (45, 60), (60, 80))
REST_FRAMES = 3  # each session opens with the arms at rest (the room path's warm-up)


@dataclass(frozen=True)
class RealFrame:
    image: np.ndarray  # (480, 640) uint8
    left: ArmAngles  # the user's own left arm (image right)
    right: ArmAngles
    left_hand: tuple[float, float]  # px, hand centre
    right_hand: tuple[float, float]
    face_box: tuple[int, int, int, int]  # px, x, y, w, h of the pasted face photo
    face_px: float  # face breadth B


@dataclass(frozen=True)
class RealSession:
    """One user in one room: a sequence of frames, each a new pose, the room and person fixed."""

    split: str  # dev | test
    identity: str  # lfw-NN | astronaut
    background: str
    sleeve: str
    shirt: str
    skin: float  # mean grey of the face and hands under gain 1
    face_px: float
    frames: list[RealFrame]

    @property
    def face_bin(self) -> str:  # noqa: D102
        for lo, hi in FACE_BINS:
            if lo <= self.face_px < hi or (hi == FACE_BINS[-1][1] and self.face_px == hi):
                return f"{lo}-{hi}px"
        return "other"


def _faces() -> dict[str, np.ndarray]:
    """The real face photos, grayscale float 0–1, cropped brow-to-chin, cheek-to-cheek."""
    import skimage.data as data

    lfw = data.lfw_subset()[:100]
    out = {f"lfw-{i:02d}": lfw[i].astype(np.float32) for i in range(100)}
    astro = cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2GRAY).astype(np.float32) / 255.0
    out["astronaut"] = astro[66:163, 177:274]  # its frontal face (the Haar box on the photo)
    return out


def _textures() -> dict[str, np.ndarray]:
    import skimage.data as data

    gray = lambda a: a if a.ndim == 2 else cv2.cvtColor(a[..., :3], cv2.COLOR_RGB2GRAY)  # noqa: E731
    return {"brick": gray(data.brick()), "grass": gray(data.grass()), "gravel": gray(data.gravel()),
            "coffee": gray(data.coffee()), "chelsea": gray(data.chelsea()), "rocket": gray(data.rocket()),
            "camera": gray(data.camera()), "text": gray(data.text())}


def split_of(identity: str) -> str:
    return "test" if identity.startswith("lfw-") and int(identity[4:]) >= 50 else "dev"


# --- backgrounds ----------------------------------------------------------------------------------

def _tile(tex: np.ndarray, shape, scale: float) -> np.ndarray:
    t = cv2.resize(tex, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR)
    reps = (shape[0] // t.shape[0] + 1, shape[1] // t.shape[1] + 1)
    return np.tile(t, reps)[:shape[0], :shape[1]].astype(np.float32)


def _background(kind: str, rng: np.random.Generator, tex: dict, shape=(480, 640)) -> np.ndarray:
    h, w = shape
    x = np.arange(w, dtype=np.float32)
    if kind == "curtain":
        level = rng.uniform(10, 35)
        folds = 1.0 + 0.3 * np.sin(x / rng.uniform(15, 30) + rng.uniform(0, 6)) * np.sin(x / 70.0)
        return np.broadcast_to(level * folds, shape).astype(np.float32).copy()
    if kind == "light_wall":
        level = rng.uniform(140, 215)
        yy = np.linspace(-1, 1, h, dtype=np.float32)[:, None]
        return (level * (1.0 + rng.uniform(-0.12, 0.12) * yy + 0.0 * x[None, :])).astype(np.float32)
    if kind == "wallpaper":
        name = rng.choice(["brick", "grass", "gravel", "stripes", "damask"])
        if name in ("brick", "grass", "gravel"):
            t = _tile(tex[name], shape, rng.uniform(0.6, 1.2))
            t = (t - t.mean()) / (t.std() + 1e-6)
        elif name == "stripes":
            period = rng.uniform(14, 40)
            t = np.sign(np.sin(2 * np.pi * x / period))[None, :] * np.ones((h, 1), np.float32)
        else:  # a printed pattern of dots on a plain ground
            yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
            p = rng.uniform(24, 44)
            t = np.where(((xx % p) - p / 2) ** 2 + ((yy % p) - p / 2) ** 2 < (p / 5) ** 2, 1.0, -0.3)
        return (rng.uniform(110, 190) + rng.uniform(18, 40) * t).astype(np.float32)
    if kind == "furniture":
        img = np.full(shape, rng.uniform(120, 200), np.float32)
        # a bookshelf on one side: dark carcass, spines of random greys
        side = rng.choice([0, 1])
        x0 = int(rng.uniform(0, 60)) if side == 0 else int(rng.uniform(470, 540))
        x1 = x0 + int(rng.uniform(90, 140))
        img[40:480, x0:x1] = rng.uniform(40, 80)
        for y in range(60, 470, 90):
            xs = x0 + 6
            while xs < x1 - 10:
                bw = int(rng.uniform(6, 16))
                img[y:y + 75, xs:xs + bw] = rng.uniform(30, 230)
                xs += bw + 1
        # a framed photo on the other side
        photo = tex[rng.choice(["coffee", "chelsea", "rocket", "camera"])]
        pw, ph = int(rng.uniform(90, 140)), int(rng.uniform(70, 110))
        px = int(rng.uniform(40, 110)) if side == 1 else int(rng.uniform(430, 520))
        px = min(px, shape[1] - pw - 7)
        py = int(rng.uniform(30, 120))
        img[py - 6:py + ph + 6, px - 6:px + pw + 6] = rng.uniform(20, 60)
        img[py:py + ph, px:px + pw] = cv2.resize(photo, (pw, ph), interpolation=cv2.INTER_AREA)
        # a lamp and a sofa back low behind the user
        lx = int(rng.uniform(200, 440))
        img[int(rng.uniform(150, 250)):480, lx:lx + 6] = rng.uniform(30, 90)
        sofa_y = int(rng.uniform(330, 400))
        img[sofa_y:480, :] = rng.uniform(60, 170)
        return img
    raise ValueError(f"unknown background kind {kind!r}")


# --- the body -------------------------------------------------------------------------------------

def _direction(angle_deg: float, sign: float) -> np.ndarray:
    a = math.radians(angle_deg)
    return np.array([sign * math.sin(a), math.cos(a)])


@dataclass(frozen=True)
class Person:
    face: np.ndarray  # photo, float 0–1
    b: float  # face breadth, px
    cx: float
    chin_y: float
    skin: float
    hair: float
    shirt: str
    shirt_levels: tuple[float, float]
    sleeve: str
    sleeve_level: float
    limb: float  # limb length factor
    girth: float
    shoulder_w: float
    neck: float  # chin-to-shoulder factor

    @property
    def shoulder_y(self) -> float:
        return self.chin_y + ANTHRO["chin_to_shoulder"] * self.neck * self.b

    def joints(self, angles: ArmAngles, side: str):
        sign = 1.0 if side == "left" else -1.0
        b = self.b
        s = np.array([self.cx + sign * ANTHRO["shoulder_half"] * self.shoulder_w * b, self.shoulder_y])
        e = s + ANTHRO["upper_arm"] * self.limb * b * _direction(angles.shoulder_deg, sign)
        d = _direction(angles.shoulder_deg + angles.elbow_deg, sign)
        wrist = e + ANTHRO["forearm"] * self.limb * b * d
        hand = wrist + 0.5 * ANTHRO["hand_length"] * self.limb * b * d
        return s, e, wrist, hand, d


def _pattern(p: Person, shape) -> np.ndarray:
    h, w = shape
    a, c = p.shirt_levels
    if p.shirt in ("white", "dark"):
        return np.full(shape, a, np.float32)
    yy, xx = np.mgrid[0:h, 0:w]
    period = max(4.0, 0.32 * p.b)
    if p.shirt == "striped":
        on = (yy // (period / 2)).astype(int) % 2 == 0
    else:
        on = ((yy // period).astype(int) + (xx // period).astype(int)) % 2 == 0
    return np.where(on, a, c).astype(np.float32)


def _draw(p: Person, left: ArmAngles, right: ArmAngles, bg: np.ndarray):
    img = bg.copy()
    shape = img.shape
    b = p.b
    P = lambda q: (int(round(q[0] * 8)), int(round(q[1] * 8)))  # noqa: E731  (3 fractional bits)
    AA, SH = cv2.LINE_AA, 3

    cloth = np.zeros(shape, np.float32)  # shirt coverage
    sleeve = np.zeros(shape, np.float32)  # sleeves in their own level
    skin = np.zeros(shape, np.float32)
    sy = p.shoulder_y
    sh_half = ANTHRO["shoulder_half"] * p.shoulder_w * b
    chest = ANTHRO["chest_half"] * p.girth * b
    torso = np.array([P((p.cx - 0.45 * b, sy - 0.35 * b)), P((p.cx + 0.45 * b, sy - 0.35 * b)),
                      P((p.cx + sh_half, sy - 0.15 * b)), P((p.cx + chest, sy + 0.9 * b)),
                      P((p.cx + chest * 1.05, shape[0] + b)), P((p.cx - chest * 1.05, shape[0] + b)),
                      P((p.cx - chest, sy + 0.9 * b)), P((p.cx - sh_half, sy - 0.15 * b))], np.int32)
    cv2.fillPoly(cloth, [torso], 1.0, AA, SH)
    hands = []
    for side, ang in (("left", left), ("right", right)):
        s, e, wr, hand, d = p.joints(ang, side)
        ut = max(1, int(round(ANTHRO["upper_arm_thick"] * p.girth * b)))
        ft = max(1, int(round(ANTHRO["forearm_thick"] * p.girth * b)))
        cv2.circle(cloth, P(s), int(round(0.42 * ut * 8)), 1.0, -1, AA, SH)  # deltoid cap
        target = sleeve if p.sleeve == "dark" else cloth
        if p.sleeve == "short":
            mid = s + 0.55 * (e - s)
            cv2.line(cloth, P(s), P(mid), 1.0, ut, AA, SH)
            cv2.line(skin, P(mid), P(e), 1.0, int(ut * 0.85), AA, SH)
            cv2.line(skin, P(e), P(wr), 1.0, int(ft * 0.9), AA, SH)
        else:
            cv2.line(target, P(s), P(e), 1.0, ut, AA, SH)
            cv2.line(target, P(e), P(wr), 1.0, ft, AA, SH)
            cv2.circle(target, P(e), int(round(0.45 * ut * 8)), 1.0, -1, AA, SH)
        ang_deg = math.degrees(math.atan2(d[1], d[0]))
        hl, hw = 0.5 * ANTHRO["hand_length"] * p.limb * b, 0.5 * ANTHRO["hand_width"] * b
        cv2.ellipse(skin, P(hand), (int(hl * 8), int(hw * 8)), ang_deg, 0, 360, 1.0, -1, AA, SH)
        hands.append(tuple(map(float, hand)))
    pat = _pattern(p, shape)
    img = img * (1 - cloth) + pat * cloth
    img = img * (1 - sleeve) + p.sleeve_level * sleeve
    img = img * (1 - skin) + p.skin * skin  # hands and bare forearms in front of everything
    # neck, head (hair cap, skin), face photo
    head_h = ANTHRO["head_height"] * b
    hb = ANTHRO["head_breadth"] * b
    neck = np.zeros(shape, np.float32)
    nb = ANTHRO["neck_breadth"] * p.girth * b
    cv2.rectangle(neck, P((p.cx - nb / 2, p.chin_y - 0.4 * b)), P((p.cx + nb / 2, sy - 0.2 * b)), 1.0, -1, AA, SH)
    img = img * (1 - neck) + 0.9 * p.skin * neck
    head_c = (p.cx, p.chin_y - head_h / 2)
    hair = np.zeros(shape, np.float32)
    cv2.ellipse(hair, P((head_c[0], head_c[1] - 0.08 * b)), (int(hb / 2 * 1.06 * 8), int(head_h / 2 * 1.02 * 8)),
                0, 0, 360, 1.0, -1, AA, SH)
    img = img * (1 - hair) + p.hair * hair
    face_h = b * 1.0  # the LFW crop is square: brow to chin, cheek to cheek
    x0, y0 = int(round(p.cx - b / 2)), int(round(p.chin_y - face_h))
    fw, fh = int(round(b)), int(round(face_h))
    skull = np.zeros(shape, np.float32)
    cv2.ellipse(skull, P((p.cx, p.chin_y - 0.55 * b)), (int(hb / 2 * 0.95 * 8), int(0.62 * b * 8)),
                0, 0, 360, 1.0, -1, AA, SH)
    img = img * (1 - skull) + p.skin * skull
    photo = cv2.resize(p.face, (fw, fh), interpolation=cv2.INTER_CUBIC if fw > p.face.shape[1] else cv2.INTER_AREA)
    photo = photo - photo.mean()
    photo = p.skin + photo * (p.skin / 0.45 * 0.9 / 1.0)  # the photo's contrast, at this skin's level
    m = np.zeros((fh, fw), np.float32)
    cv2.ellipse(m, (fw // 2, fh // 2), (int(fw * 0.52), int(fh * 0.56)), 0, 0, 360, 1.0, -1)
    m = cv2.GaussianBlur(m, (0, 0), max(0.8, 0.05 * fw))
    ys, xs = slice(max(0, y0), min(shape[0], y0 + fh)), slice(max(0, x0), min(shape[1], x0 + fw))
    sub = m[ys.start - y0:ys.stop - y0, xs.start - x0:xs.stop - x0]
    img[ys, xs] = img[ys, xs] * (1 - sub) + photo[ys.start - y0:ys.stop - y0, xs.start - x0:xs.stop - x0] * sub
    return img, hands[0], hands[1], (x0, y0, fw, fh)


def _finish(img: np.ndarray, rng: np.random.Generator, light: dict) -> np.ndarray:
    img = cv2.GaussianBlur(img, (0, 0), light["blur"])
    grad = 1.0 + light["gradient"] * np.linspace(-1, 1, img.shape[1], dtype=np.float32)
    img = img * (light["gain"] * grad)[None, :]
    img = img + rng.standard_normal(img.shape, dtype=np.float32) * np.float32(light["noise"])
    out = np.clip(img + 0.5, 0, 255).astype(np.uint8)
    ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, int(light["jpeg"])])
    return cv2.imdecode(buf, cv2.IMREAD_GRAYSCALE)


def _fits(p: Person, left: ArmAngles, right: ArmAngles, shape=(480, 640)) -> bool:
    """Both arms in the frame (a hand may leave it at the bottom), beside the head, not crossing the midline."""
    for side, ang in (("left", left), ("right", right)):
        s, e, wr, hand, d = p.joints(ang, side)
        tip = hand + 0.6 * ANTHRO["hand_length"] * p.limb * p.b * d
        for q in (e, wr, hand, tip):
            # the sides and top of the frame hold the arm; an arm may leave it at the bottom edge
            # (a camera at the waist sees a seated user's lap in part, a user close to it not at all)
            if not (0.15 * p.b <= q[0] <= shape[1] - 0.15 * p.b and 0.15 * p.b <= q[1]):
                return False
            if (q[0] - p.cx) * (1 if side == "left" else -1) < 0.9 * p.b and q[1] < p.chin_y + 0.3 * p.b:
                return False  # a hand over the face is not a planar side pose
        if (hand[0] - p.cx) * (1 if side == "left" else -1) < 0.3 * p.b:
            return False
    return True


def _person(face: np.ndarray, rng: np.random.Generator, face_px: float, sleeve: str, shirt: str,
            skin: float | None = None) -> Person:
    skin = float(rng.uniform(60, 215)) if skin is None else float(skin)
    if shirt == "white":
        levels = (float(rng.uniform(205, 245)),) * 2
    elif shirt == "dark":
        levels = (float(rng.uniform(45, 85)),) * 2
    else:
        hi, lo = float(rng.uniform(150, 235)), float(rng.uniform(35, 90))
        levels = (hi, lo)
    return Person(face=face, b=face_px, cx=float(320 + rng.uniform(-25, 25)), chin_y=0.0, skin=skin,
                  hair=float(rng.uniform(25, 220)), shirt=shirt, shirt_levels=levels, sleeve=sleeve,
                  sleeve_level=float(rng.uniform(45, 80)), limb=float(rng.uniform(0.9, 1.1)),
                  girth=float(rng.uniform(0.9, 1.15)), shoulder_w=float(rng.uniform(0.9, 1.08)),
                  neck=float(rng.uniform(0.75, 1.15)))


def _jittered(rng, pose: ArmAngles) -> ArmAngles:
    return ArmAngles(pose.shoulder_deg + float(rng.uniform(-8, 8)), max(0.0, pose.elbow_deg + float(rng.uniform(-10, 10))))


def make_session(identity: str, face: np.ndarray, background: str, sleeve: str, shirt: str, face_px: float,
                 frames: int, rng: np.random.Generator, tex: dict, rest_frames: int = REST_FRAMES,
                 skin: float | None = None, cx: float | None = None) -> RealSession | None:
    """One session: a person placed so the most poses fit; ``rest_frames`` with the arms resting at
    the sides (the coach greets first), then ``frames`` library poses that fit."""
    from dataclasses import replace

    p = _person(face, rng, face_px, sleeve, shirt, skin)
    if cx is not None:
        p = replace(p, cx=float(cx))
    # shoulders low enough for raised arms when the face is small, else as low as the frame allows
    reach_up = (ANTHRO["upper_arm"] + ANTHRO["forearm"] + ANTHRO["hand_length"]) * p.limb * face_px
    shoulder_y = min(max(reach_up + 0.3 * face_px, 250.0), 480 - 1.3 * face_px)
    chin_y = shoulder_y - ANTHRO["chin_to_shoulder"] * p.neck * face_px + float(rng.uniform(-6, 6))
    p = replace(p, chin_y=chin_y)
    if chin_y - ANTHRO["head_height"] * face_px < 2:
        return None
    bg = _background(background, rng, tex)
    if background == "curtain":
        # dark sleeves, yet lighter than the black curtain: else no grey threshold separates them
        p = replace(p, sleeve_level=max(p.sleeve_level, float(np.percentile(bg, 95)) + 22.0))
    light = {"gain": float(rng.uniform(0.6, 1.25)), "gradient": float(rng.uniform(-0.25, 0.25)),
             "noise": float(rng.uniform(2, 9)), "blur": float(rng.uniform(0.5, 1.2)), "jpeg": float(rng.uniform(40, 90))}
    poses = list(ARM_POSES.values())
    out = []
    for k in range(rest_frames + frames):
        for _ in range(300):
            if k < rest_frames:  # the greeting: arms resting at the sides
                left, right = (_jittered(rng, ARM_POSES["down"]) for _ in range(2))
            else:
                left, right = (_jittered(rng, poses[rng.integers(len(poses))]) for _ in range(2))
            if _fits(p, left, right):
                break
        else:
            return None
        img, lh, rh, box = _draw(p, left, right, bg)
        out.append(RealFrame(_finish(img, rng, light), left, right, lh, rh, box, face_px))
    return RealSession(split_of(identity), identity, background, sleeve, shirt, p.skin * light["gain"], face_px, out)


def make_set(split: str, sessions_per_kind: int = 6, frames: int = 8, seed: int = 0) -> list[RealSession]:
    """Sessions of one split: every background kind × ``sessions_per_kind`` users, conditions cycled."""
    if split not in ("dev", "test"):
        raise ValueError(f"split must be 'dev' or 'test', not {split!r}")
    faces = {k: v for k, v in _faces().items() if split_of(k) == split}
    ids = sorted(faces)
    tex = _textures()
    rng = np.random.default_rng((seed, 0 if split == "dev" else 1))
    out: list[RealSession] = []
    n = 0
    for background in BACKGROUNDS:
        made = 0
        while made < sessions_per_kind:
            identity = ids[int(rng.integers(len(ids)))]
            sleeve, shirt = SLEEVES[n % 3], SHIRTS[(n // 3) % 4]
            lo, hi = FACE_BINS[(n + n // 3) % 3]  # not in step with the sleeves
            face_px = float(rng.uniform(lo, hi))
            n += 1
            s = make_session(identity, faces[identity], background, sleeve, shirt, face_px, frames, rng, tex)
            if s is not None:
                out.append(s)
                made += 1
    return out


def write_set(folder: str, sessions: list[RealSession]) -> str:
    """PNG frames and one ``labels.json`` in ``folder`` (for looking at them; the bench works in memory)."""
    os.makedirs(folder, exist_ok=True)
    labels = []
    for i, s in enumerate(sessions):
        for j, fr in enumerate(s.frames):
            name = f"{s.split}-{i:03d}-{j:02d}.png"
            cv2.imwrite(os.path.join(folder, name), fr.image)
            labels.append({"file": name, "split": s.split, "identity": s.identity, "background": s.background,
                           "sleeve": s.sleeve, "shirt": s.shirt, "face_px": s.face_px, "face_box": fr.face_box,
                           "left": [fr.left.shoulder_deg, fr.left.elbow_deg],
                           "right": [fr.right.shoulder_deg, fr.right.elbow_deg]})
    path = os.path.join(folder, "labels.json")
    with open(path, "w") as fh:
        json.dump(labels, fh, indent=1)
    return path


def one_session(identity: str, background: str, sleeve: str = "long", shirt: str = "white", face_px: float = 45.0,
                frames: int = 4, seed: int = 0, skin: float | None = None, cx: float | None = None,
                rest_frames: int = REST_FRAMES) -> RealSession:
    """One session with the conditions given (for tests); ValueError if the poses do not fit the frame."""
    faces = _faces()
    if identity not in faces:
        raise ValueError(f"unknown identity {identity!r}")
    s = make_session(identity, faces[identity], background, sleeve, shirt, face_px, frames,
                     np.random.default_rng(seed), _textures(), rest_frames, skin, cx)
    if s is None:
        raise ValueError("no poses fit the frame for these conditions")
    return s
