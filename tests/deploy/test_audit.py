"""The router's audit trail reads zenoh's own log lines (zenoh 1.10's wording, copied from a real
router) and turns denials and refused logins into one structured warning each, rate-limited."""
from __future__ import annotations

import structlog

from agents.tools.deploy.audit import AuditTrail
from agents.runtime.bus import LogLimiter

DENIED = ("\x1b[2m2026-12-22T11:44:31.506671Z\x1b[0m \x1b[35mTRACE\x1b[0m  rx-1 ThreadId(09) "
          "zenoh::net::routing::interceptor::access_control: d474d2e8d1bfe1eec600f3f0315e3886 on "
          "Interface(lo)+Username(operator-home1)+Transport(Tls)+d474d2e8d1bfe1eec600f3f0315e3886 is unauthorized "
          "to Put (ingress) on hearth/home2/dialogue/utterance")
INIT = ("2026-12-22T11:44:32.009722Z TRACE acc-0 ThreadId(05) zenoh_transport::unicast::establishment::accept: "
        "Establishment Accept InitSyn: tls/127.0.0.1:32815 => tls/127.0.0.1:36272. Received: TransportMessage "
        "{ body: InitSyn(InitSyn { version: 9, whatami: Client, zid: 547d7d9db92541f68ec2ee278b70095f, resolution")
OPEN = ("2026-12-22T11:44:32.010002Z TRACE acc-0 ThreadId(05) zenoh_transport::unicast::establishment::accept: "
        "Establishment Accept OpenSyn: tls/127.0.0.1:32815 => tls/127.0.0.1:36272. Received: TransportMessage "
        "{ body: OpenSyn(OpenSyn { lease: 10s, ext_auth: Some(ZExtZBuf { Id: 3, Mandatory: false, Encoding: "
        "\"ZBuf\", Value: ZBuf { slices: [[42, 2a, 08, 6f, 70, 65, 72, 61, 74, 6f, 72, 20, 0c, 81]] } }), ext_mlink")
REFUSED = ("2026-12-22T11:44:32.010085Z DEBUG acc-0 ThreadId(05) zenoh_transport::unicast::establishment::accept: "
           "UsrPwd extension - Recv OpenSyn. Invalid password. at /root/.cargo/usrpwd.rs:424.")
AUTHORIZED = ("2026-12-22T11:44:16.225212Z TRACE  rx-1 ThreadId(09) zenoh::net::routing::interceptor::access_control: "
              "ed64 on Interface(lo)+Username(hearth-agent)+Transport(Tls)+ed64 is authorized to Put (ingress) on hearth")


def test_denials_and_refused_logins_become_one_warning_each_with_identity_and_key():
    trail = AuditTrail(LogLimiter(interval_s=3600))
    with structlog.testing.capture_logs() as logs:
        for _ in range(50):  # a flood of the same denied put
            trail.feed(DENIED + "\n")
        trail.feed(AUTHORIZED)
        for line in (INIT, OPEN, REFUSED):
            trail.feed(line)
    denied = [e for e in logs if e["event"] == "router.denied"]
    assert len(denied) == 1
    assert denied[0]["identity"] == "operator-home1" and denied[0]["key"] == "hearth/home2/dialogue/utterance"
    assert denied[0]["action"] == "Put" and denied[0]["flow"] == "ingress" and denied[0]["interface"] == "lo"
    refused = [e for e in logs if e["event"] == "router.login_refused"]
    assert len(refused) == 1 and refused[0]["user"] == "operator" and refused[0]["reason"] == "Invalid password"
    assert refused[0]["remote"] == "tls/127.0.0.1:36272" and refused[0]["zid"].startswith("547d7d9d")
    assert len(logs) == 2  # what was authorized is not audited
