"""Constraints and feedback: sentences that shape a path instead of naming a goal (seed §7.2.4, §7.1.2).

The seed interprets constraints "the same as instructions" and hands them to the planner as
fields in the A* cost ("Stay away from the TV set"). In running discourse we must tell them
apart; the rule written down here:
  * a negated sentence ("don't go through the kitchen") is an *avoid* constraint;
  * after a goal in the same utterance, a sentence with a constraint verb (stay, keep, avoid,
    remain), a path-shaping DSR (along, via, past) or introduced by "but"/"while" is a *prefer*
    constraint on that goal ("…but stay away from the TV", "…and walk along the wall");
  * so is a movement through/around/across a place right after a goal unless a word orders it
    in time ("…, and go through the dining room" qualifies the goal; "…, then go through the
    hall" is a step of its own);
  * a trailing path PP with no verb of its own ("go to the kitchen via the hallway") is one too,
    and a trailing goal PP after a path-shaping sentence is its goal ("walk along the wall to the
    kitchen" = go to the kitchen, along the wall);
  * a constraint with no goal in its utterance alters the last instruction, which is re-issued;
  * a goal's place constraint may settle which object the goal means (``settle_by_constraints``);
  * a verbless amount/direction phrase ("a little more to the left") is a field alteration of
    the last instruction (Fig. 7.3: shift the field), again re-issued.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace as replace_reading

from msgspec.structs import replace

from bus_schemas.dialogue import Constraint, Instruction
from dialogue import lexicon as lx
from dialogue.chart_parser import noun_phrases
from dialogue.grounding import LOW_EPS, MULTIPLE, TIE_RATIO, ground_np
from dialogue.kb import ROBOT, KnowledgeBase
from dialogue.naive_bayes import NaiveBayesModel
from dialogue.pos_tagger import Token
from dialogue.semantics import Reading, reinterpret

OBJECT_COMMANDS = frozenset({"object_action", "object_movement", "object_retrieval"})

CONSTRAINT_VERBS = frozenset({"stay", "keep", "avoid", "remain"})
PATH_SHAPING = frozenset({"along", "via", "past"})
# A movement through or around a place, right after a goal and not ordered after it in time
# ("take the milk to the table, and go through the dining room"), is how to reach that goal.
LATE_PATH = frozenset({"through", "around", "across"})
SEQUENCERS = frozenset({"then", "after", "afterwards", "next", "later", "finally", "first", "once", "before"})
INTRODUCERS = frozenset({"but", "while", "though", "although"})
_PATH_DSR = {"through": "through", "thru": "through", "via": "via", "by way of": "via", "along": "along",
             "past": "past", "across": "across", "around": "around"}
_DIRECTIONS = {"left": "left_of", "right": "right_of", "closer": "near", "nearer": "near", "forward": "in_front_of",
               "forwards": "in_front_of", "ahead": "in_front_of", "back": "behind", "backward": "behind",
               "backwards": "behind", "away": "away_from", "further": "away_from", "farther": "away_from"}


def reading_instruction(r: Reading, text: str, constraints: Sequence[Constraint] = ()) -> Instruction:
    return Instruction(command=r.command, dsr=r.dsr, ssr=r.ssr, figure=r.figure, reference=r.reference,
                       constraints=tuple(r.constraints) + tuple(constraints), probability=round(r.probability, 4),
                       action=r.action, recipient=r.recipient, text=text)


def _surface(r: Reading, toks: Sequence[Token], utterance: str) -> str:
    s = r.sentence
    return utterance[toks[s.start].start:toks[s.end - 1].end]


def _negated(r: Reading, toks: Sequence[Token]) -> bool:
    k = r.sentence.start - 1
    for _ in range(3):
        if k < 0:
            return False
        t = toks[k]
        if t.tags[0] == "NEG":
            return True
        if t.tags[0] not in ("FIL",):
            return False
        k -= 1
    return False


def _sequenced(r: Reading, toks: Sequence[Token], prev_end: int) -> bool:
    """Whether a word between the previous goal and this sentence orders them in time ("…, then
    go through the hall", "and after that"): then it is a step of its own, not the goal's path."""
    return any(toks[k].text in SEQUENCERS for k in range(prev_end, r.sentence.start))


def _introduced(r: Reading, toks: Sequence[Token]) -> bool:
    return any(toks[k].text in INTRODUCERS for k in range(max(0, r.sentence.start - 3), r.sentence.start))


def _keep_clear(r: Reading, toks: Sequence[Token]) -> bool:
    """"keep clear of the chair": an avoid constraint on being near it."""
    p = r.sentence.root_prep
    return p is not None and toks[p].text == "clear of"


def constraint_from(r: Reading, *, avoid: bool) -> Constraint:
    """The constraint a sentence states; avoiding "away from" X is avoiding being near X."""
    c = as_constraint(r, avoid=avoid)
    if avoid and c.ssr == "away_from":
        c = replace(c, ssr="near")
    return c


def as_constraint(r: Reading, *, avoid: bool) -> Constraint:
    dsr = None if r.dsr in (None, "to") else r.dsr
    return Constraint(polarity="avoid" if avoid else "prefer", dsr=dsr, ssr=r.ssr, reference=r.reference)


def _trailing_path(r: Reading, toks: Sequence[Token]) -> Constraint | None:
    """"go to the kitchen via the hallway": a path PP right after the sentence."""
    ctx = r.context
    j = r.sentence.end
    if ctx is None or j >= len(toks) - 1 or toks[j].text not in _PATH_DSR:
        return None
    spans = [(e, nps) for (a, e), nps in noun_phrases(ctx.tags).items() if a == j + 1]
    if not spans:
        return None
    end, nps = max(spans, key=lambda x: x[0])
    g = ground_np(nps[0], ctx)
    if g.flags or (not g.ids and g.kind != "wall"):
        return None
    return Constraint(polarity="prefer", dsr=_PATH_DSR[toks[j].text], reference=g.ids)


_GOAL_PREPS = {"to": "at", "into": "in", "toward": "at", "towards": "at"}


def _trailing_goal(r: Reading, toks: Sequence[Token], utterance: str, loose: Sequence[Constraint]
                   ) -> Instruction | None:
    """"walk along the wall to the kitchen": a path-shaping sentence followed by a goal PP with
    no verb of its own is the goal, shaped by the path ("walk to the kitchen along the wall")."""
    ctx = r.context
    j = r.sentence.end
    if (ctx is None or r.command != "robot_movement" or r.dsr not in PATH_SHAPING or j >= len(toks) - 1
            or toks[j].text not in _GOAL_PREPS):
        return None
    spans = [(e, nps) for (a, e), nps in noun_phrases(ctx.tags).items() if a == j + 1]
    if not spans:
        return None
    end, nps = max(spans, key=lambda x: x[0])
    g = ground_np(nps[0], ctx)
    if g.flags or len(g.ids) != 1 or g.anaphor is not None:
        return None
    c = as_constraint(r, avoid=False)
    text = utterance[toks[r.sentence.start].start:toks[end - 1].end]
    return Instruction(command="robot_movement", dsr="to", ssr=_GOAL_PREPS[toks[j].text], reference=g.ids,
                       constraints=(*loose, c), probability=round(r.probability, 4), text=text)


def assemble(readings: Sequence[Reading], seg_tokens: Sequence[Sequence[Token]], utterance: str,
             kb: KnowledgeBase, last: Sequence[Instruction]
             ) -> tuple[list[Instruction], list[Reading], list[Constraint], list[int]]:
    """Turn readings into goal instructions with their constraints attached.

    Returns the goals, the readings behind them, constraints no goal of this run took (the
    caller attaches those to the last instruction, re-issuing it), and per goal the token index
    where its last constraint ends (so a question about a goal resumes after its constraints:
    "Grab the medicine but go inside my room" — "which medicine?" — must not re-read "go inside
    my room" as an instruction of its own).
    """
    goals: list[Instruction] = []
    kept: list[Reading] = []
    loose: list[Constraint] = []
    ends: list[int] = []
    for r, toks in zip(readings, seg_tokens):
        verb = r.observation.verb if r.observation else ""
        if goals and verb in ("need", "want") and r.resolved and r.figure == goals[-1].figure:
            continue  # "fetch me the knife, I need it for the bread": a reason, not a second request
        neg = _negated(r, toks)
        after_goal = bool(goals)
        shaping = verb in CONSTRAINT_VERBS or r.dsr in PATH_SHAPING or _introduced(r, toks) \
            or (after_goal and r.command == "robot_movement" and r.dsr in LATE_PATH
                and not _sequenced(r, toks, ends[-1]))
        goal = _trailing_goal(r, toks, utterance, loose) if not neg and not _introduced(r, toks) else None
        if goal is not None:
            goals.append(goal)
            kept.append(r)
            ends.append(r.sentence.end)
            loose = []
            continue
        if neg or verb == "avoid" or (after_goal and shaping) or (not after_goal and r.dsr == "along" and last):
            avoid = neg or verb == "avoid" or _keep_clear(r, toks)
            if goals and r.flags == {MULTIPLE} and r.pending_slot is not None:
                # "…but keep clear of the chair" with four chairs: ask which, then attach it to the goal
                kept[-1] = replace_reading(r, constraint_of=kept[-1], avoid=avoid)
                ends[-1] = r.sentence.end
                continue
            c = constraint_from(r, avoid=avoid)
            if goals:
                goals[-1] = replace(goals[-1], constraints=goals[-1].constraints + (c,))
                ends[-1] = r.sentence.end
            else:
                loose.append(c)
            continue
        extra = _trailing_path(r, toks)
        ins = reading_instruction(r, _surface(r, toks, utterance), [extra] if extra else [])
        if loose:
            ins = replace(ins, constraints=ins.constraints + tuple(loose))
            loose = []
        for fig in referent_order(r.figures, kb) if r.figures else (ins.figure,):
            goals.append(replace(ins, figure=fig))  # a plural figure: one instruction per referent
            kept.append(r)
            ends.append(r.sentence.end)
    drop = _carried_groups(kept)
    return ([g for i, g in enumerate(goals) if i not in drop], [r for i, r in enumerate(kept) if i not in drop],
            loose, [e for i, e in enumerate(ends) if i not in drop])


def _carried_groups(kept: Sequence[Reading]) -> set[int]:
    """"Pick up both cups and put them on the desk": one hand carries one cup, so each cup is a
    movement of its own; the group's pick-ups are part of those movements, not steps before."""
    drop = set()
    for i, r in enumerate(kept):
        if len(r.figures) > 1 and r.action == "pick_up" and any(
                set(q.figures) == set(r.figures) and q.command in ("object_movement", "object_retrieval")
                for q in kept[i + 1:]):
            drop.add(i)
    return drop


def referent_order(ids: Sequence[str], kb: KnowledgeBase) -> list[str]:
    """The referents of a plural figure in the order the robot fetches them: nearest first, so
    no trip passes an object it will come back for."""
    near = kb.relation_scores("near", list(ids), [ROBOT])
    return sorted(ids, key=lambda i: -float(near.get(i, 0.0)))


_PLACE_SSRS = frozenset({"in", "at", "near"})


def settle_by_constraints(r: Reading, ins: Instruction, kb: KnowledgeBase, model: NaiveBayesModel
                          ) -> tuple[Reading, Instruction] | None:
    """An ambiguous figure that the goal's own place constraints single out (beyond the seed).

    "Grab the medicine but go inside my room": the constraint says where the robot will be, so
    it is the local context the figure is grounded in — the medicine in my room (only M1), as
    "go into my room and pick up the medicine" would. An *avoid* constraint ("…but don't go into
    the bathroom") rules its place out. Only constraints that place the robot (``in``/``at``/
    ``near`` with no path relation) count, only for the figure NP of an object command, and only
    when they leave a clear winner (Table 7.5's Multiple Ground test); else the robot still asks.
    """
    if r.flags != {MULTIPLE} or r.command not in OBJECT_COMMANDS or r.context is None:
        return None
    fig_slot = 1 if r.command == "object_retrieval" and len(r.grounds) == 2 and r.sentence.root_prep is None else 0
    if r.pending_slot != fig_slot:
        return None
    places = [c for c in ins.constraints if c not in r.constraints and c.reference
              and c.ssr in _PLACE_SSRS and c.dsr in (None, "to")]
    if not places:
        return None
    g = r.grounds[fig_slot]
    scores = {c: 1.0 for c in g.candidates}
    for c in places:
        got = kb.relation_scores(c.ssr, list(scores), list(c.reference))
        for cand in scores:
            v = float(got.get(cand, 0.0))
            scores[cand] *= v if c.polarity == "prefer" else 1.0 - v
    ranked = sorted(scores.items(), key=lambda kv: -kv[1])
    best = ranked[0][1] if ranked else 0.0
    if best < LOW_EPS or (len(ranked) > 1 and ranked[1][1] >= TIE_RATIO * best):
        return None
    fixed = reinterpret(r, fig_slot, ranked[0][0], r.context, model)
    if not fixed.valid:
        return None
    extra = [c for c in ins.constraints if c not in r.constraints]
    return fixed, reading_instruction(fixed, ins.text, extra)


def feedback_alteration(toks: Sequence[Token], last: Sequence[Instruction]) -> Instruction | None:
    """"a little more to the left" → the last instruction with a field alteration (Fig. 7.3)."""
    words = [t.text for t in toks]
    amount = next((t.amount for t in toks if t.amount is not None), None)
    direction = next((_DIRECTIONS[w] for w in reversed(words) if w in _DIRECTIONS), None)
    if direction is None or (amount is None and len(words) > 4) or (words and words[0] in lx.DETERMINERS):
        return None  # "the left one" names a thing; feedback is a bare amount/direction phrase
    amt = amount if amount is not None else 1.0
    text = " ".join(words)
    if last:
        return replace(last[-1], alteration=direction, alteration_amount=amt, text=text)
    return Instruction(command="robot_movement", dsr="to", ssr=direction, alteration=direction,
                       alteration_amount=amt, text=text)
