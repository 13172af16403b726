"""Generate everything a secured deployment needs, and render the secured zenoh configs.

``python -m agents.tools.deploy.secrets DIR --host robot.local --host 192.168.1.20 [--home home1 …]`` writes::

    DIR/tls/ca.pem, router.pem, router.key      private CA and the router's certificate
    DIR/secrets/passwords.txt                   the router's user:password dictionary (0600)
    DIR/zenoh/router.json5                      router-secure.json5, paths → DIR, access control
                                                generated for the homes (agents/tools/deploy/acl.py)
    DIR/zenoh/agent.json5                       agent-secure.json5 with the agents' password (0600)
    DIR/zenoh/operator-HOME.json5               operator-secure.json5 for one home's operator (0600)
    DIR/zenoh/caregiver-HOME.json5              caregiver-secure.json5 for one home's caregiver (0600)

(``operator.json5`` and ``caregiver.json5`` are copies for the first home.) The templates name files
under ``/etc/hearth``; rendering replaces that prefix with ``DIR`` and the ``@USER-password@``
placeholders with fresh random passwords, so a template copied by hand without rendering fails
closed (the router refuses the placeholder password). Copy ``DIR/tls/ca.pem`` and one home's
``operator-HOME.json5`` to that operator's machine; nothing else leaves the robot.
"""
from __future__ import annotations

import argparse
import secrets as _random
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from agents.tools.deploy import acl
from agents.tools.deploy.tls import TlsFiles, _write_private, make_tls

TEMPLATE_PREFIX = "/etc/hearth"
AGENT_USER = acl.AGENT_USER
OPERATOR_USER = "operator"  # the template's placeholder role; the user is operator-HOME
TEMPLATES = {"router": "router-secure.json5", "agent": "agent-secure.json5", "operator": "operator-secure.json5",
             "caregiver": "caregiver-secure.json5"}


class DeployFilesMissing(FileNotFoundError):
    """The ``deploy/`` folder is not next to the package (not a source checkout)."""


def deploy_dir() -> Path:
    """The repository's ``deploy/`` folder (configs, layouts, service units)."""
    here = Path(__file__).resolve().parents[3] / "deploy"
    if not (here / "zenoh").is_dir():
        raise DeployFilesMissing(f"{here}/zenoh not found: run from a Hearth source checkout")
    return here


@dataclass(frozen=True)
class SecuredDeployment:
    """Paths of one generated deployment; ``configs`` maps router/agent/operator to a JSON5 file."""

    root: Path
    tls: TlsFiles
    passwords: Path
    configs: dict[str, Path]  # router, agent, operator-HOME, caregiver-HOME (operator, caregiver: first home)
    users: dict[str, str]  # identity -> user name
    homes: tuple[str, ...] = ("home1",)


def render(template: str, root: Path, passwords: dict[str, str], users: dict[str, str] | None = None) -> str:
    """Replace the ``/etc/hearth`` prefix, every ``@NAME-user@`` (``users``) and every
    ``@NAME-password@`` placeholder (``passwords``)."""
    text = template.replace(TEMPLATE_PREFIX, str(root))
    for name, user in (users or {}).items():
        text = text.replace(f"@{name}-user@", user)
    for name, pw in passwords.items():
        text = text.replace(f"@{name}-password@", pw)
    if "-password@" in text or "-user@" in text:
        raise ValueError("template names a password placeholder for a user with no password")
    return text


def make_secrets(directory: str | Path, hosts: Sequence[str], homes: Sequence[str] = ("home1",)) -> SecuredDeployment:
    """Create CA, router certificate, passwords and rendered configs under ``directory``, with an
    operator and a caregiver identity for each home."""
    homes = tuple(dict.fromkeys(homes))
    if not homes:
        raise ValueError("at least one home is needed")
    root = Path(directory).resolve()
    tls = make_tls(root / "tls", hosts)
    users = {"agent": AGENT_USER}
    for home in homes:
        for role in acl.ROLES:
            users[f"{role}-{home}"] = acl.user(role, home)
    passwords = {user: _random.token_urlsafe(24) for user in users.values()}
    pw_file = root / "secrets" / "passwords.txt"
    _write_private(pw_file, "".join(f"{u}:{p}\n" for u, p in passwords.items()).encode())
    templates = deploy_dir() / "zenoh"
    configs = {}

    def write(identity: str, text: str) -> None:
        out = root / "zenoh" / f"{identity}.json5"
        _write_private(out, text.encode())
        configs[identity] = out

    write("router", acl.replace_block(render((templates / TEMPLATES["router"]).read_text(), root, {}), homes))
    write("agent", render((templates / TEMPLATES["agent"]).read_text(), root, passwords))
    for home in homes:
        for role in acl.ROLES:
            name = acl.user(role, home)
            write(name, render((templates / TEMPLATES[role]).read_text(), root, {role: passwords[name]}, {role: name}))
    for role in acl.ROLES:  # the first home's, under the role's plain name
        configs[role] = configs[acl.user(role, homes[0])]
    return SecuredDeployment(root, tls, pw_file, configs, users, homes)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.tools.deploy.secrets", description=__doc__.splitlines()[0])
    p.add_argument("directory", help="where to write (e.g. /etc/hearth on the robot)")
    p.add_argument("--host", action="append", required=True,
                   help="a DNS name or IP address clients use to reach the router (repeatable)")
    p.add_argument("--home", action="append", dest="homes",
                   help="a home this router serves: its operator and caregiver get identities bound to it "
                        "(repeatable; default home1)")
    args = p.parse_args(argv)
    dep = make_secrets(args.directory, args.host, args.homes or ("home1",))
    print(f"wrote CA, router certificate for {', '.join(args.host)}, passwords and configs to {dep.root}",
          file=sys.stderr)
    for identity, path in dep.configs.items():
        print(f"  {identity:<9} {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
