"""Layout files: the shipped ones load, bad ones are rejected with a message naming the entry."""
from __future__ import annotations

import pytest

from agents.tools.deploy.layout import LayoutError, load_layout, parse_layout
from agents.tools.deploy.supervisor import endpoint_address

from .conftest import DEPLOY

GOOD = {
    "bus": {"listen": ["tcp/127.0.0.1:7447"], "connect": ["tcp/127.0.0.1:7447"]},
    "process": [{"name": "router", "router": True}, {"name": "body", "agents": ["world", "action"]}],
}


def layout(**changes):
    data = {k: (v.copy() if isinstance(v, dict) else [dict(p) for p in v]) for k, v in GOOD.items()}
    for key, value in changes.items():
        data[key] = value
    return data


@pytest.mark.parametrize("path", sorted((DEPLOY / "layouts").glob("*.toml")), ids=lambda p: p.stem)
def test_shipped_layouts_load(path):
    lay = load_layout(path, check_files=False)
    assert lay.processes and all(p.host == "robot" for p in lay.processes)
    agents = [a for p in lay.processes for a in p.agents]
    assert len(agents) == len(set(agents))


def test_single_host_groups_agents_as_designed():
    lay = load_layout(DEPLOY / "layouts" / "single-host.toml")
    groups = {p.name: set(p.agents) for p in lay.processes}
    assert groups == {"router": set(), "robot-body": {"world", "action"},
                      "brain": {"dialogue", "grounding", "planning"},
                      "coach": {"perception", "coach", "speech", "database"}}
    assert lay.router.name == "router" and lay.mode == "client"
    cmd = lay.command(lay.processes[1], home="kitchen", python="py")
    assert cmd[:7] == ["py", "-m", "agents", "--log-level", "warning", "agent", "run"]
    assert cmd[cmd.index("--mode") + 1] == "client" and cmd[cmd.index("--home") + 1] == "kitchen"
    assert cmd[cmd.index("--zenoh-config") + 1].endswith("deploy/zenoh/client.json5")
    router = lay.command(lay.router, python="py")
    assert router[:3] == ["py", "-m", "agents.tools.deploy.router"] and "tcp/127.0.0.1:7447" in router


def test_peer_layout_hub_does_not_dial_itself():
    lay = load_layout(DEPLOY / "layouts" / "peers.toml")
    hub, other = lay.processes[0], lay.processes[1]
    assert "--connect" not in lay.command(hub) and "--connect" in lay.command(other)


def test_listening_beyond_this_computer_needs_tls_or_the_explicit_flag(tmp_path):
    from agents.systems.launch import public_plaintext

    assert public_plaintext(["tcp/0.0.0.0:7447", "tcp/127.0.0.1:1", "tls/0.0.0.0:7447", "tcp/[::1]:2",
                             "tcp/localhost:3", "udp/10.0.0.2:4"]) == ["tcp/0.0.0.0:7447", "udp/10.0.0.2:4"]
    open_lab = layout(bus={"listen": ["tcp/0.0.0.0:7447"], "connect": ["tcp/127.0.0.1:7447"], "insecure_public": True})
    lay = parse_layout(open_lab, tmp_path / "lab.toml")
    assert "--insecure-public" in lay.command(lay.router)
    secured = layout(bus={"listen": ["tls/0.0.0.0:7447"], "connect": ["tls/localhost:7447"]})
    assert "--insecure-public" not in parse_layout(secured, tmp_path / "s.toml").command(lay.router)


@pytest.mark.parametrize("changes, message", [
    ({"process": [{"name": "body", "agents": ["world"]}]}, "exactly one process with router = true"),
    ({"process": [{"name": "router", "router": True}, {"name": "x", "agents": ["wrold"]}]}, "unknown agent 'wrold'"),
    ({"process": [{"name": "router", "router": True}, {"name": "a", "agents": ["world"]},
                  {"name": "b", "agents": ["world"]}]}, "already runs in process 'a'"),
    ({"process": [{"name": "router", "router": True}, {"name": "a b", "agents": ["world"]}]},
     "name: 'a b' must be letters"),
    ({"process": [{"name": "router", "router": True}, {"name": "idle"}]}, "needs at least one agent"),
    ({"process": [{"name": "router", "router": True}, {"name": "a", "agents": ["world"], "speed": -1}]},
     "speed: expected `float` > 0.0 (got -1)"),
    ({"process": [{"name": "router", "router": True}, {"name": "a", "agents": ["world"], "cpu": 2}]},
     "unknown field `cpu`"),
    ({"process": [{"name": "router", "router": True},
                  {"name": "a", "agents": ["world"], "config": {"coach": {}}}]}, "config for 'coach'"),
    ({"bus": {"listen": ["7447"], "connect": ["tcp/127.0.0.1:7447"]}}, "'7447' must be an endpoint"),
    ({"bus": {"mode": "star", "connect": ["tcp/h:1"]}}, "must be \"client\""),
    ({"bus": {"mode": "peer", "connect": ["tcp/h:1"]}}, "has no router"),
    ({"bus": {"listen": ["tcp/127.0.0.1:7447"]}}, "[bus] connect must name the router"),
    ({"bus": {"listen": ["tcp/0.0.0.0:7447"], "connect": ["tcp/127.0.0.1:7447"]}}, "without TLS on every interface"),
    ({"bus": {"listen": ["tcp/192.168.1.20:7447"], "connect": ["tcp/127.0.0.1:7447"]}}, "set [bus] insecure_public"),
    ({"bus": {"listen": ["tcp/127.0.0.1:7447"], "connect": ["tcp/127.0.0.1:7447"], "insecure_public": "yes"}},
     "insecure_public: expected `bool`, got `str`"),
    ({"bus": {"listen": ["tcp/0.0.0.0:7447"], "connect": ["tcp/h:1"], "router_config": "nope.json5"}},
     "does not exist"),
    ({"supervisor": {"backoff_initial_s": 0}}, "backoff_initial_s: expected `float` > 0.0"),
    ({"layout": {"home": "a/b"}}, "must be one key chunk"),
    ({"process": []}, "no [[process]] entries"),
    # each agent's table is checked against that agent's own Config type
    ({"process": [{"name": "router", "router": True},
                  {"name": "a", "agents": ["world"], "config": {"world": {"mapp": "home"}}}]},
     "process 'a': config for 'world': Object contains unknown field `mapp`"),
    ({"process": [{"name": "router", "router": True},
                  {"name": "a", "agents": ["world"], "config": {"world": {"map": 3}}}]},
     "config for 'world': Expected `str`, got `int`"),
])
def test_bad_layouts_are_rejected_naming_the_entry(tmp_path, changes, message):
    with pytest.raises(LayoutError) as err:
        parse_layout(layout(**changes), tmp_path / "bad.toml")
    assert message in str(err.value) and "bad.toml" in str(err.value)


def test_unreadable_files_are_layout_errors(tmp_path):
    with pytest.raises(LayoutError, match="no such layout file"):
        load_layout(tmp_path / "missing.toml")
    (tmp_path / "broken.toml").write_text("[[process]\nname=")
    with pytest.raises(LayoutError, match="not valid TOML"):
        load_layout(tmp_path / "broken.toml")


def test_host_selection():
    lay = parse_layout(layout(process=[{"name": "router", "router": True, "host": "robot"},
                                       {"name": "ops", "agents": ["inspector"], "host": "laptop"}]),
                       DEPLOY / "layouts" / "x.toml")
    assert [p.name for p in lay.selected("laptop")] == ["ops"] and len(lay.selected(None)) == 2


def test_endpoint_address():
    assert endpoint_address("tcp/0.0.0.0:7447") == ("127.0.0.1", 7447)
    assert endpoint_address("tls/robot.local:7447#iface=eth0") == ("robot.local", 7447)
    assert endpoint_address("tcp/[::]:7447") == ("::1", 7447)
    assert endpoint_address("tcp/127.0.0.1:0") is None and endpoint_address("unixsock-stream//tmp/s") is None
