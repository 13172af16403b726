"""``perception``: the coach's eyes — camera frames in, the user's arm state out (Fasola §4.5).

Listens to the world's camera (``world/camera``) or reads a real camera / video file through
``cv2.VideoCapture``; publishes ``perception/arm_pose`` (``UserArmState``) for every frame, with
``present`` False when nobody sits in front of the camera. The recognition itself is the pure
``skills.activity.ArmPoseEstimator``; this module only decodes frames and binds it to keys.

Frames are processed on the event loop: ≈ 3–5 ms each (one full-frame face search, ≈ 25 ms, when a
user first appears). With ``overlap`` (the simulated coach session) a world frame is recognised on
a worker thread while the loop goes on (the world draws the next frame meanwhile, on the other
core) and its arm state is published when the next frame arrives, after waiting for it: one camera
period late, like a real camera's latency, and at the same virtual instant on every run of a seed.
The camera subscription keeps only the newest frame, so a slow consumer skips frames rather than
falling behind.
"""
from __future__ import annotations

import sys

import cv2
import msgspec
import numpy as np

from bus_schemas import perception as PER
from bus_schemas import world as W
from agents.runtime.agent import Agent, on
from skills.activity import RENDERER_BODY, ArmPoseConfig, ArmPoseError, ArmPoseEstimator

SEGMENTATIONS = ("threshold", "motion")
OVERLAP_SWITCH_INTERVAL_S = 0.001  # GIL switch interval while recognition overlaps the loop (see on_camera)
VISIONS = ("seed", "room", "auto")


class PerceptionAgentConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    source: str = "world"  # "world" (the world/camera topic), a device index ("0") or a video file path
    rate_hz: float = 20.0  # frames per second read from a device or file (the seed's camera: 20 fps)
    threshold: int | None = None  # step 1: the experimenter's grey threshold; None = Otsu per frame
    segmentation: str = "threshold"  # "threshold" (black curtain) or "motion" (frame differencing)
    vision: str = "auto"  # "seed" (threshold: the dark curtain), "room" (learned background), "auto" per session
    body: str = "human"  # body proportions: "human" (anthropometric) or "renderer" (world2d.camera's figure)
    kalman: bool = False  # Kalman filtering of hands and elbows (seed §4.5; on by default for motion)
    loop_file: bool = False  # restart a video file at its end
    overlap: bool = False  # world frames: recognise on a worker thread, publish one frame late (see on_camera)

    def __post_init__(self) -> None:
        if self.body not in ("human", "renderer"):
            raise ValueError(f"body must be 'human' or 'renderer', got {self.body!r}")
        if self.vision not in VISIONS:
            raise ValueError(f"vision must be one of {VISIONS}, got {self.vision!r}")
        if self.segmentation not in SEGMENTATIONS:
            raise ValueError(f"segmentation must be one of {SEGMENTATIONS}, got {self.segmentation!r}")
        if not 0.5 <= self.rate_hz <= 240.0:
            raise ValueError(f"rate_hz must be within 0.5..240, got {self.rate_hz}")
        if self.threshold is not None and not 0 <= self.threshold <= 255:
            raise ValueError(f"threshold must be within 0..255 (or null for Otsu), got {self.threshold}")

    def estimator_config(self) -> ArmPoseConfig:
        body = {"body": RENDERER_BODY, "measure_torso": False} if self.body == "renderer" else {}
        return ArmPoseConfig(threshold=self.threshold, segmentation=self.segmentation, vision=self.vision, **body,
                             kalman=self.kalman or self.segmentation == "motion")


def decode_frame(msg: W.CameraFrame) -> np.ndarray:
    """The grayscale image in a ``CameraFrame`` ("mono8" raw rows or "png"); ValueError if malformed."""
    if msg.encoding == "mono8":
        if msg.width <= 0 or msg.height <= 0 or len(msg.data) != msg.width * msg.height:
            raise ValueError(f"mono8 frame {msg.frame_seq}: {len(msg.data)} bytes for {msg.width}×{msg.height}")
        return np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.width)
    if msg.encoding == "png":
        img = cv2.imdecode(np.frombuffer(msg.data, np.uint8), cv2.IMREAD_GRAYSCALE)
        if img is None:
            raise ValueError(f"png frame {msg.frame_seq} does not decode")
        if img.shape != (msg.height, msg.width):
            raise ValueError(f"png frame {msg.frame_seq} is {img.shape[1]}×{img.shape[0]}, "
                             f"header says {msg.width}×{msg.height}")
        return img
    raise ValueError(f"frame {msg.frame_seq}: unknown encoding {msg.encoding!r} (mono8 or png)")


class PerceptionAgent(Agent):
    name = "perception"
    publishes = (PER.ARM_POSE,)
    Config = PerceptionAgentConfig

    def __init__(self, bus, clock=None, config: PerceptionAgentConfig | None = None):
        super().__init__(bus, clock, config)
        self.estimator = ArmPoseEstimator(self.config.estimator_config())
        self.frames = 0  # frames processed
        self.bad_frames = 0  # frames dropped as malformed
        self._file_seq = 0
        self._vision_logged: str | None = None
        self._pool = None  # overlap: the recognition thread
        self._switch_interval = sys.getswitchinterval()  # the interpreter's, restored at teardown
        self._pending = None  # overlap: (future of the estimator's result, frame_seq) not yet published

    @on(W.CAMERA, maxsize=1)
    async def on_camera(self, msg: W.CameraFrame) -> None:
        if self.config.source != "world":
            return
        try:
            img = decode_frame(msg)
        except ValueError as exc:
            self.bad_frames += 1
            self.log.warning("perception.bad_frame", frame_seq=msg.frame_seq, reason=str(exc))
            return
        if not self.config.overlap:
            self._process(img, msg.frame_seq)
            return
        if self._pool is None:
            from concurrent.futures import ThreadPoolExecutor

            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="perception")
            # Both threads run Python between OpenCV calls; at the default 5 ms switch interval the
            # one waiting for the GIL idles up to 5 ms, longer than a frame's work. At 1 ms a 20-minute
            # camera session took 60-64 s instead of 85-90 s (same CPU, same results).
            self._switch_interval = sys.getswitchinterval()
            sys.setswitchinterval(min(self._switch_interval, OVERLAP_SWITCH_INTERVAL_S))
        self._publish_pending()  # waits for the previous frame: results go out in frame order
        self._pending = (self._pool.submit(self._estimate, img), msg.frame_seq)

    @property
    def in_flight(self) -> int:
        """Frames handed to the recognition thread whose arm state is not published yet (overlap: 0 or 1)."""
        return int(self._pending is not None)

    def _estimate(self, img: np.ndarray):
        """The estimator's result, or the ArmPoseError it raised (worker thread: nothing is published here)."""
        try:
            return self.estimator.process(img)
        except ArmPoseError as exc:
            return exc

    def _publish_pending(self) -> None:
        if self._pending is not None:
            future, frame_seq = self._pending
            self._pending = None
            self._publish(future.result(), frame_seq)

    def _process(self, img: np.ndarray, frame_seq: int) -> None:
        self._publish(self._estimate(img), frame_seq)

    def _publish(self, result, frame_seq: int) -> None:
        if isinstance(result, ArmPoseError):
            self.bad_frames += 1
            self.log.warning("perception.bad_frame", frame_seq=frame_seq, reason=str(result))
            return
        self.frames += 1
        if self.estimator.vision != self._vision_logged and self.estimator.vision is not None:
            self._vision_logged = self.estimator.vision
            self.log.info("perception.vision", path=self._vision_logged, chosen=self.config.vision == "auto")
        self.publish(PER.ARM_POSE, result.to_message(frame_seq=frame_seq))

    async def teardown(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)  # the last frame's result is dropped: the session has ended
            sys.setswitchinterval(self._switch_interval)
            self._pool = None
            self._pending = None

    async def run(self) -> None:
        """Read frames from a device or file when ``source`` is not the world's camera."""
        source = self.config.source
        if source == "world":
            return
        from world2d.camera_video import VideoFrameSource

        period = 1.0 / self.config.rate_hz
        while True:
            reader = VideoFrameSource(source)  # FrameSourceError (an OSError) ends run: retried with backoff
            self.log.info("perception.source_open", source=source, fps=reader.fps)
            try:
                while True:
                    t0 = self.clock.now()
                    frame = await self.run_in_thread(reader.read) if source.isdigit() else reader.read()
                    if frame is None:
                        break
                    self._file_seq += 1
                    self._process(frame, self._file_seq)
                    await self.clock.sleep(max(0.0, period - (self.clock.now() - t0)))
            finally:
                reader.close()
            self.log.info("perception.source_ended", source=source, frames=self._file_seq)
            if not self.config.loop_file:
                return
            self.estimator.reset()
