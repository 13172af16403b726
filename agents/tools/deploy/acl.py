"""Who may do what on the secured bus: the router's access control, generated per home.

Identities (zenoh user names, each with its own password in the router's dictionary):

* ``hearth-agent`` — the robot's own processes: everything, in every home the router serves.
* ``operator-{home}`` — a person at the operator console of one home: may say (utterances) and
  press (Wiimote buttons) in that home only, ask what a noun phrase names (``grounding/ground``),
  and read what happens there, except the private streams below; never drive, move arms, query the health database or reach another home.
* ``caregiver-{home}`` — a carer of the person in one home: may read coach alerts, session
  events and the exercise history (``database/history``, ``database/progress``); sends nothing.

Private streams (camera frames of the person, health records and alerts) go only to the roles
that need them. Every rule names a concrete home, so a key expression with a wildcard home
(``hearth/*/dialogue/utterance``, ``hearth/**``) is included in no allow rule and is denied.
Zenoh decides deny-before-allow: a key included in a deny rule is refused whatever allows it.
``docs/bus.md`` prints the same table (``agents.tools.deploy.bus_doc``).
"""
from __future__ import annotations

import json
from collections.abc import Sequence

AGENT_USER = "hearth-agent"
ROLES = ("operator", "caregiver")

OPERATOR_SENDS = ("dialogue/utterance", "coach/button", "coach/start_session")  # say, press, start
OPERATOR_ASKS = ("grounding/ground",)  # hearth operator ground
PRIVATE = {  # relative key -> why it is private
    "world/camera": "camera frames of the person",
    "database/record": "health records (exercise measures) on their way to the database",
    "database/record_result": "what the database stored of those records",
    "database/history": "the person's exercise history",
    "database/progress": "the person's per-session measures",
    "coach/alert": "alerts about the person for their carers",
}
CAREGIVER_READS = ("coach/alert", "coach/session")
CAREGIVER_ASKS = ("database/history", "database/progress")

ALL_MESSAGES = ["put", "delete", "declare_subscriber", "query", "reply", "declare_queryable",
                "liveliness_token", "liveliness_query", "declare_liveliness_subscriber"]
WATCH = ["declare_subscriber", "declare_liveliness_subscriber", "liveliness_query"]


def user(role: str, home: str) -> str:
    """The zenoh user name of ``role`` in ``home``."""
    if role not in ROLES:
        raise ValueError(f"unknown role {role!r}; roles: {', '.join(ROLES)}")
    return f"{role}-{home}"


def _rule(rid: str, permission: str, flows: list[str], messages: list[str], keys: list[str]) -> dict:
    return {"id": rid, "permission": permission, "flows": flows, "messages": messages, "key_exprs": keys}


def access_control(homes: Sequence[str]) -> dict:
    """The ``access_control`` section of the router's zenoh config for these homes."""
    if not homes:
        raise ValueError("at least one home is needed")
    rules = [_rule("agents-all", "allow", ["ingress", "egress"], ALL_MESSAGES, ["hearth/**"])]
    subjects = [{"id": "agents", "usernames": [AGENT_USER]}]
    policies = [{"id": "agents", "rules": ["agents-all"], "subjects": ["agents"]}]
    for home in homes:
        h = f"hearth/{home}"
        private = [f"{h}/{k}" for k in PRIVATE]
        rules += [
            _rule(f"{home}-operator-say", "allow", ["ingress"], ["put"], [f"{h}/{k}" for k in OPERATOR_SENDS]),
            _rule(f"{home}-operator-ask", "allow", ["ingress"], ["query"], [f"{h}/{k}" for k in OPERATOR_ASKS]),
            _rule(f"{home}-operator-watch", "allow", ["ingress"], WATCH, [f"{h}/**"]),
            _rule(f"{home}-operator-read", "allow", ["egress"],
                  ["put", "delete", "declare_subscriber", "liveliness_token", "reply"], [f"{h}/**"]),
            # deny beats allow: no allow rule above can open these
            _rule(f"{home}-operator-private", "deny", ["ingress", "egress"],
                  ["put", "delete", "declare_subscriber", "query", "reply", "declare_queryable"], private),
            _rule(f"{home}-operator-no-motion", "deny", ["ingress"],
                  ["put", "delete", "query", "declare_queryable", "liveliness_token"], [f"{h}/action/**"]),
            _rule(f"{home}-caregiver-watch", "allow", ["ingress"], WATCH,
                  [f"{h}/{k}" for k in CAREGIVER_READS] + [f"{h}/alive/*"]),
            _rule(f"{home}-caregiver-read", "allow", ["egress"], ["put", "declare_subscriber"],
                  [f"{h}/{k}" for k in CAREGIVER_READS]),
            _rule(f"{home}-caregiver-alive", "allow", ["egress"], ["liveliness_token", "reply"], [f"{h}/alive/*"]),
            _rule(f"{home}-caregiver-ask", "allow", ["ingress"], ["query"], [f"{h}/{k}" for k in CAREGIVER_ASKS]),
            _rule(f"{home}-caregiver-answers", "allow", ["egress"], ["reply", "declare_queryable"],
                  [f"{h}/{k}" for k in CAREGIVER_ASKS]),
        ]
        for role in ROLES:
            subjects.append({"id": f"{home}-{role}s", "usernames": [user(role, home)]})
        policies += [
            {"id": f"{home}-operators", "subjects": [f"{home}-operators"],
             "rules": [f"{home}-operator-{r}" for r in ("say", "ask", "watch", "read", "private", "no-motion")]},
            {"id": f"{home}-caregivers", "subjects": [f"{home}-caregivers"],
             "rules": [f"{home}-caregiver-{r}" for r in ("watch", "read", "alive", "ask", "answers")]},
        ]
    return {"enabled": True, "default_permission": "deny", "rules": rules, "subjects": subjects,
            "policies": policies}


BEGIN, END = "  // BEGIN access_control", "  // END access_control"


def render_block(homes: Sequence[str]) -> str:
    """The ``access_control`` entry as JSON5 text between the template's markers."""
    acl = access_control(homes)
    lines = [f"{BEGIN} (generated by agents/tools/deploy/acl.py for homes: {', '.join(homes)})",
             "  access_control: {",
             f"    enabled: {json.dumps(acl['enabled'])},",
             f"    default_permission: {json.dumps(acl['default_permission'])},"]
    for part in ("rules", "subjects", "policies"):
        lines.append(f"    {part}: [")
        lines += [f"      {json.dumps(entry)}," for entry in acl[part]]
        lines.append("    ],")
    return "\n".join(lines + ["  },", END])


def replace_block(text: str, homes: Sequence[str]) -> str:
    """``text`` (router-secure.json5) with its access_control block generated for ``homes``."""
    start, end = text.find(BEGIN), text.find(END)
    if start < 0 or end < start:
        raise ValueError("the router template has no '// BEGIN access_control' ... '// END access_control' block")
    return text[:start] + render_block(homes) + text[end + len(END):]


def permits(role: str, home: str, flow: str, message: str, key: str) -> bool:
    """Would the router let ``role`` ("agent", "operator", "caregiver") of ``home`` do ``message``
    (e.g. "put") in ``flow`` on the concrete ``key``? Zenoh's rule: a deny rule including the key
    refuses; else an allow rule including it allows; else the default (deny)."""
    from agents.runtime.keyexpr import intersects  # a concrete key intersects a pattern iff included

    acl = access_control([home])
    subject = "agents" if role == "agent" else f"{home}-{role}s"
    policy = next(p for p in acl["policies"] if subject in p["subjects"])
    rules = [r for r in acl["rules"] if r["id"] in policy["rules"] and flow in r["flows"] and message in r["messages"]
             and any(intersects(k, key) for k in r["key_exprs"])]
    if any(r["permission"] == "deny" for r in rules):
        return False
    return any(r["permission"] == "allow" for r in rules) or acl["default_permission"] == "allow"
