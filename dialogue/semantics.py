"""From one parsed sentence to a validated reading (seed §7.2.3, §7.5.2, §9.1.1 step 3, §9.1.2).

Ground the NP parameters, build the five observations, run the Naive Bayes cascade, map the NPs
to roles for the inferred command and validate them (Table 7.5 Parameter Count / Type). Anaphors
are resolved greedily: each recent-reference candidate (most recent first) is tried until the
command semantics validate (Fig. 9.1: "toss it in the sink" rejects the kitchen, takes the cup).

A destination named by a part of a landmark keeps the landmark as reference: a side ("the left
side of the desk") gives its relation unless "on" already says the thing rests on it; the middle
or centre of a piece of furniture ("in the middle of the table") is ``on`` it for a thing put
there. A clarification answer "both" / "all of them" re-reads the sentence with the NP grounded
to every candidate (``reinterpret_group``): one instruction per referent.
"""
from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from bus_schemas.dialogue import Constraint
from dialogue.grammar import NP, Sentence
from dialogue.grounding import (LOW_PROBABLE, MULTIPLE, NO_GROUND, PARAM_COUNT, PARAM_TYPE, Ground,
                                GroundingContext, choose_part, ground_nbar, ground_np, prefer_context, restrict)
from dialogue.kb import ROBOT
from dialogue.lexicon import PREPOSITION_VARIANTS, gerund_stem
from dialogue.naive_bayes import NONE, Inference, Label, NaiveBayesModel, Observation

COMMANDS = {"RM": "robot_movement", "RO": "robot_orientation", "OM": "object_movement",
            "OR": "object_retrieval", "AO": "object_action"}
MAX_ANAPHOR_TRIES = 16
_GRASP_VERBS = {"grasp", "grip", "hold"}
# Verbs of taking: with a source ("off the sideboard", "from the dresser", "out of the bookcase")
# they are a pick-up from there, not a movement away from it (``_taking``).
TAKE_VERBS = frozenset({"take", "grab", "get", "remove", "lift", "pick", "collect", "retrieve", "snatch"})
SOURCE_PREPS = frozenset({"from", "off", "out of"})
FETCH_VERBS = frozenset({"fetch", "bring", "need", "want"})  # with a source: a retrieval from there
# "fetch" never places: a static PP after its object says where the object is, not a destination
_WHERE_PREPS = frozenset({"in", "on", "at", "by", "beside", "next to", "near", "inside", "on top of", "under"})
CARRY_VERB = "take"  # the trained verb of carrying, read for "bring X to <a place>"
_LOWERING = frozenset({"down", "back"})  # particles that may precede the object of a placement
_PROJECTIVE = frozenset({"left_of", "right_of", "in_front_of", "behind"})
_NEAR_PREPS = frozenset({"by", "beside", "next to", "near", "near to", "close to", "alongside", "besides"})
_OBJECT_VERBS = frozenset({"move", "shift", "push", "pull", "carry", "lift", "drag", "slide"})
_RELEASE_VERBS = {"release", "drop", "let"}


@dataclass(frozen=True, slots=True)
class Reading:
    """One sentence, grounded and interpreted, with the flags that make it invalid or pending."""

    sentence: Sentence
    inference: Inference
    figure: str
    reference: tuple[str, ...]
    recipient: str | None
    flags: frozenset[str]
    probability: float
    grounds: tuple[Ground, ...]
    mentioned: tuple[str, ...]  # ids to add to the recent references, textual order
    text: str
    constraints: tuple[Constraint, ...] = ()
    ssr_override: str | None = None
    pending_slot: int | None = None  # the NP a "which" question is about
    observation: Observation | None = None
    context: GroundingContext | None = field(default=None, compare=False, repr=False)
    previous_room: str | None = None
    tied: bool = False  # another parse was equally likely with a different meaning
    explanation: str = ""  # why it cannot be done, said instead of a question (dialogue.explain)
    resolved: tuple[int, ...] = ()  # NP slots that were anaphors, resolved from the recent references
    loose: int = 0  # root NPs whose PP restricts nothing (``loose_modifiers``)
    figures: tuple[str, ...] = ()  # a plural figure ("both cups", "the cup and the book"): every referent
    constraint_of: "Reading | None" = field(default=None, compare=False, repr=False)  # an ambiguous constraint's goal
    avoid: bool = False  # as a constraint: avoid (else prefer)

    @property
    def valid(self) -> bool:
        return not self.flags

    @property
    def command(self) -> str:
        return self.inference.label.command

    @property
    def dsr(self) -> str | None:
        d = self.inference.label.dsr
        return None if d == NONE else d

    @property
    def ssr(self) -> str | None:
        if self.ssr_override is not None:
            return self.ssr_override
        s = self.inference.label.ssr
        return None if s == NONE else s

    @property
    def action(self) -> str | None:
        if self.command != "object_action":
            return None
        verb = self.text.split()[0].lower() if self.text else ""
        if verb in _GRASP_VERBS:
            return "grasp"
        if verb in _RELEASE_VERBS and self.dsr != "up":
            return "release"
        return "put_down" if self.dsr == "down" else "pick_up"


def lemma(word: str) -> str:
    """Directive verbs come in the base form; fold the few inflections people still use."""
    stem = gerund_stem(word)
    if stem is not None:
        return stem
    for suffix, repl in (("ies", "y"), ("es", ""), ("s", "")):
        if word.endswith(suffix) and len(word) > 4 and not word.endswith("ss"):
            return word[: -len(suffix)] + repl
    return word


def root_preposition(word: str) -> str:
    """The observed form of a root preposition: variants of one preposition fold together."""
    return PREPOSITION_VARIANTS.get(word, word)


def loose_modifiers(s: Sentence, ctx: GroundingContext) -> int:
    """Root NPs whose PP modifier restricts nothing: the head is a pronoun, picks out one entity
    on its own ("[the remote next to the tv]" with one remote in the home), or can be the object
    the robot holds (the figure of "put the mug …" is the mug in the gripper; counted twice, as
    such a PP cannot even describe where it is). PPs of "of"/"with" never count. Such a PP is what the
    speaker wants, not which one they mean, so a parse that makes it the instruction's reference
    ("put [the remote] next to [the tv]") is the likelier one (``dialogue.sequence``)."""
    n = 0
    for np in s.nps:
        if np.child is None or np.head is None or ctx.tags[np.prep] in ("OF", "WITH"):
            continue  # "the bottom shelf of the bookcase", "the jar with the red lid": never a destination
        g = ground_nbar(np.head, ctx)
        held = ctx.holding()
        if held is not None and g.kind != "direction" and held in (g.ids or g.candidates) and np is s.nps[0]:
            n += 2  # a PP on the object in the gripper cannot say where it is: it is where it goes
        elif g.kind != "direction" and (g.anaphor is not None or (len(g.ids) == 1 and not g.flags)):
            n += 1
    return n


def _obs_kind(g: Ground) -> str:
    if g.kind == "wall":
        return "static"
    return g.kind


def observation(s: Sentence, grounds: Sequence[Ground], ctx: GroundingContext) -> Observation:
    verb = lemma(ctx.tokens[s.verb].text)
    prep = root_preposition(ctx.tokens[s.root_prep].text) if s.root_prep is not None else NONE
    if len(grounds) == 2:
        fig, ref = _obs_kind(grounds[0]), _obs_kind(grounds[1])
    elif len(grounds) == 1:
        fig, ref = "none", _obs_kind(grounds[0])
    else:
        fig, ref = "none", "none"
    return Observation(verb, len(grounds), fig, ref, prep)


def mention_order(np: NP, ctx: GroundingContext) -> list[str]:
    """Ids of an NP and its child NPs, children first (Fig. 9.1: Mary before the table by Mary)."""
    if np.parts:
        return [i for p in np.parts for i in mention_order(p, ctx)]
    out = mention_order(np.child, ctx) if np.child is not None else []
    g = ground_np(np, ctx)
    out += [i for i in g.ids if i not in out]
    out += [i for _, refs in g.ppas for i in refs if i not in out]
    return out


def evaluate(s: Sentence, ctx: GroundingContext, model: NaiveBayesModel, *, previous_room: str | None = None,
             origins: dict[str, str] | None = None, named_later: frozenset[str] = frozenset()) -> Reading:
    """Ground, interpret and validate one sentence; anaphors resolved greedily (§9.1.2), most
    recent candidate first — except that ids in ``named_later`` (what the rest of the utterance
    names with a full noun phrase, ``dialogue.sequence``) are tried only after all others."""
    grounds = [prefer_context(ground_np(np, ctx), ctx) for np in s.nps]
    slots = [i for i, g in enumerate(grounds) if g.anaphor is not None and g.candidates]
    if not slots:
        return _interpret(s, tuple(grounds), ctx, model, previous_room, origins)
    first: Reading | None = None
    combos = itertools.product(*(sorted(grounds[i].candidates, key=lambda c: c in named_later) for i in slots))
    for combo in itertools.islice(combos, MAX_ANAPHOR_TRIES):
        if len(set(combo)) < len(combo):
            continue
        trial = list(grounds)
        for i, gid in zip(slots, combo):
            trial[i] = replace(grounds[i], ids=(gid,), kind=ctx.kind_of(gid), anaphor=None)
        r = replace(_interpret(s, tuple(trial), ctx, model, previous_room, origins), resolved=tuple(slots))
        if r.valid:
            return r
        first = first or r
    return first if first is not None else _interpret(s, tuple(grounds), ctx, model, previous_room, origins)


def _taking(s: Sentence, grounds: tuple[Ground, ...], obs: Observation, inf: Inference, ctx: GroundingContext,
            model: NaiveBayesModel) -> tuple[tuple[Ground, ...], Inference]:
    """Everyday frames of taking and carrying the trained model reads as something else:
    * "take the jug off the sideboard", "get the book out of the bookcase", "grab the pills from
      the dresser": a pick-up of the object there (the source restricts it), unless the source
      is a room ("take the towel out of the bathroom" carries it out);
    * "get [the book out of the bookcase]" read as a retrieval: the same pick-up; "get/grab the
      book beside the bed" read as a placement is a pick-up of the book there too (neither verb
      places without "onto"/"into" or a pronoun: "get it on the table");
    * "fetch the keys from the hall table": a retrieval of the keys there, to the speaker; so is
      "fetch the mug on the desk in the study" (fetch never places: "in the study" is where it is);
    * "bring the paper to the study": a carry (object movement), as "take … to";
    * "take the bottle to Mary": a carry to a person is a hand-over (object retrieval)."""
    up = Label("object_action", "up", NONE)
    verb = obs.verb
    if verb in TAKE_VERBS and len(grounds) == 2 and obs.preposition in SOURCE_PREPS:
        ref = grounds[1]
        kinds = {ctx.kind_of(c) for c in (ref.ids or ref.candidates)}
        if kinds and "room" not in kinds and grounds[0].anaphor is None:
            fig = restrict(grounds[0], "near", ref.ids or ref.candidates, ctx)
            return (fig,), replace(inf, label=up)
    if verb in FETCH_VERBS and len(grounds) == 2 and obs.preposition in SOURCE_PREPS and grounds[0].anaphor is None \
            and ctx.kb.speaker() is not None:  # "fetch the keys from the hall table": bring them to me
        ref = grounds[1]
        fig = restrict(grounds[0], "in" if ctx.kind_of((ref.ids or ref.candidates or ("",))[0]) == "room" else "near",
                       ref.ids or ref.candidates, ctx)
        return (fig,), replace(inf, label=Label("object_retrieval", "to", "at"))
    if verb == "fetch" and len(grounds) == 2 and obs.preposition in _WHERE_PREPS and grounds[0].anaphor is None \
            and ctx.kb.speaker() is not None:  # "fetch the mug (sitting) on the desk in the study": where it is
        ref = grounds[1]
        ids = ref.ids or ref.candidates
        kinds = {ctx.kind_of(c) for c in ids}
        if kinds and "person" not in kinds:
            rel = "in" if kinds == {"room"} else ("on" if obs.preposition in ("on", "on top of") else "near")
            return (restrict(grounds[0], rel, ids, ctx),), replace(inf, label=Label("object_retrieval", "to", "at"))
    if verb in ("get", "grab") and len(grounds) == 2 and obs.preposition in _WHERE_PREPS and grounds[0].anaphor is None \
            and inf.label.command == "object_movement":  # "get the book (that's) beside the bed": the one there
        ids = grounds[1].ids or grounds[1].candidates
        kinds = {ctx.kind_of(c) for c in ids}
        if kinds and kinds <= {"static", "mobile"}:
            rel = "on" if obs.preposition in ("on", "on top of") else "near"
            return (restrict(grounds[0], rel, ids, ctx),), replace(inf, label=up)
    if (verb in TAKE_VERBS and verb != "take" and len(grounds) == 1 and inf.label.command == "object_retrieval"
            and s.nps[0].prep is not None and ctx.tokens[s.nps[0].prep].text in ("from", "off", "off of", "out of")
            and ctx.kb.speaker() is not None):
        return grounds, replace(inf, label=up)
    if (inf.label.command == "object_movement" and len(grounds) == 2 and s.root_prep is not None
            and inf.label.dsr == "to" and inf.label.ssr in ("at", "near", NONE)
            and ctx.kind_of((grounds[1].ids or ("",))[0]) == "person" and not grounds[1].flags):
        return grounds, replace(inf, label=Label("object_retrieval", "to", "at"))  # "take the bottle to Mary"
    if (inf.label.command == "object_retrieval" and len(grounds) == 2 and s.root_prep is not None
            and ctx.kind_of((grounds[1].ids or grounds[1].candidates or ("",))[0]) in ("room", "static")):
        alt = model.infer(replace(obs, verb=CARRY_VERB))
        if alt.label.command == "object_movement":
            return grounds, alt
    return grounds, inf


def _movable_figure(s: Sentence, grounds: tuple[Ground, ...], cmd: str, ctx: GroundingContext
                    ) -> tuple[Ground, ...]:
    """The figure of an object command can only be something movable (the ranking rule of
    ``dialogue.sequence``): "pick up the one by the window" chooses among the objects there, not
    the chair beside them."""
    if cmd in ("robot_movement", "robot_orientation") or not grounds:
        return grounds
    slot = 1 if cmd == "object_retrieval" and len(grounds) == 2 and s.root_prep is None and not _here(s.nps[1], ctx) \
        else 0
    g = grounds[slot] if slot < len(grounds) else None
    if g is None or g.flags != {MULTIPLE} or g.anaphor is not None:
        return grounds
    movable = tuple(c for c in g.candidates if ctx.kind_of(c) == "mobile")
    if not movable or len(movable) == len(g.candidates):
        return grounds
    fixed = replace(g, ids=movable, candidates=movable, flags=frozenset(), kind="mobile") if len(movable) == 1 \
        else replace(g, candidates=movable, kind="mobile")
    return grounds[:slot] + (fixed,) + grounds[slot + 1:]


def _not_there_yet(grounds: tuple[Ground, ...], ctx: GroundingContext) -> tuple[Ground, ...]:
    """"Take the cup to the round table" with one cup on it already: the other cup is meant."""
    fig, ref = grounds
    if fig.flags != {MULTIPLE} or fig.anaphor is not None or len(ref.ids) != 1 or ref.flags or fig.quantity is not None:
        return grounds
    away = tuple(c for c in fig.candidates if ctx.kind_of(c) != "mobile" or ctx.kb.entity(c).on != ref.ids[0])
    if not away or len(away) == len(fig.candidates):
        return grounds
    fixed = replace(fig, ids=away, candidates=away, flags=frozenset()) if len(away) == 1 else replace(fig, candidates=away)
    return (fixed, ref)


def _here(np: NP, ctx: GroundingContext) -> bool:
    return np.end - np.start == 1 and ctx.tokens[np.start].text == "here"


def _interpret(s: Sentence, grounds: tuple[Ground, ...], ctx: GroundingContext, model: NaiveBayesModel,
               previous_room: str | None, origins: dict[str, str] | None) -> Reading:
    obs = observation(s, grounds, ctx)
    inf = model.infer(obs)
    if inf.label.command == "object_retrieval" and (inf.label.dsr, inf.label.ssr) != ("to", "at"):
        # a retrieval always ends at the person ("grab me the jar": the verb pulls the path stage to "up")
        inf = replace(inf, label=Label("object_retrieval", "to", "at"))
    grounds, inf = _taking(s, grounds, obs, inf, ctx, model)
    if len(grounds) != len(s.nps):
        s = replace(s, nps=s.nps[:len(grounds)])
    cmd = inf.label.command
    grounds = _movable_figure(s, grounds, cmd, ctx)
    if cmd == "object_movement" and len(grounds) == 2:
        grounds = _not_there_yet(grounds, ctx)
    if (cmd == "robot_movement" and inf.label.ssr == "out" and len(grounds) == 1 and grounds[0].flags == {MULTIPLE}
            and ctx.robot_room in grounds[0].candidates):
        # "Leave the room": the room to leave is the one the robot is in.
        grounds = (replace(grounds[0], ids=(ctx.robot_room,), flags=frozenset()),)
    flags: set[str] = set()
    pending = None
    for i, g in enumerate(grounds):
        if g.anaphor is not None and not g.ids:
            flags.add(NO_GROUND)
        flags |= g.flags
        if g.ppas and not g.indefinite:
            # A definite root NP whose own PP fails, with nothing above to absorb it: Low Probable
            # Ground (parse (1) of §7.5.2). "I need a bottle between the cereal and the milk" (an
            # indefinite NP) describes where it should be, so there the PP is kept as a constraint.
            flags.add(LOW_PROBABLE)
        if MULTIPLE in g.flags and pending is None:
            pending = i
    ids = [g.ids for g in grounds]
    figure, reference, recipient = ROBOT, (), None
    prep = obs.preposition
    if prep == "back" and len(grounds) == 1 and cmd in ("object_movement", "object_action") and ids[0]:
        origin = (origins or {}).get(ids[0][0])
        if origin is not None:  # "put it back": where it was when first mentioned (beyond the seed)
            cmd = "object_movement"
            ssr_back = "in" if ctx.kind_of(origin) == "room" else "on"
            inf = replace(inf, label=Label(cmd, "to", ssr_back))
    if cmd == "robot_movement" and s.root_prep is None and len(grounds) == 1 and s.nps[0].head is not None \
            and ctx.tags[s.nps[0].head.start] == "PRO" and obs.verb in _OBJECT_VERBS and grounds[0].kind != "person":
        flags.add(PARAM_TYPE)  # "move it": the thing is to be moved, not the robot to it
    if cmd in ("robot_movement", "robot_orientation"):
        if grounds:
            reference = ids[-1]
        if len(grounds) == 2:
            flags.add(PARAM_TYPE)
        if not grounds and prep == "back" and cmd == "robot_movement":
            # "go back" / "come back": return to the room the robot came from (beyond the seed).
            reference = (previous_room,) if previous_room else ()
            if previous_room is None:
                flags.add(NO_GROUND)
            inf = replace(inf, label=replace(inf.label, dsr="to", ssr="in"))
    elif cmd == "object_retrieval":
        if len(grounds) == 2 and s.root_prep is None and _here(s.nps[1], ctx):
            figure_ids, recipient_ids = ids[0], ids[1]  # "bring it here": here is where the speaker is
        elif len(grounds) == 2 and s.root_prep is None:
            recipient_ids, figure_ids = ids[0], ids[1]
        elif len(grounds) == 2:
            figure_ids, recipient_ids = ids[0], ids[1]
        else:
            figure_ids = ids[0] if grounds else ()
            sp = ctx.kb.speaker()
            recipient_ids = (sp,) if sp else ()
        figure = figure_ids[0] if figure_ids else ROBOT
        recipient = recipient_ids[0] if recipient_ids else None
        reference = tuple(recipient_ids)
        if recipient is not None and ctx.kind_of(recipient) != "person":
            flags.add(PARAM_TYPE)
        if not grounds:
            flags.add(PARAM_COUNT)
    else:  # object_movement, object_action
        if not grounds:
            flags.add(PARAM_COUNT)
        else:
            figure = ids[0][0] if ids[0] else ROBOT
            reference = ids[1] if len(grounds) == 2 else ()
            if cmd == "object_movement" and not reference and len(grounds) < 2:
                origin = (origins or {}).get(figure)
                if prep == "back" and origin:
                    reference = (origin,)
                else:
                    flags.add(PARAM_COUNT)
    if cmd not in ("robot_movement", "robot_orientation"):
        fig_slot = 1 if (cmd == "object_retrieval" and len(grounds) == 2 and s.root_prep is None
                         and not _here(s.nps[1], ctx)) else 0
        resolved = len(grounds) > fig_slot and bool(grounds[fig_slot].ids)
        if (figure == ROBOT and resolved) or (figure != ROBOT and ctx.kind_of(figure) != "mobile") \
                or (len(grounds) > fig_slot and grounds[fig_slot].kind in ("direction", "wall")):
            flags.add(PARAM_TYPE)  # the robot cannot carry itself, a room or the furniture
        elif figure == ROBOT and len(grounds) > fig_slot and grounds[fig_slot].anaphor is None \
                and grounds[fig_slot].candidates \
                and all(ctx.kind_of(c) != "mobile" for c in grounds[fig_slot].candidates):
            flags.add(PARAM_TYPE)  # "pick up the table": whichever table, none can be carried
    if ROBOT in reference or (figure != ROBOT and figure in reference):
        flags.add(PARAM_TYPE)
    if len(s.nps) == 2 and any(p < s.nps[0].start and ctx.tokens[p].text not in _LOWERING for p in s.preps):
        flags.add(PARAM_TYPE)  # only "put down / put back X on Y" moves a particle before the object
    figures: tuple[str, ...] = ()
    if cmd not in ("robot_movement", "robot_orientation") and grounds:
        fslot = 1 if (cmd == "object_retrieval" and len(grounds) == 2 and s.root_prep is None
                      and not _here(s.nps[1], ctx)) else 0
        fids = grounds[fslot].ids if fslot < len(grounds) else ()
        if len(fids) > 1 and not flags:
            figures = tuple(fids)
            if any(ctx.kind_of(f) != "mobile" for f in figures) or set(figures) & set(reference):
                flags.add(PARAM_TYPE)
    ssr_override = None
    ref_ground = grounds[-1] if grounds and cmd not in ("object_action",) else None
    if ref_ground is not None and ref_ground.kind == "direction":
        ssr_override = ref_ground.region
        reference = ()
    elif (ref_ground is not None and ref_ground.region == "at" and ref_ground.kind == "static"
          and cmd == "object_movement"):
        ssr_override = "on"  # "in the middle of the table": a thing set in a piece's middle rests on it
    elif (ref_ground is not None and ref_ground.region and ref_ground.region != "near"
          and not (prep in ("on", "onto", "upon", "on top of") and ref_ground.kind == "static")):
        ssr_override = ref_ground.region  # "on the left side of the desk" stays on the desk
    if (ssr_override is None and prep in _NEAR_PREPS and cmd == "object_movement" and inf.label.ssr in ("on", "in")
            and ref_ground is not None and ref_ground.kind != "room"):
        ssr_override = "near"  # "pop the slippers by the bed": beside it, whatever the verb's usual "on"
    if (ssr_override is None and prep in ("to", "over to", "up to") and inf.label.ssr in _PROJECTIVE
            and not any(g.kind == "direction" for g in grounds)):
        # "move the magazine to the armchair": a side is said with its word ("to the left of"); the
        # model's independent features let the seven "turn to the left" lines vote it in
        inf = replace(inf, label=replace(inf.label, ssr="at"))
    ssr = ssr_override or (None if inf.label.ssr == NONE else inf.label.ssr)
    if ssr == "between" and len(reference) < 2:
        flags.add(PARAM_COUNT)
    mentioned: list[str] = []
    for np, g in zip(s.nps, grounds):
        own = mention_order(np, ctx) if (ground_np(np, ctx) is g and not g.flags) else list(g.ids)
        mentioned += [i for i in own if i not in mentioned]
    if not grounds and reference:
        mentioned += list(reference)  # "go back": the room returned to becomes "there"
    mentioned = [m for m in mentioned if m != ROBOT]
    constraints = tuple(Constraint(polarity="prefer", ssr=ssr_, reference=refs)
                        for g in grounds for ssr_, refs in g.attached + (g.ppas if g.indefinite else ()))
    conf = 1.0
    for g in grounds:
        conf *= g.confidence if g.confidence > 0 else 1.0
    text = " ".join(t.text for t in ctx.tokens[s.start:s.end])
    if flags - {MULTIPLE}:
        pending = None
    return Reading(s, inf, figure, tuple(reference), recipient, frozenset(flags), inf.probability * conf,
                   grounds, tuple(mentioned), text, constraints, ssr_override, pending, obs, ctx, previous_room,
                   loose=loose_modifiers(s, ctx), figures=figures)


def reinterpret(r: Reading, slot: int | None, gid: str | None, ctx: GroundingContext | None,
                model: NaiveBayesModel) -> Reading:
    """The reading with NP ``slot`` grounded to ``gid`` (a clarification answer), re-validated."""
    ctx = ctx or r.context
    grounds = list(r.grounds)
    if slot is not None and gid is not None and grounds[slot].parts:
        grounds[slot] = choose_part(grounds[slot], gid, ctx.kind_of(gid))  # one conjunct of several
    elif slot is not None and gid is not None:
        grounds[slot] = replace(grounds[slot], ids=(gid,), candidates=(gid,), flags=frozenset(),
                                kind=ctx.kind_of(gid), anaphor=None, ppas=(), confidence=1.0)  # the user said so
    return _interpret(r.sentence, tuple(grounds), ctx, model, r.previous_room, None)


def reinterpret_group(r: Reading, slot: int, gids: tuple[str, ...], ctx: GroundingContext | None,
                      model: NaiveBayesModel) -> Reading:
    """The reading with NP ``slot`` grounded to every one of ``gids`` (the answer "both of them",
    "all three"), as if the NP had been plural: one instruction per referent."""
    ctx = ctx or r.context
    grounds = list(r.grounds)
    grounds[slot] = replace(grounds[slot], ids=tuple(gids), candidates=tuple(gids), flags=frozenset(),
                            kind=ctx.kind_of(gids[0]), anaphor=None, ppas=(), confidence=1.0, quantity=0)
    return _interpret(r.sentence, tuple(grounds), ctx, model, r.previous_room, None)


FLAG_ORDER = (NO_GROUND, LOW_PROBABLE, MULTIPLE, PARAM_COUNT, PARAM_TYPE)
