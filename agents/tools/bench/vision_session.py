"""The timed camera coaching session of ``hearth bench vision --session MINUTES``.

The figure the issue asks for: a ``hearth coach --perception camera`` session (the world renders
the user at 10 Hz, the perception agent recognises every frame) must take at most 60 s of wall
time for 20 minutes on two cores. Each session runs in a fresh child process, as ``hearth coach``
would, with one seed: ours recognises each frame on a second thread while the world draws the next
(``CoachOptions.perception_overlap``, what ``hearth coach`` does); the baseline is the same session
with rendering and recognition taking turns on one thread. Wall time depends on what else the
machine runs, so the load average before and after each session is reported with it, and the
child's CPU seconds (user + system), which do not.
"""
from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time

from agents.tools.bench.rows import result

TARGET_WALL_S = 60.0  # for 20 minutes; scaled for other lengths
SESSION_SEED = 7


def _child_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed_session(minutes: float, overlap: bool, seed: int = SESSION_SEED) -> dict:
    """Run one camera session in a child process; its wall and CPU seconds, frames and the load."""
    with tempfile.TemporaryDirectory(prefix="hearth-bench-session-") as data:
        opts = {"user": "Alice", "minutes": minutes, "seed": seed, "perception": "camera",
                "perception_overlap": overlap, "data": data}
        out = os.path.join(data, "session.json")
        load_before = os.getloadavg()
        cpu0, t0 = _child_cpu_s(), time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "agents.tools.bench.vision_session", json.dumps(opts), out],
                              capture_output=True, text=True, check=False)
        wall, cpu = time.perf_counter() - t0, _child_cpu_s() - cpu0
        load_after = os.getloadavg()
        if proc.returncode != 0:
            last = (proc.stderr.strip().splitlines() or ["no error output"])[-1]
            raise RuntimeError(f"the camera session failed (exit {proc.returncode}): {last}")
        with open(out) as f:
            doc = json.load(f)
    return {"wall_s": wall, "cpu_s": cpu, "frames": doc["pipeline"]["camera_frames"],
            "perceived": doc["pipeline"]["perception_frames"],
            "load_before": [round(v, 2) for v in load_before], "load_after": [round(v, 2) for v in load_after]}


def rows(minutes: float) -> list[dict]:
    base = timed_session(minutes, overlap=False)
    ours = timed_session(minutes, overlap=True)
    target = TARGET_WALL_S * minutes / 20.0
    return [result("camera_session_wall_s", "s", ours["wall_s"], base["wall_s"],
                   "the same session, rendering and recognition in turn on one thread", "lower", target,
                   minutes=minutes, seed=SESSION_SEED, camera_hz=10.0, cores=os.cpu_count(),
                   cpu_s=ours["cpu_s"], baseline_cpu_s=base["cpu_s"], frames=ours["frames"],
                   perceived=ours["perceived"], cpu_ms_per_frame=1e3 * ours["cpu_s"] / max(ours["frames"], 1),
                   load_before=ours["load_before"], load_after=ours["load_after"],
                   baseline_load_before=base["load_before"], baseline_load_after=base["load_after"],
                   definition="wall seconds of a fresh process running a --perception camera coach session "
                              "(world renders at 10 Hz, perception recognises every frame); target 60 s per "
                              "20 minutes on two cores; load = os.getloadavg() (1, 5, 15 min)")]


def _child(opts_json: str, out: str) -> None:
    from agents.systems.coach_run import CoachOptions, run_coach

    doc = run_coach(CoachOptions(**json.loads(opts_json)))
    with open(out, "w") as f:
        json.dump(doc, f)


if __name__ == "__main__":
    _child(sys.argv[1], sys.argv[2])
