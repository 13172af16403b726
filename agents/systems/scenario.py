"""Script-driven home scenarios: each line is one user utterance (DESIGN.md ``hearth home``).

``run_script`` talks to a running system through the bus only — utterances out; interpretations,
replies, plans and task statuses in — so it drives the agents the same way whether they share
this process (MemoryBus, virtual clock) or run in other processes over Zenoh. A line that answers
a clarification question is simply the next line.
"""
from __future__ import annotations

import asyncio
from collections.abc import Callable, Sequence

import msgspec

from bus_schemas import dialogue as D
from bus_schemas import planning as P
from agents.runtime.bus import Bus
from agents.runtime.clock import Clock


def read_script(text: str) -> list[str]:
    """Utterances of a script: one per line; blank lines and ``#`` comments are skipped."""
    return [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]


def interpretation_json(interp) -> dict:
    """The DESIGN.md object for one utterance (no bus header)."""
    doc = msgspec.to_builtins(interp)
    doc.pop("header", None)
    doc.pop("type", None)
    return doc


async def run_script(bus: Bus, clock: Clock, lines: Sequence[str], *, say: Callable[[str], None] = lambda s: None,
                     reply_timeout_s: float = 10.0, task_timeout_s: float = 900.0) -> list[dict]:
    """Play the script; return one record per utterance (interpretation + what was said and done)."""
    inbox: asyncio.Queue = asyncio.Queue()
    subs = {"interp": bus.subscribe(D.INTERPRETATION), "reply": bus.subscribe(D.REPLY),
            "status": bus.subscribe(P.TASK_STATUS), "plan": bus.subscribe(P.PLAN),
            "alive": bus.watch_liveliness("*")}

    async def forward(kind, sub):
        async for sample in sub:
            inbox.put_nowait((kind, sample if kind == "alive" else sample.msg))

    pumps = [asyncio.ensure_future(forward(k, s)) for k, s in subs.items()]
    await bus.wait_for_matching(D.UTTERANCE, timeout=30.0)
    turns: list[dict] = []
    loop = asyncio.get_running_loop()

    async def next_item(deadline: float):
        return await asyncio.wait_for(inbox.get(), max(0.0, deadline - loop.time()))

    try:
        for line in lines:
            say(f"User:  {line}")
            bus.publish(D.UTTERANCE, D.UtteranceEvent(text=line, speaker="user"))
            record: dict | None = None
            said: list[str] = []
            deadline = loop.time() + reply_timeout_s
            while record is None:
                kind, m = await next_item(deadline)
                if kind == "interp" and m.utterance == line:
                    record = interpretation_json(m)
                    interp = m
                elif kind == "reply":
                    said.append(m.text)
                    say(f"Robot: {m.text}")
            record["said"], record["tasks"] = said, []
            turns.append(record)
            n = len(D.runnable(interp.instructions)) if interp.clarification is None else 0
            finals: dict[int, P.TaskStatus] = {}
            goals: dict[int, list] = {}
            summaries: dict[int, str] = {}
            attempts: dict[int, int] = {}
            deadline = loop.time() + task_timeout_s * max(n, 1)
            # the reply to this utterance, then (if it asked for work) every task's final status
            while True:
                try:
                    kind, m = await next_item(deadline if len(finals) < n else loop.time() + 0.5)
                except TimeoutError:
                    break
                if kind == "reply":
                    said.append(m.text)
                    say(f"Robot: {m.text}")
                elif kind == "plan" and m.turn == interp.turn:
                    if m.steps and m.steps[-1].goal is not None:
                        goals[m.index] = list(m.steps[-1].goal)
                    summaries[m.index] = m.summary
                    attempts[m.index] = max(attempts.get(m.index, 0), m.attempt + 1)
                    say(f"       plan {m.index + 1}/{n} (attempt {m.attempt + 1}): {m.summary}")
                elif kind == "status" and m.turn == interp.turn and m.final:
                    finals[m.index] = m
                    say(f"       task {m.index + 1}/{n} {m.status}" + (f": {m.reason}" if m.reason else ""))
                elif kind == "alive" and m.agent == "planning" and not m.alive and len(finals) < n:
                    lost = "the planning agent stopped before it finished"  # nobody is left to report
                    for i in range(n):
                        finals.setdefault(i, P.TaskStatus(turn=interp.turn, index=i, status="failed",
                                                          reason=lost, final=True))
                    say(f"       planning agent lost: {n} task(s) failed")
            for i in range(n):
                st = finals.get(i)
                record["tasks"].append({
                    "turn": len(turns) - 1, "instruction": i,
                    "status": st.status if st else "failed",
                    "reason": st.reason if st else "no report before the timeout",
                    "path": [list(p) for p in (st.path if st else ())],
                    "goal": goals.get(i),
                    "plan": summaries.get(i),  # the last plan's summary (variants, steps, length)
                    "attempts": attempts.get(i, 0),  # plans made: 1, or more after replanning
                })
    finally:
        for t in pumps:
            t.cancel()
        await asyncio.gather(*pumps, return_exceptions=True)
        for sub in subs.values():
            sub.close()
    return turns
