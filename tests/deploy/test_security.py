"""The secured bus (deploy/zenoh/*-secure.json5): nobody without credentials gets in, and an operator
may say and press but its drive and arm commands never reach the robot.

The router is a real ``python -m agents.tools.deploy.router`` process with the rendered router config;
certificates and passwords are generated per test by ``agents.tools.deploy.secrets.make_secrets``.
"""
from __future__ import annotations

import asyncio
import re

import pytest
import zenoh

from bus_schemas import action as A
from bus_schemas import coach, dialogue
from bus_schemas.coach import ButtonEvent
from bus_schemas.perception import ArmAngles
from bus_schemas.dialogue import UtteranceEvent
from bus_schemas.action import ArmCmd, VelocityCmd
from agents.tools.deploy.secrets import make_secrets
from agents.runtime.zenoh_bus import ConnectRefused, ZenohBus, zenoh_config

from .conftest import free_port, wait_port

pytestmark = [pytest.mark.zenoh, pytest.mark.slow]


@pytest.fixture
async def secured(tmp_path, children, home):
    dep = make_secrets(tmp_path / "etc", ["localhost", "127.0.0.1"], homes=[home, f"{home}b"])
    port = free_port()
    endpoint = f"tls/127.0.0.1:{port}"
    router = children.router(endpoint, dep.configs["router"], home=home)
    await wait_port(port, proc=router)
    opened: list[ZenohBus] = []

    def bus(identity: str | None, *, mode: str = "client", config: str | None = None, on_home: str = home) -> ZenohBus:
        cfg_file = config or (str(dep.configs[identity]) if identity else None)
        b = ZenohBus(on_home, zenoh_config(mode=mode, connect=[endpoint], config_file=cfg_file))
        opened.append(b)
        return b

    try:
        yield dep, endpoint, bus
    finally:
        for b in reversed(opened):
            await b.close()


async def test_connections_without_valid_credentials_are_refused_and_told_why(secured, tmp_path):
    dep, endpoint, bus = secured
    # the deployed operator config, but without its login, with a wrong password, or trusting another
    # CA; the client gives up after 2 s (as the operator console does after 3 s)
    text = dep.configs["operator"].read_text().replace("timeout_ms: 10000", "timeout_ms: 2000")
    no_login = tmp_path / "nologin.json5"
    no_login.write_text(re.sub(r"auth: \{ usrpwd: \{[^}]*\} \},", "", text))
    assert "usrpwd" not in no_login.read_text()
    wrong_pw = tmp_path / "wrongpw.json5"
    wrong_pw.write_text(text.replace('password: "', 'password: "wrong'))
    other = make_secrets(tmp_path / "other", ["localhost", "127.0.0.1"])
    wrong_ca = tmp_path / "wrongca.json5"
    wrong_ca.write_text(text.replace(str(dep.tls.ca_certificate), str(other.tls.ca_certificate)))
    loop = asyncio.get_running_loop()
    for config, why in ((no_login, "needs a user name and password"), (wrong_pw, "refused the login of user"),
                        (wrong_ca, "bad certificate")):
        t0 = loop.time()
        with pytest.raises(ConnectRefused, match="Unable to connect") as refused:
            bus(None, config=str(config))
        assert why in str(refused.value), str(refused.value)
        assert loop.time() - t0 < 6.0
    # plain zenoh with no TLS at all cannot even start a session with the TLS listener, and is told so
    with pytest.raises(ConnectRefused, match="requires TLS"):
        ZenohBus("x", zenoh_config(mode="client", connect=[endpoint.replace("tls/", "tcp/")], connect_timeout_ms=1000))
    # nobody there at all
    with pytest.raises(ConnectRefused, match="nothing accepts connections"):
        ZenohBus("x", zenoh_config(mode="client", connect=[f"tcp/127.0.0.1:{free_port()}"], connect_timeout_ms=500))


async def test_peer_without_credentials_delivers_nothing(secured, tmp_path):
    dep, endpoint, bus = secured
    robot = bus("agent")
    drives = robot.subscribe(A.DRIVE)
    utterances = robot.subscribe(dialogue.UTTERANCE)
    # a peer does not fail at open (it keeps retrying in the background), but the router never
    # admits it: TLS with the right CA, no user/password
    stranger_cfg = tmp_path / "stranger.json5"
    stranger_cfg.write_text('{ transport: { link: { tls: { root_ca_certificate: "%s" } } } }' % dep.tls.ca_certificate)
    stranger = bus(None, mode="peer", config=str(stranger_cfg))
    assert not await stranger.wait_for_matching(A.DRIVE, timeout=1.0)  # no remote subscriber is visible
    for i in range(10):
        stranger.publish(A.DRIVE, VelocityCmd(v=1.0, omega=0.0))
    # positive control on the same robot session: a legitimate agent's command does arrive
    controller = bus("agent")
    assert await controller.wait_for_matching(dialogue.UTTERANCE, timeout=5)
    controller.publish(dialogue.UTTERANCE, UtteranceEvent(text="sentinel"))
    got = await asyncio.wait_for(utterances.receive(), 5)
    assert got.msg.text == "sentinel"
    assert drives.receive_nowait() is None


async def test_operator_cannot_drive_or_move_arms_but_can_say_press_and_read(secured):
    dep, endpoint, bus = secured
    robot = bus("agent")
    drives = robot.subscribe(A.DRIVE)
    arms = robot.subscribe(A.ARMS)
    utterances = robot.subscribe(dialogue.UTTERANCE)
    buttons = robot.subscribe(coach.BUTTON)
    starts = robot.subscribe(coach.START_SESSION)
    token = robot.declare_token("world")
    operator = bus("operator")
    seen_by_operator = operator.subscribe(dialogue.REPLY)
    try:
        assert await operator.wait_for_matching(dialogue.UTTERANCE, timeout=5)
        # the drive topic has a subscriber on the robot, and the operator is allowed to know it
        assert await operator.wait_for_matching(A.DRIVE, timeout=5)
        for _ in range(5):
            operator.publish(A.DRIVE, VelocityCmd(v=0.5, omega=0.3))
            operator.publish(A.ARMS, ArmCmd(left=ArmAngles(shoulder_deg=90.0, elbow_deg=0.0)))
        # zenoh keeps one publisher session's samples in order on the link: once the utterance sent
        # after the commands has arrived, the commands would have arrived before it had they passed
        operator.publish(dialogue.UTTERANCE, UtteranceEvent(text="bring me the cup", speaker="operator"))
        operator.publish(coach.BUTTON, ButtonEvent(button="yes"))
        assert await operator.wait_for_matching(coach.START_SESSION, timeout=5)
        operator.publish(coach.START_SESSION, coach.StartSessionCmd(user="Alice", minutes=20.0))
        said = await asyncio.wait_for(utterances.receive(), 5)
        pressed = await asyncio.wait_for(buttons.receive(), 5)
        started = await asyncio.wait_for(starts.receive(), 5)  # a session starts when an operator asks
        assert said.msg.text == "bring me the cup" and pressed.msg.button == "yes" and started.msg.user == "Alice"
        assert drives.receive_nowait() is None and arms.receive_nowait() is None

        # the agents' identity may drive: same subscriber, same router
        brain = bus("agent")
        assert await brain.wait_for_matching(A.DRIVE, timeout=5)
        brain.publish(A.DRIVE, VelocityCmd(v=0.2, omega=0.0))
        assert (await asyncio.wait_for(drives.receive(), 5)).msg.v == 0.2

        # the operator reads events and sees who is alive
        assert await robot.wait_for_matching(dialogue.REPLY, timeout=5)
        robot.publish(dialogue.REPLY, dialogue.SpokenReply(turn_id="t0", text="Okay."))
        assert (await asyncio.wait_for(seen_by_operator.receive(), 5)).msg.text == "Okay."
        assert "world" in await operator.alive_agents(timeout=1.0)
    finally:
        token.undeclare()
