"""``hearth record …`` and ``hearth replay …``: MCAP recordings of the bus.

    hearth record --out FILE.mcap [KEYEXPR …] [--exclude EXPR …] [--duration S] [--connect ENDPOINT] [--home H]
    hearth record info FILE.mcap [--json]
    hearth replay FILE.mcap [--speed X | --as-fast-as-possible] [--keys EXPR …] [--exclude EXPR …]
                  [--home H] [--new-epochs] [--connect …]
    hearth replay FILE.mcap --compare KEY [--agent NAME] [--with NAME …] [--match FIELD] [--tolerance T] [--json]

Exit status: 0 done; 1 done, but the file is damaged (what was readable was used) or, with
``--compare``, the outputs differ; 2 nothing could be done (bad file, bad arguments).
"""
from __future__ import annotations

import argparse
import asyncio
import json
import sys

from agents.systems.launch import add_zenoh_arguments


def register(sub: argparse._SubParsersAction) -> None:
    rec = sub.add_parser("record", help="record the bus into an MCAP file; 'record info FILE' summarises one",
                         description="Record every message on the bus (or on the key expressions given) into "
                                     "FILE.mcap until SIGINT/SIGTERM or --duration. "
                                     "'hearth record info FILE' summarises a recording.")
    rec.add_argument("exprs", nargs="*", metavar="KEYEXPR",
                     help="key expressions relative to the home (default **) or full (hearth/**); "
                          "or: info FILE …")
    rec.add_argument("--out", "-o", metavar="FILE.mcap", help="the recording to write")
    rec.add_argument("--exclude", nargs="+", default=[], metavar="EXPR", help="leave keys matching these out")
    rec.add_argument("--duration", type=float, metavar="S", help="stop after S seconds")
    rec.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    add_zenoh_arguments(rec)
    rec.set_defaults(func=_record_or_info)

    rep = sub.add_parser("replay", help="republish an MCAP recording onto the bus, or --compare an agent's outputs",
                         description="Replay FILE.mcap with its original timing (or faster). With --compare KEY, "
                                     "replay it into a fresh agent in this process and print how its outputs on KEY "
                                     "differ from the recorded ones.")
    rep.add_argument("file", metavar="FILE.mcap")
    pace = rep.add_mutually_exclusive_group()
    pace.add_argument("--speed", type=float, default=1.0, help="time factor (2 = twice as fast)")
    pace.add_argument("--as-fast-as-possible", action="store_true", help="do not wait between messages")
    rep.add_argument("--keys", nargs="+", metavar="EXPR", help="only these key expressions (relative or full)")
    rep.add_argument("--exclude", nargs="+", default=[], metavar="EXPR", help="leave these keys out")
    rep.add_argument("--new-epochs", action="store_true",
                     help="give each recorded sender a fresh epoch, so agents that already ran these commands "
                          "run them again")
    rep.add_argument("--wait", type=float, default=2.0, metavar="S",
                     help="wait up to S seconds for a subscriber before replaying over Zenoh")
    rep.add_argument("--compare", metavar="KEY", help="replay into a fresh agent and diff its outputs on KEY")
    rep.add_argument("--agent", metavar="NAME", help="agent to run for --compare (default: KEY's owner)")
    rep.add_argument("--config", metavar="JSON", help="that agent's configuration as JSON")
    rep.add_argument("--with", dest="with_agents", action="append", default=[], metavar="NAME",
                     help="also run this agent live (a service the compared agent queries, e.g. grounding)")
    rep.add_argument("--match", metavar="FIELD", help="pair outputs by this field (e.g. frame_seq), not by order")
    rep.add_argument("--tolerance", type=float, default=1e-6, help="absolute tolerance on numbers")
    rep.add_argument("--rel-tolerance", type=float, default=1e-6, help="relative tolerance on numbers")
    rep.add_argument("--ignore", nargs="+", default=["header"], metavar="FIELD",
                     help="field paths not compared (default: header)")
    rep.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    add_zenoh_arguments(rep)
    rep.set_defaults(func=_replay, home=None)


def _err(cmd: str, text: str) -> None:
    print(f"hearth {cmd}: {text}", file=sys.stderr)


# -- record ----------------------------------------------------------------------------------------
def _record_or_info(args) -> int:
    if args.exprs and args.exprs[0] == "info" and args.out is None:
        return _info(args, args.exprs[1:])
    if not args.out:
        _err("record", "give --out FILE.mcap (or: hearth record info FILE)")
        return 2
    if args.duration is not None and args.duration <= 0:
        _err("record", "--duration must be positive")
        return 2
    from agents.runtime.keyexpr import KeyExprError

    try:
        stats = asyncio.run(_record_live(args))
    except (KeyExprError, ValueError, OSError) as exc:
        _err("record", str(exc))
        return 2
    doc = {"file": args.out, "messages": stats.messages, "keys": dict(stats.per_key),
           "decode_errors": dict(stats.decode_errors)}
    if args.json:
        print(json.dumps(doc, indent=2))
    print(f"hearth record: wrote {stats.messages} messages on {len(stats.per_key)} keys to {args.out}", file=sys.stderr)
    return 0


async def _record_live(args):
    from agents.tools.recording import Recorder
    from agents.runtime.clock import WallClock
    from agents.runtime.runner import install_signal_handlers
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    stop = asyncio.Event()
    install_signal_handlers(stop)
    bus = ZenohBus(args.home, zenoh_config(mode=args.mode, listen=args.listen, connect=args.connect,
                                           config_file=args.zenoh_config))
    try:
        async with Recorder(bus, args.out, args.exprs or ["**"], exclude=args.exclude, clock=WallClock(),
                            metadata={"source": "hearth record"}) as rec:
            print(f"hearth record: recording {', '.join(rec.subscribed)} to {args.out}; "
                  "Ctrl-C to stop", file=sys.stderr)
            try:
                await asyncio.wait_for(stop.wait(), args.duration)
            except TimeoutError:
                pass
        return rec.stats
    finally:
        await bus.close()


def _info(args, files: list[str]) -> int:
    from agents.tools.recording import RecordingError, summarize

    if not files:
        _err("record info", "give the recording to summarise: hearth record info FILE.mcap")
        return 2
    status, docs = 0, []
    for path in files:
        try:
            info = summarize(path)
        except RecordingError as exc:
            _err("record info", str(exc))
            status = 2
            continue
        docs.append(_info_doc(info))
        if not args.json:
            print(_info_text(info))
        if info.problems:
            _err("record info", f"{path} is damaged; summarised what is readable: " + "; ".join(info.problems))
            status = max(status, 1)
    if args.json:
        print(json.dumps(docs[0] if len(docs) == 1 else docs, indent=2))
    return status


def _info_doc(info) -> dict:
    return {"file": info.path, "size_bytes": info.size_bytes, "complete": info.complete, "messages": info.messages,
            "start_s": info.start, "end_s": info.end, "duration_s": info.duration, "schemas": info.schemas,
            "channels": [{"key": c.key, "schema": c.schema, "encoding": c.encoding, "codec": c.codec,
                          "count": c.count, "bytes": c.bytes, "first_s": c.first, "last_s": c.last}
                         for c in info.channels],
            "metadata": info.metadata, "problems": info.problems}


def _info_text(info) -> str:
    span = "—" if info.start is None else f"{info.start:.3f} s … {info.end:.3f} s"
    lines = [f"{info.path}: {info.size_bytes} bytes, {'complete' if info.complete else 'INCOMPLETE'}",
             f"  messages {info.messages}, channels {len(info.channels)}, schemas {len(info.schemas)}",
             f"  time {span} (duration {info.duration:.3f} s)"]
    for key in ("home", "clock", "source", "created_utc"):
        if key in info.metadata:
            lines.append(f"  {key}: {info.metadata[key]}")
    width = max((len(c.key) for c in info.channels), default=10)
    for c in info.channels:
        rate = (c.count - 1) / (c.last - c.first) if c.count > 1 and c.last > c.first else 0.0
        lines.append(f"  {c.key:<{width}}  {c.count:>7}  {rate:7.2f} Hz  {c.schema}")
    return "\n".join(lines)


# -- replay ----------------------------------------------------------------------------------------
def _replay(args) -> int:
    from agents.tools.recording import Recording, RecordingError

    if args.speed <= 0:
        _err("replay", "--speed must be positive")
        return 2
    try:
        rec = Recording(args.file)
    except RecordingError as exc:
        _err("replay", str(exc))
        return 2
    if args.compare:
        return _compare(args)
    from agents.runtime.keyexpr import KeyExprError

    try:
        stats = asyncio.run(_replay_live(args, rec))
    except (KeyExprError, ValueError) as exc:
        _err("replay", str(exc))
        return 2
    doc = {"file": args.file, "published": stats.published, "skipped": stats.skipped, "keys": dict(stats.per_key),
           "complete": stats.complete, "problems": [str(p) for p in stats.problems]}
    if args.json:
        print(json.dumps(doc, indent=2))
    print(f"hearth replay: published {stats.published} messages on {len(stats.per_key)} keys", file=sys.stderr)
    if stats.problems:
        _err("replay", f"{args.file} is damaged; replayed what is readable: "
                       + "; ".join(str(p) for p in stats.problems))
        return 1
    return 0


async def _replay_live(args, rec):
    from agents.tools.recording import replay
    from agents.runtime.clock import WallClock
    from agents.runtime.runner import install_signal_handlers
    from agents.runtime.tasks import TaskSet
    from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

    rec.read_channels()  # which homes and keys the file holds
    homes = rec.homes()
    home = args.home or (homes[0] if homes else "home1")
    bus = ZenohBus(home, zenoh_config(mode=args.mode, listen=args.listen, connect=args.connect,
                                      config_file=args.zenoh_config))
    stop = asyncio.Event()
    install_signal_handlers(stop)
    try:
        keys = [ch.key if args.home is None else f"hearth/{home}/{ch.relative_key}" for ch in rec.channels.values()]
        await _wait_for_subscriber(bus, keys, args.wait)
        async with TaskSet() as tasks:
            task = tasks.start(replay(bus, rec, clock=WallClock(), speed=args.speed,
                                      as_fast_as_possible=args.as_fast_as_possible, keys=args.keys,
                                      exclude=args.exclude, home=args.home, new_epochs=args.new_epochs))
            stopper = tasks.start(stop.wait())
            await asyncio.wait({task, stopper}, return_when=asyncio.FIRST_COMPLETED)
            if not task.done():
                task.cancel()
                _err("replay", "interrupted")
            try:
                return await task
            except asyncio.CancelledError:
                from agents.tools.recording import ReplayStats

                return ReplayStats()
    finally:
        await bus.close()


async def _wait_for_subscriber(bus, keys: list[str], timeout: float) -> None:
    """Zenoh peers need a moment to discover each other: wait until someone listens (or give up)."""
    loop = asyncio.get_running_loop()
    deadline = loop.time() + max(0.0, timeout)
    while keys and loop.time() < deadline:
        for k in keys:
            if await bus.wait_for_matching(k, timeout=0.0):
                return
        await asyncio.sleep(0.05)


def _compare(args) -> int:
    from agents.tools.recording import RecordingError, compare_replay
    from agents.systems.registry import UnknownAgent

    config = None
    if args.config:
        try:
            config = json.loads(args.config)
        except ValueError as exc:
            _err("replay", f"--config is not JSON: {exc}")
            return 2
    try:
        if config is not None:
            import msgspec

            from agents.tools.recording.compare import owner_agent
            from agents.systems.registry import agent_class

            rel = args.compare.split("/", 2)[2] if args.compare.startswith("hearth/") else args.compare
            cls = agent_class(args.agent) if args.agent else owner_agent(rel)
            cfg_type = getattr(cls, "Config", None)
            if cfg_type is None:
                raise ValueError(f"agent {cls.name!r} takes no configuration")
            config = msgspec.convert(config, cfg_type)
        report = compare_replay(args.file, args.compare, agent=args.agent, config=config,
                                with_agents=args.with_agents, match=args.match,
                                abs_tol=args.tolerance, rel_tol=args.rel_tolerance, ignore=args.ignore)
    except (RecordingError, UnknownAgent, ValueError) as exc:
        _err("replay", str(exc))
        return 2
    if args.json:
        print(json.dumps(report.to_dict(), indent=2, default=repr))
    else:
        print(report.format())
    if report.replay is not None and report.replay.problems:
        _err("replay", f"{args.file} is damaged; compared what is readable")
    return 0 if report.ok else 1
