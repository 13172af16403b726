"""The process supervisor behind ``hearth up``: start a layout's processes, watch, restart, stop.

- Start order: the router first (the supervisor waits until its endpoint accepts connections),
  then every other process at once.
- Watching: each child's exit is noticed at once (``Process.wait``); the supervisor also holds a
  zenoh session of its own and watches the agents' liveliness tokens (``hearth/{home}/alive/*``),
  so it reports a killed agent within milliseconds and restarts a process whose agent has lost
  its token for ``liveliness_grace_s`` while the process itself still runs (hung, or cut off).
  It also reads every agent's ``system/status``: an agent whose input queue has held work its
  consumer did not take for ``stall_timeout_s`` (its ``lag_s``), or whose reports stopped for that
  long while its token stayed up (a blocked event loop), is hung, and its process is restarted.
- Restarts: exponential backoff from ``backoff_initial_s`` to ``backoff_max_s``, reset once a
  process has stayed up ``stable_after_s``.
- Stop (SIGINT/SIGTERM): agents' processes get SIGTERM (they undeclare and exit within 2 s),
  then the router; whatever is still running after ``stop_timeout_s`` gets SIGKILL. Children run
  in their own session so a terminal's Ctrl-C reaches only the supervisor, which stops them in
  that order. If the supervisor itself dies (even by SIGKILL), the kernel sends each child SIGTERM
  (``PR_SET_PDEATHSIG``, set by ``agents.systems.launch`` when ``HEARTH_SUPERVISOR_PID`` is in
  its environment), so none outlives it; under systemd the unit's cgroup is a second net.

Events (``on_event``) are plain dicts: ``{"event": "started", "process": ..., "pid": ...}``,
``exited``, ``restarting``, ``agent_alive``, ``agent_lost``, ``liveliness_timeout``,
``router_ready``, ``consumer_stalled``, ``status_overdue``, ``stopping``, ``stopped``; each has ``t``
(seconds since start).
"""
from __future__ import annotations

import asyncio
import os
import signal
import sys
from collections.abc import Callable
from dataclasses import dataclass, field

from agents.runtime.tasks import TaskSet
from agents.tools.deploy.layout import Layout, ProcessSpec

Event = dict


class RouterDidNotStart(RuntimeError):
    pass


@dataclass
class Child:
    spec: ProcessSpec
    cmd: list[str]
    proc: asyncio.subprocess.Process | None = None
    started_at: float = 0.0
    restarts: int = 0
    lost: dict[str, float] = field(default_factory=dict)  # agent -> when its token vanished
    reported: dict[str, float] = field(default_factory=dict)  # agent -> when its last status arrived

    @property
    def running(self) -> bool:
        return self.proc is not None and self.proc.returncode is None


def endpoint_address(endpoint: str) -> tuple[str, int] | None:
    """(host, port) to probe for a tcp/tls endpoint; None for other transports or port 0."""
    proto, _, rest = endpoint.partition("/")
    if proto not in ("tcp", "tls"):
        return None
    rest = rest.split("#", 1)[0].split("?", 1)[0]
    host, _, port = rest.rpartition(":")
    host = host.strip("[]")
    if not port.isdigit() or int(port) == 0:
        return None
    if host in ("0.0.0.0", "", "::"):
        host = "127.0.0.1" if host != "::" else "::1"
    return host, int(port)


async def wait_for_endpoint(endpoint: str, timeout: float, alive: Callable[[], bool] = lambda: True) -> bool:
    """Poll until a TCP connection to ``endpoint`` succeeds (True) or ``timeout`` passes (False)."""
    addr = endpoint_address(endpoint)
    loop = asyncio.get_running_loop()
    deadline = loop.time() + timeout
    if addr is None:
        return True
    while loop.time() < deadline and alive():
        try:
            _, writer = await asyncio.wait_for(asyncio.open_connection(*addr), 0.5)
            writer.close()
            return True
        except (OSError, TimeoutError):
            await asyncio.sleep(0.05)
    return False


class Supervisor:
    def __init__(self, layout: Layout, *, home: str | None = None, host: str | None = None,
                 python: str = sys.executable, log_level: str = "warning",
                 on_event: Callable[[Event], None] | None = None, watch_liveliness: bool = True,
                 processes: tuple[ProcessSpec, ...] | None = None):
        self.layout = layout
        self.home = home or layout.home
        self.settings = layout.supervisor
        specs = processes if processes is not None else layout.selected(host)
        self.children = [Child(p, layout.command(p, home=self.home, python=python, log_level=log_level))
                         for p in specs]
        self._on_event = on_event or (lambda ev: None)
        self._watch = watch_liveliness
        self._stop = asyncio.Event()
        self._stopping = False
        self._t0 = 0.0
        self._bus = None
        self._tasks = TaskSet()
        self.events: list[Event] = []

    # -- events --------------------------------------------------------------------------------
    def _emit(self, event: str, **fields) -> None:
        ev = {"event": event, "t": round(asyncio.get_running_loop().time() - self._t0, 4), **fields}
        self.events.append(ev)
        self._on_event(ev)

    def _spawn_task(self, coro) -> asyncio.Task:
        return self._tasks.start(coro)

    def child_of(self, agent: str) -> Child | None:
        return next((c for c in self.children if agent in c.spec.agents), None)

    # -- children ------------------------------------------------------------------------------
    async def _start(self, child: Child) -> None:
        env = {**os.environ, "PYTHONUNBUFFERED": "1", "HEARTH_SUPERVISOR_PID": str(os.getpid())}
        child.proc = await asyncio.create_subprocess_exec(
            *child.cmd, stdin=asyncio.subprocess.DEVNULL, stdout=asyncio.subprocess.DEVNULL,
            stderr=asyncio.subprocess.PIPE, env=env, start_new_session=True)
        child.started_at = asyncio.get_running_loop().time()
        child.lost.clear()
        for c in self.children if child.spec.router else (child,):  # a new router: reports resume anew
            c.reported.clear()
        self._spawn_task(self._relay(child.spec.name, child.proc))
        self._emit("started", process=child.spec.name, pid=child.proc.pid, agents=list(child.spec.agents),
                   restarts=child.restarts)

    async def _relay(self, name: str, proc: asyncio.subprocess.Process) -> None:
        """Copy a child's stderr to ours, each line prefixed with the process name."""
        assert proc.stderr is not None
        while True:
            line = await proc.stderr.readline()
            if not line:
                return
            sys.stderr.write(f"[{name}] {line.decode(errors='replace')}")

    async def _keep(self, child: Child) -> None:
        """Run one child for as long as the supervisor runs, restarting it with backoff."""
        s = self.settings
        delay = s.backoff_initial_s
        loop = asyncio.get_running_loop()
        while not self._stopping:
            if not child.running:
                await self._start(child)
            assert child.proc is not None
            rc = await child.proc.wait()
            uptime = loop.time() - child.started_at
            if self._stopping:
                return
            if uptime >= s.stable_after_s:
                delay = s.backoff_initial_s
            self._emit("exited", process=child.spec.name, pid=child.proc.pid, returncode=rc,
                       uptime_s=round(uptime, 3))
            self._emit("restarting", process=child.spec.name, in_s=delay)
            try:
                await asyncio.wait_for(self._stop.wait(), delay)
                return
            except TimeoutError:
                pass
            delay = min(delay * 2, s.backoff_max_s)
            child.restarts += 1

    async def _terminate(self, children: list[Child]) -> None:
        live = [c for c in children if c.running]
        for c in live:
            try:
                c.proc.send_signal(signal.SIGTERM)
            except ProcessLookupError:
                pass
        if not live:
            return
        async with TaskSet() as reaping:
            waits = [reaping.start(c.proc.wait()) for c in live]
            _, pending = await asyncio.wait(waits, timeout=self.settings.stop_timeout_s)
            for c in live:
                if c.running:
                    self._emit("killed", process=c.spec.name, pid=c.proc.pid)
                    try:
                        c.proc.kill()
                    except ProcessLookupError:
                        pass
            if pending:
                await asyncio.wait(pending, timeout=2.0)

    # -- liveliness ----------------------------------------------------------------------------
    async def _open_bus(self):
        from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

        lay = self.layout
        mode = "client" if lay.mode == "client" else "peer"
        cfg = zenoh_config(mode=mode, connect=lay.connect,
                           config_file=str(lay.client_config) if lay.client_config else None)
        return await asyncio.to_thread(ZenohBus, self.home, cfg)

    async def _watch_liveliness(self) -> None:
        try:
            self._bus = await self._open_bus()
        except Exception as exc:  # no bus: keep supervising by process exit alone
            self._emit("liveliness_unavailable", error=f"{type(exc).__name__}: {exc}")
            return
        self._spawn_task(self._watch_status(self._bus))
        self._spawn_task(self._check_overdue())
        watch = self._bus.watch_liveliness("*")
        loop = asyncio.get_running_loop()
        async for ev in watch:
            child = self.child_of(ev.agent)
            if child is None:
                continue
            if ev.alive:
                child.lost.pop(ev.agent, None)
                self._emit("agent_alive", agent=ev.agent, process=child.spec.name)
            else:
                child.lost[ev.agent] = loop.time()
                self._emit("agent_lost", agent=ev.agent, process=child.spec.name,
                           process_running=child.running)
                self._spawn_task(self._grace(child, ev.agent, child.proc))

    async def _grace(self, child: Child, agent: str, proc) -> None:
        await asyncio.sleep(self.settings.liveliness_grace_s)
        if self._stopping or agent not in child.lost or child.proc is not proc or not child.running:
            return
        if not self._router_up():
            return  # everyone lost their tokens with the router; its restart brings them back
        self._emit("liveliness_timeout", agent=agent, process=child.spec.name, pid=proc.pid)
        await self._kill_hung(proc)

    def _router_up(self) -> bool:
        router = next((c for c in self.children if c.spec.router), None)
        return router is None or router.running

    async def _kill_hung(self, proc) -> None:
        """SIGTERM, then SIGKILL after ``stop_timeout_s``; ``_keep`` then restarts the process."""
        try:
            proc.send_signal(signal.SIGTERM)
            await asyncio.wait_for(proc.wait(), self.settings.stop_timeout_s)
        except TimeoutError:
            proc.kill()
        except ProcessLookupError:
            pass

    async def _watch_status(self, bus) -> None:
        """Restart the process of an agent that reports a consumer stalled for ``stall_timeout_s``."""
        from bus_schemas.system import AGENT_STATUS

        loop = asyncio.get_running_loop()
        async for sample in bus.subscribe(AGENT_STATUS, maxsize=256):
            st = sample.msg
            child = self.child_of(st.agent)
            if child is None or not child.running or self._stopping:
                continue
            child.reported[st.agent] = loop.time()
            if st.lag_s >= self.settings.stall_timeout_s:
                proc = child.proc
                child.reported.clear()
                self._emit("consumer_stalled", agent=st.agent, process=child.spec.name, pid=proc.pid,
                           lag_s=st.lag_s, queued=st.queued)
                self._spawn_task(self._kill_hung(proc))

    async def _check_overdue(self) -> None:
        """Restart the process of an agent whose status reports stopped while it still runs (its
        event loop is blocked: liveliness, kept by zenoh's own threads, would not show it)."""
        loop = asyncio.get_running_loop()
        limit = self.settings.stall_timeout_s
        while not self._stopping:
            await asyncio.sleep(min(1.0, limit / 4))
            now = loop.time()
            for child in self.children:
                overdue = [a for a, t in child.reported.items() if now - t >= limit]
                if not overdue or not child.running or not self._router_up():
                    continue
                silent = max(now - child.reported[a] for a in overdue)
                child.reported.clear()
                self._emit("status_overdue", agents=overdue, process=child.spec.name, pid=child.proc.pid,
                           silent_s=round(silent, 3))
                self._spawn_task(self._kill_hung(child.proc))

    # -- main ----------------------------------------------------------------------------------
    def request_stop(self) -> None:
        self._stop.set()

    async def run(self, stop: asyncio.Event | None = None) -> int:
        """Supervise until ``stop`` is set (or ``request_stop``); returns 0, or 1 if the router failed."""
        loop = asyncio.get_running_loop()
        self._t0 = loop.time()
        if stop is not None:
            self._spawn_task(self._forward_stop(stop))
        keepers: list[asyncio.Task] = []
        rc = 0
        try:
            routers = [c for c in self.children if c.spec.router]
            for r in routers:
                keepers.append(self._spawn_task(self._keep(r)))
                await asyncio.sleep(0)
                eps = r.spec.listen or self.layout.listen
                ok = all([await wait_for_endpoint(ep, 15.0, lambda: r.running or r.proc is None) for ep in eps])
                if not ok:
                    raise RouterDidNotStart(f"router process {r.spec.name!r} did not open {', '.join(eps)}")
                self._emit("router_ready", process=r.spec.name, endpoints=list(eps))
            if self._watch:
                self._spawn_task(self._watch_liveliness())
            for c in self.children:
                if not c.spec.router:
                    keepers.append(self._spawn_task(self._keep(c)))
            await self._stop.wait()
        except RouterDidNotStart as exc:
            self._emit("error", error=str(exc))
            rc = 1
        finally:
            self._stopping = True
            self._stop.set()
            self._emit("stopping")
            await self._terminate([c for c in self.children if not c.spec.router])
            await self._terminate([c for c in self.children if c.spec.router])
            if self._bus is not None:
                await self._bus.close()
            await self._tasks.close(timeout=1.0)
            self._emit("stopped")
        return rc

    async def _forward_stop(self, stop: asyncio.Event) -> None:
        await stop.wait()
        self._stop.set()
