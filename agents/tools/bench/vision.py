"""Arm-pose recognition: fps at 640×480 on one core, angle error and gesture accuracy vs the seed's way.

Fasola §4.5 reports 20 fps on a 2.4 GHz Core 2 Duo and no accuracy figure. Here both pipelines run
on the same rendered frames (``world2d.camera``; users of varied size, girth, clothing, skin and hair,
lighting 0.45–1.35 with a gradient, sensor noise σ 3–15), one OpenCV thread:

* ours — ``RENDER_OURS``: half-size segmentation thresholded from the face, face tracked in a shrunk region,
  geodesic hands, link-axis elbows;
* baseline — ``SEED_BASELINE``: the text's pipeline at full size, the frontal cascade on the whole
  frame every frame (scaleFactor 1.1), the extrema hand rules and the raw farthest-from-line elbow
  pixel, with the experimenter's threshold set once per session (Otsu on its first frame). Both get
  our 3×3 opening and arm region, so the comparison isolates face handling, resolution and steps 3–4.

Each session is one user; every frame shows a new pose. Gesture accuracy: per arm and frame, the
nearest pose of the seven-pose library (``skills.activity.poses``, ±20°/±25°) must be the one shown
(shown = a library pose plus jitter well inside tolerance). Angle error: uniformly random planar poses
beside the body (shoulder 0–180°, elbow 0–130°), |Δ| of shoulder and elbow pooled. The ``_hard``
rows repeat both on harsher rooms (no target: they show where the method starts to bend).
"""
from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import cv2
import numpy as np

from agents.tools.bench.rows import result
from bus_schemas.perception import ArmAngles
from skills.activity import ARM_POSES, RENDERER_BODY, SEED_BASELINE, ArmPoseConfig, ArmPoseEstimator, nearest_pose
from skills.activity.face import load_cascade
from world2d.camera import CameraSettings, RenderedFrame, pose_is_clear, render_user
from world2d.camera_scenes import random_appearance, random_pose, random_settings

# The renderer's frames are read with its own proportions (its head is ≈ 1.4× too large for its
# body, see skills.activity.config.RENDERER_BODY); its torso box is the drawn torso.
RENDER_OURS = ArmPoseConfig(body=RENDERER_BODY, vision="seed", measure_torso=False)
RENDER_BASE = replace(SEED_BASELINE, body=RENDERER_BODY)
SEED_FPS = 20.0
SEED_FPS_SOURCE = "Fasola 2014 §4.5: 20 fps on a 2.4 GHz Core 2 Duo"
BASELINE_NAME = "seed-style: full-frame Haar every frame, extrema hands, pixel elbows, full size"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--sessions", type=int, default=16, help="users (and rooms) per frame set (default 16)")
    parser.add_argument("--frames", type=int, default=8, help="frames per session (default 8)")
    parser.add_argument("--seed", type=int, default=2014)
    parser.add_argument("--real-sessions", type=int, default=6,
                        help="real-face sessions per background kind and split (default 6; 0 skips the real set)")
    parser.add_argument("--real-frames", type=int, default=10, help="frames per real-face session (default 10)")
    parser.add_argument("--write-real", metavar="DIR", help="also write the real-face frames and labels to DIR")
    parser.add_argument("--session", type=float, default=0.0, metavar="MINUTES",
                        help="also time a camera coaching session this long (e.g. 20; target 60 s wall per 20 min)")


@dataclass
class Session:
    frames: list[RenderedFrame]


def _jittered(rng: np.random.Generator, pose: ArmAngles) -> ArmAngles:
    return ArmAngles(pose.shoulder_deg + float(rng.uniform(-8, 8)), max(0.0, pose.elbow_deg + float(rng.uniform(-10, 10))))


def _library_pair(rng: np.random.Generator, appearance, settings) -> tuple[ArmAngles, ArmAngles]:
    poses = list(ARM_POSES.values())
    for _ in range(500):
        left, right = (_jittered(rng, poses[rng.integers(len(poses))]) for _ in range(2))
        if pose_is_clear(left, right, appearance, settings):
            return left, right
    raise RuntimeError("no clear library pose pair")


def hard_settings(rng: np.random.Generator) -> CameraSettings:
    """Beyond the main ranges: noise σ 15–25, lighting 0.3–1.6 with a ±35 % gradient, a greyer curtain."""
    return CameraSettings(backdrop=float(rng.uniform(10, 45)), gain=float(rng.uniform(0.3, 1.6)),
                          gain_gradient=float(rng.uniform(-0.35, 0.35)), noise_sigma=float(rng.uniform(15, 25)))


def make_sessions(rng: np.random.Generator, sessions: int, frames: int, library: bool,
                  room: Callable[[np.random.Generator], CameraSettings] = random_settings) -> list[Session]:
    out = []
    for _ in range(sessions):
        appearance, settings = random_appearance(rng), room(rng)
        shown = []
        for _ in range(frames):
            left, right = _library_pair(rng, appearance, settings) if library else random_pose(rng, appearance, settings)
            shown.append(render_user(left, right, appearance=appearance, settings=settings, rng=rng))
        out.append(Session(shown))
    return out


@dataclass
class Timing:
    cpu_s: float = 0.0  # CPU seconds in process(), frames after each session's first
    wall_s: float = 0.0
    frames: int = 0
    first_cpu_s: float = 0.0  # CPU seconds of each session's first frame (face acquisition)
    sessions: int = 0

    @property
    def fps(self) -> float:
        return self.frames / self.cpu_s if self.cpu_s else 0.0


def motion_sessions(rng: np.random.Generator, sessions: int, frames: int) -> list[Session]:
    """Both arms sweeping smoothly (shoulder 15–165°, elbow 0–90°, 2–6° per frame), for the motion variant."""
    out = []
    while len(out) < sessions:
        appearance, settings = random_appearance(rng), random_settings(rng)
        phase, rate = rng.uniform(0, 2 * np.pi, 4), rng.uniform(0.035, 0.08, 4)
        shown = []
        for i in range(frames):
            c = 0.5 - 0.5 * np.cos(phase + rate * i)
            left, right = ArmAngles(15 + 150 * c[0], 90 * c[1]), ArmAngles(15 + 150 * c[2], 90 * c[3])
            if not pose_is_clear(left, right, appearance, settings):
                break
            shown.append(render_user(left, right, appearance=appearance, settings=settings, rng=rng))
        if len(shown) == frames:
            out.append(Session(shown))
    return out


def run_sessions(config: ArmPoseConfig, sessions: list[Session], cascade, per_session_threshold: bool = False):
    """Process every session with a fresh estimator; returns (frame, result) pairs and the timing.

    Time is the process's CPU time (one OpenCV thread), so other work on a shared machine does not
    count against the pipeline; wall time is kept too. A session's first frame acquires the face on
    the whole frame and is timed apart: in a 20-minute session it is one frame in 24 000.
    """
    results, timing = [], Timing()
    for session in sessions:
        cfg = config
        if per_session_threshold:  # the experimenter sets the threshold for this session's light
            otsu, _ = cv2.threshold(session.frames[0].image, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
            cfg = replace(config, threshold=int(otsu))
        est = ArmPoseEstimator(cfg, cascade=cascade)
        timing.sessions += 1
        for i, frame in enumerate(session.frames):
            c0, w0 = time.process_time(), time.perf_counter()
            res = est.process(frame.image)
            c1, w1 = time.process_time(), time.perf_counter()
            if i == 0:
                timing.first_cpu_s += c1 - c0
            else:
                timing.cpu_s += c1 - c0
                timing.wall_s += w1 - w0
                timing.frames += 1
            results.append((frame, res))
    return results, timing


def score(results, skip_missing: bool = False) -> dict:
    """Pooled |Δ| of shoulder and elbow, gesture accuracy and hand failures over (frame, result) pairs.

    A missing arm counts as a 180° error, a wrong gesture and a hand failure, unless ``skip_missing``
    (the motion variant has nothing to say before the first motion); ``coverage`` counts them.
    """
    errors, correct, arms, hand_fail, found = [], 0, 0, 0, 0
    for frame, res in results:
        t = frame.truth
        for side, truth in (("left", t.left_angles), ("right", t.right_angles)):
            est = res.arm(side)
            if est is None and skip_missing:
                arms += 1
                continue
            arms += 1
            correct += nearest_pose(est.angles if est else None) == nearest_pose(truth)
            if est is None:
                errors += [180.0, 180.0]
                hand_fail += 1
                continue
            found += 1
            errors += [abs(est.angles.shoulder_deg - truth.shoulder_deg), abs(est.angles.elbow_deg - truth.elbow_deg)]
            geo = getattr(t, side)
            hand_fail += float(np.hypot(*np.subtract(est.points.hand, geo.hand))) > 0.5 * t.face_width_px
    e = np.array(errors) if errors else np.array([np.nan])
    return {"median": float(np.median(e)), "p90": float(np.percentile(e, 90)), "accuracy": correct / max(arms, 1),
            "hand_failures": hand_fail / max(arms, 1), "arms": arms, "coverage": found / max(arms, 1)}


def run(args) -> list[dict]:
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        out = _run(args)
    finally:
        cv2.setNumThreads(threads)
    if args.session > 0:
        from agents.tools.bench.vision_session import rows

        out += rows(args.session)
    return out


def _run(args) -> list[dict]:
    rng = np.random.default_rng(args.seed)
    cascade = load_cascade(ArmPoseConfig().cascade)
    library = make_sessions(rng, args.sessions, args.frames, library=True)
    random_sets = make_sessions(rng, args.sessions, args.frames, library=False)
    everything = library + random_sets

    ours_lib, t_lib = run_sessions(RENDER_OURS, library, cascade)
    ours_rand, t_rand = run_sessions(RENDER_OURS, random_sets, cascade)
    human_rand, _ = run_sessions(ArmPoseConfig(vision="seed"), random_sets, cascade)
    human_lib, _ = run_sessions(ArmPoseConfig(vision="seed"), library, cascade)
    _, t_ours = run_sessions(RENDER_OURS, everything, cascade)  # the timing pass, warm
    base_lib, _ = run_sessions(RENDER_BASE, library, cascade, per_session_threshold=True)
    base_rand, t_base = run_sessions(RENDER_BASE, random_sets, cascade, per_session_threshold=True)
    far_rand, _ = run_sessions(replace(RENDER_OURS, hand_rule="farthest", elbow_rule="pixel"), random_sets, cascade)
    hard_lib = make_sessions(rng, args.sessions, args.frames, library=True, room=hard_settings)
    hard_rand = make_sessions(rng, args.sessions, args.frames, library=False, room=hard_settings)
    hard = {name: (score(run_sessions(cfg, hard_lib, cascade, seed)[0]), score(run_sessions(cfg, hard_rand, cascade, seed)[0]))
            for name, cfg, seed in (("ours", RENDER_OURS, False), ("base", RENDER_BASE, True))}

    moving = motion_sessions(rng, max(2, args.sessions // 4), 40)
    motion = score(run_sessions(replace(RENDER_OURS, segmentation="motion", kalman=True), moving, cascade)[0],
                   skip_missing=True)
    still = score(run_sessions(RENDER_OURS, moving, cascade)[0], skip_missing=True)

    real_rows = _real_rows(args, cascade) if args.real_sessions > 0 and _have_real_faces() else []
    acc, acc_b = score(ours_lib), score(base_lib)
    err_h, acc_h = score(human_rand), score(human_lib)
    err, err_b, err_f = score(ours_rand), score(base_rand), score(far_rand)
    fps = {"frames": t_ours.frames, "resolution": "640x480", "threads": 1, "clock": "process CPU time",
           "wall_fps": t_ours.frames / t_ours.wall_s if t_ours.wall_s else None,
           "acquisition_ms": 1e3 * t_ours.first_cpu_s / max(t_ours.sessions, 1)}
    return [
        result("pipeline_fps", "fps", t_ours.fps, t_base.fps, BASELINE_NAME, "higher", 200.0,
               baseline_frames=t_base.frames, **fps),
        result("pipeline_fps_vs_seed", "fps", t_ours.fps, SEED_FPS, SEED_FPS_SOURCE, "higher", 200.0, **fps),
        result("median_arm_angle_error", "deg", err["median"], err_b["median"], BASELINE_NAME, "lower", 5.0,
               p90_deg=err["p90"], baseline_p90_deg=err_b["p90"], arm_samples=err["arms"]),
        result("gesture_accuracy", "fraction", acc["accuracy"], acc_b["accuracy"], BASELINE_NAME, "higher", 0.98,
               library=sorted(ARM_POSES), arm_samples=acc["arms"]),
        result("renderer_with_human_ratios_median_error", "deg", err_h["median"], err["median"],
               "the renderer's own proportions (RENDERER_BODY)", "lower", None, p90_deg=err_h["p90"],
               gesture_accuracy=acc_h["accuracy"],
               definition="the renderer's frames read with the anthropometric BodyRatios() a person gets"),
        result("gesture_accuracy_hard", "fraction", hard["ours"][0]["accuracy"], hard["base"][0]["accuracy"],
               BASELINE_NAME, "higher", None, conditions=hard_settings.__doc__),
        result("median_arm_angle_error_hard", "deg", hard["ours"][1]["median"], hard["base"][1]["median"],
               BASELINE_NAME, "lower", None, p90_deg=hard["ours"][1]["p90"], conditions=hard_settings.__doc__),
        result("motion_variant_median_error", "deg", motion["median"], still["median"],
               "the curtain pipeline on the same frames", "lower", None, coverage=motion["coverage"],
               p90_deg=motion["p90"], definition="frame differencing + Kalman on both arms sweeping; "
               "coverage = arm-frames with an estimate"),
        result("hand_failure_rate", "fraction", err["hand_failures"], err_f["hand_failures"],
               "farthest-from-shoulder hand pixel (vision-facts.md)", "lower", None,
               definition="hand estimate more than half a face width from the true hand centre"),
    ] + real_rows


def _have_real_faces() -> bool:
    """The real-face set is built from photos bundled in scikit-image, a dev extra: say so, once."""
    try:
        import skimage.data  # noqa: F401
    except ImportError:
        print("hearth bench vision: the real-face set needs scikit-image (pip install -e '.[dev]'); "
              "reporting the renderer's frames only", file=sys.stderr)
        return False
    return True


def _real_rows(args, cascade) -> list[dict]:
    """The real-face set (``vision_set``): seed path on the dark curtain, room path in rooms, both splits."""
    from agents.tools.bench.vision_real import ROOM_WARMUP, evaluate, timed_fps
    from agents.tools.bench.vision_set import make_set, write_set

    sets = {split: make_set(split, args.real_sessions, args.real_frames, seed=args.seed) for split in ("dev", "test")}
    if args.write_real:
        write_set(args.write_real, sets["dev"] + sets["test"])
    out, tables = {}, {}
    for split, sessions in sets.items():
        dark = [s for s in sessions if s.background == "curtain"]
        rooms = [s for s in sessions if s.background != "curtain"]
        seed_t, _ = evaluate(dark, "seed", cascade, warmup=ROOM_WARMUP)
        room_t, _ = evaluate(rooms, "room", cascade, warmup=ROOM_WARMUP)
        seed_all, _ = evaluate(sessions, "seed", cascade, warmup=ROOM_WARMUP)
        auto_t, auto_info = evaluate(sessions, "auto", cascade, warmup=ROOM_WARMUP)
        out[split] = {"seed_dark": seed_t.summary(("scored", "curtain")),
                      "room_rooms": room_t.summary(("scored", "room")),
                      "room_warmup": room_t.summary(("warmup", "room")),
                      "seed_rooms": seed_all.summary(("scored", "room")),
                      "auto_all": auto_t.summary(("scored", "all")), "auto_chosen": auto_info["chosen"],
                      "face_all": auto_t.summary(("scored", "all"))}
        tables[split] = {"seed_path": seed_all.table(), "room_path": room_t.table()}
    dark = [s for s in sets["test"] if s.background == "curtain"]
    rooms = [s for s in sets["test"] if s.background != "curtain"]
    seed_fps, room_fps = timed_fps(dark, "seed", cascade), timed_fps(rooms, "room", cascade)
    dev, test = out["dev"], out["test"]
    src = "real faces (scikit-image LFW + astronaut) on our anthropometric body drawing; see agents/tools/bench/vision_set.py"
    return [
        result("real_seed_gesture_accuracy_dark", "fraction", test["seed_dark"]["accuracy"], None, "", "higher", 0.95,
               dev=dev["seed_dark"]["accuracy"], arm_samples=test["seed_dark"]["arms"], set=src, split="test",
               per_condition=tables),
        result("real_seed_median_error_dark", "deg", test["seed_dark"]["median_deg"], None, "", "lower", 8.0,
               dev=dev["seed_dark"]["median_deg"], split="test"),
        result("real_room_gesture_accuracy", "fraction", test["room_rooms"]["accuracy"],
               test["seed_rooms"]["accuracy"], "the seed path on the same room frames", "higher", 0.85,
               dev=dev["room_rooms"]["accuracy"], median_deg=test["room_rooms"]["median_deg"],
               warmup_accuracy=test["room_warmup"]["accuracy"], warmup_frames=ROOM_WARMUP, split="test"),
        result("real_auto_gesture_accuracy", "fraction", test["auto_all"]["accuracy"], None, "", "higher", None,
               dev=dev["auto_all"]["accuracy"], chosen=test["auto_chosen"], split="test"),
        result("real_face_found", "fraction", test["face_all"]["face_found"], None,
               "frames where a full-resolution Haar search finds the face (auto path, all rooms)", "higher", 0.98,
               dev=dev["face_all"]["face_found"], reference_frames=test["face_all"]["face_ref"], split="test"),
        result("real_seed_fps", "fps", seed_fps, None, "", "higher", 200.0, resolution="640x480", threads=1),
        result("real_room_fps", "fps", room_fps, None, "", "higher", 30.0, resolution="640x480", threads=1,
               background_every=10),
    ]
