"""The operator commands' arguments and execution, shared by the command line and the console.

``add_arguments(name, parser)`` declares one command's own options; ``execute(bus, args, out, err)``
runs it on an open bus and writes the result (text, or one JSON document with ``--json``) to
``out``; it raises ``OperatorError`` when the system does not answer.
"""
from __future__ import annotations

import argparse
import asyncio
import json
from typing import IO

from agents.tools.operator import client, render
from agents.tools.operator.show import sample_json, sample_line, to_json
from agents.tools.operator.watch import watch, watch_keys

DEFAULT_TIMEOUT_S = 5.0
HELP = {
    "say": "send an utterance as the user; print the robot's interpretation and reply or question",
    "press": "press a Wiimote button of the coach (yes, no, break, attempt); print how the coach reacted",
    "start": "ask the coach to run an exercise session for a user now",
    "watch": "follow bus messages live, readable or as JSON lines",
    "agents": "list the live agents (liveliness tokens) and the keys each declares",
    "history": "a user's coach history from the database agent",
    "ground": "ask the grounding agent which things a noun phrase names, with each candidate's field scores",
}


def add_common(p: argparse.ArgumentParser, timeout_default: float | None = DEFAULT_TIMEOUT_S) -> None:
    p.add_argument("--timeout", type=float, default=timeout_default, metavar="S",
                   help=f"seconds to wait for the system to hear and answer (default {DEFAULT_TIMEOUT_S:g})")
    p.add_argument("--json", action="store_true", help="print one JSON document (watch: one per line)")


def add_arguments(name: str, p: argparse.ArgumentParser) -> None:
    if name == "say":
        p.add_argument("words", nargs="+", metavar="WORDS", help='the utterance, e.g. "go to the kitchen"')
        p.add_argument("--follow", action="store_true",
                       help="also wait until the turn's tasks end and print how they ended")
        p.add_argument("--follow-timeout", type=float, default=60.0, metavar="S",
                       help="seconds to follow the tasks (default 60)")
        p.add_argument("--speaker", default="user", help="who is speaking (default: user)")
    elif name == "press":
        p.add_argument("button", choices=client.BUTTONS)
        p.add_argument("--wait", type=float, default=3.0, metavar="S",
                       help="seconds to collect the coach's reaction after the press (default 3; 0: none)")
        p.add_argument("--user", default="user", help="whose Wiimote (default: user)")
    elif name == "watch":
        p.add_argument("keys", nargs="*", metavar="KEY",
                       help="key expressions relative to the home (dialogue/reply, planning/*, or a domain "
                            "such as coach); default: every key except laser, camera, world state and other "
                            "high-rate streams")
        p.add_argument("--all", action="store_true", dest="everything", help="every key, high-rate and unregistered")
        p.add_argument("--count", type=int, metavar="N", help="stop after N messages")
        p.add_argument("--duration", type=float, metavar="S", help="stop after S seconds")
    elif name == "agents":
        pass
    elif name == "ground":
        p.add_argument("words", nargs="+", metavar="WORDS", help='the noun phrase, e.g. "the cup by the sink"')
    elif name == "history":
        p.add_argument("--user", required=True, metavar="NAME", help="the user's name")
        p.add_argument("--sessions", action="store_true", help="every session's measures, not only the last")
    elif name == "start":
        p.add_argument("--user", required=True, metavar="NAME", help="the user's name")
        p.add_argument("--minutes", type=float, default=20.0, help="session length (default 20)")
        p.add_argument("--plain", action="store_true", help="the non-relational condition (Study 1)")
        p.add_argument("--selection", default="schedule", dest="game_selection",
                       help="game selection: schedule (default), random, user_choice, fixed_cycle (Study 2)")
        p.add_argument("--seed", type=int, default=None, help="replay a session (default: the coach draws one)")
    else:
        raise ValueError(f"unknown operator command {name!r}")


def _print(out: IO[str], as_json: bool, doc: dict, text: str) -> None:
    out.write(json.dumps(doc, ensure_ascii=False) + "\n" if as_json else text)
    out.flush()


async def execute(bus, args: argparse.Namespace, out: IO[str], err: IO[str], *,
                  stop: asyncio.Event | None = None) -> int:
    """Run one parsed command (``args.operator_command``) on ``bus``; returns the exit status."""
    name = args.operator_command
    timeout = args.timeout if args.timeout is not None else DEFAULT_TIMEOUT_S
    if timeout <= 0:
        raise client.OperatorError(f"--timeout must be positive, got {timeout:g}")
    if name == "say":
        follow_s = args.follow_timeout if args.follow else 0.0
        res = await client.say(bus, " ".join(args.words), timeout=timeout, follow_s=follow_s, speaker=args.speaker)
        _print(out, args.json, render.say_json(res), render.say_text(res))
    elif name == "press":
        res = await client.press(bus, args.button, timeout=timeout, wait_s=max(args.wait, 0.0), user=args.user)
        _print(out, args.json, render.press_json(res, bus.home), render.press_text(res, bus.home))
    elif name == "agents":
        live = await client.live_agents(bus, timeout=timeout)
        _print(out, args.json, render.agents_json(live, bus.home), render.agents_text(live, bus.home))
    elif name == "history":
        h = await client.history(bus, args.user, timeout=timeout)
        sessions = await client.progress(bus, args.user, timeout=timeout) if args.sessions and h.known else None
        _print(out, args.json, render.history_json(h, sessions), render.history_text(h, sessions))
        if not h.known:
            print(f"no user named {h.user!r} in the coach database", file=err)
            return 1
    elif name == "start":
        ev = await client.start_session(bus, args.user, minutes=args.minutes, relational=not args.plain,
                                        game_selection=args.game_selection, seed=args.seed, timeout=timeout)
        _print(out, args.json, to_json(ev), f"session {ev.session} started for {ev.user}\n")
    elif name == "ground":
        reply = await client.ground(bus, " ".join(args.words), timeout=timeout)
        _print(out, args.json, to_json(reply), render.ground_text(reply))
        if reply.error:
            print(reply.error, file=err)
            return 1
    elif name == "watch":
        return await _watch(bus, args, out, err, stop, timeout)
    else:
        raise client.OperatorError(f"unknown operator command {name!r}")
    return 0


async def _watch(bus, args, out: IO[str], err: IO[str], stop: asyncio.Event | None, timeout: float) -> int:
    exprs = watch_keys(args.keys, everything=args.everything, home=bus.home)
    await client.live_agents(bus, timeout=timeout)  # NoAnswer: no system to watch
    shown = ", ".join(exprs) if len(exprs) <= 4 else f"{len(exprs)} keys (all but the high-rate streams)"

    def subscribed() -> None:
        print(f"watching {shown} in home {bus.home!r}", file=err, flush=True)

    def emit(sample, wall: float) -> None:
        if args.json:
            out.write(json.dumps(sample_json(sample, bus.home, wall), ensure_ascii=False) + "\n")
        else:
            out.write(sample_line(sample, bus.home, wall) + "\n")
        out.flush()

    summary = await watch(bus, exprs, emit, count=args.count, duration_s=args.duration, stop=stop,
                          on_ready=subscribed)
    note = f"; {summary.undecodable} payloads did not decode and were dropped" if summary.undecodable else ""
    if summary.oversize:
        note += f"; {summary.oversize} payloads exceeded their key's size limit and were dropped"
    if summary.unprintable:
        note += f"; {summary.unprintable} messages could not be shown"
    print(f"{summary.messages} message{'s' if summary.messages != 1 else ''}{note}", file=err)
    return 0
