"""Speech messages: what to say, whether the robot is speaking, and lip movements (seed §4.4; seed-coach §5.4).

The behaviour module sends text; the speech module speaks it, tells the behaviour module when it is
speaking and when it has finished ("waiting for the robot to finish giving a praise comment before
demonstrating the next exercise gesture"), and sends mouth open/close commands at the silence
boundaries of the audio.
"""
from __future__ import annotations

from typing import Literal

from bus_schemas._base import Message, QoS, Topic

# The buttons the words ask the listener to press: none; Yes when ready; Yes or No; Yes if fine or Break.
Asks = Literal["", "yes", "yes_or_no", "yes_or_break"]


class SayRequest(Message, frozen=True):
    """Speak ``text``. Requests are spoken one after another in arrival order.

    Beside the words, what they are, for a listener that reacts to them (the simulated user): the
    ``category``, the number a counting cue counts, and the press they ask for.
    """

    utterance_id: int  # the sender's id, increasing (coach ``Say.utterance_id``)
    text: str
    category: str = ""  # praise, correction, empathy, relational, instruction, ...
    game: str | None = None  # game the utterance belongs to, None outside games
    count: int = 0  # a counting cue ("Three!"): the number counted; 0 otherwise
    asks: Asks = ""  # the press the words ask for ("Press Yes when you're ready": "yes")


class SpeechState(Message, frozen=True):
    """Whether the robot is speaking, sent on every change.

    The latest state alone is enough: ``finished_utterance`` only grows.
    """

    speaking: bool
    utterance_id: int | None = None  # the utterance now playing (speaking) or just ended
    finished_utterance: int | None = None  # highest utterance id whose playback has ended
    duration_s: float = 0.0  # s, length of the utterance now playing (0 when not speaking)
    queued: int = 0  # requests waiting behind the current one


class MouthCmd(Message, frozen=True):
    """Open or close the robot's mouth (lips), timed to the speech audio."""

    open: bool
    utterance_id: int


class AudioEvent(Message, frozen=True):
    """An utterance starts playing: its audio file and timing."""

    utterance_id: int
    text: str
    path: str  # WAV file written, "" when the duration was estimated or the file not kept
    duration_s: float  # s
    engine: str  # "espeak-ng" or "estimate"
    mouth_times_s: tuple[float, ...] = ()  # s from playback start: open, close, open, close, ...


SAY = Topic("speech", "say", SayRequest, QoS.COMMAND, "text to speak; sent by the coach and dialogue")
SPEECH_STATE = Topic("speech", "state", SpeechState, QoS.STATE, "speaking / finished, on change")
MOUTH = Topic("speech", "mouth", MouthCmd, QoS.COMMAND, "lip open/close at silence boundaries")
AUDIO = Topic("speech", "audio", AudioEvent, QoS.EVENT, "each utterance's audio file and timing")
