"""Arm poses of real photographed faces (``agents.tools.bench.vision_set``): the seed path and the room path.

Scored per session in order (each session is one user in one room; the estimator is fresh per
session; each opens with ``REST_FRAMES`` frames of arms at rest): gesture accuracy (the nearest library pose of the estimate equals that of the truth,
per arm and frame), median |Δ| of shoulder and elbow angles (a missing arm counts 180°), and face
found: among frames where a plain full-resolution Haar search (frontal alt2, scaleFactor 1.1,
3 neighbours, 20 px minimum) finds the true face, those where the estimator's face box (detected
or kept) is centred within 0.3 box widths of it. The room path learns its background from the
session's frames (every frame joins it here, as each shows a new pose); the opening rest frames
are its warm-up and are scored apart (``warmup``) for both paths.
"""
from __future__ import annotations

import time
from collections import defaultdict

import cv2
import numpy as np

from skills.activity import ArmPoseConfig, ArmPoseEstimator, nearest_pose

from agents.tools.bench.vision_set import REST_FRAMES

ROOM_WARMUP = REST_FRAMES  # the sessions' opening frames, arms at rest
ROOM_KINDS = ("light_wall", "wallpaper", "furniture")


_REFERENCE: dict[int, bool] = {}


def reference_face(cascade, image: np.ndarray, box) -> bool:
    """Whether the plain full-resolution Haar search finds the true face in ``image`` (kept per image)."""
    key = id(image)
    if key not in _REFERENCE:
        _REFERENCE[key] = _reference_face(cascade, image, box)
    return _REFERENCE[key]


def _reference_face(cascade, image: np.ndarray, box) -> bool:
    x, y, w, h = box
    faces = cascade.detectMultiScale(image, 1.1, 3, minSize=(20, 20))
    return any(abs(fx + fw / 2 - x - w / 2) < 0.3 * w and abs(fy + fh / 2 - y - h / 2) < 0.3 * w
               for fx, fy, fw, fh in faces)


class Tally:
    """Counts per condition key: arms right, arms, errors, faces found / referenced."""

    def __init__(self) -> None:
        self.rows = defaultdict(lambda: {"right": 0, "arms": 0, "errors": [], "face": 0, "face_ref": 0})

    def add(self, keys, right: int, arms: int, errors: list[float], face: int, face_ref: int) -> None:
        for k in keys:
            r = self.rows[k]
            r["right"] += right
            r["arms"] += arms
            r["errors"] += errors
            r["face"] += face
            r["face_ref"] += face_ref

    def summary(self, key) -> dict:
        r = self.rows.get(key)
        if r is None or r["arms"] == 0:
            return {"accuracy": None, "median_deg": None, "arms": 0, "face_found": None}
        return {"accuracy": r["right"] / r["arms"], "median_deg": float(np.median(r["errors"])), "arms": r["arms"],
                "face_found": r["face"] / r["face_ref"] if r["face_ref"] else None, "face_ref": r["face_ref"]}

    def table(self) -> dict:
        return {"/".join(k): self.summary(k) for k in sorted(self.rows)}


def evaluate(sessions, vision: str, cascade, warmup: int = 0) -> tuple[Tally, dict]:
    """Run ``vision`` ("seed" | "room" | "auto") over sessions; tallies by condition and the timing."""
    tally = Tally()
    cpu, frames = 0.0, 0
    chosen = defaultdict(int)
    cfg = ArmPoseConfig(vision=vision, room_bg_every=1)
    for s in sessions:
        est = ArmPoseEstimator(cfg, cascade=cascade)
        for i, fr in enumerate(s.frames):
            c0 = time.process_time()
            res = est.process(fr.image)
            dt = time.process_time() - c0
            if i > 0:
                cpu += dt
                frames += 1
            ref = reference_face(cascade, fr.image, fr.face_box)
            face = 0
            if ref and est.faces.last is not None:
                fx, fy, fw, fh = est.faces.last
                x, y, w, h = fr.face_box
                face = int(abs(fx + fw / 2 - x - w / 2) < 0.3 * w and abs(fy + fh / 2 - y - h / 2) < 0.3 * w)
            right, errors = 0, []
            for side, truth in (("left", fr.left), ("right", fr.right)):
                e = res.arm(side)
                right += nearest_pose(e.angles if e else None) == nearest_pose(truth)
                errors += [180.0, 180.0] if e is None else [abs(e.angles.shoulder_deg - truth.shoulder_deg),
                                                            abs(e.angles.elbow_deg - truth.elbow_deg)]
            phase = "warmup" if i < warmup else "scored"
            keys = [(phase, "all"), (phase, s.background), (phase, "sleeve", s.sleeve), (phase, "shirt", s.shirt),
                    (phase, "face", s.face_bin), (phase, s.background, s.sleeve, s.face_bin)]
            if s.background in ROOM_KINDS:
                keys.append((phase, "room"))
            tally.add(keys, right, 2, errors, face, int(ref))
        chosen[f"{s.background}->{est.vision}"] += 1
    return tally, {"fps": frames / cpu if cpu else 0.0, "frames": frames, "chosen": dict(chosen)}


def timed_fps(sessions, vision: str, cascade, repeats: int = 1) -> float:
    """Frames per CPU second of ``process`` alone, each session's first frame (the face acquisition)
    apart, and on the room path its opening rest frames (the background's warm-up).

    The room path samples its background every 10th frame in a session; a session here is too short
    for that to fill the warm-up, so the opening rest frames all join it (untimed), and the timed
    frames then sample it every 10th frame as a session would: without the warm-up no mask is ever
    made and the figure would time a path that does nothing.
    """
    cpu, frames = 0.0, 0
    untimed = ROOM_WARMUP if vision == "room" else 1
    for _ in range(repeats):
        for s in sessions:
            est = ArmPoseEstimator(ArmPoseConfig(vision=vision, room_bg_every=1), cascade=cascade)
            for i, fr in enumerate(s.frames):
                if i == ROOM_WARMUP:
                    est.room.every = 10
                c0 = time.process_time()
                est.process(fr.image)
                if i >= untimed:
                    cpu += time.process_time() - c0
                    frames += 1
    return frames / cpu if cpu else 0.0


def with_one_thread(fn, *args, **kw):
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        return fn(*args, **kw)
    finally:
        cv2.setNumThreads(threads)
