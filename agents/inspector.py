"""``inspector``: a tap on every key of a home, logged to rerun for live inspection (R19).

The only module that imports rerun, and only when an inspector is actually started, so every
other agent pays nothing when inspection is off. Entities mirror keys (``world/robot``,
``planning/path``, ``fields/…``, ``camera/…``, ``transcript``); every log is stamped on the
``sim_time`` timeline with the message's header stamp.

The static background is the map ``world`` serves (``world/map``), drawn again whenever a
``world/state`` names a new revision.
Map coordinates: rerun's 2D views point y down; the map is drawn with y negated so north is up.
"""
from __future__ import annotations

import collections
import math

import cv2
import msgspec
import numpy as np

from bus_schemas.world import CameraFrame, WorldState
from agents.runtime.agent import Agent, every, on
from agents.runtime.bus import Sample
from agents.runtime.world_map import MapFollower


class InspectorConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    save: str | None = None  # .rrd file to write
    connect: str | None = None  # a running viewer, e.g. "rerun+http://127.0.0.1:9876/proxy"
    recording_id: str = "hearth"
    trail_points: int = 2000
    # Camera images are logged as JPEG (rerun decodes it in the viewer) and at most this often per
    # image stream on the sim timeline: raw 640x480 frames at 5-10 Hz made a two-minute demo
    # recording ~150 MB; a JPEG at 2 Hz keeps the arm poses watchable at a few MB.
    frame_hz: float = 2.0
    jpeg_quality: int = 80


def _flip(points) -> list[list[float]]:
    return [[float(x), -float(y)] for x, y in points]


class InspectorAgent(Agent):
    name = "inspector"
    publishes = ()
    Config = InspectorConfig

    def __init__(self, bus, clock=None, config: InspectorConfig | None = None):
        super().__init__(bus, clock, config)
        import rerun as rr

        self.rr = rr
        cfg = self.config
        self.rec = rr.RecordingStream("hearth", recording_id=cfg.recording_id)
        if cfg.save:
            self.rec.save(cfg.save)
        elif cfg.connect:
            self.rec.connect_grpc(cfg.connect)
        self._trail: collections.deque = collections.deque(maxlen=cfg.trail_points)
        self._last_frame: dict[str, float] = {}  # image entity -> sim stamp of its last logged frame
        self.logged = collections.Counter()  # entity path -> rows, for tests and statistics
        self.world_map = MapFollower(self, self._log_map)  # drawn once per revision world serves

    async def setup(self) -> None:
        await self.world_map.try_now()  # draw the home at once if world already serves it

    async def teardown(self) -> None:
        self.rec.flush(timeout_sec=5.0)
        self.rec.disconnect()

    def _log(self, path: str, archetype, *, static: bool = False) -> None:
        self.rec.log(path, archetype, static=static)
        self.logged[path] += 1

    def _log_map(self, layout) -> None:
        rr = self.rr
        rooms = [_flip(list(r.polygon) + [r.polygon[0]]) for r in layout.rooms]
        self._log("world/map/rooms", rr.LineStrips2D(rooms, colors=[180, 180, 180], radii=0.03,
                                                      labels=[r.names[0] for r in layout.rooms]), static=True)
        furn = [_flip(list(f.polygon) + [f.polygon[0]]) for f in layout.furniture]
        self._log("world/map/furniture", rr.LineStrips2D(furn, colors=[140, 100, 60], radii=0.02,
                                                          labels=[f.names[0] for f in layout.furniture]), static=True)
        doors = [_flip(d.segment) for d in layout.doors]
        self._log("world/map/doors", rr.LineStrips2D(doors, colors=[60, 160, 60], radii=0.04), static=True)

    def _time(self, msg) -> None:
        stamp = getattr(getattr(msg, "header", None), "stamp", None)
        if stamp is not None:
            self.rec.set_time("sim_time", duration=float(stamp))

    @on("**", sample=True)
    async def on_any(self, sample: Sample) -> None:
        msg = sample.msg
        if msg is None:
            return
        self._time(msg)
        if isinstance(msg, WorldState):
            await self.world_map.follow(msg.map_revision)
        if isinstance(msg, CameraFrame):
            self._frame(msg, "camera/frame" if sample.key.endswith("world/camera") else "robot_view")
            return
        handler = getattr(self, f"_on_{type(msg).__name__}", None)
        if handler is not None:
            handler(msg)
        elif isinstance(getattr(msg, "text", None), str):
            self._log(f"transcript/{type(msg).__name__}",
                      self.rr.TextLog(f"{msg.header.source}: {msg.text}"))

    # -- home ----------------------------------------------------------------------------------
    def _on_WorldState(self, msg) -> None:
        rr = self.rr
        x, y, th = msg.robot.pose
        self._trail.append((x, y))
        self._log("world/robot", rr.Points2D([[x, -y]], radii=0.2, colors=[40, 120, 240], labels=["robot"]))
        self._log("world/robot/heading", rr.Arrows2D(origins=[[x, -y]], vectors=[[0.4 * math.cos(th), -0.4 * math.sin(th)]]))
        if len(self._trail) > 1:
            self._log("world/robot/trail", rr.LineStrips2D([_flip(self._trail)], colors=[40, 120, 240], radii=0.01))
        if msg.objects:
            self._log("world/objects", rr.Points2D(_flip([o.position for o in msg.objects]), radii=0.06,
                                                   labels=[o.id for o in msg.objects], colors=[230, 160, 30]))
        if msg.people:
            self._log("world/people", rr.Points2D(_flip([p.position for p in msg.people]), radii=0.25,
                                                  labels=[p.id for p in msg.people], colors=[200, 60, 160]))
        if msg.robot.left_arm is not None:
            self._log("bandit/left_shoulder_deg", rr.Scalars(msg.robot.left_arm.shoulder_deg))
            self._log("bandit/right_shoulder_deg", rr.Scalars(msg.robot.right_arm.shoulder_deg))

    def _on_LaserScan(self, msg) -> None:
        r = np.frombuffer(msg.ranges, dtype="<f4")
        a = msg.angle_min + msg.angle_increment * np.arange(len(r)) + msg.pose[2]
        keep = r < msg.range_max - 1e-3
        pts = np.stack([msg.pose[0] + r[keep] * np.cos(a[keep]), -(msg.pose[1] + r[keep] * np.sin(a[keep]))], 1)
        self._log("world/laser", self.rr.Points2D(pts, radii=0.015, colors=[230, 40, 40]))

    def _on_TaskPlan(self, msg) -> None:
        rr = self.rr
        paths = [_flip(s.path) for s in msg.steps if s.path]
        if paths:
            self._log("planning/path", rr.LineStrips2D(paths, colors=[30, 200, 120], radii=0.03))
        self._log("planning/summary", rr.TextLog(f"turn {msg.turn_id}.{msg.index} attempt {msg.attempt}: {msg.summary}"))
        if msg.field_png:
            img = cv2.imdecode(np.frombuffer(msg.field_png, np.uint8), cv2.IMREAD_GRAYSCALE)
            if img is not None:
                rel = msg.instruction.ssr or msg.instruction.dsr or msg.instruction.command
                self._log(f"fields/{rel}", rr.Image(img))

    def _on_TaskStatus(self, msg) -> None:
        text = f"task {msg.turn_id}.{msg.index}: {msg.status}" + (f" ({msg.reason})" if msg.reason else "")
        self._log("planning/status", self.rr.TextLog(text))
        if msg.path:
            self._log("planning/executed", self.rr.LineStrips2D([_flip(msg.path)], colors=[240, 200, 40], radii=0.02))

    def _on_UtteranceEvent(self, msg) -> None:
        self._log("transcript", self.rr.TextLog(f"{msg.speaker}: {msg.text}"))

    def _on_SpokenReply(self, msg) -> None:
        self._log("transcript", self.rr.TextLog(f"robot: {msg.text}"))

    def _on_Interpretation(self, msg) -> None:
        self._log("dialogue/interpretation", self.rr.TextLog(msgspec.json.encode(msg).decode()))

    # -- coach -------------------------------------------------------------------------------------
    def _frame(self, msg, path: str) -> None:
        """A camera frame (world/camera) or the on-screen robot (action/robot_view) as a JPEG image,
        at most ``frame_hz`` per entity (the skeleton and face overlays are logged at full rate)."""
        stamp = float(msg.header.stamp)
        last = self._last_frame.get(path)
        if last is not None and 0.0 <= stamp - last < 1.0 / self.config.frame_hz:
            return
        if msg.encoding == "png":
            img = cv2.imdecode(np.frombuffer(msg.data, np.uint8), cv2.IMREAD_GRAYSCALE)
        else:
            img = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.width)
        if img is None:
            return
        ok, jpeg = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, self.config.jpeg_quality])
        if ok:
            self._last_frame[path] = stamp
            self._log(path, self.rr.EncodedImage(contents=jpeg.tobytes(), media_type="image/jpeg"))

    def _on_UserArmState(self, msg) -> None:
        rr = self.rr
        if msg.face is not None:
            x, y, w, h = msg.face
            self._log("camera/frame/face", rr.Boxes2D(mins=[[x, y]], sizes=[[w, h]], colors=[60, 220, 60]))
        strips, labels = [], []
        for side, pts, ang in (("left", msg.left_points, msg.left), ("right", msg.right_points, msg.right)):
            if pts is not None:
                strips.append([list(pts.shoulder), list(pts.elbow), list(pts.hand)])
                labels.append(f"{side} {ang.shoulder_deg:.0f}°/{ang.elbow_deg:.0f}°" if ang else side)
            if ang is not None:
                self._log(f"coach/arms/{side}_shoulder_deg", rr.Scalars(ang.shoulder_deg))
                self._log(f"coach/arms/{side}_elbow_deg", rr.Scalars(ang.elbow_deg))
        if strips:
            self._log("camera/frame/arms", rr.LineStrips2D(strips, labels=labels, colors=[240, 60, 60], radii=2.0))

    @every(5.0)
    async def statistics(self) -> None:
        self.rec.set_time("sim_time", duration=float(self.clock.now()))
        self._log("bus/published", self.rr.Scalars(float(self.bus.stats.published)))
        self._log("bus/decode_errors", self.rr.Scalars(float(sum(self.bus.stats.decode_errors.values()))))
