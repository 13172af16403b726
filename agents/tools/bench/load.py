"""Load: N simulated homes on one Zenoh router, each running a coach session.

Process layout (chosen for a 2-core machine): one router process (``agents.tools.deploy.router``),
``--processes`` worker processes (default 2) that share the homes between them (10 homes → 5
per worker; each home is its own Zenoh client session and its own ``Runner`` with ``coach``,
``speech`` (estimated timing), ``database`` (its own SQLite file) and ``user_sim`` (direct
perception: the simulated user's arm states at 20 Hz, no camera)), and a monitor in this process,
a client of the same router subscribed to ``hearth/*/**``.

Measured at the monitor, over ``--seconds`` of wall time after every home is up:
- message rate: messages per second over all homes;
- latency: publish → monitor, from each header's stamp (a worker reports the wall time of its
  clock's origin, so ``stamp / speed + origin`` is the wall time of publication);
- loss: ``Header.seq`` gaps per (home, source, key, epoch), split into reliable keys (EVENT,
  COMMAND: blocking congestion control, should be 0) and STATE keys (may drop under congestion);
  and database records never acknowledged (``database/record`` vs ``database/record_result``).

Baseline (same run, same layout): one home alone for ``--baseline-seconds``. Rows: rate ratio is
ours ÷ (homes × one home's rate), i.e. 1.0 = linear scaling; latency ratios are N homes ÷ 1 home.
"""
from __future__ import annotations

import argparse
import asyncio
import collections
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path

import msgspec

from bus_schemas._base import Header, QoS
from bus_schemas.keys import topic_for_key
from agents.runtime.ports import free_port as _free_port, wait_listening_blocking

DEPLOY = Path(__file__).resolve().parents[3] / "deploy"


class _Stamped(msgspec.Struct):
    """Only the header of any message (msgspec skips the other fields)."""

    header: Header = Header()


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--homes", type=int, default=10, help="simulated homes (namespaces) on the router")
    p.add_argument("--seconds", type=float, default=60.0, help="wall seconds measured with every home running")
    p.add_argument("--processes", type=int, default=2, help="worker processes sharing the homes")
    p.add_argument("--speed", type=float, default=1.0, help="clock speed of the homes (wall time × speed)")
    p.add_argument("--baseline-seconds", type=float, default=None,
                   help="wall seconds of the one-home baseline (default: a quarter of --seconds, at least 3)")


# ---- worker process ----------------------------------------------------------------------------------
def _home_agents(bus, clock, index: int, minutes: float, data_dir: str) -> list:
    from agents.coach import CoachAgent, CoachAgentConfig
    from agents.database import DatabaseAgent, DatabaseConfig
    from agents.speech import SpeechAgent, SpeechConfig
    from agents.user_sim import UserSimAgent, UserSimConfig

    return [DatabaseAgent(bus, clock, DatabaseConfig(data_dir=data_dir)),
            SpeechAgent(bus, clock, SpeechConfig(engine="estimate")),
            UserSimAgent(bus, clock, UserSimConfig(perception="direct", seed=index, user=f"user{index}")),
            CoachAgent(bus, clock, CoachAgentConfig(user=f"User {index}", minutes=minutes, seed=index,
                                                    autostart=True))]


async def _worker(router: str, homes: list[str], speed: float, minutes: float, data_root: str) -> None:
    from agents.runtime.clock import WallClock
    from agents.runtime.runner import Runner, install_signal_handlers
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    stop = asyncio.Event()
    install_signal_handlers(stop)
    client = str(DEPLOY / "zenoh" / "client.json5")
    buses, runners, origins, agents = [], [], {}, {}
    try:
        for home in homes:
            bus = ZenohBus(home, zenoh_config(mode="client", connect=[router], config_file=client))
            buses.append(bus)
            clock = WallClock(speed)
            clock.now()  # fix the origin now: stamp 0 is this wall time
            origins[home] = time.time()
            data = Path(data_root) / home
            runner = Runner(bus, clock)
            index = int(home.rsplit("h", 1)[-1])
            agents[home] = _home_agents(bus, clock, index, minutes, str(data))
            await runner.start(*agents[home])
            runners.append(runner)
        print(json.dumps({"ready": origins}), flush=True)
        await stop.wait()
    finally:
        for r in runners:
            await r.stop()
        stats = {h: {a.name: msgspec.to_builtins(a.stats) for a in ags} for h, ags in agents.items()}
        decode = {b.home: sum(b.stats.decode_errors.values()) for b in buses}
        for b in buses:
            await b.close()
        print(json.dumps({"stats": stats, "decode_errors": decode}), flush=True)


# ---- the monitor -------------------------------------------------------------------------------------
class Tally:
    """What the monitor saw: arrivals, latencies and sequence numbers per stream."""

    def __init__(self, origins: dict[str, float], speed: float):
        self.origins, self.speed = origins, speed
        self.count = 0
        self.latency_ms: list[float] = []
        self.seqs: dict[tuple, set[int]] = collections.defaultdict(set)
        self.qos: dict[tuple, QoS] = {}
        self.records = collections.Counter()  # home -> records seen
        self.acks = collections.Counter()  # home -> record results seen
        self._dec = msgspec.msgpack.Decoder(_Stamped)

    def add(self, key: str, payload: bytes, now: float) -> None:
        parts = key.split("/", 2)
        if len(parts) < 3 or parts[1] not in self.origins:
            return
        home, rel = parts[1], parts[2]
        try:
            h = self._dec.decode(payload).header
        except msgspec.DecodeError:
            return
        self.count += 1
        self.latency_ms.append((now - (self.origins[home] + h.stamp / self.speed)) * 1e3)
        stream = (home, h.source, rel, h.epoch)
        self.seqs[stream].add(h.seq)
        if stream not in self.qos:
            topic = topic_for_key(rel)
            self.qos[stream] = topic.qos if topic is not None else QoS.EVENT
        if rel == "database/record":
            self.records[home] += 1
        elif rel == "database/record_result":
            self.acks[home] += 1

    def lost(self, qos_state: bool) -> tuple[int, int]:
        """(missing sequence numbers, expected messages) over the streams of that kind."""
        missing = expected = 0
        for stream, seqs in self.seqs.items():
            if (self.qos[stream] is QoS.STATE) != qos_state or not seqs:
                continue
            span = max(seqs) - min(seqs) + 1
            missing += span - len(seqs)
            expected += span
        return missing, expected




def _wait_port(port: int, timeout_s: float = 30.0) -> None:
    wait_listening_blocking(port, timeout_s)


def _spawn(args: list[str], stdout=subprocess.DEVNULL) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, *args], stdin=subprocess.DEVNULL, stdout=stdout,
                            stderr=subprocess.DEVNULL, env={**os.environ, "PYTHONUNBUFFERED": "1"}, text=True)


async def _measure(homes: int, processes: int, seconds: float, speed: float) -> dict:
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    port = _free_port()
    router_ep = f"tcp/127.0.0.1:{port}"
    tag = f"ld{os.getpid()}x{uuid.uuid4().hex[:4]}"
    names = [f"{tag}h{i}" for i in range(homes)]
    minutes = min(180.0, max(1.0, math.ceil(seconds * speed / 60.0) + 1.0))
    procs: list[subprocess.Popen] = []
    mon = None
    data_root = tempfile.mkdtemp(prefix="hearth-load-")
    try:
        procs.append(_spawn(["-m", "agents.tools.deploy.router", "--home", tag, "--listen", router_ep,
                             "--zenoh-config", str(DEPLOY / "zenoh" / "router.json5")]))
        await asyncio.to_thread(_wait_port, port)
        mon = ZenohBus(f"{tag}mon", zenoh_config(mode="client", connect=[router_ep],
                                                 config_file=str(DEPLOY / "zenoh" / "client.json5")))
        sub = mon.subscribe("hearth/*/**", raw=True)
        workers = []
        n = max(1, min(processes, homes))
        for w in range(n):
            mine = names[w::n]
            workers.append(_spawn(["-m", "agents.tools.bench.load", "worker", router_ep, ",".join(mine), str(speed),
                                   str(minutes), data_root], stdout=subprocess.PIPE))
        procs += workers
        origins: dict[str, float] = {}
        for wp in workers:
            while True:
                line = await asyncio.wait_for(asyncio.to_thread(wp.stdout.readline), 120)
                if not line:
                    raise RuntimeError(f"a load worker exited ({wp.poll()}) before its homes were up")
                if line.startswith('{"ready"'):
                    origins.update(json.loads(line)["ready"])
                    break
        while sub.receive_nowait() is not None:  # start counting with every home running
            pass
        tally = Tally(origins, speed)
        loop = asyncio.get_running_loop()
        t_end = loop.time() + seconds
        t0 = time.time()
        while (left := t_end - loop.time()) > 0:
            try:
                s = await asyncio.wait_for(sub.receive(), left)
            except TimeoutError:
                break
            tally.add(s.key, s.payload, time.time())
        elapsed = time.time() - t0
        t_late = loop.time() + 0.5  # acknowledgements of the window's last records, nothing else
        while (left := t_late - loop.time()) > 0:
            try:
                s = await asyncio.wait_for(sub.receive(), left)
            except TimeoutError:
                break
            if s.key.endswith("/database/record_result") and s.key.split("/")[1] in origins:
                tally.acks[s.key.split("/")[1]] += 1
        finals, handler_errors = {}, 0
        for wp in workers:
            wp.send_signal(signal.SIGTERM)
        for wp in workers:
            out, _ = await asyncio.to_thread(wp.communicate, None, 30)
            for ln in out.splitlines():
                if ln.startswith('{"stats"'):
                    doc = json.loads(ln)
                    finals.update(doc["decode_errors"])
                    handler_errors += sum(a["handler_errors"] + a["restarts"] for h in doc["stats"].values()
                                          for a in h.values())
        lat = sorted(tally.latency_ms)
        lost_rel, exp_rel = tally.lost(qos_state=False)
        lost_state, exp_state = tally.lost(qos_state=True)
        unacked = sum(max(0, tally.records[h] - tally.acks[h]) for h in names)  # acks of earlier records too
        return {"rate": tally.count / elapsed, "p50": _pct(lat, 0.5), "p99": _pct(lat, 0.99),
                "lost_reliable": lost_rel, "expected_reliable": exp_rel, "lost_state": lost_state,
                "expected_state": exp_state, "records": sum(tally.records.values()), "unacked": unacked,
                "messages": tally.count, "seconds": elapsed, "homes_seen": len({s[0] for s in tally.seqs}),
                "decode_errors": sum(finals.values()),
                "handler_errors": handler_errors, "homes_reported": len(finals)}
    finally:
        if mon is not None:
            await mon.close()
        for p in reversed(procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(5)
            if p.stdout is not None:
                p.stdout.close()
        import shutil

        shutil.rmtree(data_root, ignore_errors=True)


def _pct(xs: list[float], q: float) -> float:
    return xs[min(len(xs) - 1, int(q * len(xs)))] if xs else float("nan")


def run(args) -> list[dict]:
    from agents.tools.bench.rows import result

    homes, seconds = args.homes, args.seconds
    if homes < 1 or seconds <= 0 or args.processes < 1 or args.speed <= 0:
        raise SystemExit("hearth bench load: --homes, --seconds, --processes and --speed must be positive")
    base_s = args.baseline_seconds if args.baseline_seconds is not None else max(3.0, seconds / 4)
    print(f"load: {homes} homes on one router, {min(args.processes, homes)} worker processes, {seconds:g} s ...",
          file=sys.stderr)
    ours = asyncio.run(_measure(homes, args.processes, seconds, args.speed))
    print(f"load: baseline, 1 home for {base_s:g} s ...", file=sys.stderr)
    one = asyncio.run(_measure(1, 1, base_s, args.speed))
    layout = (f"1 router process + {min(args.processes, homes)} worker processes "
              f"({math.ceil(homes / min(args.processes, homes))} homes each, one zenoh client per home) + monitor")
    common = {"homes": homes, "seconds": round(ours["seconds"], 2), "layout": layout, "speed": args.speed}
    base_name = "1 home alone, same layout"
    return [
        result("load_message_rate", "msg_per_s", ours["rate"], one["rate"] * homes,
               f"{homes} x the rate of {base_name}", "higher", messages=ours["messages"],
               homes_seen=ours["homes_seen"], **common),
        result("load_latency_p50", "p50_ms", ours["p50"], one["p50"], base_name, "lower", **common),
        result("load_latency_p99", "p99_ms", ours["p99"], one["p99"], base_name, "lower", **common),
        result("load_lost_reliable", "messages", ours["lost_reliable"], one["lost_reliable"], base_name, "lower",
               target=0, expected=ours["expected_reliable"], **common),
        result("load_lost_state", "messages", ours["lost_state"], one["lost_state"], base_name, "lower",
               expected=ours["expected_state"], **common),
        result("load_records_unacknowledged", "records", ours["unacked"], one["unacked"], base_name, "lower",
               target=0, records=ours["records"], **common),
        result("load_decode_errors", "messages", ours["decode_errors"], one["decode_errors"], base_name, "lower",
               target=0, homes_reported=ours["homes_reported"], **common),
        result("load_handler_errors", "errors", ours["handler_errors"], one["handler_errors"], base_name, "lower",
               target=0, note="handler errors plus task restarts in every agent of every home", **common),
    ]


if __name__ == "__main__" and len(sys.argv) >= 7 and sys.argv[1] == "worker":
    from agents.runtime.logging import configure_logging

    configure_logging("error")  # stderr; stdout carries the worker's two JSON lines
    _, _, router_ep, home_list, speed_s, minutes_s, data_root = sys.argv[:7]
    asyncio.run(_worker(router_ep, home_list.split(","), float(speed_s), float(minutes_s), data_root))
