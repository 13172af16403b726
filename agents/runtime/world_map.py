"""Follow the map ``world`` serves, so no agent but ``world`` reads a map file (DESIGN.md "Agents").

``world`` answers ``world/map`` with the map it simulates (name, revision, TOML) and names that
revision on every ``world/state``. An agent keeps a ``MapFollower``: ``await follower.get()`` gives
the current map (fetching it the first time, waiting and retrying while ``world`` is not up; ``try_now()`` in
``setup`` fetches it before the first input when world already answers), and
``await follower.follow(state.map_revision)`` from its ``world/state`` handler fetches the map again
when the revision changes — a map loaded into ``world`` reaches every agent within a state tick.
There is no retained message on Zenoh; a queryable plus a revision on a periodic topic is what lets
an agent that joins late, or misses a change, catch up.

``build(layout)`` turns a parsed map into what the agent keeps (a scene, wall segments); it runs
once per revision.
"""
from __future__ import annotations

import asyncio
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from bus_schemas import world as W

T = TypeVar("T")
WAIT_LOG_EVERY = 10  # while world is not up: log the first failed fetch, then every tenth


def state_positions(scene, state: W.WorldState) -> dict[str, tuple[float, float]]:
    """Where world ``state`` has the scene's objects and people now (for ``Scene.with_positions``)."""
    moves = {o.id: o.position for o in state.objects if scene.has(o.id)}
    moves.update({p.id: p.position for p in state.people if scene.has(p.id)})
    return moves


class MapUnavailable(Exception):
    """``world`` did not serve a usable map in time."""


@dataclass(frozen=True)
class FollowedMap(Generic[T]):
    name: str
    revision: str
    toml: str
    layout: Any  # world2d.layout.HomeLayout
    built: T  # what ``build`` made of it


class MapFollower(Generic[T]):
    def __init__(self, agent, build: Callable[[Any], T] = lambda layout: layout, *,
                 timeout_s: float = 2.0, retry_s: float = 1.0, max_retry_s: float = 10.0):
        self.agent = agent
        self.build = build
        self.timeout_s = timeout_s
        self.retry_s = retry_s  # the first pause after a failed fetch; it doubles up to max_retry_s
        self.max_retry_s = max_retry_s
        self.current: FollowedMap[T] | None = None
        self._lock = asyncio.Lock()
        self._failures = 0
        self._next_try = float("-inf")  # clock time before which a state tick does not re-ask
        self._superseded: set[str] = set()  # revisions world had already replaced when we asked for them

    @property
    def revision(self) -> str | None:
        return self.current.revision if self.current is not None else None

    async def get(self, *, wait_s: float | None = None) -> FollowedMap[T]:
        """The current map; fetched (retrying every ``retry_s``) if none is held yet.

        ``wait_s``: give up after this long with ``MapUnavailable`` (None: wait as long as it takes)."""
        if self.current is not None:
            return self.current
        clock = self.agent.clock
        deadline = None if wait_s is None else clock.now() + wait_s
        while True:
            try:
                return await self.refresh()
            except MapUnavailable:
                pause = self._pause()
                if deadline is not None and clock.now() + pause > deadline:
                    raise
            await clock.sleep(pause)

    async def try_now(self) -> bool:
        """One fetch, no waiting: for an agent's ``setup``, so its first input does not pay for parsing
        the map. In one process world already answers (the runner declares every queryable before
        any setup); across processes world may not be up yet, and ``get``/``follow`` catch up later."""
        if self.current is not None:
            return True
        try:
            await self.refresh()
        except MapUnavailable:
            return False
        return True

    async def follow(self, revision: str) -> bool:
        """Fetch the map again if ``revision`` (from a ``world/state``) is not the one held.

        True when a new map was taken; a failed fetch is logged and retried on a later state."""
        if (revision == self.revision or not revision or revision in self._superseded
                or self.agent.clock.now() < self._next_try):  # (states queued before a change name the old one)
            return False
        try:
            await self.refresh(expect=revision)
        except MapUnavailable:
            return False
        return True

    async def refresh(self, expect: str | None = None) -> FollowedMap[T]:
        """Ask ``world`` for its map now (one fetch at a time); ``MapUnavailable`` if it cannot be had."""
        async with self._lock:
            if expect is not None and self.revision == expect:
                return self.current  # fetched meanwhile by another caller
            log = self.agent.log
            try:
                wm: W.WorldMap = await self.agent.request(W.MAP, W.MapRequest(), timeout=self.timeout_s)
            except (TimeoutError, RuntimeError) as exc:
                self._failed()
                if self._failures == 1 or self._failures % WAIT_LOG_EVERY == 0:
                    log.warning("world_map.waiting", error=str(exc), attempts=self._failures,
                                note="world is not serving its map yet; retrying")
                raise MapUnavailable(f"world did not serve its map: {exc}") from None
            if expect is not None and wm.revision != expect:
                if len(self._superseded) > 64:
                    self._superseded.clear()
                self._superseded.add(expect)
            if wm.revision == self.revision:
                return self.current
            from world2d.layout import MapError, parse_map

            try:
                layout = parse_map(wm.toml, source=f"map {wm.name!r} from world")
                built = self.build(layout)
            except (MapError, KeyError, ValueError) as exc:
                self._failed()
                log.error("world_map.unusable", map=wm.name, revision=wm.revision, error=str(exc))
                raise MapUnavailable(f"the map world serves is unusable here: {exc}") from None
            old = self.revision
            self.current = FollowedMap(wm.name, wm.revision, wm.toml, layout, built)
            self._failures = 0
            self._next_try = float("-inf")
            log.info("world_map.loaded", map=wm.name, revision=wm.revision, previous=old)
            return self.current

    def _pause(self) -> float:
        return min(self.max_retry_s, self.retry_s * 2 ** max(0, self._failures - 1))

    def _failed(self) -> None:
        self._failures += 1
        self._next_try = self.agent.clock.now() + self._pause()
