"""Runtime-level messages: benchmarks' ping and the agents' health reports."""
from __future__ import annotations

from bus_schemas._base import Message, QoS, Topic


class Ping(Message, frozen=True):
    """A fixed-size probe for bus benchmarks and contract tests."""

    n: int
    sent_ns: int = 0  # perf_counter_ns at send, same machine only
    body: bytes = b""


class AgentStatus(Message, frozen=True):
    """Periodic health of one agent (counts since its process started).

    ``lag_s`` is the longest time any of its input queues has held messages that its consumer did
    not take: a consumer that is stuck shows a growing lag while its liveliness token stays up.
    ``drops`` counts, per reason and key (``"oversize hearth/home1/dialogue/utterance"``), the
    messages it never handled: ``decode_error``, ``oversize``, ``overflow`` (a bounded queue
    dropped its oldest), ``unstamped``, ``repeat``, ``stale`` (replay protection).
    """

    agent: str
    decode_errors: int = 0
    handler_errors: int = 0
    restarts: int = 0
    alive: bool = True
    handled: int = 0
    queued: int = 0  # messages waiting in its input queues now
    lag_s: float = 0.0  # s
    drops: dict[str, int] = {}
    period_s: float = 0.0  # s between reports; a report overdue by several periods means a hung process


PING = Topic("system", "ping", Ping, QoS.EVENT, "bench and contract-test probe")
PONG = Topic("system", "pong", Ping, QoS.EVENT, "echo of PING")
AGENT_STATUS = Topic("system", "status", AgentStatus, QoS.STATE, "per-agent health")
