"""Safe defaults: the single-host layout, the plain zenoh configs and the systemd defaults listen
on 127.0.0.1 only; listening without TLS beyond this computer needs an explicit flag."""
from __future__ import annotations

import json
import subprocess
import sys

import zenoh

from agents.tools.deploy.layout import load_layout
from agents.systems.launch import public_plaintext

from .conftest import DEPLOY, REPO, free_port


def test_shipped_plain_defaults_listen_on_loopback_only():
    lay = load_layout(DEPLOY / "layouts" / "single-host.toml")
    assert lay.listen == ("tcp/127.0.0.1:7447",) and not lay.insecure_public
    for name in ("router.json5", "peer.json5"):
        eps = json.loads(zenoh.Config.from_file(str(DEPLOY / "zenoh" / name)).get_json("listen/endpoints"))
        assert eps and public_plaintext(eps) == [], name
    env = dict(line.split("=", 1) for line in (DEPLOY / "systemd" / "hearth.env").read_text().splitlines()
               if line and not line.startswith("#"))
    assert env["HEARTH_LISTEN"] == "tcp/127.0.0.1:7447"
    secure = load_layout(DEPLOY / "layouts" / "secure.toml", check_files=False)
    assert all(ep.startswith("tls/") for ep in secure.listen)  # all interfaces, but TLS (and logins, ACL)


def test_the_router_refuses_plain_tcp_on_all_interfaces_unless_told():
    port = free_port()
    cmd = [sys.executable, "-m", "agents.tools.deploy.router", "--home", "h", "--listen", f"tcp/0.0.0.0:{port}"]
    refused = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=60)
    assert refused.returncode == 2
    assert "without TLS" in refused.stderr and "--insecure-public" in refused.stderr
    agent = subprocess.run([sys.executable, "-m", "agents", "agent", "run", "echo", "--mode", "peer",
                            "--listen", f"tcp/0.0.0.0:{port}"], cwd=REPO, capture_output=True, text=True, timeout=60)
    assert agent.returncode == 2 and "without TLS" in agent.stderr
