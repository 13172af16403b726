"""The router's audit trail: every denied message and every refused login, with identity and key.

Zenoh decides access control and authentication inside its Rust core and says so only in its
own log (``tracing``): a denial is a TRACE line of ``zenoh::net::routing::interceptor::access_control``
("<zid> on Interface(lo)+Username(operator-home1)+… is unauthorized to Put (ingress) on <key>"),
a refused login a DEBUG line of the transport's accept step ("UsrPwd extension - Recv OpenSyn.
Invalid password."), preceded on the same thread by the OpenSyn that carried the user name. That
log goes to file descriptor 1 of the process, so the router points fd 1 at a pipe, reads it on a
thread, and turns those lines into structured warnings on stderr::

    router.denied        identity=operator-home1 action=Put flow=ingress key=hearth/home2/… zid=…
    router.login_refused user=operator-home1 remote=tls/127.0.0.1:51034 zid=… reason="Invalid password"

Each (identity, action, key) is logged at most once per interval with a count of the ones not
logged, so a flood of denied puts cannot flood the log. Zenoh's own warnings and errors pass
through as ``router.zenoh``; everything else it says at these levels is dropped.
"""
from __future__ import annotations

import os
import re
import sys
import threading

import structlog

from agents.runtime.bus import LogLimiter

log = structlog.get_logger("hearth.router")
ZENOH_LOG_FILTER = ("warn,zenoh::net::routing::interceptor::access_control=trace,"
                    "zenoh_transport::unicast::establishment::accept=trace")
ANSI = re.compile(r"\x1b\[[0-9;]*m")
DENIED = re.compile(r"(?P<zid>[0-9a-f]+) on (?P<subject>\S+) is unauthorized to (?P<action>.+?) "
                    r"\((?P<flow>ingress|egress)\) on (?P<key>\S+)")
THREAD = re.compile(r"^\S+\s+(?P<level>[A-Z]+)\s+(?P<thread>\S+)?\s*ThreadId")
INIT_SYN = re.compile(r"Accept InitSyn: \S+ => (?P<remote>\S+?)\. Received: .*?zid: (?P<zid>[0-9a-f]+)")
OPEN_SYN = re.compile(r"Accept OpenSyn: \S+ => (?P<remote>\S+?)\. Received: .*?ext_auth: Some\(ZExtZBuf \{ Id: 3,"
                      r".*?slices: \[\[(?P<bytes>[0-9a-f, ]+)\]\]")
REFUSED = re.compile(r"UsrPwd extension - Recv OpenSyn\. (?P<reason>[^.]+)\.")


def _user_from_auth(hex_bytes: str) -> str | None:
    """The user name in a usrpwd OpenSyn extension: (ext id, length, name length, name, hmac)."""
    try:
        raw = bytes(int(b, 16) for b in hex_bytes.split(","))
        n = raw[2]
        return raw[3:3 + n].decode("utf-8", errors="replace") if n < 128 and len(raw) >= 3 + n else None
    except (ValueError, IndexError):
        return None


class AuditTrail:
    """Parses zenoh log lines (``feed``) into audit events; one per process."""

    def __init__(self, limiter: LogLimiter | None = None):
        self.limiter = limiter or LogLimiter()
        self._peer: dict[str, dict] = {}  # accepting thread -> what its current handshake said

    def feed(self, line: str) -> None:
        line = ANSI.sub("", line).rstrip("\n")
        if not line:
            return
        m = DENIED.search(line)
        if m is not None:
            subject = m["subject"]
            user = re.search(r"Username\(([^)]*)\)", subject)
            iface = re.search(r"Interface\(([^)]*)\)", subject)
            identity = user.group(1) if user else f"zid:{m['zid']}"
            self.limiter.warning("router.denied", m["key"], identity=identity, action=m["action"], flow=m["flow"],
                                 zid=m["zid"], interface=iface.group(1) if iface else None)
            return
        t = THREAD.search(line)
        thread = t["thread"] if t and t["thread"] else ""
        if (m := INIT_SYN.search(line)) is not None:
            self._peer[thread] = {"remote": m["remote"], "zid": m["zid"], "user": None}
            return
        if (m := OPEN_SYN.search(line)) is not None:
            peer = self._peer.setdefault(thread, {"remote": m["remote"], "zid": None, "user": None})
            peer["user"] = _user_from_auth(m["bytes"])
            return
        if (m := REFUSED.search(line)) is not None:
            peer = self._peer.pop(thread, {})
            who = peer.get("user") or "(no user name)"
            self.limiter.warning("router.login_refused", who, user=who, remote=peer.get("remote"),
                                 zid=peer.get("zid"), reason=m["reason"])
            return
        if t is not None and t["level"] in ("WARN", "ERROR"):
            log.warning("router.zenoh", line=line[:500])


def start(stream_fd: int = 1) -> AuditTrail:
    """Point ``stream_fd`` (zenoh's log output) at a pipe read by an audit thread, and turn zenoh's
    logging on with ``ZENOH_LOG_FILTER`` (``RUST_LOG``, when set, wins). Python's own ``sys.stdout``
    keeps writing where fd 1 wrote before. Call before the first ``zenoh.open``."""
    from agents.runtime.zenoh_bus import enable_zenoh_log

    trail = AuditTrail()
    saved = os.dup(stream_fd)
    r, w = os.pipe()
    os.dup2(w, stream_fd)
    os.close(w)
    sys.stdout = os.fdopen(saved, "w", buffering=1)

    def pump() -> None:
        with os.fdopen(r, "r", errors="replace") as lines:
            for line in lines:
                try:
                    trail.feed(line)
                except Exception:  # an audit bug must not stop the router's log from draining
                    log.exception("router.audit_failed")

    threading.Thread(target=pump, name="zenoh-audit", daemon=True).start()
    enable_zenoh_log(ZENOH_LOG_FILTER)
    return trail
