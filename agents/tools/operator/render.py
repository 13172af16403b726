"""Operator results for people (plain text) and for programs (one JSON document each)."""
from __future__ import annotations

from bus_schemas import database as DB
from bus_schemas import grounding as G
from agents.tools.operator.client import AgentInfo, PressOutcome, SayOutcome
from agents.tools.operator.show import _num, instruction_text, message_text, relative_key, to_json


# -- say -------------------------------------------------------------------------------------------
def say_text(out: SayOutcome) -> str:
    i = out.interpretation
    lines = [f"you: {out.utterance}"]
    lines += [f"  understood: {instruction_text(ins)}" for ins in i.instructions]
    answers = [r for r in out.replies if r.kind != "report"]
    if not answers and i.reply:
        answers = [None]
    for r in answers:
        text = i.reply if r is None else r.text
        kind = "question" if (r is None and i.clarification is not None) or (r is not None and r.kind == "question") \
            else "reply"
        lines.append(f"robot{' (question)' if kind == 'question' else ''}: {text}")
    if i.clarification is not None and i.clarification.candidates:
        lines.append(f"  candidates: {', '.join(i.clarification.candidates)}")
    for t in out.tasks:
        lines.append(f"  task {t.index}: {t.status}" + (f" ({t.reason})" if t.reason else ""))
    lines += [f"robot: {r.text}" for r in out.replies if r.kind == "report"]
    if out.turn is not None and out.turn.status != "answered":  # an answer alone is shown above
        lines.append(f"  turn: {out.turn.status}" + (f" ({out.turn.reason})" if out.turn.reason else ""))
    if not out.complete:
        lines.append("  (stopped following before the turn ended)")
    return "\n".join(lines) + "\n"


def say_json(out: SayOutcome) -> dict:
    return {"utterance": out.utterance, "turn_id": out.turn_id, "interpretation": to_json(out.interpretation),
            "replies": [to_json(r) for r in out.replies], "tasks": [to_json(t) for t in out.tasks],
            "complete": out.complete, "turn": None if out.turn is None else to_json(out.turn)}


# -- press -----------------------------------------------------------------------------------------
def press_text(out: PressOutcome, home: str) -> str:
    lines = [f"pressed {out.button}"]
    if not out.reactions:
        lines.append("  no reaction from the coach within the wait")
    for s in out.reactions:
        msg = s.msg
        name = type(msg).__name__ if msg is not None else "?"
        lines.append(f"  {relative_key(s.key, home)} {name}: {message_text(msg) if msg is not None else ''}".rstrip())
    return "\n".join(lines) + "\n"


def press_json(out: PressOutcome, home: str) -> dict:
    return {"button": out.button, "reactions": [
        {"key": relative_key(s.key, home), "type": type(s.msg).__name__ if s.msg is not None else None,
         "msg": to_json(s.msg) if s.msg is not None else None} for s in out.reactions]}


# -- agents ----------------------------------------------------------------------------------------
def agents_text(agents: list[AgentInfo], home: str) -> str:
    lines = [f"{len(agents)} agent{'s' if len(agents) != 1 else ''} alive in home {home!r}"]
    for a in agents:
        lines.append(f"{a.name}" + ("" if a.known else "  (not in this build; keys by owner segment)"))
        for label, keys in (("publishes", a.publishes), ("listens", a.listens), ("serves", a.serves)):
            if keys:
                lines.append(f"  {label + ':':<11}{', '.join(keys)}")
        lines.append(f"  {'status:':<11}{status_text(a.status)}")
    return "\n".join(lines) + "\n"


def status_text(st) -> str:
    """One line of an agent's system/status report."""
    if st is None:
        return "no report (it does not publish system/status, or none arrived in time)"
    text = (f"handled {st.handled}, queued {st.queued}, lag {st.lag_s:.1f} s, handler errors {st.handler_errors}, "
            f"decode errors {st.decode_errors}, restarts {st.restarts}")
    if st.drops:
        text += "; dropped " + ", ".join(f"{n} {what}" for what, n in sorted(st.drops.items()))
    return text


def status_json(st) -> dict | None:
    if st is None:
        return None
    return {"alive": st.alive, "handled": st.handled, "queued": st.queued, "lag_s": st.lag_s,
            "handler_errors": st.handler_errors, "decode_errors": st.decode_errors, "restarts": st.restarts,
            "drops": dict(st.drops)}


def agents_json(agents: list[AgentInfo], home: str) -> dict:
    return {"home": home, "agents": [{"name": a.name, "publishes": list(a.publishes), "listens": list(a.listens),
                                      "serves": list(a.serves), "known": a.known,
                                      "status": status_json(a.status)} for a in agents]}


# -- history ---------------------------------------------------------------------------------------
def _m(v, unit: str = "") -> str:
    return "-" if v is None else (_num(v) if isinstance(v, float) else str(v)) + unit


def measures_lines(s: DB.SessionMeasures, indent: str = "  ") -> list[str]:
    dur = "-" if s.duration_s is None else f"{s.duration_s / 60:.1f} min"
    return [
        f"{indent}session {s.index}: {s.started_at} ({dur}"
        + (", did not end normally" if s.ended_at is None else "") + ")",
        f"{indent}  condition {_m(s.condition)}, games {', '.join(s.games) or '-'}",
        f"{indent}  exercises {s.total_exercises} (given {s.exercises_given}, completed {s.exercises_completed}, "
        f"failed {s.failures}), prompts {s.prompts}, feedback {_m(s.feedback_pct, '%')}",
        f"{indent}  workout {_m(s.workout_mean_completion_s, ' s')} to complete; sequences {s.sequences}/"
        f"{s.sequence_pairs} pairs; memory best {_m(s.memory_max)}, {s.memory_correct}/{s.memory_attempts} correct",
        f"{indent}  breaks taken {s.breaks_taken} of {s.breaks_offered} offered"
        + (f"; next session {s.next_session}" if s.next_session else ""),
    ]


def history_text(h: DB.HistoryResult, sessions: DB.ProgressResult | None = None) -> str:
    if not h.known:
        return f"{h.user}: no sessions recorded\n"
    lines = [f"{h.user}: {h.sessions_count} session{'s' if h.sessions_count != 1 else ''}, "
             f"last on {h.last_session_date or '-'}"]
    if h.games_played:
        lines.append("games played: " + ", ".join(f"{g} {n}x" for g, n in sorted(h.games_played.items())))
    if h.high_scores:
        lines.append("high scores: " + ", ".join(f"{g} {v}" for g, v in sorted(h.high_scores.items())))
    if h.next_session:
        lines.append(f"next session: {h.next_session}")
    if sessions is not None and sessions.sessions:
        lines.append("sessions:")
        for s in sessions.sessions:
            lines += measures_lines(s)
    elif h.last_session is not None:
        lines.append("last session:")
        lines += measures_lines(h.last_session)
    return "\n".join(lines) + "\n"


def history_json(h: DB.HistoryResult, sessions: DB.ProgressResult | None = None) -> dict:
    doc = to_json(h)
    if sessions is not None:
        doc["sessions"] = [to_json(s) for s in sessions.sessions]
    return doc


def ground_text(r: G.GroundReply) -> str:
    """One line per candidate, best first: id, name, score and each relation's field value."""
    if r.error:
        return ""
    head = f"{r.text!r} in map {r.map_name}: " + (f"names {r.best}" if r.best else "names no one thing")
    head += f" ({', '.join(r.flags)})" if r.flags else ""
    lines = [head]
    for c in r.candidates:
        fields = ", ".join(f"{f.ssr}({'+'.join(f.reference)}) {f.value:.3g}" for f in c.fields)
        lines.append(f"  {c.id:<14} {c.name:<18} {c.score:.3g}" + (f"   {fields}" if fields else ""))
    return "\n".join(lines) + "\n"
