"""``hearth bench home``: utterance → plan latency and real-time factor of the household system.

For each scenario of ``world2d/scenarios`` (default: the seed runs that pass today) the script is
played twice: all agents in one process on the in-memory bus with the virtual clock (as ``hearth
home``), and the agents split over three OS processes talking Zenoh on loopback, on wall time ×
``--speed``. Measured in both, side by side (each row's baseline is the other bus):

- wall time from an utterance being published to the first ``TaskPlan`` of its turn (interpretation,
  grounding round trip, planning; median and p99 over every utterance that asked for work);
- real-time factor of the whole script: simulated seconds ÷ wall seconds (virtual clock: how far the
  clock jumped; Zenoh: how far the world's ``sim_time`` advanced).

Targets: utterance → plan ≤ 50 ms median; a scenario ≥ 20× real time.

The cluster layout: process A runs ``world`` and ``action`` and listens on a free loopback port; B (``grounding``,
``dialogue``) and C (``planning``) connect to it as Zenoh clients, and so does the caller's bus.
Clients, because two peers that only connect to a third peer do not see each other's liveliness
tokens (peers do not route for peers; measured with zenoh 1.10). Over Zenoh agents follow wall
time × ``speed`` (DESIGN.md "Time"). ``Cluster`` is also used by ``tests/scenarios/test_distributed.py``.
"""
from __future__ import annotations

import argparse
import asyncio
import json
import os
import signal
import subprocess
import sys
import time
import uuid
from dataclasses import dataclass, field

import numpy as np

from agents.runtime.ports import free_port, stop_processes, wait_listening_blocking
from agents.runtime.tasks import TaskSet

DEFAULT_SCENARIOS = ("t8_2_run1", "t8_2_run4", "t8_7_run1", "t9_4_run1", "t9_4_run2", "t9_4_run3",
                     "ch10_which_medicine", "ch10_confirm_bottle")

LAYOUT = {"A": ("world", "action"), "B": ("grounding", "dialogue"), "C": ("planning",)}
AGENTS = frozenset(a for names in LAYOUT.values() for a in names)




def wait_port(port: int, proc: subprocess.Popen | None = None, timeout_s: float = 30.0) -> None:
    """Block until something accepts TCP connections on the loopback port (bounded readiness probe)."""
    wait_listening_blocking(port, timeout_s, proc)


@dataclass
class Cluster:
    """Three agent processes for one home; ``close()`` kills whatever is left."""

    map: str = "home"
    speed: float = 8.0
    start: tuple[float, float, float] | None = None
    holding: str | None = None
    home: str = field(default_factory=lambda: f"dist{os.getpid()}x{uuid.uuid4().hex[:6]}")
    port: int = field(default_factory=free_port)
    procs: dict[str, subprocess.Popen] = field(default_factory=dict)

    @property
    def endpoint(self) -> str:
        return f"tcp/127.0.0.1:{self.port}"

    def _config(self, name: str) -> str | None:
        """``--config NAME=JSON`` for world, the one agent that reads the map (the others get it from world)."""
        if name != "world":
            return None
        cfg: dict = {"map": self.map}
        if self.start is not None:
            cfg["start"] = list(self.start)
        if self.holding is not None:
            cfg["holding"] = self.holding
        return f"{name}={json.dumps(cfg)}"

    def _spawn(self, label: str, *net: str) -> None:
        names = LAYOUT[label]
        cmd = [sys.executable, "-m", "agents", "agent", "run", *names, "--home", self.home,
               "--speed", str(self.speed), *net]
        for n in names:
            if c := self._config(n):
                cmd += ["--config", c]
        self.procs[label] = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                             stderr=None, env={**os.environ, "PYTHONUNBUFFERED": "1"})

    def start_all(self) -> None:
        self._spawn("A", "--listen", self.endpoint)
        wait_port(self.port, self.procs["A"])
        self._spawn("B", "--mode", "client", "--connect", self.endpoint)
        self._spawn("C", "--mode", "client", "--connect", self.endpoint)

    def bus(self):
        from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

        return ZenohBus(self.home, zenoh_config(mode="client", connect=[self.endpoint]))

    def kill(self, label: str) -> None:
        p = self.procs[label]
        p.send_signal(signal.SIGKILL)
        p.wait(10)

    def close(self) -> None:
        stop_processes(self.procs.values())


async def wait_alive(bus, agents=AGENTS, timeout_s: float = 60.0) -> set[str]:
    """Wait until every agent's liveliness token is seen; returns the set seen."""
    watch = bus.watch_liveliness("*")
    seen: set[str] = set()

    async def loop():
        async for ev in watch:
            if ev.alive:
                seen.add(ev.agent)
            else:
                seen.discard(ev.agent)
            if set(agents) <= seen:
                return

    try:
        await asyncio.wait_for(loop(), timeout_s)
    finally:
        watch.close()
    return seen


def final_from_state(state, turns: list[dict]) -> dict:
    """The DESIGN.md ``final`` document from a ``world/state`` message."""
    r = state.robot
    return {"robot": {"pose": list(r.pose), "room": r.room, "holding": r.holding},
            "objects": {o.id: {"position": list(o.position), "room": o.room, "on": o.on, "in": o.in_,
                               "held": o.held, "held_by": o.held_by} for o in state.objects},
            "tasks": [t for turn in turns for t in turn["tasks"]], "sim_time": state.sim_time}


# -- timing ---------------------------------------------------------------------------------------
async def timed_script(bus, clock, lines, *, sim_now, task_timeout_s: float = 300.0):
    """Play ``lines`` through ``run_script`` while timing utterance → first plan of each turn.

    Returns (turns, latencies_s, interpretation_latencies_s, sim_seconds, wall_seconds).
    ``sim_now()`` reads simulated time (the virtual clock, or the world's last ``sim_time``).
    """
    from bus_schemas import dialogue as D
    from bus_schemas import planning as P
    from agents.systems.scenario import run_script

    said: dict[str, float] = {}  # turn id -> when it was said
    interp_at: dict[str, float] = {}
    plan_at: dict[str, float] = {}
    import msgspec

    utterance = msgspec.msgpack.Decoder(D.UtteranceEvent)

    def heard(key: str, payload: bytes) -> None:
        # stamped on delivery, not when a pump task gets to it: a dialogue that answers without
        # awaiting anything would otherwise publish its interpretation before the utterance is timed
        said.setdefault(utterance.decode(payload).turn_id, time.perf_counter())

    subs = [bus.subscribe(D.UTTERANCE, sink=heard), bus.subscribe(D.INTERPRETATION), bus.subscribe(P.PLAN)]

    async def pump(sub):
        async for sample in sub:
            now = time.perf_counter()
            m = sample.msg
            if isinstance(m, D.Interpretation):
                interp_at.setdefault(m.turn_id, now)
            elif isinstance(m, P.TaskPlan) and m.index == 0 and m.attempt == 0:
                plan_at.setdefault(m.turn_id, now)

    pumps = TaskSet()
    try:
        for s in subs[1:]:  # (the utterance tap needs no pump)
            pumps.start(pump(s))
        sim0, wall0 = sim_now(), time.perf_counter()
        turns = await run_script(bus, clock, lines, task_timeout_s=task_timeout_s)
        wall, sim = time.perf_counter() - wall0, sim_now() - sim0
    finally:
        await pumps.close()
        for s_ in subs:
            s_.close()
    to_plan, to_interp = [], []
    for turn, t_int in sorted(interp_at.items(), key=lambda kv: kv[1]):
        t_utt = said.get(turn)
        if t_utt is None:
            continue
        to_interp.append(t_int - t_utt)
        if turn in plan_at:
            to_plan.append(plan_at[turn] - t_utt)
    return turns, to_plan, to_interp, sim, wall


def run_memory(sc) -> dict:
    """One scenario, all agents in this process (memory bus, virtual clock), as ``hearth home``."""
    from agents.systems.home import HomeOptions, home_agents
    from agents.runtime.clock import run_virtual
    from agents.runtime.memory_bus import MemoryBus
    from agents.runtime.runner import Runner

    opts = HomeOptions(map=sc.map, start=sc.start, holding=sc.holding, home=f"bench{uuid.uuid4().hex[:6]}")

    async def main(clock):
        bus = MemoryBus(opts.home)
        try:
            async with Runner(bus, clock) as runner:
                await runner.start(*home_agents(bus, clock, opts))
                turns, plan, interp, sim, wall = await timed_script(bus, clock, sc.lines, sim_now=clock.now)
        finally:
            await bus.close()
        return {"turns": turns, "plan": plan, "interp": interp, "sim": sim, "wall": wall}

    return run_virtual(main)


async def _run_zenoh(sc, speed: float, settle_s: float = 0.0) -> dict:
    from bus_schemas import world as W
    from agents.runtime.clock import WallClock

    cluster = Cluster(map=sc.map, speed=speed, start=sc.start, holding=sc.holding)
    bus = None
    try:
        cluster.start_all()
        bus = cluster.bus()
        await wait_alive(bus, timeout_s=60)
        # The runner declares an agent's liveliness token before its setup() (planning builds its
        # grid there, ~0.5-1 s), so "alive" is not yet "ready"; without this settle the first
        # utterance measures the start-up race (≈1 s) instead of the system. No readiness signal
        # exists on the bus to wait for instead (see the notes for the runtime).
        await asyncio.sleep(settle_s)
        states = bus.subscribe(W.WORLD_STATE)
        last = {"sim": (await asyncio.wait_for(states.receive(), 10)).msg.sim_time}

        async def follow():
            async for sample in states:
                last["sim"] = sample.msg.sim_time

        async with TaskSet() as tasks:
            tasks.start(follow())
            turns, plan, interp, sim, wall = await timed_script(bus, WallClock(speed), sc.lines,
                                                                sim_now=lambda: last["sim"])
        return {"turns": turns, "plan": plan, "interp": interp, "sim": sim, "wall": wall}
    finally:
        if bus is not None:
            await bus.close()
        cluster.close()


def run_zenoh(sc, speed: float, settle_s: float = 0.0) -> dict:
    """One scenario with world+action, grounding+dialogue and planning in three processes."""
    return asyncio.run(_run_zenoh(sc, speed, settle_s))


def _pct(xs, q: float) -> float:
    return float(np.percentile(np.asarray(xs, dtype=float), q * 100)) if len(xs) else float("nan")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenarios", default=",".join(DEFAULT_SCENARIOS),
                        help="comma-separated scenario ids from world2d/scenarios/index.toml")
    # 30, not 20: on wall time x speed a script can never run faster than `speed` times real time,
    # so at 20 the 20x target could only be met with zero overhead (measured 19.8x). At 30 every
    # task of the default scripts still succeeds across processes (20/20, 28.9x real time).
    parser.add_argument("--speed", type=float, default=30.0, help="Zenoh runs: clock speed factor (default 30)")
    parser.add_argument("--no-zenoh", action="store_true", help="only the in-memory runs")
    parser.add_argument("--settle", type=float, default=3.0,
                        help="Zenoh runs: wall seconds to let agents finish setup after their liveliness "
                             "appears (default 3; 0 measures the start-up race)")


def _summary(runs: list[dict]) -> dict:
    plan = [x for r in runs for x in r["plan"]]
    first = [r["plan"][0] for r in runs if r["plan"]]  # each scenario starts from fresh agents
    warm = [x for r in runs for x in r["plan"][1:]]
    interp = [x for r in runs for x in r["interp"]]
    tasks = [t for r in runs for turn in r["turns"] for t in turn["tasks"]]
    sim, wall = sum(r["sim"] for r in runs), sum(r["wall"] for r in runs)
    return {"plan_med": 1e3 * _pct(plan, 0.5), "plan_p99": 1e3 * _pct(plan, 0.99), "n": len(plan),
            "interp_med": 1e3 * _pct(interp, 0.5), "first_med": 1e3 * _pct(first, 0.5),
            "warm_med": 1e3 * _pct(warm, 0.5), "n_warm": len(warm), "rtf": sim / wall if wall > 0 else float("nan"),
            "rtf_worst": min((r["sim"] / r["wall"] for r in runs if r["wall"] > 0), default=float("nan")),
            "sim": sim, "wall": wall, "tasks": len(tasks),
            "succeeded": sum(t["status"] == "succeeded" for t in tasks)}


def run(args) -> list[dict]:
    from agents.tools.bench.rows import result
    from world2d.scenarios import scenarios

    wanted = [s.strip() for s in args.scenarios.split(",") if s.strip()]
    known = {s.id: s for s in scenarios()}
    missing = [w for w in wanted if w not in known]
    if missing:
        raise SystemExit(f"hearth bench home: unknown scenario(s) {', '.join(missing)}; see world2d/scenarios/index.toml")
    chosen = [known[w] for w in wanted]
    mem = _summary([run_memory(sc) for sc in chosen])
    zen = None if args.no_zenoh else _summary([run_zenoh(sc, args.speed, args.settle) for sc in chosen])
    sides = [("memory", mem, zen, "the same scripts over Zenoh, 3 processes"),
             ("zenoh", zen, mem, "the same scripts in one process (memory bus)")]
    rows = []
    for name, ours, other, other_name in sides:
        if ours is None:
            continue
        extra = {"n": ours["n"], "scenarios": len(chosen), "tasks": ours["tasks"], "succeeded": ours["succeeded"]}
        if name == "zenoh":
            extra.update(speed=args.speed, settle_s=args.settle)
        base = (lambda k: other[k]) if other is not None else (lambda k: None)
        bname = other_name if other is not None else "—"
        rows.append(result(f"utterance_to_plan_{name}", "median_ms", ours["plan_med"], base("plan_med"), bname,
                           "lower", target=50.0, p99_ms=ours["plan_p99"],
                           utterance_to_interpretation_median_ms=ours["interp_med"],
                           first_utterance_median_ms=ours["first_med"], later_utterances_median_ms=ours["warm_med"],
                           n_later=ours["n_warm"], **extra))
        rows.append(result(f"utterance_to_plan_{name}_p99", "p99_ms", ours["plan_p99"], base("plan_p99"), bname,
                           "lower", **extra))
        rows.append(result(f"scenario_realtime_{name}", "x_realtime", ours["rtf"], base("rtf"), bname, "higher",
                           target=20.0, worst_scenario=ours["rtf_worst"], sim_s=ours["sim"], wall_s=ours["wall"],
                           **extra))
    return rows
