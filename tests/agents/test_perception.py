"""The perception agent on the in-memory bus: camera frames (world topic or video file) -> arm state."""
from __future__ import annotations

import cv2
import pytest

from bus_schemas import perception as PER
from bus_schemas import world as W
from bus_schemas.perception import ArmAngles
from agents.perception import PerceptionAgent, PerceptionAgentConfig, decode_frame
from agents.runtime.clock import run_virtual
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus
from world2d.camera import CameraSettings, UserCamera
from world2d.camera_video import write_video

LEFT, RIGHT = ArmAngles(135.0, 0.0), ArmAngles(90.0, 90.0)


def frame_msg(img, seq: int, encoding: str = "png") -> W.CameraFrame:
    data = cv2.imencode(".png", img)[1].tobytes() if encoding == "png" else img.tobytes()
    return W.CameraFrame(width=img.shape[1], height=img.shape[0], encoding=encoding, data=data, frame_seq=seq)


def close(angles: ArmAngles, truth: ArmAngles) -> bool:
    return abs(angles.shoulder_deg - truth.shoulder_deg) <= 5.0 and abs(angles.elbow_deg - truth.elbow_deg) <= 8.0


def test_world_frames_become_arm_states_with_their_frame_numbers(home):
    cam = UserCamera(settings=CameraSettings(noise_sigma=6.0), seed=1)
    frames = [frame_msg(cam.render(LEFT, RIGHT).image, 1, "png"),
              frame_msg(cam.render(LEFT, RIGHT).image, 2, "mono8"),
              frame_msg(cam.render(LEFT, RIGHT, present=False).image, 3, "mono8")]

    async def main(clock):
        async with Harness(MemoryBus(home), clock) as h:
            agent = PerceptionAgent(h.bus, clock)
            await h.start(agent)
            out = []
            for f in frames:
                h.publish(W.CAMERA, f)
                out.append(await h.wait_for(PER.ARM_POSE, lambda m, s=f.frame_seq: m.frame_seq == s, timeout_s=5.0))
            return out, agent.frames

    (first, second, empty), n = run_virtual(main)
    assert n == 3
    for state in (first, second):
        assert state.present and state.header.source == "perception"
        assert close(state.left, LEFT) and close(state.right, RIGHT)
        assert state.left_points.hand[0] > state.face[0]  # the user's left arm on the image right
    assert first.face_detected and second.face_detected
    assert not empty.present and empty.left is None


def test_a_malformed_frame_is_dropped_and_counted_and_the_next_one_served(home):
    cam = UserCamera(seed=2)
    good = frame_msg(cam.render(LEFT, RIGHT).image, 8)
    bad = W.CameraFrame(width=640, height=480, encoding="png", data=b"not a png", frame_seq=7)

    async def main(clock):
        async with Harness(MemoryBus(home), clock) as h:
            agent = PerceptionAgent(h.bus, clock)
            await h.start(agent)
            h.publish(W.CAMERA, bad)
            # virtual time moves only once every task is idle: the bad frame has been handled by then
            # (the camera queue keeps only the newest frame, so publishing both at once drops the bad one)
            await clock.sleep(0.05)
            h.publish(W.CAMERA, good)
            state = await h.wait_for(PER.ARM_POSE, timeout_s=5.0)
            return state, agent.bad_frames, len(h.outputs[PER.ARM_POSE.key])

    state, bad_count, published = run_virtual(main)
    assert state.frame_seq == 8 and close(state.left, LEFT)
    assert bad_count == 1 and published == 1


def test_a_video_file_source_is_read_at_the_configured_rate(home, tmp_path):
    cam = UserCamera(seed=3)
    poses = [(ArmAngles(s, 0.0), ArmAngles(90.0, 0.0)) for s in (45.0, 90.0, 135.0, 180.0)]
    path = tmp_path / "user.avi"
    write_video(path, [cam.render(left, right).image for left, right in poses])

    async def main(clock):
        async with Harness(MemoryBus(home), clock) as h:
            await h.start(PerceptionAgent(h.bus, clock, PerceptionAgentConfig(source=str(path), rate_hz=10.0)))
            await h.wait_for(PER.ARM_POSE, lambda m: m.frame_seq == len(poses), timeout_s=10.0)
            return list(h.outputs[PER.ARM_POSE.key])

    states = run_virtual(main)
    assert [s.frame_seq for s in states] == [1, 2, 3, 4]
    stamps = [s.header.stamp for s in states]
    assert all(b - a == pytest.approx(0.1, abs=0.02) for a, b in zip(stamps, stamps[1:]))
    for state, (left, right) in zip(states, poses):
        assert close(state.left, left) and close(state.right, right)


def test_world_camera_and_perception_end_to_end(home):
    from agents.world import WorldAgent, WorldAgentConfig

    async def main(clock):
        async with Harness(MemoryBus(home), clock) as h:
            world = WorldAgent(h.bus, clock, WorldAgentConfig(map="home", camera_hz=10.0))
            await h.start(world, PerceptionAgent(h.bus, clock))
            h.publish(W.USER_ARMS, W.UserArmsCmd(left=LEFT, right=RIGHT, present=True))
            return await h.wait_for(PER.ARM_POSE, lambda m: m.present and m.left is not None
                                    and close(m.left, LEFT) and close(m.right, RIGHT), timeout_s=5.0)

    state = run_virtual(main)
    assert state.face_detected


def test_bad_config_and_frames_are_rejected_with_messages():
    with pytest.raises(ValueError, match="segmentation"):
        PerceptionAgentConfig(segmentation="colour")
    with pytest.raises(ValueError, match="rate_hz"):
        PerceptionAgentConfig(rate_hz=0.0)
    with pytest.raises(ValueError, match="bytes"):
        decode_frame(W.CameraFrame(width=4, height=4, encoding="mono8", data=b"\x00" * 3))
    with pytest.raises(ValueError, match="encoding"):
        decode_frame(W.CameraFrame(width=4, height=4, encoding="jpeg", data=b""))


def test_overlapped_recognition_publishes_each_frame_when_the_next_arrives_with_the_same_result(home):
    cam = UserCamera(settings=CameraSettings(noise_sigma=6.0), seed=4)
    poses = [(LEFT, RIGHT), (ArmAngles(45.0, 0.0), ArmAngles(90.0, 0.0)), (LEFT, ArmAngles(135.0, 0.0))]
    frames = [frame_msg(cam.render(left, right).image, i + 1, "mono8") for i, (left, right) in enumerate(poses)]

    def session(overlap: bool):
        async def main(clock):
            async with Harness(MemoryBus(home), clock) as h:
                agent = PerceptionAgent(h.bus, clock, PerceptionAgentConfig(overlap=overlap))
                await h.start(agent)
                seen = []  # arm-state frame numbers published by the time each frame has been handled
                for f in frames:
                    h.publish(W.CAMERA, f)
                    await clock.sleep(0.1)  # virtual: returns once every task is idle
                    seen.append([m.frame_seq for m in h.outputs[PER.ARM_POSE.key]])
                return seen, list(h.outputs[PER.ARM_POSE.key])
        return run_virtual(main)

    plain_seen, plain = session(False)
    late_seen, late = session(True)
    assert plain_seen == [[1], [1, 2], [1, 2, 3]]
    assert late_seen == [[], [1], [1, 2]]  # one frame late: the last waits for a frame that never comes
    for a, b in zip(plain, late):
        assert (a.frame_seq, a.left, a.right, a.face) == (b.frame_seq, b.left, b.right, b.face)
    assert all(close(s.left, left) and close(s.right, right) for s, (left, right) in zip(late, poses))
