"""Loopback ports for processes that talk Zenoh over real sockets (tests, benchmarks, `hearth up`).

Another process's listener gives no event to wait on, so readiness is a bounded probe.
"""
from __future__ import annotations

import asyncio
import random
import socket
import time


_EPHEMERAL_FILE = "/proc/sys/net/ipv4/ip_local_port_range"
_LOWEST = 20000
_handed_out: set[int] = set()  # never the same port twice from one process


def _ephemeral_range() -> tuple[int, int]:
    try:
        with open(_EPHEMERAL_FILE) as f:
            lo, hi = (int(v) for v in f.read().split())
        return lo, hi
    except (OSError, ValueError):
        return 32768, 60999  # Linux's default


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now, for a listener started soon after.

    Picked at random below the kernel's ephemeral range: a port the kernel hands out for ``bind(0)``
    or an outgoing connection (every zenoh client dials one) could be taken again between this
    probe and the listener's bind; a port outside that range can only be taken by someone who asks
    for it by number.
    """
    lo, _ = _ephemeral_range()
    if lo - _LOWEST >= 1000:
        rng = random.SystemRandom()
        for _ in range(200):
            port = rng.randrange(_LOWEST, lo)
            if port in _handed_out:
                continue
            with socket.socket() as s:
                try:
                    s.bind(("127.0.0.1", port))
                except OSError:
                    continue
            _handed_out.add(port)
            return port
    with socket.socket() as s:  # no room below the ephemeral range: the kernel's choice
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _exited(proc, port: int) -> None:
    if proc is not None and proc.poll() is not None:
        raise RuntimeError(f"process exited with {proc.returncode} before listening on {port}")


async def wait_listening(port: int, timeout: float = 10.0, proc=None) -> None:
    """Poll until something accepts TCP connections on 127.0.0.1:``port``; fail early if ``proc``
    (a ``Popen``, the process meant to listen there) exits first."""
    loop = asyncio.get_running_loop()
    deadline = loop.time() + timeout
    while True:
        try:
            _, w = await asyncio.open_connection("127.0.0.1", port)
            w.close()
            return
        except OSError:
            _exited(proc, port)
            if loop.time() > deadline:
                raise TimeoutError(f"nothing listens on {port} after {timeout} s") from None
            await asyncio.sleep(0.02)


def wait_listening_blocking(port: int, timeout: float = 30.0, proc=None) -> None:
    """``wait_listening`` for code outside an event loop (benchmark set-up)."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
            return
        except OSError:
            _exited(proc, port)
            if time.monotonic() > deadline:
                raise TimeoutError(f"nothing listens on {port} after {timeout} s") from None
            time.sleep(0.02)


def stop_processes(procs, timeout: float = 5.0) -> None:
    """SIGTERM every live ``Popen`` at once (so they shut down in parallel), then reap each,
    SIGKILLing one that has not exited within ``timeout`` seconds."""
    import subprocess

    for p in procs:
        if p.poll() is None:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout)
