"""``hearth demo``: the whole system in one process on embedded defaults (DESIGN.md).

A short exercise session with the simulated older adult (camera → arm-pose recognition → coach,
speech, database), then a series of home instructions — one needs a clarification, one uses
anaphora — all on one in-memory bus and the virtual clock (``--live``: the wall clock). It writes
a rerun recording, the SQLite database and a JSON summary into a fresh folder it names.
"""
from __future__ import annotations

import argparse
import asyncio
import contextlib
import json
import sys
import time
from pathlib import Path

HOME_SCRIPT = (
    "Go to the kitchen",
    "Bring me the medicine",          # two medicines: the robot asks which
    "the one in the bedroom",         # ... and this answers the question
    "Take the cup to the dining table",
    "Now put it on the coffee table",  # "it": the cup (anaphora)
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="run the whole system in one process on embedded defaults")
    p.add_argument("--data", metavar="DIR", help="data folder (else $HEARTH_DATA, else per-user)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--user", default="Alice", help="the exerciser's name")
    p.add_argument("--minutes", type=float, default=2.0, help="length of the exercise session")
    p.add_argument("--live", action="store_true", help="run on the wall clock so a person can watch")
    p.add_argument("--record", metavar="FILE.mcap", help="also record the bus to MCAP")
    p.add_argument("--no-rerun", action="store_true", help="skip the rerun recording")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from agents.database.store.paths import data_dir

    out = data_dir(args.data) / time.strftime("demo-%Y%m%d-%H%M%S")
    out.mkdir(parents=True, exist_ok=True)
    print(f"hearth demo: writing into {out}", file=sys.stderr)
    t0 = time.perf_counter()
    if args.live:
        from agents.runtime.clock import WallClock

        summary = asyncio.run(demo(WallClock(), out, args))
    else:
        from agents.runtime.clock import run_virtual

        summary = run_virtual(lambda clock: demo(clock, out, args))
    summary["wall_seconds"] = round(time.perf_counter() - t0, 2)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(f"\nhearth demo: finished in {summary['wall_seconds']} s; everything is in {out}", file=sys.stderr)
    for name, what in (("summary.json", "the summary"), ("hearth.sqlite3", "the coach database"),
                       ("demo.rrd", "the rerun recording"), ("demo.mcap", "the bus recording")):
        if (out / name).exists():
            print(f"  {what:<22} {out / name}", file=sys.stderr)
    if (out / "demo.rrd").exists():
        print(f"  open the recording with:  rerun {out / 'demo.rrd'}", file=sys.stderr)
    return 0


def _printer(clock, phase: str):
    def say(line: str) -> None:
        print(f"[{phase} {clock.now():7.1f} s] {line}", file=sys.stderr, flush=True)
    return say


async def demo(clock, out: Path, args) -> dict:
    from agents.systems.coach_run import CoachOptions, play_coach
    from agents.systems.home import HomeOptions, play
    from agents.runtime.memory_bus import MemoryBus
    from agents.runtime.runner import Runner

    bus = MemoryBus("demo")
    try:
        async with contextlib.AsyncExitStack() as stack:
            if args.record:
                from agents.tools.recording import record_bus

                await stack.enter_async_context(record_bus(bus, str(Path(args.record).resolve()), clock))
            if not args.no_rerun:
                from agents.inspector import InspectorAgent, InspectorConfig

                taps = await stack.enter_async_context(Runner(bus, clock))
                await taps.start(InspectorAgent(bus, clock, InspectorConfig(save=str(out / "demo.rrd"),
                                                                            recording_id="hearth-demo")))
            say = _printer(clock, "coach")
            say(f"1/2  an exercise session with {args.user} ({args.minutes:g} min, simulated older adult)")
            coach = await play_coach(bus, clock, CoachOptions(user=args.user, minutes=args.minutes, seed=args.seed,
                                                              data=str(out), perception="camera", camera_hz=5.0,
                                                              home=bus.home), say)
            say = _printer(clock, "home ")
            say("2/2  household instructions")
            home = await play(bus, clock, HOME_SCRIPT, HomeOptions(seed=args.seed, home=bus.home), say)
    finally:
        await bus.close()
    tasks = home["final"]["tasks"]
    return {
        "folder": str(out),
        "coach": coach,
        "home": {"utterances": list(HOME_SCRIPT), "tasks": [{k: t[k] for k in ("turn", "instruction", "status", "reason")}
                                                             for t in tasks],
                 "final": {k: v for k, v in home["final"].items() if k != "tasks"}},
        "sim_seconds": round(clock.now(), 1),
    }
