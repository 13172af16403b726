"""The shipped zenoh configs parse in zenoh 1.10 and encode the topology and security rules."""
from __future__ import annotations

import json
import stat

import pytest
import zenoh

from agents.tools.deploy.acl import render_block
from agents.tools.deploy.secrets import make_secrets, render

from .conftest import DEPLOY, REPO

CONFIGS = sorted((DEPLOY / "zenoh").glob("*.json5"))


def get(cfg: zenoh.Config, key: str):
    return json.loads(cfg.get_json(key))


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.stem)
def test_every_config_parses_and_never_scouts_by_multicast(path):
    cfg = zenoh.Config.from_file(str(path))
    assert get(cfg, "scouting/multicast/enabled") is False
    mode = get(cfg, "mode")
    if mode == "peer":  # a star of peers with gossip off delivers nothing between the spokes
        assert get(cfg, "scouting/gossip/enabled") is True
    if mode == "client":
        assert get(cfg, "listen/endpoints") in ([], {"router": [], "peer": [], "client": []})


def test_secured_configs_use_tls_and_usrpwd_and_commit_no_secret():
    router = zenoh.Config.from_file(str(DEPLOY / "zenoh" / "router-secure.json5"))
    assert get(router, "transport/link/protocols") == ["tls"]
    assert all(ep.startswith("tls/") for ep in get(router, "listen/endpoints"))
    assert get(router, "transport/auth/usrpwd/dictionary_file").endswith("passwords.txt")
    acl = get(router, "access_control")
    assert render_block(["home1"]) in (DEPLOY / "zenoh" / "router-secure.json5").read_text(), \
        "the template's access_control block is what agents/tools/deploy/acl.py generates"
    assert acl["enabled"] is True and acl["default_permission"] == "deny"
    rules = {r["id"]: r for r in acl["rules"]}
    policy = next(p for p in acl["policies"] if p["subjects"] == ["home1-operators"])
    operator_rules = [rules[r] for r in policy["rules"]]
    allowed_puts = {k for r in operator_rules if r["permission"] == "allow" and "put" in r["messages"]
                    and "ingress" in r["flows"] for k in r["key_exprs"]}
    assert allowed_puts == {"hearth/home1/dialogue/utterance", "hearth/home1/coach/button",
                            "hearth/home1/coach/start_session"}  # no wildcard home
    assert any(r["permission"] == "deny" and "hearth/home1/action/**" in r["key_exprs"] and "put" in r["messages"]
               for r in operator_rules)
    denied = {k for r in operator_rules if r["permission"] == "deny" and "egress" in r["flows"] for k in r["key_exprs"]}
    assert {"hearth/home1/world/camera", "hearth/home1/database/record", "hearth/home1/coach/alert"} <= denied
    for name in ("agent-secure.json5", "operator-secure.json5", "caregiver-secure.json5"):
        cfg = zenoh.Config.from_file(str(DEPLOY / "zenoh" / name))
        assert get(cfg, "transport/auth/usrpwd/password").startswith("@")  # a placeholder, not a password
        assert get(cfg, "transport/link/tls/root_ca_certificate") == "/etc/hearth/tls/ca.pem"
    committed = [p for p in (REPO / "deploy").rglob("*") if p.is_file() and b"PRIVATE KEY" in p.read_bytes()]
    assert committed == []


def test_make_secrets_renders_loadable_private_configs(tmp_path):
    dep = make_secrets(tmp_path / "etc", ["robot.local", "192.168.1.20"])
    for identity, path in dep.configs.items():
        cfg = zenoh.Config.from_file(str(path))
        assert "/etc/hearth" not in path.read_text()
        assert stat.S_IMODE(path.stat().st_mode) == 0o600
        if identity != "router":
            pw = get(cfg, "transport/auth/usrpwd/password")
            assert f"{get(cfg, 'transport/auth/usrpwd/user')}:{pw}\n" in dep.passwords.read_text()
    assert stat.S_IMODE(dep.tls.router_private_key.stat().st_mode) == 0o600
    assert stat.S_IMODE(dep.passwords.stat().st_mode) == 0o600
    from cryptography import x509

    cert = x509.load_pem_x509_certificate(dep.tls.router_certificate.read_bytes())
    san = cert.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    assert san.get_values_for_type(x509.DNSName) == ["robot.local"]
    assert [str(ip) for ip in san.get_values_for_type(x509.IPAddress)] == ["192.168.1.20"]


def test_render_fails_closed_on_an_unknown_password_placeholder(tmp_path):
    with pytest.raises(ValueError, match="password placeholder"):
        render('{ password: "@nobody-password@" }', tmp_path, {"operator": "x"})
    with pytest.raises(ValueError, match="at least one host"):
        make_secrets(tmp_path / "x", [])
