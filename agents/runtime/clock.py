"""Time for agents: wall time with a speed factor, or a virtual clock that skips idle time.

The virtual clock is an event loop whose ``time()`` is simulated: whenever no callback is ready
and no real I/O or worker thread is pending, the loop jumps straight to its next timer. Every
``asyncio.sleep``, ``wait_for`` timeout and ``call_later`` then runs on simulated time, so a
20-minute session takes as long as its computation, and the same seed gives the same trace.
It goes with the in-memory bus (DESIGN.md "Time"): Zenoh deliveries come from other threads and
would make "idle" unknowable.
"""
from __future__ import annotations

import asyncio
import collections
import selectors
from collections.abc import Awaitable, Callable
from typing import Protocol, TypeVar

T = TypeVar("T")


class Clock(Protocol):
    def now(self) -> float:
        """Seconds since the clock's origin (simulation time)."""

    async def sleep(self, dt_s: float) -> None:
        """Wait ``dt_s`` seconds of clock time."""


class WallClock:
    """Real time, optionally sped up: ``speed=10`` makes one wall second ten clock seconds."""

    def __init__(self, speed: float = 1.0, start_s: float = 0.0):
        if speed <= 0:
            raise ValueError("speed must be positive")
        self.speed = speed
        self._start = start_s
        self._t0: float | None = None

    def _origin(self) -> float:
        if self._t0 is None:
            self._t0 = asyncio.get_running_loop().time()
        return self._t0

    def now(self) -> float:
        try:
            loop_time = asyncio.get_running_loop().time()
        except RuntimeError:
            import time

            loop_time = time.monotonic()
        return self._start + (loop_time - self._origin()) * self.speed

    async def sleep(self, dt_s: float) -> None:
        self._origin()
        await asyncio.sleep(max(0.0, dt_s) / self.speed)


class _SkippingSelector(selectors.DefaultSelector):
    """Selector that advances the loop's virtual time instead of blocking on timers."""

    loop: "VirtualTimeLoop"

    def select(self, timeout: float | None = None):
        events = super().select(0)
        if events or (timeout is not None and timeout <= 0):
            return events
        loop = self.loop
        if loop._in_flight:  # idle, with work in a thread: time stands still until the oldest is done
            if loop._deliver_oldest():
                return []
            return super().select(0.005)  # real time; the thread's completion also wakes us
        if timeout is None:  # no timers at all: only outside I/O can wake us
            return super().select(None)
        loop._now += timeout
        return []


class VirtualTimeLoop(asyncio.SelectorEventLoop):
    """Worker threads (``asyncio.to_thread``, ``run_in_executor``) take no simulated time, and their
    results arrive in the order the work was handed out, each when everything else runnable at that
    instant has run — so a seed gives the same trace however fast the threads happen to be."""

    def __init__(self, start_s: float = 0.0):
        self._now = start_s
        self._in_flight: collections.deque[tuple[asyncio.Future, asyncio.Future]] = collections.deque()
        selector = _SkippingSelector()
        super().__init__(selector)
        selector.loop = self

    def time(self) -> float:
        return self._now

    @property
    def threads_in_flight(self) -> int:
        """Work handed to threads whose result has not been delivered yet."""
        return len(self._in_flight)

    def run_in_executor(self, executor, func, *args):
        inner = super().run_in_executor(executor, func, *args)
        outer = self.create_future()  # not chained to ``inner``: a running thread is busy until it returns
        self._in_flight.append((inner, outer))
        return outer

    def _deliver_oldest(self) -> bool:
        """Hand the oldest thread's result to its awaiter if that thread is done."""
        inner, outer = self._in_flight[0]
        if not inner.done():
            return False
        self._in_flight.popleft()
        if outer.done():  # the awaiter gave up (cancelled)
            if not inner.cancelled():
                inner.exception()  # retrieved: not reported as never retrieved
        elif inner.cancelled():
            outer.cancel()
        elif inner.exception() is not None:
            outer.set_exception(inner.exception())
        else:
            outer.set_result(inner.result())
        return True


class VirtualClock:
    """Clock that reads the virtual loop's time (see ``run_virtual``)."""

    def __init__(self, loop: VirtualTimeLoop | None = None):
        self._loop = loop

    def now(self) -> float:
        loop = self._loop or asyncio.get_running_loop()
        return loop.time()

    async def sleep(self, dt_s: float) -> None:
        await asyncio.sleep(max(0.0, dt_s))


def run_virtual(main: Callable[[VirtualClock], Awaitable[T]], *, start_s: float = 0.0, debug: bool = False) -> T:
    """Run ``main(clock)`` on a fresh virtual-time loop and return its result."""
    loop = VirtualTimeLoop(start_s)
    with asyncio.Runner(loop_factory=lambda: loop, debug=debug) as runner:
        return runner.run(main(VirtualClock(loop)))


def is_virtual(loop: asyncio.AbstractEventLoop | None = None) -> bool:
    loop = loop or asyncio.get_running_loop()
    return isinstance(loop, VirtualTimeLoop)
