"""Replay a recording into a fresh agent and diff its outputs on one key against the recorded ones.

``compare_replay(path, "perception/arm_pose")`` runs, on a virtual clock and an in-memory bus in
the recording's home, a new instance of the agent that owns the key (or the one named), replays
every recorded message except the agent's own outputs (its ``publishes`` and the compared key),
with the original timing, collects what the agent now publishes on the key, and pairs it with
what it published then: in order, or by a field (``match="frame_seq"``). Paired messages are
diffed field by field (``diff``): numbers within a tolerance, everything else exactly; fields in
``ignore`` (the header by default: its sequence numbers and stamps are bookkeeping) are skipped.

The virtual clock starts where the recorder's clock started (recorded in the file's metadata),
so an agent's own timers line up with the recording. Services (queries) are not recorded: an
agent that asks another one for something needs that one running beside it (``with_agents``);
likewise an agent that matches replies by request ids it draws at random (uuid4) cannot be
answered by recorded replies, whose ids were drawn in the original run.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import msgspec

from agents.tools.recording.codec import CodecError
from agents.tools.recording.reader import Recording, RecordingError
from agents.tools.recording.replay import ReplayStats, replay
from agents.runtime.agent import ANY
from agents.runtime.clock import run_virtual
from agents.runtime.memory_bus import MemoryBus
from agents.runtime.runner import Runner


@dataclass(frozen=True)
class Difference:
    path: str  # dotted field path, e.g. "left.shoulder_deg", "objects[2].position[0]"
    recorded: Any
    replayed: Any

    @property
    def abs_error(self) -> float | None:
        a, b = self.recorded, self.replayed
        if _is_number(a) and _is_number(b):
            return abs(float(a) - float(b))
        return None


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def diff(recorded, replayed, *, abs_tol: float = 1e-6, rel_tol: float = 1e-6,
         ignore: Iterable[str] = ("header",)) -> list[Difference]:
    """Field-by-field differences between two messages (Structs or plain data)."""
    out: list[Difference] = []
    _diff(msgspec.to_builtins(recorded), msgspec.to_builtins(replayed), "", out, abs_tol, rel_tol, frozenset(ignore))
    return out


def _diff(a, b, path, out, abs_tol, rel_tol, ignore) -> None:
    if path in ignore:
        return
    if _is_number(a) and _is_number(b):
        fa, fb = float(a), float(b)
        if math.isnan(fa) and math.isnan(fb):
            return
        if not math.isclose(fa, fb, rel_tol=rel_tol, abs_tol=abs_tol):
            out.append(Difference(path or "(value)", a, b))
        return
    if isinstance(a, dict) and isinstance(b, dict):
        for k in list(a) + [k for k in b if k not in a]:
            sub = f"{path}.{k}" if path else str(k)
            if k not in a or k not in b:
                if sub not in ignore:
                    out.append(Difference(sub, a.get(k, "(missing)"), b.get(k, "(missing)")))
                continue
            _diff(a[k], b[k], sub, out, abs_tol, rel_tol, ignore)
        return
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(Difference(f"{path}.length" if path else "length", len(a), len(b)))
        for i, (x, y) in enumerate(zip(a, b)):
            _diff(x, y, f"{path}[{i}]", out, abs_tol, rel_tol, ignore)
        return
    if a != b:
        out.append(Difference(path or "(value)", a, b))


@dataclass
class CompareReport:
    key: str
    agent: str
    recorded: int = 0
    replayed: int = 0
    identical: int = 0
    differing: list[tuple[Any, list[Difference]]] = field(default_factory=list)  # (pair id, diffs)
    missing: list[Any] = field(default_factory=list)  # pair ids recorded but not produced again
    extra: list[Any] = field(default_factory=list)  # pair ids produced now but not recorded
    max_abs_error: dict[str, float] = field(default_factory=dict)  # field path -> worst numeric error
    replay: ReplayStats | None = None

    @property
    def ok(self) -> bool:
        return not self.differing and not self.missing and not self.extra

    def to_dict(self, limit: int = 20) -> dict:
        return {
            "key": self.key, "agent": self.agent, "ok": self.ok, "recorded": self.recorded,
            "replayed": self.replayed, "identical": self.identical, "differing": len(self.differing),
            "missing": self.missing[:limit], "extra": self.extra[:limit], "max_abs_error": self.max_abs_error,
            "differences": [{"pair": pid, "fields": [{"path": d.path, "recorded": d.recorded, "replayed": d.replayed}
                                                     for d in ds[:10]]} for pid, ds in self.differing[:limit]],
            "replay_problems": [str(p) for p in (self.replay.problems if self.replay else [])],
        }

    def format(self, limit: int = 10) -> str:
        lines = [f"compare {self.key} (agent {self.agent}): recorded {self.recorded}, replayed {self.replayed}, "
                 f"identical {self.identical}, differing {len(self.differing)}, missing {len(self.missing)}, "
                 f"extra {len(self.extra)} -> {'SAME' if self.ok else 'DIFFERENT'}"]
        for path, err in sorted(self.max_abs_error.items(), key=lambda kv: -kv[1])[:limit]:
            lines.append(f"  max |error| {path}: {err:.6g}")
        for pid, ds in self.differing[:limit]:
            shown = "; ".join(f"{d.path}: {d.recorded!r} -> {d.replayed!r}" for d in ds[:4])
            more = f" (+{len(ds) - 4} more)" if len(ds) > 4 else ""
            lines.append(f"  #{pid}: {shown}{more}")
        if self.missing:
            lines.append(f"  missing (recorded, not produced again): {self.missing[:limit]}")
        if self.extra:
            lines.append(f"  extra (produced now, not recorded): {self.extra[:limit]}")
        if self.replay is not None:
            lines.extend(f"  recording: {p}" for p in self.replay.problems)
        return "\n".join(lines)


def _pair_id(msg, i: int, match: str | None):
    if match is None:
        return i
    value = msgspec.to_builtins(msg)
    for part in match.split("."):
        value = value.get(part) if isinstance(value, dict) else None
    return value


def compare_messages(key: str, agent: str, recorded: Sequence, replayed: Sequence, *, match: str | None = None,
                     abs_tol: float = 1e-6, rel_tol: float = 1e-6, ignore: Iterable[str] = ("header",)) -> CompareReport:
    report = CompareReport(key, agent, len(recorded), len(replayed))
    ignore = tuple(ignore)
    old = {_pair_id(m, i, match): m for i, m in enumerate(recorded)}
    new = {_pair_id(m, i, match): m for i, m in enumerate(replayed)}
    for pid, m in old.items():
        if pid not in new:
            report.missing.append(pid)
            continue
        ds = diff(m, new[pid], abs_tol=abs_tol, rel_tol=rel_tol, ignore=ignore)
        if not ds:
            report.identical += 1
            continue
        report.differing.append((pid, ds))
        for d in ds:
            err = d.abs_error
            if err is not None:
                report.max_abs_error[d.path] = max(err, report.max_abs_error.get(d.path, 0.0))
    report.extra = [pid for pid in new if pid not in old]
    return report


def _resolve_key(rec: Recording, key: str) -> tuple[str, str]:
    """(home, relative key) of the compared key; a relative key needs a one-home recording."""
    if key.startswith("hearth/"):
        parts = key.split("/", 2)
        if len(parts) < 3:
            raise RecordingError(f"bad key {key!r}")
        return parts[1], parts[2]
    rec.read_channels()
    homes = rec.homes()
    if len(homes) != 1:
        raise RecordingError(f"{rec.path}: recording spans homes {homes}; give the full key hearth/HOME/{key}")
    return homes[0], key


def owner_agent(rel_key: str):
    """The agent class that publishes ``rel_key``: the key's owner segment if that agent declares
    it, else the one available agent that does."""
    from agents.systems import registry

    def publishes(cls) -> bool:
        return cls.publishes is ANY or any(t.key == rel_key for t in cls.publishes)

    owner = rel_key.split("/", 1)[0]
    if owner in registry.AGENTS:
        cls = registry.agent_class(owner)
        if publishes(cls):
            return cls
    found = []
    for name in sorted(registry.AGENTS):
        try:
            cls = registry.agent_class(name)
        except registry.UnknownAgent:
            continue
        if cls.publishes is not ANY and publishes(cls):
            found.append(cls)
    if len(found) != 1:
        which = ", ".join(c.name for c in found) or "none of the agents in this build"
        raise registry.UnknownAgent(f"which agent publishes {rel_key}? {which}; name it with --agent")
    return found[0]


def compare_replay(path: str | Path, key: str, *, agent: str | None = None, config: Any = None,
                   with_agents: Sequence[str] = (), match: str | None = None, abs_tol: float = 1e-6,
                   rel_tol: float = 1e-6, ignore: Iterable[str] = ("header",), settle_s: float = 1.0) -> CompareReport:
    """Replay ``path`` into a new ``agent`` (default: the key's owner) and diff its output on ``key``.

    ``with_agents`` run live beside it (default configurations), for what a recording cannot
    stand in for: services it queries (``grounding`` for ``dialogue``), or replies matched by
    request ids drawn at random. Their outputs are not replayed either."""
    from agents.systems import registry

    rec = Recording(path)
    home, rel = _resolve_key(rec, key)
    cls = registry.agent_class(agent) if agent else owner_agent(rel)
    name = cls.name
    helpers = [registry.agent_class(n) for n in with_agents]
    if any(h.publishes is ANY for h in helpers):
        raise ValueError("an agent that may publish anything cannot run beside a replay")
    own = [t.key for c in [cls, *helpers] if c.publishes is not ANY for t in c.publishes]
    full = f"hearth/{home}/{rel}"
    recorded = []
    for m in rec.messages(keys=[full]):
        try:
            recorded.append(m.decode())
        except CodecError:
            continue
    starts = [t for t in (rec.start_time,) if t is not None]
    first = next((m.time for m in rec.messages()), 0.0)
    start_s = min(starts[0], first) if starts else first

    async def main(clock):
        bus = MemoryBus(home)
        out = bus.subscribe(full, maxsize=0)
        try:
            async with Runner(bus, clock) as runner:
                await runner.start(cls(bus, clock, config), *(h(bus, clock) for h in helpers))
                stats = await replay(bus, rec, clock=clock, exclude=[full] + [f"hearth/{home}/{k}" for k in own],
                                     origin=start_s)
                await clock.sleep(settle_s)
            got = []
            while (s := out.receive_nowait()) is not None:
                if s.msg is not None:
                    got.append(s.msg)
            return stats, got
        finally:
            await bus.close()

    stats, replayed = run_virtual(main, start_s=start_s)
    report = compare_messages(full, name, recorded, replayed, match=match, abs_tol=abs_tol, rel_tol=rel_tol,
                              ignore=ignore)
    report.replay = stats
    return report
