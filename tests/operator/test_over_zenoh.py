"""``hearth operator …`` as a subprocess against a system the test starts over Zenoh on loopback.

One system process serves the whole module: the household robot (world grounding dialogue
planning action), the exercise coach with its voice (coach speech; it waits to be asked, and the
break test asks with ``hearth operator start``; nobody sits in front of the camera), and the
database holding one session of Alice,
listening on a free port in a unique home.
"""
from __future__ import annotations

import asyncio
import json
import os
import signal
import subprocess
import sys
import uuid

import pytest

from bus_schemas import dialogue
from agents.tools.operator import say
from agents.runtime.zenoh_bus import ZenohBus, zenoh_config
from skills.coach.phrases import BREAK_BUTTON
from tests.support.processes import wait_all_alive

from .conftest import free_port, record_alice_session

pytestmark = [pytest.mark.zenoh, pytest.mark.slow]
SYSTEM = ("world", "grounding", "dialogue", "planning", "action", "coach", "speech", "database")
ENV = {**os.environ, "PYTHONUNBUFFERED": "1"}


async def _wait_alive(home: str, port: int, names, timeout: float) -> None:
    async with ZenohBus(home, zenoh_config(connect=[f"tcp/127.0.0.1:{port}"])) as bus:
        await wait_all_alive(bus.watch_liveliness("*"), names, timeout)


@pytest.fixture(scope="module")
def system(tmp_path_factory):
    """(home, port) of a running home system with a database; killed at the end of the module."""
    data = tmp_path_factory.mktemp("operator-data")
    record_alice_session(data / "hearth.sqlite3")
    home, port = f"op{os.getpid()}x{uuid.uuid4().hex[:6]}", free_port()
    log = open(data / "system.log", "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "agents", "agent", "run", *SYSTEM, "--home", home,
         "--listen", f"tcp/127.0.0.1:{port}", "--config", f"database={json.dumps({'data_dir': str(data)})}",
         "--config", 'coach={"user": "Carol"}', "--config", 'speech={"engine": "estimate"}'],
        stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, env=ENV)
    try:
        asyncio.run(_wait_alive(home, port, SYSTEM, timeout=30))
        yield home, port
    finally:
        proc.kill()
        proc.wait(5)
        log.close()


async def operator(*args: str, port: int, home: str, stdin: bytes | None = None, timeout: float = 30):
    """Run ``python -m agents operator ARGS`` against the system; (exit code, stdout, stderr).

    Unless the test sets one, ``--timeout 15``: it bounds only the failures (answers return at
    once), and a loaded CI machine can take seconds to plan while the dialogue answers.
    """
    if "--timeout" not in args and args[0] != "console":
        args = (*args, "--timeout", "15")
    proc = await asyncio.create_subprocess_exec(
        sys.executable, "-m", "agents", "operator", *args, "--connect", f"tcp/127.0.0.1:{port}", "--home", home,
        stdin=asyncio.subprocess.PIPE if stdin is not None else asyncio.subprocess.DEVNULL,
        stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.PIPE, env=ENV)
    try:
        out, err = await asyncio.wait_for(proc.communicate(stdin), timeout)
    finally:
        if proc.returncode is None:
            proc.kill()
            await proc.wait()
    return proc.returncode, out.decode(), err.decode()


async def test_say_prints_the_interpretation_and_reply(system):
    home, port = system
    rc, out, err = await operator("say", "go to the kitchen", "--json", port=port, home=home)
    assert rc == 0, err
    doc = json.loads(out)
    ins = doc["interpretation"]["instructions"]
    assert [(i["command"], i["dsr"], i["ssr"], i["reference"]) for i in ins] == [
        ("robot_movement", "to", "at", ["kitchen"])]
    assert doc["replies"][0]["kind"] == "reply" and "kitchen" in doc["replies"][0]["text"]
    assert doc["replies"][0]["header"]["source"] == "dialogue"
    assert doc["turn_id"].startswith("operator-") and doc["interpretation"]["turn_id"] == doc["turn_id"]
    assert {r["turn_id"] for r in doc["replies"]} == {doc["turn_id"]}


async def test_ground_prints_the_candidates_and_their_field_scores(system):
    home, port = system
    rc, out, err = await operator("ground", "the", "cup", "by", "the", "sink", "--json", port=port, home=home)
    assert rc == 0, err
    doc = json.loads(out)
    assert doc["best"] == "C1" and [c["id"] for c in doc["candidates"]] == ["C1", "C2"]
    assert {tuple(f["reference"]) for f in doc["candidates"][0]["fields"]} == {("F-ksink",), ("F-bsink",)}
    rc, out, err = await operator("ground", "go", "to", "the", "kitchen", port=port, home=home)
    assert rc == 1 and "name of a thing" in err


async def test_watch_shows_the_dialogue_of_a_say_one_readable_line_each_until_ctrl_c(system):
    home, port = system
    watcher = await asyncio.create_subprocess_exec(
        sys.executable, "-m", "agents", "operator", "watch", "dialogue/utterance", "dialogue/interpretation",
        "--connect", f"tcp/127.0.0.1:{port}", "--home", home,  # one of each per utterance
        stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.PIPE, env=ENV)
    try:
        first = await asyncio.wait_for(watcher.stderr.readline(), 15)
        assert first.decode().startswith("watching dialogue/utterance, dialogue/interpretation in home"), first
        async with ZenohBus(home, zenoh_config(mode="client", connect=[f"tcp/127.0.0.1:{port}"])) as bus:
            said = await say(bus, "go to the bedroom", timeout=15)
        assert said.interpretation.instructions[0].reference == ("bedroom",)
        text = [(await asyncio.wait_for(watcher.stdout.readline(), 15)).decode() for _ in range(2)]
        watcher.send_signal(signal.SIGINT)
        assert await asyncio.wait_for(watcher.wait(), 10) == 0  # Ctrl-C ends a watch normally
        assert (await watcher.stderr.read()).decode() == "2 messages\n"
    finally:
        if watcher.returncode is None:
            watcher.kill()
            await watcher.wait()
    lines = sorted(line.rstrip("\n").split(" ", 1)[1] for line in text)  # without the time column
    assert len(lines) == 2
    assert lines[0].startswith("dialogue/interpretation Interpretation [dialogue t=")
    assert "'go to the bedroom' [robot_movement robot to/at bedroom p=" in lines[0]
    assert lines[1] == ("dialogue/utterance UtteranceEvent [operator t=0] text='go to the bedroom' speaker='user' "
                        f"turn_id={said.turn_id!r}")


async def test_two_operators_saying_the_same_words_at_once_each_get_their_own_turn(system):
    home, port = system
    config = zenoh_config(mode="client", connect=[f"tcp/127.0.0.1:{port}"])
    async with ZenohBus(home, config) as one, ZenohBus(home, config) as two:
        a, b = await asyncio.gather(say(one, "go to the kitchen", timeout=15), say(two, "go to the kitchen", timeout=15))
    assert a.turn_id != b.turn_id
    for out in (a, b):
        assert out.interpretation.turn_id == out.turn_id and out.interpretation.utterance == "go to the kitchen"
        assert out.replies and {r.turn_id for r in out.replies} == {out.turn_id}
    assert a.interpretation.turn != b.interpretation.turn  # two turns of the dialogue, not one seen twice


async def test_agents_lists_every_live_agent_with_its_keys(system):
    home, port = system
    rc, out, err = await operator("agents", "--json", port=port, home=home)
    assert rc == 0, err
    doc = json.loads(out)
    assert doc["home"] == home and [a["name"] for a in doc["agents"]] == sorted(SYSTEM)
    agents = {a["name"]: a for a in doc["agents"]}
    assert "dialogue/utterance" in agents["dialogue"]["listens"]
    assert agents["database"]["serves"] == ["database/history", "database/progress"]
    assert "world/laser" in agents["world"]["publishes"]
    for name, a in agents.items():  # each agent's latest system/status report
        st = a["status"]
        assert st is not None and st["alive"] and st["restarts"] == 0 and st["lag_s"] < 5.0, (name, st)
    rc, text, err = await operator("agents", port=port, home=home)
    assert rc == 0 and text.count("  status:    handled ") == len(SYSTEM), text


async def test_watch_goes_on_after_a_payload_that_cannot_be_decoded(system):
    home, port = system
    watcher = await asyncio.create_subprocess_exec(
        sys.executable, "-m", "agents", "operator", "watch", "dialogue/reply", "--count", "1",
        "--connect", f"tcp/127.0.0.1:{port}", "--home", home,
        stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.PIPE, env=ENV)
    try:
        await asyncio.wait_for(watcher.stderr.readline(), 15)  # "watching …": subscribed
        async with ZenohBus(home, zenoh_config(mode="client", connect=[f"tcp/127.0.0.1:{port}"])) as bus:
            assert await bus.wait_for_matching("dialogue/reply", timeout=10)
            nested = b"\x83\xa4type\xabSpokenReply\xa4turn\x01\xa1x" + b"\x91" * 5000 + b"\xc0"
            bus.publish_raw("dialogue/reply", nested)  # RecursionError in msgspec: it once ended the watch
            bus.publish(dialogue.REPLY, dialogue.SpokenReply(turn_id="t1", text="still here"))
        assert await asyncio.wait_for(watcher.wait(), 15) == 0
        out, err = (await watcher.stdout.read()).decode(), (await watcher.stderr.read()).decode()
        assert "still here" in out
        assert err.endswith("\n1 message; 1 payloads did not decode and were dropped\n") and "RecursionError" in err, err
    finally:
        if watcher.returncode is None:
            watcher.kill()
            await watcher.wait()


async def test_history_prints_the_stored_session(system):
    home, port = system
    rc, out, err = await operator("history", "--user", "Alice", port=port, home=home)
    assert rc == 0, err
    assert out.startswith("Alice: 1 session, last on 2026-12-01\n")
    assert "high scores: memory 4" in out and "next session: Thursday" in out
    rc, out, err = await operator("history", "--user", "Alice", "--sessions", "--json", port=port, home=home)
    doc = json.loads(out)
    assert rc == 0 and doc["sessions_count"] == 1 and doc["sessions"][0]["exercises_completed"] == 2


async def test_press_break_makes_the_coach_take_a_break(system):
    home, port = system
    rc, out, err = await operator("start", "--user", "Carol", port=port, home=home)  # no session by itself
    assert rc == 0 and "started for Carol" in out, err
    # A generous wait: the press returns 0.3 s after the coach's reaction, however long that took.
    rc, out, err = await operator("press", "break", "--wait", "60", "--json", port=port, home=home, timeout=120)
    assert rc == 0, err
    doc = json.loads(out)
    said = [r["msg"] for r in doc["reactions"] if r["key"] == "speech/say"]
    assert doc["button"] == "break"
    assert any(m["text"] in BREAK_BUTTON and m["header"]["source"] == "coach" for m in said), doc  # seed-coach §5.4
    assert all(r["type"] != "ButtonEvent" for r in doc["reactions"])


async def test_console_runs_several_commands_on_one_connection(system):
    home, port = system
    # a reference the map lacks makes the robot ask wherever it is; the next line answers
    script = (b"say go to the chair\nsay the bedroom\nagents\nhistory --user Nobody\nbogus\n"
              b"say stop\nquit\nsay never\n")
    rc, out, err = await operator("console", "--timeout", "15", port=port, home=home, stdin=script)
    assert rc == 0, err
    question, answer = out.split("you: ")[1:3]
    assert question == "go to the chair\nrobot (question): Sorry, I don't know the chair. Which place do you mean?\n"
    assert answer.startswith("the bedroom\n  understood: robot_movement robot to/at bedroom p=")
    assert "robot (question)" not in answer
    assert f"{len(SYSTEM)} agents alive in home '{home}'" in answer  # agents and history come next
    assert "Nobody: no sessions recorded" in answer and "no user named 'Nobody'" in err
    assert out.endswith("you: stop\nrobot: Okay, I'm stopping.\n")
    assert "error: unknown command 'bogus'" in err and "Traceback" not in err


async def test_the_wrong_home_is_named_in_the_error(system):
    _, port = system
    rc, out, err = await operator("press", "yes", "--timeout", "0.5", port=port, home="elsewhere")
    assert rc == 1 and out == "" and "Traceback" not in err
    assert err.startswith("hearth operator press: no coach is listening on hearth/elsewhere/coach/button "
                          "(waited 0.5 s); is the system running in home 'elsewhere' and reachable?")


async def test_no_system_fails_with_one_line_and_no_traceback():
    """As a peer the session opens with nothing at the other end, and each kind of wait times out
    (a subscriber to match, liveliness tokens, a queryable); as a client (the default) opening the
    session already fails. press and start wait like say, watch like agents (tests/operator/test_client.py)."""
    cases = [(("say", "go to the kitchen", "--mode", "peer"), "no dialogue agent is listening on"),
             (("agents", "--mode", "peer"), "no agent is alive in home"),
             (("history", "--user", "Alice", "--mode", "peer"), "no database agent answered on"),
             (("say", "hello"), "cannot open a Zenoh session (tcp/127.0.0.1:")]
    results = await asyncio.gather(*(operator(*args, "--timeout", "0.5", port=free_port(), home=f"none{i}")
                                     for i, (args, _) in enumerate(cases)))
    for (args, message), (rc, out, err) in zip(cases, results):
        assert rc == 1 and out == "", (args, err)
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
        assert err.startswith(f"hearth operator {args[0]}: {message}"), err
