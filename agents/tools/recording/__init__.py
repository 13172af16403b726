"""Record the bus into MCAP and play it back (ROS-bag style), in the format Foxglove and mcap open.

- ``record_bus(bus, path, clock)`` / ``Recorder``: async context manager recording a live bus;
- ``Recording(path)``: read back (tolerates truncation and corruption), ``summarize(path)``;
- ``replay(bus, path, ...)``: republish with the original timing or faster;
- ``compare_replay(path, key)``: replay into a fresh agent and diff its outputs with the recorded ones.
"""
from agents.tools.recording.codec import CodecError
from agents.tools.recording.compare import CompareReport, Difference, compare_messages, compare_replay, diff
from agents.tools.recording.reader import (ChannelInfo, ReadProblem, RecordedMessage, Recording, RecordingError,
                                     RecordingInfo, summarize)
from agents.tools.recording.recorder import Recorder, RecordingWriteError, record_bus
from agents.tools.recording.replay import ReplayStats, replay, retarget
from agents.tools.recording.writer import BusWriter, WriterStats

__all__ = [
    "BusWriter", "ChannelInfo", "CodecError", "CompareReport", "Difference", "ReadProblem", "RecordedMessage",
    "Recorder", "Recording", "RecordingError", "RecordingInfo", "RecordingWriteError", "ReplayStats", "WriterStats",
    "compare_messages", "compare_replay", "diff", "record_bus", "replay", "retarget", "summarize",
]
