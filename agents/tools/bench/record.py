"""Recording overhead: the same run with and without ``record_bus`` (target: at most 10 % slower).

Workloads (``--workload``, default ``all`` = home + camera):

- ``home``: the real household system (``agents.systems.home.run_home``: world, grounding, dialogue,
  planning, action on the virtual clock) playing a four-line script, recorded through the same
  ``HomeOptions(record=…)`` that ``hearth home --record`` uses.
- ``camera``: the coaching half's heavy stream, until ``hearth demo`` runs it: the echo agent, a
  world stand-in publishing 10 Hz world states, 20 Hz 640×480 camera frames rendered by
  ``world2d.camera`` (a cv2 stand-in when it is unavailable) and 20 Hz pings, and a perception
  stand-in running the real arm-pose pipeline ``skills.activity.ArmPoseEstimator`` on every frame
  (Otsu threshold + contours when unavailable), for ``--seconds`` simulated seconds. Frames are
  PNG as ``agents.world`` publishes them (the target case) and, as a worst case without a
  target, raw mono8 that the recorder must compress itself.
- ``demo``: ``hearth demo --data TMP [--record FILE]`` in a subprocess (once the demo has
  ``--record``): point the benchmark at the finished demo with ``--workload demo``.

Runs alternate (plain, recorded, recorded, plain, …) and the best of each kind is compared (on a
shared machine the fastest run is the least disturbed one; every run's time is in the row); the
wall time of a recorded run includes finishing the file. The process CPU ratio (all threads: the
coach's writer thread and OpenCV's too) is reported beside the wall ratio. Two figures that a
shared, busy machine disturbs less (``_paired``, ``_writer_share``, home workload):

- the median over rounds of recorded/plain CPU time, the two runs of a round back to back (a
  lucky fastest run of one kind cannot make the ratio on its own);
- 1 + the time spent inside the recorder's ``BusWriter`` (timed in extra recorded runs, best of
  ``--repeat``) over the plain run's CPU time: the recorder's own cost, without subtracting two
  noisy runs (it leaves out the tap's delivery call and cache effects).
"""
from __future__ import annotations

import contextlib
import gc
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

from bus_schemas import system, world
from bus_schemas.perception import ArmAngles
from bus_schemas.system import Ping
from bus_schemas.world import CameraFrame, ObjectState, PersonState, RobotState, WorldState
from agents.tools.bench.rows import result

TARGET_SLOWDOWN = 1.10


def add_arguments(p) -> None:
    p.add_argument("--workload", choices=("all", "home", "camera", "demo"), default="all")
    p.add_argument("--seconds", type=float, default=5.0, help="simulated seconds per camera run")
    p.add_argument("--repeat", type=int, default=5, help="runs of each kind")
    p.add_argument("--camera-encoding", choices=("mono8", "png"),
                   help="only this camera variant (default: png, the target case, and mono8, the worst case)")


# -- the synthetic workload ------------------------------------------------------------------------
def _renderer(width: int = 640, height: int = 480):
    """(name, render(i) -> uint8 image): world2d's camera when present, else a cv2 stand-in."""
    try:
        from world2d.camera import UserCamera

        cam = UserCamera(seed=1)
        return "world2d.camera.UserCamera", lambda i: cam.render(
            ArmAngles(45.0 + 40.0 * np.sin(i / 10), 10.0), ArmAngles(90.0 + 30.0 * np.cos(i / 7), 20.0)).image
    except Exception:  # the renderer is another team's; keep the bench runnable without it
        rng = np.random.default_rng(1)

        def draw(i: int) -> np.ndarray:
            img = np.full((height, width), 25, np.float32)
            cv2.ellipse(img, (width // 2, 120), (40, 55), 0, 0, 360, 190, -1)
            cv2.rectangle(img, (width // 2 - 70, 180), (width // 2 + 70, 440), 150, -1)
            a = np.radians(45 + 40 * np.sin(i / 10))
            cv2.line(img, (width // 2 + 70, 190), (int(width // 2 + 70 + 150 * np.sin(a)),
                                                    int(190 + 150 * np.cos(a))), 170, 28)
            img = cv2.GaussianBlur(img, (0, 0), 1.2) + rng.standard_normal(img.shape, dtype=np.float32) * 6
            return np.clip(img, 0, 255).astype(np.uint8)

        return "cv2 stand-in", draw


def _arm_pose():
    """(name, process(image)): the real arm-pose pipeline when present, else threshold + contours."""
    try:
        from skills.activity.estimator import ArmPoseEstimator

        est = ArmPoseEstimator()
        return "skills.activity.ArmPoseEstimator", est.process
    except Exception:
        def process(img: np.ndarray):
            _, mask = cv2.threshold(cv2.GaussianBlur(img, (5, 5), 0), 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
            contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
            return max((cv2.contourArea(c) for c in contours), default=0.0)

        return "threshold+contours stand-in", process


def _agents(bus, clock, encoding: str):
    from agents.echo import EchoAgent
    from agents.runtime.agent import Agent, every, on

    _, render = _renderer()

    class WorldStandIn(Agent):
        name = "world"
        publishes = (world.WORLD_STATE, world.CAMERA, system.PING)

        async def setup(self) -> None:
            self.i = 0

        @every(0.1)
        async def state(self) -> None:
            t = self.clock.now()
            self.publish(world.WORLD_STATE, WorldState(
                map_name="home", sim_time=t,
                robot=RobotState(pose=(3.0 + 0.1 * t, 2.0, 0.5), velocity=(0.1, 0.0), room="kitchen"),
                objects=tuple(ObjectState(id=f"O{k}", position=(k * 0.5, 1.0), room="kitchen") for k in range(12)),
                people=(PersonState(id="user", position=(3.8, 1.0)),)))

        @every(0.05)
        async def camera(self) -> None:
            self.i += 1
            img = render(self.i)
            # PNG with the parameters agents.world uses, or raw pixels
            data = cv2.imencode(".png", img, [cv2.IMWRITE_PNG_COMPRESSION, 1])[1].tobytes() \
                if encoding == "png" else img.tobytes()
            self.publish(world.CAMERA, CameraFrame(width=img.shape[1], height=img.shape[0], encoding=encoding,
                                                   data=data, frame_seq=self.i))
            self.publish(system.PING, Ping(n=self.i))

    class PerceptionStandIn(Agent):
        name = "perception"

        async def setup(self) -> None:
            _, self.process = _arm_pose()

        @on(world.CAMERA)
        async def frame(self, msg: CameraFrame) -> None:
            if msg.encoding == "png":
                img = cv2.imdecode(np.frombuffer(msg.data, np.uint8), cv2.IMREAD_GRAYSCALE)
            else:
                img = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.width)
            self.last = self.process(img)

    return [EchoAgent(bus, clock), WorldStandIn(bus, clock), PerceptionStandIn(bus, clock)]


def run_synthetic(record_path: Path | None, seconds: float, encoding: str = "mono8") -> dict:
    """One run of the synthetic workload; ``record_path`` None runs it without recording."""
    from agents.tools.recording import record_bus
    from agents.runtime.clock import run_virtual
    from agents.runtime.memory_bus import MemoryBus
    from agents.runtime.runner import Runner

    async def main(clock):
        bus = MemoryBus("bench")
        recorder = record_bus(bus, record_path, clock) if record_path is not None else contextlib.nullcontext()
        async with recorder as rec:
            async with Runner(bus, clock) as runner:
                await runner.start(*_agents(bus, clock, encoding))
                await clock.sleep(seconds)
        await bus.close()
        return rec.stats if rec is not None else None

    t0, c0 = time.perf_counter(), time.process_time()
    stats = run_virtual(main)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    out = {"wall_s": wall, "cpu_s": cpu}
    if stats is not None:
        out.update(messages=stats.messages, camera_frames=stats.per_key.get("hearth/bench/world/camera", 0),
                   camera_bytes=sum(n for k, n in _camera_bytes(record_path)), file_bytes=record_path.stat().st_size)
    return out


def _camera_bytes(path: Path):
    from agents.tools.recording import Recording

    for m in Recording(path).messages(keys=["world/camera"]):
        yield m.key, len(m.data)


HOME_SCRIPT = ("go to the kitchen", "take the cup to the dining table", "the one in the kitchen",
               "go to the bedroom")


def run_home_script(record_path: Path | None) -> dict:
    """One run of the household system on its script (``hearth home --record`` when recording)."""
    from agents.systems.home import HomeOptions, run_home

    t0, c0 = time.perf_counter(), time.process_time()
    doc = run_home(HOME_SCRIPT, HomeOptions(record=str(record_path) if record_path else None))
    out = {"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
           "tasks": [t["status"] for t in doc["final"]["tasks"]]}
    if record_path is not None:
        from agents.tools.recording import summarize

        out.update(messages=summarize(record_path).messages, file_bytes=record_path.stat().st_size)
    return out


def run_demo(record_path: Path | None, data_dir: Path) -> dict:
    """One ``hearth demo`` in a subprocess (with ``--record FILE`` when recording)."""
    cmd = [sys.executable, "-m", "agents", "demo", "--data", str(data_dir)]
    if record_path is not None:
        cmd += ["--record", str(record_path)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr.strip()[-400:]}")
    out = {"wall_s": wall}
    if record_path is not None and record_path.exists():
        out["file_bytes"] = record_path.stat().st_size
    return out


# -- the benchmark ------------------------------------------------------------------------------------
def measure(workload, tmp: Path, tag: str, repeat: int, warm_up: bool = True) -> dict:
    """Alternating plain/recorded runs of ``workload(record_path | None) -> {"wall_s", "cpu_s"?, …}``;
    the best of each kind, every run's wall time, and the last recording's facts."""
    walls: dict[bool, list[float]] = {False: [], True: []}
    cpus: dict[bool, list[float]] = {False: [], True: []}
    last: dict = {}
    if warm_up:
        workload(None)  # imports, cascades, caches: not what recording costs
    for i in range(max(1, repeat)):
        for rec in ((False, True) if i % 2 == 0 else (True, False)):
            path = tmp / f"{tag}{i}.mcap"
            gc.collect()  # each run starts with the same heap: a collection owed by the last run is not its cost
            r = workload(path if rec else None)
            walls[rec].append(r["wall_s"])
            if "cpu_s" in r:
                cpus[rec].append(r["cpu_s"])
            if rec:
                last = r
            path.unlink(missing_ok=True)  # camera recordings are tens of MB
    out = {"wall_plain_s": min(walls[False]), "wall_recorded_s": min(walls[True]),
           "wall_plain_all_s": walls[False], "wall_recorded_all_s": walls[True],
           # each round ran one of each kind back to back: their ratio sees (nearly) the same load
           "wall_ratio_pairs": [r / p for p, r in zip(walls[False], walls[True])],
           **{k: v for k, v in last.items() if k not in ("wall_s", "cpu_s")}}
    if cpus[False]:
        out.update(cpu_plain_s=min(cpus[False]), cpu_recorded_s=min(cpus[True]),
                   cpu_ratio_pairs=[r / p for p, r in zip(cpus[False], cpus[True])])
    return out


def writer_cost(workload, tmp: Path, tag: str, repeat: int) -> dict:
    """Recorded runs with the recorder's ``BusWriter`` timed from the inside: seconds spent opening,
    writing (decode, JSON, MCAP framing, chunk compression) and closing, the least of ``repeat``
    runs. This is the recorder's own cost without the noise of a second run to subtract; it leaves
    out the tap's delivery call (~0.1 µs a message) and cache effects on the rest of the run."""
    from agents.tools.recording import recorder as recorder_mod

    base = recorder_mod.BusWriter
    spent = [0.0]

    class TimedWriter(base):
        def __init__(self, *a, **kw):
            t = time.perf_counter()
            super().__init__(*a, **kw)
            spent[0] += time.perf_counter() - t

        def write(self, key, payload, recv_time):
            t = time.perf_counter()
            ok = super().write(key, payload, recv_time)
            spent[0] += time.perf_counter() - t
            return ok

        def close(self):
            t = time.perf_counter()
            super().close()
            spent[0] += time.perf_counter() - t

    best, messages = None, 0
    recorder_mod.BusWriter = TimedWriter
    try:
        for i in range(max(1, repeat)):
            path = tmp / f"{tag}-timed{i}.mcap"
            spent[0] = 0.0
            gc.collect()
            r = workload(path)
            path.unlink(missing_ok=True)
            if best is None or spent[0] < best:
                best, messages = spent[0], r.get("messages", 0)
    finally:
        recorder_mod.BusWriter = base
    return {"writer_s": best, "messages": messages}


def _rows(name: str, m: dict, target: float | None, cost: dict | None = None, **extra) -> list[dict]:
    base = "same run without recording (ratio 1.0)"
    rows = [result(name, "wall_ratio", m["wall_recorded_s"] / m["wall_plain_s"], 1.0, base, "lower", target,
                   **extra, **m)]
    if "cpu_plain_s" in m:
        rows.append(result(f"{name}_cpu", "cpu_ratio", m["cpu_recorded_s"] / m["cpu_plain_s"], 1.0, base, "lower",
                           target, note="process CPU time, all threads (the writer's and OpenCV's too)"))
    pairs = m.get("cpu_ratio_pairs") or m["wall_ratio_pairs"]
    rows.append(result(f"{name}_paired", "cpu_ratio_median" if m.get("cpu_ratio_pairs") else "wall_ratio_median",
                       statistics.median(pairs), 1.0, base, "lower", target, pairs=pairs,
                       note="median over rounds of recorded/plain, the two runs of a round back to back"))
    if cost is not None and cost.get("writer_s") is not None:
        plain = m.get("cpu_plain_s", m["wall_plain_s"])
        rows.append(result(f"{name}_writer_share", "writer_s_over_plain_run", 1.0 + cost["writer_s"] / plain, 1.0, base,
                           "lower", target, writer_s=cost["writer_s"], plain_s=plain,
                           writer_us_per_message=cost["writer_s"] / cost["messages"] * 1e6 if cost["messages"] else None,
                           note="1 + the recorder's writer time (timed inside, best of the runs) / the plain run"))
    return rows


def run(args) -> list[dict]:
    rows: list[dict] = []
    with tempfile.TemporaryDirectory(prefix="hearth-bench-record-") as tmp:
        tmp = Path(tmp)
        if args.workload == "demo":
            m = measure(lambda p: run_demo(p, tmp / f"data{time.monotonic_ns()}"), tmp, "demo", args.repeat,
                        warm_up=False)
            return _rows("demo_recording_slowdown", m, TARGET_SLOWDOWN, workload="hearth demo")
        if args.workload in ("all", "home"):
            m = measure(run_home_script, tmp, "home", args.repeat)
            cost = writer_cost(run_home_script, tmp, "home", args.repeat)
            rows += _rows("home_recording_slowdown", m, TARGET_SLOWDOWN, cost, workload="agents.systems.home.run_home",
                          script=list(HOME_SCRIPT))
        if args.workload in ("all", "camera"):
            encodings = [args.camera_encoding] if args.camera_encoding else ["png", "mono8"]
            for enc in encodings:
                m = measure(lambda p, enc=enc: run_synthetic(p, args.seconds, enc), tmp, f"camera-{enc}", args.repeat)
                name = "camera_recording_slowdown" if enc == "png" else "camera_raw_frames_recording_slowdown"
                rows += _rows(name, m, TARGET_SLOWDOWN if enc == "png" else None, workload="camera stand-in",
                              simulated_s=args.seconds, camera_encoding=enc, renderer=_renderer()[0],
                              perception=_arm_pose()[0])
                if m.get("camera_frames"):
                    rows.append(result(f"camera_bytes_per_frame_{enc}", "bytes", m["camera_bytes"] / m["camera_frames"],
                                       640.0 * 480.0, "raw mono8 frame (640×480)", "lower"))
    return rows
