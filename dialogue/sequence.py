"""Probabilistic extraction of instruction sequences (seed §9.1.1, Table 9.2; seed-spatial §9).

Per tag array: scan word indices left to right; at each index test every S of maximum length,
keep the valid one of highest probability, skip the words it covers; else move on ("Invalid S").
Each tag array carries its own recent-references list, updated by the sentences it accepts
(§9.1.2).

THE RANKING RULE (ours; the most important one): at each index, readings are ranked by what the
world allows *before* any probability decides.
0. A reading the current state makes impossible loses to every possible one, valid or pending:
   a put-down or release of an object the robot will not be holding (``possible``; the held
   object is tracked through the utterance), a pick-up of furniture, a move of a room or a person
   (Parameter Type, explained by ``dialogue.explain`` when nothing else is left). Only when no
   possible reading exists does an impossible valid one stand (the executor then reports it).
   The figure of put/place/set/leave is the held object unless the words name another: a head
   noun that can be the held object picks it out, so its PP is no restriction but the
   destination ("place the mug next to the sink", mug in hand: the mug goes to a sink — which
   one is asked — never "put down [the mug next to the sink]" where the robot stands).
1. Among possible readings, one with fewer loose PPs (below) wins, even over a valid one when
   the tighter reading is only pending on a Multiple Ground (it asks which destination).
2. Then valid before pending, then the seed's flags and probability.

Two choices of ours inside that scan, both so that no decision rests on comparing the confidences
of readings with different observations (each is its own normalised posterior, and two confident
ones differ by noise):
* Step 3, among the valid parses at one index, a parse with fewer *loose* PPs wins before the
  probabilities are compared: a PP attached to an NP whose head is a pronoun or already picks out
  one entity restricts nothing ("put [the remote next to the tv]", one remote), so it is where
  the thing should go ("put [the remote] next to [the tv]"). Only parses with as many loose PPs
  can tie (§18.7). Where the head is ambiguous the PP may be what identifies it, and the seed's
  rule (flags, then probability) decides alone.
* Anaphors (§9.1.2, greedy, most recent first) try last what the rest of the utterance names with
  a full noun phrase: in "pick it up and put it between the cereal and the milk" the milk, just
  mentioned, is not "it" (Table 10.3: both are the bottle). The seed's own Fig. 9.1 has this
  within a sentence ("toss it in the sink": the sink is not a candidate); we extend it to the
  utterance, by a second pass over a tag array when its first pass resolved an anaphor to such
  an id.

Step 5, ranking the tag arrays' candidates (``Candidate.score``, compared lexicographically):
1. the most sentences to act on or ask about (the seed: "instruction sequences of greater length
   are favored"; only equal lengths are compared further);
2. then the most instruction content accounted for: the tokens inside accepted sentences, not
   counting words the lexicon lets stand as fillers (``content``: "please", "can", "that"...),
   which §9.1.1 exists to skip. Tokens no candidate parses (chatter, "thank you") count for none;
   so this is the same as ranking by how many tokens that a competing reading parses into an
   instruction this one leaves unparsed. "Put it back" with "back" as a particle beats "put it"
   with "back" read as a verb that starts no S; "put the book on top of the coffee table"
   (ambiguous: ask) beats "book on top of the coffee table" (valid, but "put the" dropped);
   a sentence pending on a No or Low Probable Ground accounts for no words, since they describe
   nothing we know: "go stand by the coffee table" is "stand by the coffee table" ("go" left
   over), not "go to [stand by the coffee table]" with "stand" a noun;
   then the most explained (impossible) sentences — after content, so that by rule 0 an
   impossible reading of words loses to a possible reading of the same words: "bring me the
   book on the side table" is one retrieval, not "bring me" (can't carry you) + "book on …";
3. then the most valid sentences: a pending one (below) is our addition, kept so the robot can ask;
   in the seed only valid sentences form candidates, so where another tag array reads the same
   words validly ("the main/N area" = the hallway, not an unknown "main/A area"), that one wins;
4. then the highest product of the sentences' probabilities, as the seed says.
Expert choice for 2 (the seed ranks equal-length candidates by probability alone): its tag arrays
differ only where the lexicon disagrees with the default tags, so a reading that loses words does
so because a tag made them unparseable, not because they were chatter; ranking that by
probability made the choice hinge on third-decimal posterior differences (0.624 vs 0.618 for
"put it back") that any change of the training data or of its smoothing flips.

Beyond the seed (its ch. 11 names this the main cause of failure): each accepted sentence moves
the robot's *expected* room, and later sentences ground against it ("go to the bathroom and pick
up the medicine" → the bathroom's medicine). A sentence whose only problem is an ambiguity the
user can settle (Multiple Ground, or an unknown place with a known verb) is kept as *pending*, so
the dialogue can ask instead of silently dropping it. A sentence whose only fault is an
immovable figure ("put the kitchen on the table") is kept as *explained*, so the robot can say why
it cannot (``dialogue.explain``); explained sentences rank below any to act on or ask about.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from dialogue.anaphora import RecentReferences
from dialogue.chart_parser import parse
from dialogue.explain import explanation
from dialogue.grounding import LOW_PROBABLE, MULTIPLE, NO_GROUND, GroundingContext
from dialogue.kb import ROBOT, KnowledgeBase
from dialogue.naive_bayes import NaiveBayesModel
from dialogue.pos_tagger import Token, tag_assignments
from dialogue.semantics import FETCH_VERBS, TAKE_VERBS, Reading, evaluate, lemma

MIN_CLARIFY_COMMAND_P = 0.5  # a pending No/Low Probable Ground needs a command inferred this surely
_GROUND_RANK = {"": 0, MULTIPLE: 1, NO_GROUND: 2, LOW_PROBABLE: 3}  # how badly a reading's words ground
_GROUND_FLAGS = frozenset(_GROUND_RANK) - {""}
TIE_TOLERANCE = 0.01  # parses within 1 % of each other are "equally likely" (§7.5.2; seed-spatial §18.7)


@dataclass(frozen=True, slots=True)
class Step:
    """One column of Table 9.2: what happened at a word index."""

    index: int
    outcome: str  # "no_s" | "valid" | "pending" | "explain" | "invalid" | "skip"
    length: int = 0


@dataclass
class Candidate:
    """The instruction sequence one tag array yields."""

    tags: tuple[str, ...]
    readings: list[Reading] = field(default_factory=list)
    refs: RecentReferences = field(default_factory=RecentReferences)
    steps: list[Step] = field(default_factory=list)
    final_room: str | None = None
    final_held: str | None = None
    covered: int = 0  # instruction-content tokens inside the accepted sentences (see ``content``)

    @property
    def score(self) -> tuple[int, int, int, int, float]:
        """Most sentences to act on or ask about, then the most instruction content accounted
        for, then most explained ones, then the most valid sentences, then the most probable
        (the module docstring says why)."""
        p = 1.0
        n = 0
        for r in self.readings:
            if not r.explanation:
                p *= r.probability
                n += 1
        return (n, self.covered, len(self.readings) - n, sum(r.valid for r in self.readings), p)


@dataclass
class SequenceContext:
    kb: KnowledgeBase
    model: NaiveBayesModel
    refs: RecentReferences
    utterance: int
    robot_room: str | None
    previous_room: str | None = None
    origins: dict[str, str] = field(default_factory=dict)
    focus: tuple[str, ...] = ()
    held: str | None = None  # what the robot will hold when this utterance starts
    held_known: bool = False
    exhaustive: bool = False  # benchmark baseline: no chart memo, every S at every index evaluated
    sent_room: str | None = None  # where earlier instructions sent the robot (``grounding._local_context``)


def _room_after(r: Reading, kb: KnowledgeBase, room: str | None) -> str | None:
    """Where the robot will be once this instruction is done (its future local context)."""
    if r.command in ("robot_movement", "object_movement", "object_retrieval") and r.reference:
        if r.ssr in ("out", "away_from") or r.dsr in ("through", "past", "via", "around", "along", "across"):
            return room if r.ssr != "out" else None
        target = r.reference[0]
        if target == ROBOT:
            return room
        try:
            info = kb.entity(target)
        except KeyError:
            return room
        return target if info.kind == "room" else info.room
    if r.command == "object_action" and r.figure != ROBOT:
        try:
            return kb.entity(r.figure).room or room
        except KeyError:
            return room
    return room


def content(token: Token) -> bool:
    """Whether a token is instruction content: not a word the lexicon lets stand as a filler,
    politeness or non-spatial word ("please", "can", "that", "over"), which §9.1.1 skips."""
    return "FIL" not in token.tags


def _clarifiable(r: Reading, model: NaiveBayesModel) -> bool:
    if r.flags == {MULTIPLE}:  # askable when the ambiguous NP has candidates to offer
        return r.pending_slot is not None and len(r.grounds[r.pending_slot].candidates) > 1
    return (r.flags in ({NO_GROUND}, {LOW_PROBABLE}) and r.observation is not None and model.known_verb(r.observation.verb)
            and r.inference.p_command >= MIN_CLARIFY_COMMAND_P and len(r.grounds) > 0)


def extract_segment(tokens: Sequence[Token], ctx: SequenceContext) -> Candidate:
    """Steps 1–5 of §9.1.1 over one segment of the utterance."""
    best: Candidate | None = None
    memo: dict = {}  # NP groundings, shared by the tag arrays (keys include the tags they read)
    for tags in tag_assignments(tokens):
        cand = _run(tokens, tags, ctx, memo)
        named = _named(cand.readings)
        if any(_resolved_ids(r) & _later(named, r.sentence.start) for r in cand.readings):
            cand = _run(tokens, tags, ctx, memo, named)  # an anaphor took what the utterance names later
        if best is None or cand.score > best.score:
            best = cand
    assert best is not None
    return best


def _resolved_ids(r: Reading) -> set[str]:
    return {gid for k in r.resolved for gid in r.grounds[k].ids}


def _named(readings: Sequence[Reading]) -> list[tuple[int, frozenset[str]]]:
    """Per accepted sentence, where it starts and what it names with full noun phrases."""
    return [(r.sentence.start, frozenset(set(r.mentioned) - _resolved_ids(r))) for r in readings]


def _later(named: Sequence[tuple[int, frozenset[str]]], index: int) -> frozenset[str]:
    return frozenset().union(*(ids for start, ids in named if start >= index))


def _run(tokens: Sequence[Token], tags: tuple[str, ...], ctx: SequenceContext, memo: dict,
         named: Sequence[tuple[int, frozenset[str]]] = ()) -> Candidate:
    chart = parse.__wrapped__(tags) if ctx.exhaustive else parse(tags)
    cand = Candidate(tags, refs=ctx.refs, final_room=ctx.robot_room)
    room = ctx.robot_room
    held, held_known = ctx.held, ctx.held_known
    i = 0
    while i < chart.n:
        sents = chart.sentences[i]
        if not sents:
            cand.steps.append(Step(i, "no_s"))
            i += 1
            continue
        longest = sents[0].length
        gctx = GroundingContext(ctx.kb, tokens, tags, cand.refs, ctx.utterance, room, ctx.focus, memo=memo,
                                sent_room=ctx.sent_room,
                                held=held, held_known=held_known)
        later = _later(named, i)
        if ctx.exhaustive:
            gctx.memo = {}
            every = [evaluate(s, gctx, ctx.model, previous_room=ctx.previous_room, origins=ctx.origins,
                              named_later=later) for s in sents]
            readings = [r for r in every if r.sentence.length == longest]
        else:
            readings = [evaluate(s, gctx, ctx.model, previous_room=ctx.previous_room, origins=ctx.origins,
                                 named_later=later) for s in sents if s.length == longest]
        holding = held if held_known else ctx.kb.holding()
        possible_valid = [r for r in readings if r.valid and possible(r, holding)]
        pending = [r for r in readings if not r.valid and _clarifiable(r, ctx.model) and possible(r, holding)]
        valid = possible_valid or ([] if pending else [r for r in readings if r.valid])
        if valid and pending and min(r.loose for r in valid) > min(r.loose for r in pending) \
                and any(r.flags == {MULTIPLE} for r in pending) and not _taking_verb(tokens, i):
            valid = []  # "place [the mug next to the sink]" (held mug): the PP is the destination; ask which sink
        if valid:
            chosen = max(valid, key=lambda r: (-r.loose, r.probability))
            outcome = "valid"
            if any(_meaning(r) != _meaning(chosen) and r.loose == chosen.loose
                   and r.probability >= (1 - TIE_TOLERANCE) * chosen.probability for r in valid):
                chosen = replace(chosen, tied=True)  # equally likely parses: ask before acting
        elif (explained := _explained(readings, pending, ctx)) is not None:
            chosen = explained
            outcome = "explain"
        elif pending:
            # An ambiguous reading beats one whose description fails (Multiple < No < Low Probable).
            chosen = min(pending, key=lambda r: (_GROUND_RANK[next(iter(r.flags))], -r.probability))
            outcome = "pending"
        else:
            cand.steps.append(Step(i, "invalid", longest))
            i += 1
            continue
        cand.readings.append(chosen)
        if outcome != "pending" or chosen.flags == {MULTIPLE}:  # words that ground nothing account for nothing
            cand.covered += sum(1 for k in range(chosen.sentence.start, chosen.sentence.end) if content(tokens[k]))
        cand.steps.append(Step(i, outcome, chosen.sentence.length))
        cand.steps.extend(Step(k, "skip") for k in range(i + 1, chosen.sentence.end))
        cand.refs = cand.refs.add(ctx.utterance, chosen.mentioned)
        if len(chosen.figures) > 1:
            cand.refs = cand.refs.with_group(ctx.utterance, chosen.figures)
        if not chosen.explanation:  # an impossible request moves nothing
            room = _room_after(chosen, ctx.kb, room)
        if chosen.valid:
            held, held_known = _held_after(chosen, held if held_known else ctx.kb.holding()), True
        i = chosen.sentence.end
    cand.final_room = room
    cand.final_held = held if held_known else ctx.kb.holding()
    return cand


def _explained(readings: Sequence[Reading], pending: Sequence[Reading], ctx: SequenceContext) -> Reading | None:
    """The reading whose figure cannot be moved (``dialogue.explain``), unless a Multiple Ground
    question is open — then asking is still the better move. Among several, the one whose words
    ground best (as for pending readings: grounded, then ambiguous, then no / low probable
    ground), then the most probable: "put [the kitchen] on [the table]" (the room cannot be
    moved), not "put [the kitchen on the table]" (down), whose NP describes nothing."""
    if any(r.flags == {MULTIPLE} for r in pending):
        return None
    best: Reading | None = None
    best_key: tuple[int, float] | None = None
    for r in readings:
        if r.observation is None or not ctx.model.known_verb(r.observation.verb):
            continue
        key = (_GROUND_RANK[max(r.flags & _GROUND_FLAGS, key=_GROUND_RANK.get, default="")], -r.probability)
        if best_key is not None and key >= best_key:
            continue
        text = explanation(r, ctx.kb)
        if text:
            best, best_key = replace(r, explanation=text), key
    return best


def possible(r: Reading, holding: str | None) -> bool:
    """Whether the world allows the reading at all (rule 0 of step 3, module docstring): a
    put-down or release of an object the robot will not be holding is not, nor a taking of an
    object to where it already is ("grab the remote that's on the armchair" is no movement onto
    the armchair: the PP says which remote)."""
    if r.command == "object_action" and r.action in ("put_down", "release") and r.figure != ROBOT:
        return r.figure == holding
    if r.command == "object_movement" and r.figure not in (ROBOT, holding) and len(r.reference) == 1 \
            and r.ssr in ("on", "in", "at", "near", None) and r.context is not None and not r.explanation \
            and r.observation is not None and r.observation.verb in TAKE_VERBS | FETCH_VERBS:
        try:
            info = r.context.kb.entity(r.figure)
        except KeyError:
            return True
        return info.on != r.reference[0] and not (r.ssr == "in" and info.room == r.reference[0] and info.on is None)
    return True


def _taking_verb(tokens: Sequence[Token], i: int) -> bool:
    """A verb of taking ("grab", "take", "get", "bring"): its PP says where the object is."""
    return lemma(tokens[i].text) in TAKE_VERBS | FETCH_VERBS


def _meaning(r: Reading) -> tuple:
    return (r.command, r.dsr, r.ssr, r.figure, r.reference)


def _held_after(r: Reading, held: str | None) -> str | None:
    """What the gripper will hold after this instruction (future context, like the room)."""
    if r.command == "object_action":
        return r.figure if r.action in ("pick_up", "grasp") else None
    if r.command in ("object_movement", "object_retrieval"):
        return None
    return held
