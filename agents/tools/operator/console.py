"""``console``: an interactive prompt running the operator commands on one connection.

Each input line is one command with the same options as on the command line (``say go to the
kitchen``, ``press yes``, ``watch dialogue --count 5``, ``agents``, ``history --user Alice``),
plus ``help [COMMAND]`` and ``quit``. A ``watch`` runs until its ``--count``/``--duration`` or
Ctrl-C, and at a terminal also until the next input line (Enter; a command typed instead runs
next). Lines read from a pipe never stop a watch: a script waits for each command in turn. A
failing command prints its reason and the prompt returns.
"""
from __future__ import annotations

import argparse
import asyncio
import shlex
import sys
import threading
from dataclasses import dataclass
from typing import IO

from agents.runtime.tasks import TaskSet
from agents.tools.operator import commands
from agents.tools.operator.client import OperatorError

PROMPT = "hearth> "
COMMAND_NAMES = tuple(commands.HELP)
QUIT_WORDS = frozenset({"quit", "exit", "q"})


class ConsoleError(ValueError):
    """A line that is not a valid console command; the message says what is wrong."""


class _HelpShown(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """An argparse parser that raises instead of exiting, and writes help to a given stream."""

    def __init__(self, *a, out: IO[str] | None = None, **kw):
        super().__init__(*a, **kw)
        self.out = out

    def error(self, message: str):
        raise ConsoleError(f"{self.prog.strip()}: {message}")

    def exit(self, status: int = 0, message: str | None = None):
        if status:
            raise ConsoleError((message or "").strip() or f"{self.prog}: invalid command")
        raise _HelpShown

    def print_help(self, file=None) -> None:
        (self.out or file or sys.stdout).write(self.format_help())


def console_parser(out: IO[str] | None = None, timeout: float = commands.DEFAULT_TIMEOUT_S) -> _Parser:
    root = _Parser(prog="", add_help=False, out=out)
    sub = root.add_subparsers(dest="operator_command", required=True, metavar="COMMAND",
                              parser_class=_Parser)
    for name in COMMAND_NAMES:
        p = sub.add_parser(name, help=commands.HELP[name], description=commands.HELP[name], prog=name, out=out)
        commands.add_arguments(name, p)
        commands.add_common(p, timeout_default=timeout)
    return root


@dataclass(frozen=True)
class Line:
    """One parsed input line: ``kind`` is "run" (``args`` set), "help" (``text`` set), "quit" or "empty"."""

    kind: str
    args: argparse.Namespace | None = None
    text: str = ""


def help_text(parser: _Parser, topic: str | None = None) -> str:
    if topic:
        if topic not in COMMAND_NAMES:
            raise ConsoleError(f"help: no command {topic!r}; commands: {', '.join(COMMAND_NAMES)}")
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        return sub.choices[topic].format_help()
    width = max(map(len, COMMAND_NAMES))
    rows = [f"  {n:<{width}}  {commands.HELP[n]}" for n in COMMAND_NAMES]
    rows += [f"  {'help':<{width}}  this list, or one command's options: help COMMAND",
             f"  {'quit':<{width}}  leave the console (also Ctrl-D)"]
    return "commands:\n" + "\n".join(rows) + "\n"


def parse_line(line: str, parser: _Parser) -> Line:
    """Parse one console line; ``ConsoleError`` says what is wrong with a bad one."""
    text = line.strip()
    if not text or text.startswith("#"):
        return Line("empty")
    try:
        words = shlex.split(text)
    except ValueError:
        words = text.split()  # an apostrophe in an utterance ("don't go through the kitchen")
    head = words[0].lower()
    if head in QUIT_WORDS:
        return Line("quit")
    if head in ("help", "?"):
        return Line("help", text=help_text(parser, words[1] if len(words) > 1 else None))
    if head not in COMMAND_NAMES:
        raise ConsoleError(f"unknown command {words[0]!r}; commands: {', '.join(COMMAND_NAMES)}, help, quit")
    try:
        args = parser.parse_args([head, *words[1:]])
    except _HelpShown:
        return Line("help", text="")
    return Line("run", args=args)


class Console:
    """Reads lines from a queue (``None`` = end of input) and runs them on one bus."""

    def __init__(self, bus, lines: asyncio.Queue, out: IO[str], err: IO[str], *,
                 timeout: float = commands.DEFAULT_TIMEOUT_S, interactive: bool = False):
        self.bus, self.lines, self.out, self.err = bus, lines, out, err
        self.parser = console_parser(out, timeout)
        self.interactive = interactive
        self.failures = 0
        self._watch_stop: asyncio.Event | None = None
        self._pending: list[str | None] = []  # a line read while a watch ran, to run next

    def interrupt(self) -> None:
        """Ctrl-C: stop a running watch, else leave the console."""
        if self._watch_stop is not None and not self._watch_stop.is_set():
            self._watch_stop.set()
        else:
            self.lines.put_nowait(None)

    async def run(self) -> int:
        print(f"hearth operator console, home {self.bus.home!r}; type help", file=self.err)
        while True:
            if self.interactive:
                self.out.write(PROMPT)
                self.out.flush()
            raw = self._pending.pop() if self._pending else await self.lines.get()
            if raw is None:
                break
            try:
                line = parse_line(raw, self.parser)
            except ConsoleError as exc:
                print(f"error: {exc}", file=self.err)
                continue
            if line.kind == "quit":
                break
            if line.kind == "help":
                self.out.write(line.text)
                self.out.flush()
            elif line.kind == "run":
                await self._run(line.args)
        return 0

    async def _run(self, args: argparse.Namespace) -> None:
        async with TaskSet() as tasks:  # the watch's stopper ends with the command
            if args.operator_command == "watch":
                self._watch_stop = asyncio.Event()
                if self.interactive:
                    if not args.count and not args.duration:
                        print("(press Enter to stop watching)", file=self.err)
                    tasks.start(self._stop_on_line(self._watch_stop))
            try:
                await commands.execute(self.bus, args, self.out, self.err, stop=self._watch_stop)
            except OperatorError as exc:
                self.failures += 1
                print(f"error: {exc}", file=self.err)
            finally:
                self._watch_stop = None

    async def _stop_on_line(self, stop: asyncio.Event) -> None:
        line = await self.lines.get()
        if line is None or line.strip():  # end of input, or a command: it runs after the watch
            self._pending.append(line)
        stop.set()


def stdin_lines(loop: asyncio.AbstractEventLoop, stream: IO[str] | None = None) -> asyncio.Queue:
    """A queue fed with the lines of ``stream`` (stdin) by a daemon thread, then ``None`` at its end.

    A daemon thread, not ``asyncio.to_thread``: a read blocked on a terminal must not hold up exit.
    """
    queue: asyncio.Queue = asyncio.Queue()
    stream = stream if stream is not None else sys.stdin

    def pump() -> None:
        try:
            for line in iter(stream.readline, ""):
                loop.call_soon_threadsafe(queue.put_nowait, line)
        except (OSError, ValueError):
            pass
        try:
            loop.call_soon_threadsafe(queue.put_nowait, None)
        except RuntimeError:  # loop closed
            pass

    threading.Thread(target=pump, name="operator-stdin", daemon=True).start()
    return queue
