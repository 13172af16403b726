"""One contract, both buses: delivery, ordering, wildcards, queries, timeouts, liveliness."""
from __future__ import annotations

import asyncio

import pytest

from bus_schemas import system
from bus_schemas.system import Ping
from agents.runtime.bus import Sample


async def recv(sub, timeout=2.0):
    return await asyncio.wait_for(sub.receive(), timeout)


async def ready(pub_bus, expr):
    assert await pub_bus.wait_for_matching(expr, timeout=3.0)


async def test_typed_delivery_roundtrip(bus_pair):
    a, b = bus_pair
    sub = b.subscribe(system.PING)
    await ready(a, system.PING)
    a.publish(system.PING, Ping(n=7, body=b"x" * 10))
    got = await recv(sub)
    assert isinstance(got, Sample) and got.msg == Ping(n=7, body=b"x" * 10)
    assert got.key == f"hearth/{a.home}/system/ping"


async def test_ordering_per_publisher(bus_pair):
    a, b = bus_pair
    sub = b.subscribe(system.PING)
    await ready(a, system.PING)
    for i in range(500):
        a.publish(system.PING, Ping(n=i))
    got = [(await recv(sub)).msg.n for _ in range(500)]
    assert got == list(range(500))


@pytest.mark.parametrize("expr,matches", [
    ("system/*", {"system/ping", "system/pong"}),
    ("**", {"system/ping", "system/pong", "world/x/y"}),
    ("*/ping", {"system/ping"}),
    ("system/p$*g", {"system/ping", "system/pong"}),
    ("world/**", {"world/x/y"}),
])
async def test_wildcards(bus_pair, expr, matches):
    a, b = bus_pair
    sub = b.subscribe(expr, raw=True)
    last = sorted(matches)[0]
    for key in ("system/ping", "system/pong", "world/x/y"):
        await ready(a, key) if key in matches else None
    for key in ("system/ping", "system/pong", "world/x/y"):
        a.publish_raw(key, b"p")
    a.publish_raw(last, b"end")  # same subscriber, same session: arrives after the others
    seen = set()
    while (s := await recv(sub)).payload != b"end":
        seen.add(s.key.split("/", 2)[2])
    assert seen == matches


async def test_homes_are_isolated(bus):
    other_home = bus.home + "other"
    sub = bus.subscribe("**", raw=True)
    bus.publish_raw(f"hearth/{other_home}/system/ping", b"foreign")
    bus.publish_raw("system/ping", b"mine")
    got = await recv(sub)
    assert got.payload == b"mine" and sub.receive_nowait() is None


async def test_decode_error_dropped_and_counted(bus):
    sub = bus.subscribe(system.PING)
    bus.publish_raw("system/ping", b"\xc1garbage")
    bus.publish(system.PING, Ping(n=1))
    got = await recv(sub)
    assert got.msg.n == 1
    assert bus.stats.decode_errors[bus.key(system.PING)] == 1
    assert sub.decode_errors == 1


async def test_publish_checks_type(bus):
    with pytest.raises(TypeError):
        bus.publish(system.PING, system.AgentStatus(agent="x"))


async def test_query_several_repliers(bus_pair):
    a, b = bus_pair

    async def make(name):
        async def handler(req: bytes):
            return name.encode() + b":" + req
        return handler

    d1 = a.declare_queryable("svc/one", await make("one"))
    d2 = b.declare_queryable("svc/two", await make("two"))
    d3 = a.declare_queryable("svc/*", await make("star"))
    try:
        async def poll():
            while True:
                replies = await b.get("svc/*", b"hi", timeout=1.0)
                if len(replies) == 3:  # remote queryables appear once their declaration propagates
                    return replies
        replies = await asyncio.wait_for(poll(), 5)
        bodies = sorted(r.payload for r in replies)
        assert bodies == [b"one:hi", b"star:hi", b"two:hi"]
        assert all(r.ok for r in replies)
    finally:
        d1.undeclare(), d2.undeclare(), d3.undeclare()


async def test_query_error_and_nobody(bus, agent_failures):
    async def broken(req):
        raise ValueError("no such plan")

    d = bus.declare_queryable("svc/broken", broken)
    replies = await bus.get("svc/broken", b"", timeout=1.0)
    assert len(replies) == 1 and not replies[0].ok and "no such plan" in replies[0].error
    assert [(f.event, f.error) for f in agent_failures.failures] == [("bus.query_handler_error", "ValueError: no such plan")]
    d.undeclare()
    assert await bus.get("svc/nobody", b"", timeout=0.5) == []


async def test_query_timeout(bus):
    release = asyncio.Event()

    async def slow(req):
        await release.wait()
        return b"late"

    d = bus.declare_queryable("svc/slow", slow)
    loop = asyncio.get_running_loop()
    t0 = loop.time()
    replies = await bus.get("svc/slow", b"", timeout=0.3)
    elapsed = loop.time() - t0
    release.set()
    d.undeclare()
    assert replies == [] and 0.25 <= elapsed < 2.0


async def test_liveliness_appear_and_close(bus_pair):
    a, b = bus_pair
    watch = b.watch_liveliness("*")
    token = a.declare_token("perception")
    ev = await recv(watch)
    assert (ev.agent, ev.alive) == ("perception", True)
    assert "perception" in await b.alive_agents(timeout=1.0)
    token.undeclare()
    ev = await recv(watch)
    assert (ev.agent, ev.alive) == ("perception", False)


async def test_liveliness_history(bus):
    token = bus.declare_token("coach")
    watch = bus.watch_liveliness("*", history=True)
    ev = await recv(watch)
    assert ev.agent == "coach" and ev.alive
    token.undeclare()


async def test_subscription_close_ends_iteration(bus):
    sub = bus.subscribe(system.PING)

    async def drain():
        return [s async for s in sub]

    task = asyncio.ensure_future(drain())
    await asyncio.sleep(0)
    sub.close()
    assert await asyncio.wait_for(task, 1) == []
