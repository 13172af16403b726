"""Baselines for ``hearth bench bus``: the same ping/pong written against bare zenoh-python.

Bare programs use the ecosystem notes' recommended asyncio bridge (callback →
``call_soon_threadsafe`` → asyncio.Queue) and the same msgspec encode/decode, so the ratio
measures what our bus adds (typed keys, headers, registry decode, dispatch), nothing else.
The one place besides ``agents/runtime/zenoh_bus.py`` that imports zenoh, because a baseline
must not go through our code. Run as ``python -m agents.tools.bench._bare_zenoh echo PORT HOME``.
"""
from __future__ import annotations

import asyncio
import sys

import msgspec
import zenoh

from bus_schemas.system import Ping
from agents.runtime.zenoh_bus import zenoh_config

BLOCK = zenoh.CongestionControl.BLOCK


class BareEndpoint:
    """A zenoh session with one bridged subscriber and one BLOCK publisher."""

    def __init__(self, cfg, sub_key: str, pub_key: str):
        self.loop = asyncio.get_running_loop()
        self.queue: asyncio.Queue = asyncio.Queue()
        self.session = zenoh.open(cfg)
        self.enc = msgspec.msgpack.Encoder()
        self.dec = msgspec.msgpack.Decoder(Ping)
        self.sub = self.session.declare_subscriber(sub_key, self._on_sample)
        self.pub = self.session.declare_publisher(pub_key, congestion_control=BLOCK)

    def _on_sample(self, sample) -> None:
        try:
            self.loop.call_soon_threadsafe(self.queue.put_nowait, sample.payload.to_bytes())
        except RuntimeError:
            pass

    def send(self, msg: Ping) -> None:
        self.pub.put(self.enc.encode(msg))

    async def recv(self) -> Ping:
        return self.dec.decode(await self.queue.get())

    async def wait_matching(self, timeout: float = 10.0) -> bool:
        deadline = self.loop.time() + timeout
        while not self.pub.matching_status.matching:
            if self.loop.time() > deadline:
                return False
            await asyncio.sleep(0.005)
        return True

    def close(self) -> None:
        self.sub.undeclare()
        self.pub.undeclare()
        self.session.close()


async def echo(port: int, home: str) -> None:
    ep = BareEndpoint(zenoh_config(connect=[f"tcp/127.0.0.1:{port}"]),
                      f"hearth/{home}/system/ping", f"hearth/{home}/system/pong")
    token = ep.session.liveliness().declare_token(f"hearth/{home}/alive/bare_echo")
    try:
        while True:
            ep.send(await ep.recv())
    finally:
        token.undeclare()
        ep.close()


if __name__ == "__main__":
    import signal

    async def main():
        async with asyncio.TaskGroup() as group:
            task = group.create_task(echo(int(sys.argv[2]), sys.argv[3]))
            asyncio.get_running_loop().add_signal_handler(signal.SIGTERM, task.cancel)

    asyncio.run(main())
