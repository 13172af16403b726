"""Bus latency and throughput: ours against the bare library, three pairs, one run.

(a) MemoryBus vs a bare asyncio.Queue (ours includes the size limit and any-exception decode
checks), (a') a guarded command with and without the replay guard (the cost of that check alone),
(b) ZenohBus in one process vs bare zenoh-python, (c)
ZenohBus across two processes vs bare zenoh-python across two processes. Messages are ~200-byte
``Ping``s; every side encodes and decodes with msgspec. Latency: one-way in one process, round
trip (ping → echo process → pong) across processes. Throughput: N messages published in a tight
loop, rate = received ÷ (last receive − first send); across processes N pings come back as N
pongs, so "lost" counts both directions.
"""
from __future__ import annotations

import asyncio
import os
import statistics
import subprocess
import sys
import time
import uuid

import msgspec

from bus_schemas import system
from bus_schemas.system import Ping
from agents.tools.bench.rows import result
from agents.runtime.ports import free_port as _free_port

BODY = b"x" * 170  # the encoded Ping is ~200 bytes
TARGET_RATIO = 1.5


def add_arguments(p) -> None:
    p.add_argument("--latency-n", type=int, default=2000, help="round trips per latency run")
    p.add_argument("--throughput-n", type=int, default=10000, help="messages per throughput run")


def _pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))]




def _ping(n: int) -> Ping:
    return Ping(n=n, sent_ns=time.perf_counter_ns(), body=BODY)


# ---- (a) in memory -------------------------------------------------------------------------------
async def _memory_ours(n_lat: int, n_tp: int):
    from agents.runtime.memory_bus import MemoryBus

    bus = MemoryBus(f"bench{uuid.uuid4().hex[:6]}")
    sub = bus.subscribe(system.PING)
    lat = []
    for i in range(n_lat):
        bus.publish(system.PING, _ping(i))
        s = await sub.receive()
        lat.append((time.perf_counter_ns() - s.msg.sent_ns) / 1e3)
    t0 = time.perf_counter()
    for i in range(n_tp):
        bus.publish(system.PING, _ping(i))
    got = 0
    while got < n_tp:
        await sub.receive()
        got += 1
    rate = n_tp / (time.perf_counter() - t0)
    await bus.close()
    return lat, rate, n_tp - got


async def _memory_bare(n_lat: int, n_tp: int):
    q: asyncio.Queue = asyncio.Queue()
    enc, dec = msgspec.msgpack.Encoder(), msgspec.msgpack.Decoder(Ping)
    lat = []
    for i in range(n_lat):
        q.put_nowait(enc.encode(_ping(i)))
        m = dec.decode(await q.get())
        lat.append((time.perf_counter_ns() - m.sent_ns) / 1e3)
    t0 = time.perf_counter()
    for i in range(n_tp):
        q.put_nowait(enc.encode(_ping(i)))
    for _ in range(n_tp):
        dec.decode(await q.get())
    return lat, n_tp / (time.perf_counter() - t0), 0


# ---- (a') the checks of guarded inputs ------------------------------------------------------------
async def _guarded(n_lat: int, n_tp: int, check: bool):
    """A command on MemoryBus, stamped as agents stamp it, with (ours) or without (baseline) the
    replay guard an agent applies to each guarded input: the cost of the checks alone."""
    from bus_schemas._base import Header
    from bus_schemas.speech import MOUTH, MouthCmd
    from agents.runtime.memory_bus import MemoryBus
    from agents.runtime.replay import ReplayGuard

    bus = MemoryBus(f"bench{uuid.uuid4().hex[:6]}")
    sub, guard, key = bus.subscribe(MOUTH), ReplayGuard(), bus.key(MOUTH)
    epoch = 12345

    def send(i: int) -> None:
        bus.publish(MOUTH, MouthCmd(open=True, utterance_id=time.perf_counter_ns(),
                                    header=Header(stamp=float(i), source="bench", seq=i + 1, epoch=epoch)))

    async def take() -> MouthCmd:
        s = await sub.receive()
        if check and guard.check(key, s.msg.header) is not None:
            raise RuntimeError("a fresh command was refused")
        return s.msg

    lat = []
    for i in range(n_lat):
        send(i)
        m = await take()
        lat.append((time.perf_counter_ns() - m.utterance_id) / 1e3)
    t0 = time.perf_counter()
    for i in range(n_lat, n_lat + n_tp):
        send(i)
    for _ in range(n_tp):
        await take()
    rate = n_tp / (time.perf_counter() - t0)
    await bus.close()
    return lat, rate, 0


async def _guarded_ours(n_lat: int, n_tp: int):
    return await _guarded(n_lat, n_tp, True)


async def _guarded_bare(n_lat: int, n_tp: int):
    return await _guarded(n_lat, n_tp, False)


# ---- (b) zenoh, one process ---------------------------------------------------------------------------
async def _zenoh_ours_local(n_lat: int, n_tp: int):
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    bus = ZenohBus(f"bench{uuid.uuid4().hex[:6]}", zenoh_config())
    try:
        sub = bus.subscribe(system.PING)
        await bus.wait_for_matching(system.PING)
        return await _drive(lambda m: bus.publish(system.PING, m), lambda: _recv_msg(sub), n_lat, n_tp)
    finally:
        await bus.close()


async def _recv_msg(sub) -> Ping:
    return (await sub.receive()).msg


async def _zenoh_bare_local(n_lat: int, n_tp: int):
    from agents.tools.bench._bare_zenoh import BareEndpoint
    from agents.runtime.zenoh_bus import zenoh_config

    key = f"hearth/bench{uuid.uuid4().hex[:6]}/system/ping"
    ep = BareEndpoint(zenoh_config(), key, key)
    try:
        await ep.wait_matching()
        return await _drive(ep.send, ep.recv, n_lat, n_tp)
    finally:
        ep.close()


async def _drive(send, recv, n_lat, n_tp):
    lat = []
    for i in range(n_lat):
        send(_ping(i))
        m = await asyncio.wait_for(recv(), 5)
        lat.append((time.perf_counter_ns() - m.sent_ns) / 1e3)
    t0 = time.perf_counter()
    for i in range(n_tp):
        send(_ping(i))
    got = 0
    try:
        while got < n_tp:
            await asyncio.wait_for(recv(), 5)
            got += 1
    except TimeoutError:
        pass
    return lat, got / (time.perf_counter() - t0), n_tp - got


# ---- (c) zenoh, two processes --------------------------------------------------------------------------
def _spawn(args: list[str]) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", *args], stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})


async def _drive_remote(send, recv, n_lat, n_tp):
    for i in range(200):  # warm-up round trips: connections and routes settle
        send(_ping(-1))
        await asyncio.wait_for(recv(), 10)
    return await _drive(send, recv, n_lat, n_tp)


async def _zenoh_ours_remote(n_lat: int, n_tp: int):
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    home, port = f"bench{uuid.uuid4().hex[:6]}", _free_port()
    bus = ZenohBus(home, zenoh_config(listen=[f"tcp/127.0.0.1:{port}"]))
    proc = _spawn(["agents", "agent", "run", "echo", "--home", home, "--connect", f"tcp/127.0.0.1:{port}"])
    try:
        sub = bus.subscribe(system.PONG)
        if not await bus.wait_for_matching(system.PING, timeout=30):
            raise RuntimeError("echo agent did not come up")
        return await _drive_remote(lambda m: bus.publish(system.PING, m), lambda: _recv_msg(sub), n_lat, n_tp)
    finally:
        proc.terminate()
        proc.wait(10)
        await bus.close()


async def _zenoh_bare_remote(n_lat: int, n_tp: int):
    from agents.tools.bench._bare_zenoh import BareEndpoint
    from agents.runtime.zenoh_bus import zenoh_config

    home, port = f"bench{uuid.uuid4().hex[:6]}", _free_port()
    ep = BareEndpoint(zenoh_config(listen=[f"tcp/127.0.0.1:{port}"]),
                      f"hearth/{home}/system/pong", f"hearth/{home}/system/ping")
    proc = _spawn(["agents.tools.bench._bare_zenoh", "echo", str(port), home])
    try:
        if not await ep.wait_matching(timeout=30):
            raise RuntimeError("bare echo did not come up")
        return await _drive_remote(ep.send, ep.recv, n_lat, n_tp)
    finally:
        proc.terminate()
        proc.wait(10)
        ep.close()


PAIRS = [
    ("memory", "MemoryBus", _memory_ours, "bare asyncio.Queue + msgspec", _memory_bare),
    ("guarded", "MemoryBus command + replay guard", _guarded_ours, "MemoryBus command, no replay guard", _guarded_bare),
    ("zenoh_local", "ZenohBus one process", _zenoh_ours_local, "bare zenoh-python + asyncio bridge", _zenoh_bare_local),
    ("zenoh_2proc", "ZenohBus two processes", _zenoh_ours_remote, "bare zenoh-python two processes", _zenoh_bare_remote),
]


def run(args) -> list[dict]:
    rows = []
    n_lat, n_tp = args.latency_n, args.throughput_n
    for name, _, ours_fn, base_name, base_fn in PAIRS:
        lat_o, rate_o, lost_o = asyncio.run(ours_fn(n_lat, n_tp))
        lat_b, rate_b, lost_b = asyncio.run(base_fn(n_lat, n_tp))
        kind = "rtt" if name == "zenoh_2proc" else "one_way"
        p50o, p50b = statistics.median(lat_o), statistics.median(lat_b)
        row = result(f"{name}_{kind}_p50", "p50_us", p50o, p50b, base_name, "lower", ratio_target=TARGET_RATIO)
        row["met"] = row["ratio"] <= TARGET_RATIO  # the target is on the ratio: ≤ 1.5× the bare library
        rows.append(row)
        rows.append(result(f"{name}_{kind}_p99", "p99_us", _pct(lat_o, 0.99), _pct(lat_b, 0.99), base_name, "lower"))
        rows.append(result(f"{name}_throughput", "msg_per_s", rate_o, rate_b, base_name, "higher"))
        rows.append(result(f"{name}_lost", "messages", lost_o, lost_b, base_name, "lower",
                           target=0 if name == "zenoh_2proc" else None, n=n_tp))
    return rows
