"""The secured router against a client written with zenoh and msgpack only: an operator of home A
cannot put to home B or to wildcard keys, cannot drive, and never receives camera frames or health
records; a caregiver reads alerts and history; the router logs each denial and refused login with
identity and key. Certificates and passwords come from ``agents.tools.deploy.secrets`` (set-up only)."""
from __future__ import annotations

import os
import re
import subprocess
import sys
import time
import uuid

import msgpack
import pytest
import zenoh

from agents.tools.deploy.secrets import make_secrets
from agents.runtime.ports import free_port, wait_listening_blocking

from .conftest import REPO
from .wire import Client, drain, wait_for

pytestmark = [pytest.mark.zenoh, pytest.mark.slow]


@pytest.fixture(scope="module")
def secured(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("acl")
    a, b = f"a{uuid.uuid4().hex[:6]}", f"b{uuid.uuid4().hex[:6]}"
    dep = make_secrets(tmp / "etc", ["localhost", "127.0.0.1"], homes=[a, b])
    port = free_port()
    endpoint = f"tls/127.0.0.1:{port}"
    log_path = tmp / "router.log"
    with open(log_path, "wb") as log:
        router = subprocess.Popen([sys.executable, "-m", "agents.tools.deploy.router", "--home", a, "--listen", endpoint,
                                   "--zenoh-config", str(dep.configs["router"])], cwd=REPO, stdin=subprocess.DEVNULL,
                                  stdout=subprocess.DEVNULL, stderr=log, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    clients: list[Client] = []

    def connect(identity: str, home: str) -> Client:
        c = Client(endpoint, home, str(dep.configs[identity]), source=identity)
        clients.append(c)
        return c

    try:
        wait_listening_blocking(port, proc=router)
        yield a, b, dep, endpoint, connect, log_path
    finally:
        for c in clients:
            c.close()
        router.terminate()
        router.wait(10)


def router_log_has(path, pattern: str, timeout: float = 10.0) -> list[str]:
    """Lines of the router's log matching ``pattern``, waiting until there is one."""
    deadline = time.monotonic() + timeout
    while True:
        lines = [ln for ln in path.read_text(errors="replace").splitlines() if re.search(pattern, ln)]
        if lines or time.monotonic() > deadline:
            return lines
        time.sleep(0.05)


def utterance(text: str, seq: int) -> bytes:
    return msgpack.packb({"type": "UtteranceEvent", "text": text,
                          "header": {"stamp": time.monotonic(), "source": "op", "seq": seq, "epoch": 7}})


def test_an_operator_cannot_put_to_another_home_or_to_wildcards_and_the_router_logs_it(secured):
    a, b, dep, endpoint, connect, log_path = secured
    robot_a, robot_b = connect("agent", a), connect("agent", b)
    at_a, at_b = robot_a.subscribe(f"hearth/{a}/**"), robot_b.subscribe(f"hearth/{b}/**")
    operator = connect(f"operator-{a}", a)
    denied = [f"hearth/{b}/dialogue/utterance", "hearth/*/dialogue/utterance", "hearth/**",
              f"hearth/{a}/*/utterance", f"hearth/{a}/action/drive"]
    for key in denied:
        operator.put(key, utterance("go to the kitchen", 1))
    operator.put(f"hearth/{a}/dialogue/utterance", utterance("sentinel", 2))
    msg, _ = wait_for(at_a, lambda m: m.get("text") == "sentinel", 10)
    for key in denied:  # the audit trail names the identity and the key of every denied put
        assert router_log_has(log_path, rf"router\.denied.*identity=operator-{a}.*key={re.escape(key)}"), key
    assert drain(at_b) == [] and drain(at_a) == [], "a denied put was delivered"


def test_an_operator_never_receives_camera_frames_or_health_records_but_a_caregiver_gets_alerts(secured):
    a, b, dep, endpoint, connect, log_path = secured
    robot = connect("agent", a)
    operator, caregiver = connect(f"operator-{a}", a), connect(f"caregiver-{a}", a)
    op_all = operator.subscribe(f"hearth/{a}/**")
    op_camera, op_records = operator.subscribe(f"hearth/{a}/world/camera"), operator.subscribe(f"hearth/{a}/database/**")
    care_alerts, care_camera = caregiver.subscribe(f"hearth/{a}/coach/alert"), caregiver.subscribe(f"hearth/{a}/world/camera")
    served = robot.session.declare_queryable(f"hearth/{a}/database/history",
                                             lambda q: q.reply(q.key_expr, msgpack.packb({"type": "HistoryResult",
                                                                                          "user": "Nancy"})))
    try:
        seen: list[dict] = []  # everything the operator's "**" subscription delivered
        got = alert = None
        deadline = time.monotonic() + 60
        # until both subscriptions are in place at the router (each is declared on its own link)
        while (got is None or alert is None) and time.monotonic() < deadline:
            robot.put(f"hearth/{a}/world/camera", msgpack.packb({"type": "CameraFrame", "width": 2, "height": 1,
                                                                 "encoding": "mono8", "data": b"\x00\x01"}))
            robot.put(f"hearth/{a}/database/record", msgpack.packb({"type": "RecordEvent", "kind": "exercise"}))
            robot.put(f"hearth/{a}/coach/alert", msgpack.packb({"type": "CoachAlert", "text": "tired"}))
            robot.put(f"hearth/{a}/dialogue/reply", msgpack.packb({"type": "SpokenReply", "turn": 1, "text": "Okay."}))
            try:
                if got is None:
                    got, _ = wait_for(op_all, lambda m: seen.append(m) or m.get("type") == "SpokenReply", 0.5)
                if alert is None:
                    alert, _ = wait_for(care_alerts, lambda m: m.get("type") == "CoachAlert", 0.5)
            except TimeoutError:
                pass
        assert got is not None, "the operator reads ordinary events"
        assert alert is not None, "the caregiver reads alerts"
        # the robot sent frame, record and alert before each reply on one link: had they passed, they would be here
        seen += drain(op_all)
        assert {m["type"] for m in seen} == {"SpokenReply"}, [m["type"] for m in seen]
        assert drain(op_camera) == [] and drain(op_records) == [] and drain(care_camera) == []
        assert [r for r in operator.get(f"hearth/{a}/database/history") if r[0] == "ok"] == []
        answers = [r for r in caregiver.get(f"hearth/{a}/database/history") if r[0] == "ok"]
        assert answers and msgpack.unpackb(answers[0][1])["user"] == "Nancy"
        assert router_log_has(log_path, rf"router\.denied.*identity=operator-{a}.*key=hearth/{a}/world/camera")
    finally:
        served.undeclare()


def test_a_refused_login_is_logged_with_the_user_it_claimed(secured, tmp_path):
    a, b, dep, endpoint, connect, log_path = secured
    wrong = tmp_path / "wrong.json5"
    wrong.write_text(dep.configs[f"operator-{a}"].read_text().replace('password: "', 'password: "wrong'))
    with pytest.raises(zenoh.ZError):
        Client(endpoint, a, str(wrong)).close()
    assert router_log_has(log_path, rf"router\.login_refused.*user=operator-{a}.*Invalid password"
                          rf"|router\.login_refused.*reason='Invalid password'.*user=operator-{a}")
