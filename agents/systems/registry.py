"""Agent names (DESIGN.md "Agents") → the class that implements each, imported on demand."""
from __future__ import annotations

import importlib

from agents.runtime.agent import Agent

AGENTS: dict[str, str] = {
    "echo": "agents.echo:EchoAgent",
    "world": "agents.world:WorldAgent",
    "user_sim": "agents.user_sim:UserSimAgent",
    "perception": "agents.perception:PerceptionAgent",
    "coach": "agents.coach:CoachAgent",
    "speech": "agents.speech:SpeechAgent",
    "dialogue": "agents.dialogue:DialogueAgent",
    "grounding": "agents.grounding:GroundingAgent",
    "planning": "agents.planning:PlanningAgent",
    "action": "agents.action:ActionAgent",
    "database": "agents.database:DatabaseAgent",
    "inspector": "agents.inspector:InspectorAgent",
}


class UnknownAgent(LookupError):
    pass


def agent_class(name: str) -> type[Agent]:
    target = AGENTS.get(name)
    if target is None:
        raise UnknownAgent(f"unknown agent {name!r}; known: {', '.join(sorted(AGENTS))}")
    module, cls = target.split(":")
    try:
        return getattr(importlib.import_module(module), cls)
    except (ModuleNotFoundError, AttributeError) as exc:
        raise UnknownAgent(f"agent {name!r} cannot be loaded ({exc})") from exc
