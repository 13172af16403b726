"""Remote operator tools over the bus (``hearth operator …``): say, press, start, watch, agents, history, console.

The actions are plain async functions over any ``Bus`` (``agents.tools.operator.client``), so they run
the same on the in-memory bus in tests and over Zenoh from another machine.
"""
from agents.tools.operator.client import (
    BUTTONS,
    AgentInfo,
    NoAnswer,
    OperatorError,
    PressOutcome,
    SayOutcome,
    describe_agent,
    history,
    live_agents,
    press,
    progress,
    say,
    start_session,
)
from agents.tools.operator.watch import WatchSummary, default_keys, watch, watch_keys

__all__ = ["BUTTONS", "AgentInfo", "NoAnswer", "OperatorError", "PressOutcome", "SayOutcome", "WatchSummary",
           "default_keys", "describe_agent", "history", "live_agents", "press", "progress", "say", "start_session",
           "watch", "watch_keys"]
