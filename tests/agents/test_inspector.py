"""The inspector writes a rerun recording that rerun itself verifies."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from bus_schemas import dialogue as D
from agents.inspector import InspectorAgent, InspectorConfig
from agents.runtime.clock import run_virtual
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus
from agents.world import WorldAgent, WorldAgentConfig


def test_recording_of_the_home_verifies(tmp_path):
    rrd = tmp_path / "home.rrd"

    async def main(clock):
        async with Harness(MemoryBus("insp"), clock) as h:
            insp = InspectorAgent(h.bus, clock, InspectorConfig(save=str(rrd)))  # draws the map world serves
            await h.start(WorldAgent(h.bus, clock, WorldAgentConfig(map="home")), insp)
            h.publish(D.UTTERANCE, D.UtteranceEvent(text="go to the kitchen"))
            await clock.sleep(2.0)
            return dict(insp.logged)

    logged = run_virtual(main)
    assert logged["world/robot"] >= 10 and logged["world/laser"] >= 10 and logged["transcript"] == 1
    assert logged["world/map/rooms"] == 1
    assert rrd.stat().st_size > 1000
    rerun = shutil.which("rerun") or str(Path(sys.executable).parent / "rerun")
    out = subprocess.run([rerun, "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr


def test_camera_frames_are_logged_as_jpeg_at_the_configured_rate(tmp_path):
    """Ten seconds of 10 Hz frames at frame_hz=2 log about 20 JPEG images, each far below raw size."""
    import numpy as np
    import rerun as rr

    from bus_schemas import world as W

    rrd = tmp_path / "frames.rrd"
    sizes = []

    async def main(clock):
        async with Harness(MemoryBus("insp-frames"), clock) as h:
            insp = InspectorAgent(h.bus, clock, InspectorConfig(save=str(rrd), frame_hz=2.0))
            original = insp._log

            def spy(path, archetype, **kw):
                if isinstance(archetype, rr.EncodedImage):
                    sizes.append(archetype.blob.as_arrow_array()[0].values.to_numpy().size)
                original(path, archetype, **kw)

            insp._log = spy
            await h.start(insp)
            rng = np.random.default_rng(0)
            base = rng.integers(0, 40, (480, 640), dtype=np.uint8)  # a dark, slightly noisy scene
            base[100:400, 250:390] = 180
            for k in range(100):
                h.publish(W.CAMERA, W.CameraFrame(width=640, height=480, encoding="mono8", data=base.tobytes(),
                                                  frame_seq=k))
                await clock.sleep(0.1)
            return insp.logged["camera/frame"]

    logged = run_virtual(main)
    assert 18 <= logged <= 22
    assert sizes and max(sizes) < 640 * 480 / 4
