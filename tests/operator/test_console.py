"""The console: its line parser (no SystemExit, clear errors) and a scripted session on the in-memory bus."""
from __future__ import annotations

import asyncio
import io

import pytest

from bus_schemas import coach as C
from bus_schemas import dialogue as D
from bus_schemas import speech as S
from agents.tools.operator.console import Console, ConsoleError, console_parser, parse_line
from agents.runtime.memory_bus import MemoryBus


@pytest.fixture
def parser():
    return console_parser(io.StringIO(), timeout=2.5)


def test_commands_parse_with_the_command_line_options(parser):
    say = parse_line('say "go to the kitchen" --follow', parser)
    assert say.kind == "run" and say.args.operator_command == "say"
    assert say.args.words == ["go to the kitchen"] and say.args.follow and say.args.timeout == 2.5
    assert parse_line("say go to the kitchen", parser).args.words == ["go", "to", "the", "kitchen"]
    assert parse_line("say don't go through the kitchen", parser).args.words[0] == "don't"  # unbalanced quote
    press = parse_line("press break --wait 0", parser).args
    assert (press.button, press.wait) == ("break", 0.0)
    w = parse_line("watch dialogue coach/button --count 3 --json", parser).args
    assert (w.keys, w.count, w.json, w.everything) == (["dialogue", "coach/button"], 3, True, False)
    assert parse_line("history --user Alice --sessions --timeout 9", parser).args.timeout == 9.0
    assert parse_line("agents", parser).args.operator_command == "agents"
    start = parse_line("start --user Alice --minutes 10 --plain --selection random", parser).args
    assert (start.user, start.minutes, start.plain, start.game_selection) == ("Alice", 10.0, True, "random")


def test_help_quit_and_blank_lines(parser):
    assert parse_line("", parser).kind == "empty" and parse_line("# a comment", parser).kind == "empty"
    for word in ("quit", "exit", "QUIT"):
        assert parse_line(word, parser).kind == "quit"
    text = parse_line("help", parser).text
    assert all(f"  {c}" in text for c in ("say", "press", "watch", "agents", "history", "help", "quit"))
    assert "--follow" in parse_line("help say", parser).text


@pytest.mark.parametrize("line, message", [
    ("dance", "unknown command 'dance'"),
    ("press maybe", "press: argument button: invalid choice: 'maybe'"),
    ("history", "history: the following arguments are required: --user"),
    ("watch --count many", "watch: argument --count: invalid int value: 'many'"),
    ("help dance", "help: no command 'dance'"),
    ("say", "say: the following arguments are required: WORDS"),
])
def test_bad_lines_raise_a_console_error_naming_the_problem(parser, line, message):
    with pytest.raises(ConsoleError, match=message):
        parse_line(line, parser)


async def _serve(sub, handler):
    async for sample in sub:
        handler(sample.msg)


async def test_a_scripted_console_session_on_one_bus(home):
    bus = MemoryBus(home)
    out, err = io.StringIO(), io.StringIO()
    bus.declare_token("dialogue")

    def dialogue(msg):
        bus.publish(D.INTERPRETATION, D.Interpretation(utterance=msg.text, reply="Okay, I'm stopping.", turn=1,
                                                       turn_id=msg.turn_id))
        bus.publish(D.REPLY, D.SpokenReply(turn_id=msg.turn_id, text="Okay, I'm stopping."))

    def coach(msg):
        bus.publish(S.SAY, S.SayRequest(utterance_id=1, text=f"You pressed {msg.button}."))

    tasks = [asyncio.ensure_future(_serve(bus.subscribe(D.UTTERANCE), dialogue)),
             asyncio.ensure_future(_serve(bus.subscribe(C.BUTTON), coach))]
    lines: asyncio.Queue = asyncio.Queue()
    for line in ("help", "say stop", "press yes --wait 0.2", "dance", "history --user Alice --timeout 0.1",
                 "agents", "quit", "say never reached"):
        lines.put_nowait(line + "\n")
    try:
        status = await asyncio.wait_for(Console(bus, lines, out, err, timeout=1).run(), 5)
    finally:
        for t in tasks:
            t.cancel()
        await bus.close()
    assert status == 0
    text = out.getvalue()
    assert "commands:" in text and "you: stop\nrobot: Okay, I'm stopping.\n" in text
    assert "pressed yes\n  speech/say SayRequest: utterance_id=1 text='You pressed yes.'" in text
    assert f"1 agent alive in home '{home}'\ndialogue\n" in text
    assert "never reached" not in text
    errors = err.getvalue()
    assert "error: unknown command 'dance'" in errors
    assert f"error: no database agent answered on hearth/{home}/database/history within 0.1 s" in errors


@pytest.mark.slow  # seconds, not milliseconds: among the slowest tests of the quick selection
async def test_at_a_terminal_enter_or_a_command_stops_a_watch(home):
    bus = MemoryBus(home)
    bus.declare_token("dialogue")
    out, err = io.StringIO(), io.StringIO()
    lines: asyncio.Queue = asyncio.Queue()
    console = Console(bus, lines, out, err, timeout=1, interactive=True)
    # a watch stopped by Enter; a watch stopped by a command, which then runs; Ctrl-D
    for line in ("watch dialogue\n", "\n", "watch coach\n", "help\n", None):
        lines.put_nowait(line)
    try:
        assert await asyncio.wait_for(console.run(), 5) == 0
    finally:
        await bus.close()
    assert err.getvalue().count("(press Enter to stop watching)") == 2 and err.getvalue().count("0 messages") == 2
    assert out.getvalue().count("hearth> ") == 4 and "commands:" in out.getvalue()  # prompts: 2 watches, help, end


async def test_in_a_script_lines_wait_for_the_watch_to_end(home):
    bus = MemoryBus(home)
    bus.declare_token("dialogue")
    heard = bus.subscribe(D.UTTERANCE)  # a listener that never answers
    out, err = io.StringIO(), io.StringIO()
    lines: asyncio.Queue = asyncio.Queue()
    for line in ("watch dialogue/utterance --duration 0.3", "say hello", None):
        lines.put_nowait(line)
    try:
        assert await asyncio.wait_for(Console(bus, lines, out, err, timeout=0.2).run(), 5) == 0
        assert heard.receive_nowait().msg.text == "hello"
    finally:
        await bus.close()
    log = err.getvalue()
    assert "0 messages" in log and "error: the dialogue agent heard 'hello' but did not answer" in log
    assert log.index("0 messages") < log.index("heard 'hello'")  # the say ran after the watch ended


async def test_commands_with_no_system_report_why_and_the_console_carries_on(home):
    bus = MemoryBus(home)
    out, err = io.StringIO(), io.StringIO()
    lines: asyncio.Queue = asyncio.Queue()
    for line in ("watch --count 1", "press yes", "start --user Alice", "say hello", "agents", None):
        lines.put_nowait(line)
    try:
        assert await asyncio.wait_for(Console(bus, lines, out, err, timeout=0.1).run(), 5) == 0
    finally:
        await bus.close()
    assert out.getvalue() == ""
    assert [line.split(" on ")[0].split(" in ")[0] for line in err.getvalue().splitlines()[1:]] == [
        "error: no agent is alive", "error: no coach is listening", "error: no coach is listening",
        "error: no dialogue agent is listening", "error: no agent is alive"]
