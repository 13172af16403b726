"""Script-driven home scenarios: each line is one user utterance (DESIGN.md ``hearth home``).

``run_script`` talks to a running system through the bus only — utterances out; each turn's
interpretation, replies, plans and task statuses in (``agents.runtime.turns``) — so it drives the agents the same way whether they share
this process (MemoryBus, virtual clock) or run in other processes over Zenoh. A line that answers
a clarification question is simply the next line.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence

import msgspec

from bus_schemas import dialogue as D
from bus_schemas import planning as P
from agents.runtime.bus import Bus
from agents.runtime.clock import Clock
from agents.runtime.turns import Turn, mint_turn_id, turn_topics


def read_script(text: str) -> list[str]:
    """Utterances of a script: one per line; blank lines and ``#`` comments are skipped."""
    return [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]


def interpretation_json(interp) -> dict:
    """The DESIGN.md object for one utterance, without what only the bus needs (the header, the random
    turn id), so that a run's JSON is the same every time."""
    doc = msgspec.to_builtins(interp)
    for key in ("header", "type", "turn_id"):
        doc.pop(key, None)
    return doc


async def run_script(bus: Bus, clock: Clock, lines: Sequence[str], *, say: Callable[[str], None] = lambda s: None,
                     reply_timeout_s: float = 10.0, task_timeout_s: float = 900.0) -> list[dict]:
    """Play the script; return one record per utterance (interpretation + what was said and done).

    Each line is its own turn (``agents.runtime.turns``), followed until the dialogue says it ended:
    ``task_timeout_s`` per instruction bounds the wait.
    """
    def follow_s(turn: Turn) -> float:  # the wait for the work, once the turn is answered
        return task_timeout_s * max(len(turn.runnable), 1)

    await bus.wait_for_matching(D.UTTERANCE, timeout=30.0)
    turns: list[dict] = []
    async with turn_topics(bus, plans=True) as follower:
        for line in lines:
            say(f"User:  {line}")
            turn = Turn(mint_turn_id("script"))
            bus.publish(D.UTTERANCE, D.UtteranceEvent(text=line, speaker="user", turn_id=turn.turn_id))
            async for m in follower.follow(turn, answer_timeout_s=reply_timeout_s, follow_s=follow_s):
                _narrate(m, turn, say)
            if turn.interpretation is None:
                raise TimeoutError(f"no interpretation of {line!r} within {reply_timeout_s:g} s")
            turns.append(_record(turn, len(turns)))
    return turns


def _narrate(m, turn: Turn, say: Callable[[str], None]) -> None:
    n = len(turn.runnable)
    if isinstance(m, D.SpokenReply):
        say(f"Robot: {m.text}")
    elif isinstance(m, P.TaskPlan):
        say(f"       plan {m.index + 1}/{n} (attempt {m.attempt + 1}): {m.summary}")
    elif isinstance(m, P.TaskStatus) and m.final:
        say(f"       task {m.index + 1}/{n} {m.status}" + (f": {m.reason}" if m.reason else ""))
    elif isinstance(m, D.TurnStatus) and m.cause == "executor_lost":
        say(f"       {m.reason}: {n - len(turn.tasks)} task(s) failed")


def _record(turn: Turn, index: int) -> dict:
    """The DESIGN.md record of one script line: its interpretation, what was said, and each task."""
    record = interpretation_json(turn.interpretation)
    record["said"] = [r.text for r in turn.replies]
    goals: dict[int, list] = {}
    summaries: dict[int, str] = {}
    attempts: dict[int, int] = {}
    for m in turn.plans:
        if m.steps and m.steps[-1].goal is not None:
            goals[m.index] = list(m.steps[-1].goal)
        summaries[m.index] = m.summary
        attempts[m.index] = max(attempts.get(m.index, 0), m.attempt + 1)
    # a task with no report of its own: the turn's account says why (its executor died), else a timeout
    missing = turn.status.reason if turn.status is not None and turn.status.reason else "no report before the timeout"
    record["tasks"] = []
    for i in range(len(turn.runnable)):
        st = turn.tasks.get(i)
        record["tasks"].append({
            "turn": index, "instruction": i,
            "status": st.status if st else "failed",
            "reason": st.reason if st else missing,
            "path": [list(p) for p in (st.path if st else ())],
            "goal": goals.get(i),
            "plan": summaries.get(i),  # the last plan's summary (variants, steps, length)
            "attempts": attempts.get(i, 0),  # plans made: 1, or more after replanning
        })
    return record
