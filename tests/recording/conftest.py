"""A deterministic in-process scenario recorded to MCAP, and a JSON Schema check for its channels.

The scenario runs the echo agent on a MemoryBus under the virtual clock and publishes, with
stamped headers, pings (echoed as pongs), 10 Hz world states, a laser scan (bytes field),
dialogue messages, 20 Hz camera frames (raw mono8 with sensor noise, and one PNG-encoded frame),
a payload on a key no schema registers, and one payload that does not decode.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import msgspec
import numpy as np
import pytest

from bus_schemas import dialogue, system, world
from bus_schemas._base import Header
from bus_schemas.dialogue import Clarification, Instruction, Interpretation, UtteranceEvent
from bus_schemas.perception import ArmAngles
from bus_schemas.system import Ping
from bus_schemas.world import CameraFrame, LaserScan, ObjectState, PersonState, RobotState, WorldState
from agents.echo import EchoAgent
from agents.tools.recording import record_bus
from agents.runtime.bus import encode
from agents.runtime.clock import run_virtual
from agents.runtime.memory_bus import MemoryBus
from agents.runtime.runner import Runner

W, H = 160, 120


def camera_image(i: int) -> bytes:
    """A seated-figure-like frame with sensor noise (PNG cannot shrink noise much: a fair test)."""
    rng = np.random.default_rng(i)
    img = np.full((H, W), 20, np.float32)
    cv2.ellipse(img, (W // 2, 30), (12, 16), 0, 0, 360, 200, -1)
    cv2.rectangle(img, (W // 2 - 20, 48), (W // 2 + 20, 110), 160, -1)
    a = math.radians(30 + 10 * i)
    cv2.line(img, (W // 2 + 20, 52), (int(W // 2 + 20 + 40 * math.sin(a)), int(52 + 40 * math.cos(a))), 180, 8)
    img += rng.standard_normal(img.shape).astype(np.float32) * 8
    return np.clip(img, 0, 255).astype(np.uint8).tobytes()


def world_state(i: int) -> WorldState:
    return WorldState(
        map_name="home", sim_time=i * 0.1,
        robot=RobotState(pose=(3.0 + 0.01 * i, 2.0, 3.1416), velocity=(0.1, 0.0), room="kitchen",
                         left_arm=ArmAngles(10.0 * i, 5.0), right_arm=None),
        objects=(ObjectState(id="C2", position=(8.5, 7.7), room="kitchen", on="F-kcounter"),
                 ObjectState(id="B1", position=(1.25, 0.5), in_="F-sink", held=i % 2 == 0)),
        people=(PersonState(id="user", position=(3.8, 1.0), heading=-0.5, moving=True),))


@dataclass
class Scenario:
    path: Path
    home: str
    published: list[tuple[str, bytes]] = field(default_factory=list)  # (full key, payload) in order
    pongs: list[Ping] = field(default_factory=list)
    stats: object = None
    bad_key: str = ""
    unregistered_key: str = ""


def run_scenario(path: Path, home: str, *, chunk_bytes: int = 1 << 20, seconds: int = 2) -> Scenario:
    sc = Scenario(path, home)

    async def main(clock):
        bus = MemoryBus(home)
        seq = iter(range(1, 10_000))

        def pub(topic, msg):
            msg = msgspec.structs.replace(msg, header=Header(stamp=clock.now(), source="test", seq=next(seq)))
            sc.published.append((bus.key(topic), encode(msg)))
            bus.publish(topic, msg)

        pongs = bus.subscribe(system.PONG)
        async with record_bus(bus, path, clock, chunk_bytes=chunk_bytes) as rec:
            async with Runner(bus, clock) as runner:
                await runner.start(EchoAgent(bus, clock))
                pub(dialogue.UTTERANCE, UtteranceEvent(text="take the cup to the dining table"))
                pub(dialogue.INTERPRETATION, Interpretation(
                    utterance="take the cup to the dining table", turn=1, reply="Okay.",
                    instructions=(Instruction(command="object_movement", dsr="to", ssr="on", figure="C2",
                                              reference=("F-dtable",), probability=0.93),),
                    clarification=Clarification(kind="which", text="Which table?", candidates=("F-dtable", "F-t2"))))
                pub(world.LASER, LaserScan(pose=(1.0, 2.0, 0.5), angle_min=-1.57, angle_increment=0.0175,
                                           range_max=8.0, ranges=np.linspace(0.5, 8.0, 180, dtype="<f4").tobytes()))
                sc.bad_key = bus.key(world.WORLD_STATE)
                bus.publish_raw(sc.bad_key, b"\xc1not msgpack")  # dropped and counted by the recorder
                sc.unregistered_key = bus.key("scratch/notes")
                sc.published.append((sc.unregistered_key, msgspec.msgpack.encode({"note": "unregistered"})))
                bus.publish_raw(sc.unregistered_key, sc.published[-1][1])
                for step in range(seconds * 20):  # 20 Hz camera, 10 Hz world state, 5 Hz ping
                    if step % 2 == 0:
                        pub(world.WORLD_STATE, world_state(step // 2))
                    pub(world.CAMERA, CameraFrame(width=W, height=H, encoding="mono8", data=camera_image(step),
                                                  frame_seq=step))
                    if step % 4 == 0:
                        pub(system.PING, Ping(n=step // 4, body=bytes(range(step % 7))))
                    await clock.sleep(0.05)
                ok, png = cv2.imencode(".png", np.frombuffer(camera_image(99), np.uint8).reshape(H, W))
                pub(world.CAMERA, CameraFrame(width=W, height=H, encoding="png", data=png.tobytes(), frame_seq=999))
                await clock.sleep(0.1)
            sc.stats = rec.stats
        while (s := pongs.receive_nowait()) is not None:
            sc.pongs.append(s.msg)
        await bus.close()

    run_virtual(main)
    return sc


@pytest.fixture
def scenario(tmp_path, home) -> Scenario:
    return run_scenario(tmp_path / "scenario.mcap", home)


# -- JSON Schema validation -------------------------------------------------------------------------
def validate_json(instance, schema: dict) -> list[str]:
    """Errors of ``instance`` against ``schema`` (Draft 2020-12, which msgspec's schemas follow)."""
    import jsonschema

    return [e.message for e in jsonschema.Draft202012Validator(schema).iter_errors(instance)]


@pytest.fixture
def json_validator():
    return validate_json


@pytest.fixture
def make_scenario(tmp_path, home):
    """``make_scenario(name, chunk_bytes=…, seconds=…)`` runs the scenario into ``tmp_path/name``."""
    return lambda name="scenario.mcap", **kw: run_scenario(tmp_path / name, home, **kw)
