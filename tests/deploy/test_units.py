"""The systemd unit templates: their ExecStart lines, fed the environment files that
``agents.tools.deploy.units`` writes, really start a router and an agent process that comes alive."""
from __future__ import annotations

import os
import re
import shlex
import shutil
import signal
import subprocess

import pytest

from agents.tools.deploy.layout import LayoutError, load_layout
from agents.tools.deploy.units import unit_environment, write_unit_environment
from agents.runtime.zenoh_bus import ZenohBus, zenoh_config

from .conftest import DEPLOY, REPO, free_port, wait_alive, wait_port
from .test_up import LAYOUT


def exec_script(unit: str) -> str:
    """The shell script inside a unit's ``ExecStart=/bin/sh -c '…'``, with systemd's $$ unescaped."""
    text = (DEPLOY / "systemd" / unit).read_text()
    line = re.search(r"^ExecStart=/bin/sh -c '(.*)'$", text, re.M).group(1)
    return line.replace("$$", "$")


def read_env(*paths) -> dict[str, str]:
    env = {}
    for path in paths:
        for line in path.read_text().splitlines():
            if line and not line.startswith("#"):
                key, _, value = shlex.split(line)[0].partition("=")
                env[key] = value
    return env


def test_environment_files_for_the_single_host_layout(tmp_path):
    lay = load_layout(DEPLOY / "layouts" / "single-host.toml")
    files = unit_environment(lay, bin_dir="/opt/hearth/.venv/bin")
    assert set(files) == {"hearth.env", "processes/robot-body.env", "processes/brain.env", "processes/coach.env"}
    assert files["processes/brain.env"]["HEARTH_AGENTS"] == "dialogue grounding planning"
    assert files["hearth.env"]["HEARTH_CONNECT"] == "tcp/127.0.0.1:7447"
    assert files["hearth.env"]["HEARTH_LISTEN"] == "tcp/127.0.0.1:7447" and files["hearth.env"]["HEARTH_ROUTER_ARGS"] == ""
    with pytest.raises(LayoutError, match="peer layout"):
        unit_environment(load_layout(DEPLOY / "layouts" / "peers.toml"))


@pytest.mark.slow
@pytest.mark.zenoh
@pytest.mark.skipif(shutil.which("sh") is None, reason="needs a POSIX shell")
async def test_unit_exec_lines_start_router_and_agents(tmp_path, home):
    port = free_port()
    layout_file = tmp_path / "echo.toml"
    layout_file.write_text(LAYOUT.format(port=port, deploy=DEPLOY))
    write_unit_environment(load_layout(layout_file), tmp_path / "etc", home=home)
    shared = tmp_path / "etc" / "hearth.env"
    procs = []
    bus = None
    try:
        env = {**os.environ, **read_env(shared)}
        procs.append(subprocess.Popen(["sh", "-c", exec_script("hearth-router.service")], env=env, cwd=REPO))
        await wait_port(port, proc=procs[0])
        env = {**os.environ, **read_env(shared, tmp_path / "etc" / "processes" / "pinger.env")}
        procs.append(subprocess.Popen(["sh", "-c", exec_script("hearth-agent@.service")], env=env, cwd=REPO))
        bus = ZenohBus(home, zenoh_config(mode="client", connect=[f"tcp/127.0.0.1:{port}"]))
        await wait_alive(bus.watch_liveliness("*"), "echo", True, timeout=15)
        for p in reversed(procs):  # systemd stops with SIGTERM: both exit cleanly
            p.send_signal(signal.SIGTERM)
            assert p.wait(5) == 0
    finally:
        if bus is not None:
            await bus.close()
        for p in procs:
            if p.poll() is None:
                p.kill()
            p.wait(5)
