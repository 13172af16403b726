"""The speech agent: speaks ``SayRequest``s, reports speaking/finished, times the mouth (seed §4.4).

Requests are spoken one at a time in arrival order. For each: synthesise (espeak-ng, or estimated
timing when it is missing — logged once), publish the ``AudioEvent`` and ``SpeechState(speaking)``,
send ``MouthCmd`` open/close at the silence boundaries on the clock, then ``SpeechState(finished)``
when the audio ends. An utterance that cannot be spoken (no words) is reported finished at once, so
the coach never waits for it.
"""
from __future__ import annotations

import asyncio
import collections
import shutil
import tempfile
import uuid
from pathlib import Path

import msgspec

from bus_schemas import speech as topics
from bus_schemas.speech import AudioEvent, MouthCmd, SayRequest, SpeechState
from agents.runtime.agent import Agent, on
from skills.speech import ESTIMATE, Speech, SpeechError, Synthesizer, Voice

ENGINES = ("auto", "estimate")


class SpeechConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    voice: str = "en-us"  # espeak-ng voice
    rate_wpm: int = 150  # words per minute
    pitch: int = 50  # espeak-ng pitch, 0..99
    engine: str = "auto"  # "auto": espeak-ng when installed; "estimate": timing from text only
    audio_dir: str | None = None  # keep each WAV here (AudioEvent.path); None: analyse, then delete
    player: tuple[str, ...] = ()  # command that plays a WAV given as last argument, e.g. ("aplay", "-q")
    cache_size: int = 256  # utterances whose synthesis is reused when the same text comes again

    def __post_init__(self) -> None:
        if self.engine not in ENGINES:
            raise ValueError(f"speech engine must be one of {ENGINES}, got {self.engine!r}")
        if self.cache_size < 0:
            raise ValueError(f"cache_size must not be negative, got {self.cache_size}")


class SpeechAgent(Agent):
    name = "speech"
    publishes = (topics.SPEECH_STATE, topics.MOUTH, topics.AUDIO)
    Config = SpeechConfig

    def __init__(self, bus, clock=None, config: SpeechConfig | None = None):
        super().__init__(bus, clock, config)
        self._queue: asyncio.Queue[SayRequest] = asyncio.Queue()
        self._finished: int | None = None
        self._run_tag = uuid.uuid4().hex[:8]  # keeps WAV names unique across runs in one folder
        self._tmp: Path | None = None
        self._cache: collections.OrderedDict[str, Speech] = collections.OrderedDict()  # text -> speech, LRU
        self.synth: Synthesizer | None = None

    async def setup(self) -> None:
        cfg: SpeechConfig = self.config
        voice = Voice(name=cfg.voice, rate_wpm=cfg.rate_wpm, pitch=cfg.pitch)
        self.synth = Synthesizer(voice=voice, engine_path=None if cfg.engine == ESTIMATE else "auto")
        if cfg.player and cfg.audio_dir is None:
            self._tmp = Path(tempfile.mkdtemp(prefix="hearth-speech-"))
        self._log_notice()

    async def teardown(self) -> None:
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)

    @on(topics.SAY)
    async def on_say(self, msg: SayRequest) -> None:
        self._queue.put_nowait(msg)

    async def run(self) -> None:
        while True:
            await self._speak(await self._queue.get())

    # ------------------------------------------------------------------------------------------
    def _log_notice(self) -> None:
        notice = self.synth.take_notice() if self.synth is not None else None
        if notice:
            self.log.warning("speech.estimated_timing", reason=notice)

    def _wav_path(self, req: SayRequest) -> Path | None:
        folder = Path(self.config.audio_dir) if self.config.audio_dir is not None else self._tmp
        return None if folder is None else folder / f"{self._run_tag}-{req.utterance_id:05d}.wav"

    async def _synthesize(self, req: SayRequest) -> Speech:
        """Synthesise, or reuse the synthesis of the same text (praise repeats; its WAV, if kept, too)."""
        cached = self._cache.get(req.text)
        if cached is not None:
            self._cache.move_to_end(req.text)
            return cached
        path = self._wav_path(req)
        if self.synth.engine == ESTIMATE:
            speech = self.synth.synthesize(req.text, path)  # pure arithmetic, no thread needed
        else:
            speech = await self.run_in_thread(self.synth.synthesize, req.text, path)
        self._log_notice()
        reusable = speech.wav_path is None or self.config.audio_dir is not None  # temp WAVs are deleted
        if reusable and self.config.cache_size:
            self._cache[req.text] = speech
            if len(self._cache) > self.config.cache_size:
                self._cache.popitem(last=False)
        return speech

    def _state(self, speaking: bool, uid: int, duration_s: float = 0.0) -> SpeechState:
        return SpeechState(speaking=speaking, utterance_id=uid, finished_utterance=self._finished,
                           duration_s=duration_s, queued=self._queue.qsize())

    def _finish(self, uid: int) -> None:
        self._finished = uid if self._finished is None else max(self._finished, uid)
        self.publish(topics.SPEECH_STATE, self._state(False, uid))

    async def _speak(self, req: SayRequest) -> None:
        try:
            speech = await self._synthesize(req)
        except SpeechError as exc:
            self.log.warning("speech.unspeakable", utterance_id=req.utterance_id, error=str(exc))
            self._finish(req.utterance_id)
            return
        t0 = self.clock.now()
        uid = req.utterance_id
        keep = self.config.audio_dir is not None and speech.wav_path is not None
        self.publish(topics.AUDIO, AudioEvent(
            utterance_id=uid, text=speech.text, path=str(speech.wav_path) if keep else "",
            duration_s=speech.duration_s, engine=speech.engine, mouth_times_s=tuple(e.t_s for e in speech.mouth)))
        self.publish(topics.SPEECH_STATE, self._state(True, uid, speech.duration_s))
        player = await self._play(speech)
        try:
            for event in speech.mouth:
                await self.clock.sleep(t0 + event.t_s - self.clock.now())
                self.publish(topics.MOUTH, MouthCmd(open=event.state == "open", utterance_id=uid))
            await self.clock.sleep(t0 + speech.duration_s - self.clock.now())
            if player is not None:
                await player.wait()
        finally:
            if speech.wav_path is not None and not keep:
                speech.wav_path.unlink(missing_ok=True)
        self._finish(uid)

    async def _play(self, speech: Speech) -> asyncio.subprocess.Process | None:
        if not self.config.player or speech.wav_path is None:
            return None
        try:
            return await asyncio.create_subprocess_exec(*self.config.player, str(speech.wav_path),
                                                        stdout=asyncio.subprocess.DEVNULL,
                                                        stderr=asyncio.subprocess.DEVNULL)
        except OSError as exc:
            self.log.warning("speech.player_failed", player=self.config.player, error=str(exc))
            return None
