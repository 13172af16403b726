"""``Dialogue``: spatial language understanding across turns (seed §7, §9.1, §10.3; DESIGN.md).

One call per utterance. State carried between calls: the utterance index, the recent-references
list (§9.1.2), a pending clarification and its query count (at most six per ground, then the
robot gives up politely), the last instructions (feedback and constraints alter them), the
robot's expected room after what it was told (future local context) and the rooms it came from
("go back"), and where objects came from ("put it back").

Within an utterance: a goal's constraints stay with it across a question about the goal (the
question resumes after them) and may settle which object it means (``settle_by_constraints``);
a request that cannot be done is explained, not asked about (``dialogue.explain``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from msgspec.structs import replace

from bus_schemas.dialogue import CANCEL, Clarification, Instruction, Interpretation
from dialogue import clarify, normalize, phrasing, scope
from dialogue import lexicon as lx
from dialogue.synonyms import known_words as synonym_words
from dialogue.anaphora import RecentReferences
from dialogue.constraints import (assemble, constraint_from, feedback_alteration, reading_instruction,
                                  referent_order, settle_by_constraints)
from dialogue.explain import explanation
from dialogue.grounding import LOW_PROBABLE, MULTIPLE, NO_GROUND
from dialogue.kb import ROBOT, KnowledgeBase
from dialogue.naive_bayes import Label, NaiveBayesModel
from dialogue.pos_tagger import Token, segments, tokenize
from dialogue.exclusion import drop_excepted, excepted_choices, rest_of_kind, split_exception
from dialogue.region_scope import scope_constraints, split_region_scope
from dialogue.semantics import Reading, reinterpret, reinterpret_group
from dialogue.sequence import SequenceContext, _held_after, _room_after, extract_segment

_SYNONYMS = synonym_words()
_CORRECTION_LEADS = frozenset("oh wait hmm um er erm well ah ok okay so right love dear darling pet".split())
MAX_TOKENS = 200  # longer input is read up to here (and the reply says so)
CONFIRM_BELOW = 0.5  # command posterior under which the robot asks "Would you like me to …?"
MIN_VERB_SUPPORT = 2  # a verb seen in fewer training examples is unfamiliar: confirm (§10.4.4)


@dataclass
class _Work:
    """An utterance being interpreted: what is decided so far and what is still to read."""

    utterance: str
    rest: list[list[Token]]  # token runs not yet interpreted (the remainder after a question)
    refs: RecentReferences
    room: str | None  # the robot's expected room at this point of the utterance
    held: str | None  # and the gripper's expected content
    held_known: bool
    done: list[Instruction] = field(default_factory=list)
    done_readings: list[Reading] = field(default_factory=list)
    note: str = ""
    explained: list[str] = field(default_factory=list)  # why requests in it cannot be done, not yet said
    tokens: list[Token] = field(default_factory=list)  # the utterance as read (a correction re-reads it)
    before: tuple | None = None  # the discourse state before it: (room, held, held known, refs, came-from count)


@dataclass
class _Pending:
    """A question the robot asked and the utterance it interrupts."""

    kind: str  # "which" | "confirm"
    question: str
    candidates: tuple[str, ...]
    noun: str
    reading: Reading  # the sentence being clarified
    slot: int | None  # its NP the question is about (None: confirm the whole instruction)
    draft: Instruction  # the instruction as first understood
    work: _Work
    suggested: str | None = None
    open_choice: bool = False
    queries: int = 1
    group: tuple[str, ...] = ()  # a confirm about all of these ("I can only see two jars. Both?")


class Dialogue:
    """Interpret utterances in discourse. ``kb`` answers grounding questions; ``model`` is the
    Naive Bayes interpreter (``dialogue.load_model()`` when omitted)."""

    def __init__(self, kb: KnowledgeBase, model: NaiveBayesModel | None = None, *, exhaustive: bool = False) -> None:
        if model is None:
            from dialogue.training import load_model
            model = load_model()
        self._kb = kb
        self.model = model
        self.turn = 0
        self.refs = RecentReferences()
        self.pending: _Pending | None = None
        self.last_instructions: tuple[Instruction, ...] = ()
        self._last_readings: list[Reading] = []
        self._vocab = kb.vocabulary()
        self._expected_room: str | None = None
        self._sent_room: str | None = None  # the room the last instructions sent the robot to
        self._expected_held: str | None = None
        self._held_known = False
        self._came_from: list[str] = []
        self.origins: dict[str, str] = {}
        self.exhaustive = exhaustive  # benchmark baseline only (see sequence.SequenceContext)
        self._answer_text: str | None = None  # set while an answer completes an interrupted utterance
        self._last_tokens: list[Token] = []  # the last utterance that issued instructions, as read
        self._before_last: tuple | None = None  # the discourse state before it (a correction restores it)
        self._cancels = False  # the utterance being interpreted replaces what the last one asked for

    # ------------------------------------------------------------------ public
    def interpret(self, text: str) -> Interpretation:
        """The meaning of one utterance: instructions to run, or a question to ask first."""
        if not isinstance(text, str):
            raise TypeError(f"utterance must be str, not {type(text).__name__}")
        interp = self._interpret(text)
        backs = [normalize.says_put_back(i.text) for i in interp.instructions]
        if not any(backs):
            return interp
        return replace(interp, instructions=tuple(replace(i, put_back=True) if back else i
                                                  for i, back in zip(interp.instructions, backs)))

    def _interpret(self, text: str) -> Interpretation:
        rest, region = split_region_scope(text, self.kb) if self.pending is None else (text, None)
        if region is not None and rest:  # "... while you are in the kitchen": constraints hold there
            interp = self.interpret(rest)
            return scope_constraints(replace(interp, utterance=text), region)
        rest_done = rest_of_kind(text, self.last_instructions, self.kb, self.refs.recent(self.turn + 1)) \
            if self.pending is None else None
        if rest_done is not None:  # "and now the other two": the last instruction for the rest of that kind
            self.turn += 1
            done, reply = rest_done
            if done:
                self.last_instructions = done
                self._last_readings = []
                self.refs = self.refs.add(self.turn, [i.figure for i in done])
            return Interpretation(utterance=text, instructions=done, reply=reply, turn=self.turn)
        rest, excepted = split_exception(text) if self.pending is None else (text, None)
        if excepted is not None and rest:  # "all the mugs except the blue one": the plural, less that one
            whole = self.interpret(rest)
            p = self.pending
            if p is not None and p.kind == "which" and len(p.candidates) > 1:  # "the knife that isn't on the counter"
                out = excepted_choices(excepted, p.candidates, self.kb, self._vocab)
                left = tuple(c for c in p.candidates if c not in out)
                if out and len(left) == 1:
                    p.candidates = left
                    return replace(self._answer(text, tokenize("the first one", self._vocab)) or whole, utterance=text)
                if out and left:
                    p.candidates = left
                    p.question = phrasing.which_question(self.kb, p.noun or "one", left)
                    clar = Clarification(kind="which", text=p.question, candidates=left)
                    return replace(whole, utterance=text, clarification=clar, reply=p.question)
            interp = drop_excepted(replace(whole, utterance=text), excepted, self.kb, self._vocab)
            if interp.instructions != whole.instructions and len(self._last_readings) == len(whole.instructions):
                keep = [k for k, i in enumerate(whole.instructions) if i in interp.instructions]
                self.last_instructions = interp.instructions
                self._last_readings = [self._last_readings[k] for k in keep]
            return interp
        self.turn += 1
        self._cancels = False
        raw = tokenize(text, self._vocab, notes=self.pending is None)  # an answer is no note to put something
        tokens = normalize.clean(raw, text, self.kb, self._vocab, self.model.verb_support)
        if self.pending is not None and not [t for t in tokens if t.tags != ("END",)]:
            tokens = raw  # "hmm": no answer, the question is asked again
        note = ""
        if len(tokens) > MAX_TOKENS:
            tokens = tokens[:MAX_TOKENS]
            note = f" (I only read the first {MAX_TOKENS} words.)"
        if not [t for t in tokens if t.tags != ("END",)]:
            return self._say(text, "I didn't catch that. What would you like me to do?")
        if normalize.is_cancel(tokens):
            return self._declined(self._cancel(text), [])
        cancelled, tokens = normalize.split_cancel(tokens)  # "forget that, put it back"
        screened, declined = scope.screen(tokens, self.kb, self.model.known_verb)
        if declined:
            tokens = screened
        if declined and not [t for t in tokens if t.tags != ("END",)]:
            reply = " ".join(declined)
            if self.pending is not None:  # the question still stands
                reply += " " + self.pending.question
            return self._say(text, reply)
        if cancelled:
            self.pending = None
            self._cancels = True
        if self.pending is not None:
            answered = self._answer(text, tokens)
            if answered is not None:
                return self._declined(answered, declined)
        elif not cancelled:
            corrected = self._correction(text, tokens)
            if corrected is not None:
                return self._declined(corrected, declined)
        return self._declined(self._fresh(text, tokens, note), declined)

    def _declined(self, interp: Interpretation, declined: list[str]) -> Interpretation:
        """The interpretation, saying also which parts of the request the robot will not do, and
        whether it replaces what the last utterance asked for (a correction, "forget that, …")."""
        if declined:
            interp = replace(interp, reply=(interp.reply + " " + " ".join(declined)).strip())
        if self._cancels:
            interp = replace(interp, instructions=(cancel_instruction(interp.utterance), *interp.instructions))
        return interp

    def _cancel(self, text: str) -> Interpretation:
        """"Forget it": the question is dropped, the last request called off."""
        asked, self.pending = self.pending is not None, None
        self._cancels = True
        self.last_instructions = ()
        self._last_readings = []
        if asked:
            return self._say(text, "Okay, I'll leave it. What would you like me to do?")
        return self._say(text, "Okay, I won't do that.")

    # ------------------------------------------------------------------ corrections
    def _correction(self, text: str, tokens: list[Token], *, pending: _Pending | None = None) -> Interpretation | None:
        """"No wait, the living room" / "sorry, I meant the study" / "the left one" after an
        instruction: the last request (or the one a question interrupted) with that phrase put in
        place of the phrase it corrects, re-read and issued instead. None when ``tokens`` are no
        correction or there is nothing to correct."""
        words = [t.text for t in tokens]
        if pending is None:
            also = _additive(tokens)
            if also is not None:
                return self._also(text, also)
        marker, k = None, 0
        while True:  # "oh, no, sorry, I meant …"
            m = normalize.correction_marker(words, k)
            if m is not None:
                marker, k = m, k + len(m)
            elif k < len(words) and words[k] in _CORRECTION_LEADS:
                k += 1
            else:
                break
        if words[k:k + 1] == ["not"] or (marker is not None and marker[-1] == "not" and k < len(words)
                                         and words[k] not in ("not",)):  # "not the kitchen, the living room"
            k += 1 if words[k:k + 1] == ["not"] else 0
            if k < len(words) and words[k] in ("there", "here", "that", "this", "it"):
                k += 1  # "no, not there, the dining room": a pointing word stands for the phrase
                if k < len(words) and words[k] == "one":
                    k += 1
            else:
                if k < len(words) and tokens[k].tags[0] in ("DET", "POSS"):
                    k += 1
                while k < len(words) and tokens[k].tags[0] in ("N", "A", "NUM"):
                    k += 1
            marker = marker or ("not",)
        rest = [t for t in tokens[k:] if t.tags != ("END",)]
        while rest and rest[0].text in ("instead", "then", "rather", "please"):
            rest.pop(0)
        while rest and rest[-1].text in ("instead", "rather", "sorry", "please"):  # "the study instead"
            rest.pop()
            marker = marker or ("instead",)
        nots = [i for i, t in enumerate(rest) if t.text == "not"]
        if nots and nots[-1] > 0 and all(t.tags[0] in ("DET", "POSS", "N", "A", "NUM") for t in rest[nots[-1] + 1:]):
            rest = rest[:nots[-1]]  # "the study, not the kitchen"
            marker = marker or ("not",)
        if not rest or (marker is None and not _answer_like(rest)):
            return None
        if any(t.tags[0] == "V" and t.text in lx.VERBS for t in rest[:2]):
            # "actually, put it back": a new instruction instead of the last one
            self._cancels = pending is None and bool(self.last_instructions)
            self.pending = None
            return self._fresh(text, rest, "")
        if pending is not None:
            source = tokenize(pending.work.utterance, self._vocab)
            source = normalize.clean(source, pending.work.utterance, self.kb, self._vocab, self.model.verb_support)
            state = None
        elif self.last_instructions and self._last_tokens:
            source, state = self._last_tokens, self._before_last
        elif _answer_like(rest):
            return self._say(text, "I haven't asked which one, so I'm not sure what you mean. "
                                   "What would you like me to do?")
        else:
            return None
        cut = max((i + 1 for i, t in enumerate(source) if t.tags == ("END",)), default=0)
        fixed = normalize.replace_phrase(list(source[cut:]), rest, self.kb, one_is_head=True)
        if fixed is None:
            if _answer_like(rest):  # "the left one" when there was only one
                return self._say(text, "I haven't asked which one, so I'm not sure what you mean. "
                                       "What would you like me to do?")
            return None
        new_text = _join(source[:cut] + fixed)
        if state is not None:  # read it as the last utterance was read, before it ran
            self._expected_room, self._expected_held, self._held_known, self.refs, came = state
            del self._came_from[came:]
        self.pending = None
        self._cancels = pending is None  # what ran before a pending question is not what is corrected
        new_tokens = normalize.clean(tokenize(new_text, self._vocab), new_text, self.kb, self._vocab,
                                     self.model.verb_support)
        interp = self._fresh(new_text, new_tokens, "")
        return replace(interp, utterance=text)

    def _also(self, text: str, phrase: list[Token]) -> Interpretation | None:
        """"Bring me the keys" … "and the remote too": the last request again with the new noun
        phrase in place of its own, in addition to it (nothing is called off)."""
        if not (self.last_instructions and self._last_tokens):
            return None
        source = self._last_tokens
        cut = max((i + 1 for i, t in enumerate(source) if t.tags == ("END",)), default=0)
        fixed = normalize.replace_phrase(list(source[cut:]), phrase, self.kb)
        if fixed is None:
            return None
        new_text = _join(fixed)
        new_tokens = normalize.clean(tokenize(new_text, self._vocab), new_text, self.kb, self._vocab,
                                     self.model.verb_support)
        return replace(self._fresh(new_text, new_tokens, ""), utterance=text)

    @property
    def kb(self) -> KnowledgeBase:
        return self._kb

    @kb.setter
    def kb(self, kb: KnowledgeBase) -> None:
        self.observe(kb)

    def observe(self, kb: KnowledgeBase) -> None:
        """The world as it now is (after execution): ground against ``kb`` and forget the expected
        room and gripper, which the new KB now states. Discourse (references, questions) is kept.
        Assigning ``dialogue.kb = kb`` does the same. Within one utterance the expected context
        still carries ("go to the bathroom and pick up the medicine")."""
        if kb is self._kb:
            return
        self._kb = kb
        self._vocab = kb.vocabulary()
        self._expected_room = None
        self._expected_held, self._held_known = None, False

    def correct(self, index: int = 0, *, command: str | None = None, dsr: str | None = None,
                ssr: str | None = None) -> Instruction:
        """Learn from the user's correction of instruction ``index`` of the last utterance.

        The corrected label is added to the model (online learning, seed §7.2.3) and the
        corrected instruction returned.
        """
        if not 0 <= index < len(self._last_readings):
            raise IndexError(f"no instruction {index} in the last utterance ({len(self._last_readings)} interpreted)")
        r = self._last_readings[index]
        old = r.inference.label
        label = Label(command or old.command, dsr or old.dsr, ssr or old.ssr)
        if r.observation is not None:
            self.model.learn(r.observation, label)
        ins = self.last_instructions[index] if index < len(self.last_instructions) else None
        fixed = replace(ins, command=label.command, dsr=None if label.dsr == "none" else label.dsr,
                        ssr=None if label.ssr == "none" else label.ssr) if ins else None
        if fixed is None:
            raise IndexError(f"instruction {index} was not issued")
        self.last_instructions = tuple(fixed if k == index else x for k, x in enumerate(self.last_instructions))
        return fixed

    # ------------------------------------------------------------------ fresh utterances
    def _robot_room(self) -> str | None:
        return self._expected_room if self._expected_room is not None else self.kb.robot_room()

    def _fresh(self, text: str, tokens, note: str) -> Interpretation:
        self.pending = None
        work = _Work(text, [list(tokens[a:b]) for a, b in segments(tokens)], self.refs, self._robot_room(),
                     self._expected_held, self._held_known, note=note, tokens=list(tokens),
                     before=(self._expected_room, self._expected_held, self._held_known, self.refs,
                             len(self._came_from)))
        return self._continue(work)

    def _continue(self, work: _Work) -> Interpretation:
        """Interpret what is left of an utterance; stop at the first thing that needs a question."""
        while work.rest:
            seg = work.rest.pop(0)
            if not [t for t in seg if t.tags[0] != "FIL"]:
                continue
            ctx = SequenceContext(self.kb, self.model, work.refs, self.turn, work.room,
                                  previous_room=next((r for r in reversed(self._came_from) if r != work.room), None),
                                  origins=self.origins, held=work.held, held_known=work.held_known,
                                  exhaustive=self.exhaustive, sent_room=self._sent_room)
            cand = extract_segment(seg, ctx)
            if not cand.readings:
                alt = feedback_alteration(seg, [*self.last_instructions, *work.done])
                if alt is not None:
                    work.done.append(alt)
                continue
            explained = [r for r in cand.readings if r.explanation]  # impossible requests: say why
            acting = [r for r in cand.readings if not r.explanation]
            last = [*self.last_instructions, *work.done]
            instructions, kept, loose, ends = assemble(acting, [seg] * len(acting), work.utterance, self.kb, last)
            if explained and not instructions:
                loose = []  # constraints of an impossible request alter nothing
            for k, r in enumerate(kept):
                settled = settle_by_constraints(r, instructions[k], self.kb, self.model)
                if settled is not None:  # "grab the medicine but go inside my room": the one in my room
                    r, instructions[k] = settled
                    kept[k] = r
                question = self._question_for(r)
                if question is not None:
                    work.explained += [e.explanation for e in explained if e.sentence.start < ends[k]]
                    self._remember_origins(kept[:k + 1])
                    work.done += instructions[:k]
                    work.done_readings += kept[:k]
                    gctx = r.context
                    work.refs, work.room = gctx.refs, gctx.robot_room
                    work.held, work.held_known = gctx.holding(), True
                    work.rest.insert(0, seg[ends[k]:])  # after the goal's own constraints
                    return self._ask(work, instructions[k], r, question)
            self._remember_origins(kept)
            work.explained += [e.explanation for e in explained]
            work.done += instructions
            work.done_readings += kept
            work.refs, work.room = cand.refs, cand.final_room
            work.held, work.held_known = cand.final_held, True
            if loose:  # constraints with no goal in this run: they alter the last instruction
                if work.done:
                    work.done[-1] = replace(work.done[-1], constraints=work.done[-1].constraints + tuple(loose))
                elif self.last_instructions:
                    prev = self.last_instructions[-1]
                    work.done.append(replace(prev, constraints=prev.constraints + tuple(loose), text=work.utterance))
        if not work.done:
            if work.explained:
                self.refs = work.refs
                return self._say(self._answer_text or work.utterance, " ".join(work.explained) + work.note)
            return self._say(work.utterance, self._not_understood(tokenize(work.utterance)) + work.note)
        return self._issue(work)

    def _question_for(self, r: Reading) -> tuple[str, str, tuple[str, ...], int | None] | None:
        if r.flags == {MULTIPLE} and r.pending_slot is not None:
            g = r.grounds[r.pending_slot]
            cands = phrasing.spoken_order(self.kb, g.noun or "one", g.candidates)
            return "which", phrasing.which_question(self.kb, g.noun or "one", cands), cands, r.pending_slot
        if r.flags == {LOW_PROBABLE}:
            slot = next((i for i, g in enumerate(r.grounds) if LOW_PROBABLE in g.flags or g.ppas), None)
            if slot is None:
                return None
            g = r.grounds[slot]
            cands = g.candidates or g.ids
            if g.quantity and g.quantity > len(cands) > 1:  # "the three jars" with two jars: those two?
                n = next((w for w, v in lx.NUMBERS.items() if v == len(cands)), str(len(cands)))
                nouns = g.noun if g.noun.endswith("s") else g.noun + "s"
                said = "both of them" if len(cands) == 2 else f"all {n}"
                return "confirm", f"I can only see {n} {nouns}. Do you mean {said}?", tuple(cands), slot
            if len(cands) == 1:
                return "confirm", f"I couldn't find {g.text}. Do you mean {phrasing.name(self.kb, cands[0])}?", \
                    tuple(cands), slot
            cands = phrasing.spoken_order(self.kb, g.noun, cands)
            return "which", f"I couldn't find {g.text}. " + phrasing.which_question(self.kb, g.noun, cands), \
                cands, slot
        if r.flags == {NO_GROUND}:
            slot = next((i for i, g in enumerate(r.grounds) if NO_GROUND in g.flags or not g.ids), None)
            if slot is None:
                return None
            g = r.grounds[slot]
            role = "place" if slot == len(r.grounds) - 1 and r.command in ("robot_movement", "object_movement") \
                else "object" if g.kind in ("mobile", "unknown") else "one"
            if g.noun in ("me", "i", "myself", "us", "here"):
                return "which", "Sorry, I can't find you on my map. Where are you?", (), slot
            if g.noun in ("there", "here") and role == "place":  # "put it there" with no place said yet
                what, example = ("put it", "on the table") if r.command == "object_movement" else ("go", "to the kitchen")
                return "which", f"Where should I {what}? Tell me the place, for example \"{example}\".", (), slot
            if g.anaphor is not None:  # "bring it to me" with nothing mentioned yet
                who = "who" if g.anaphor[0] == "person" else "what"
                return "which", f"Sorry, {who} do you mean by \"{g.text}\"?", (), slot
            if g.noun and self._unknown_word(g.noun):  # "credenza": ask about the word itself
                if role == "place" and r.command == "object_movement" and r.ssr in ("on", "in", "near", None):
                    role = "piece of furniture"
                article = "an" if g.noun[0] in "aeiou" else "a"
                return "which", f"I don't know what {article} '{g.noun}' is — which {role} do you mean?", (), slot
            return "which", f"Sorry, I don't know {g.text or 'that'}. Which {role} do you mean?", (), slot
        if not r.flags and (r.tied or r.inference.p_command < CONFIRM_BELOW
                            or self.model.verb_support(r.observation.verb) < MIN_VERB_SUPPORT):
            return "confirm", "", (), None
        return None

    def _unknown_word(self, noun: str) -> bool:
        """A head noun neither the map, the synonym lexicon nor the grammar's lexicon knows."""
        words = noun.split()
        head = words[-1] if words else noun
        return not (head in self._vocab or head in _SYNONYMS or head in lx.GENERIC_NOUNS
                    or head in lx.DIRECTION_NOUNS or head in lx.WALL_NOUNS or self.kb.lookup(head)
                    or (head.endswith("s") and head[:-1] in self._vocab))

    def _ask(self, work: _Work, draft: Instruction, r: Reading, question) -> Interpretation:
        kind, qtext, cands, slot = question
        group = tuple(cands) if kind == "confirm" and slot is not None and len(cands) > 1 else ()
        suggested = cands[0] if kind == "confirm" and slot is not None and cands and not group else None
        if kind == "confirm" and slot is None:
            qtext = f"Would you like me to {phrasing.verb_phrase(draft, self.kb)}?"
            cands = (draft.figure,) if draft.figure != ROBOT else tuple(draft.reference)
        self.pending = _Pending(kind, qtext, tuple(cands), r.grounds[slot].noun if slot is not None else "",
                                r, slot, draft, work, suggested=suggested, open_choice=(kind == "which" and not cands),
                                group=group)
        clar = Clarification(kind=kind, text=qtext, candidates=tuple(cands))
        said, work.explained = " ".join([*work.explained, qtext]), []
        return Interpretation(utterance=self._answer_text or work.utterance, instructions=tuple(work.done),
                              clarification=clar, reply=said, turn=self.turn)

    # ------------------------------------------------------------------ answers
    def _answer(self, text: str, tokens) -> Interpretation | None:
        p = self.pending
        assert p is not None
        words = [t.text for t in tokens]
        choosing = bool(words) and words[0] in ("the", "that", "this") and ("one" in words[:4] or "ones" in words[:4])
        has_instruction = not choosing and self._parses_as_instruction(tokens)  # "the one holding the cup"
        described = phrasing.describe_candidates(self.kb, p.noun or "one", p.candidates[:6]) \
            if p.kind == "which" and len(p.candidates) > 1 else []
        ans = clarify.parse_answer(tokens, p.candidates, self.kb, suggested=p.suggested,
                                   open_choice=p.open_choice, has_instruction=has_instruction,
                                   descriptions=described)
        if ans.kind == "new":
            self.pending = None
            return None
        if ans.kind in ("unclear", "narrow", "no") and normalize.correction_marker([t.text for t in tokens], 0):
            corrected = self._correction(text, list(tokens), pending=p)  # "sorry, I meant the study"
            if corrected is not None:
                return corrected
        if p.kind == "confirm" and p.slot is not None and p.group and ans.kind in ("yes", "all"):
            ans = clarify.Answer("all", narrowed=p.group)  # "Do you mean both of them?" - "yes"
        elif p.kind == "confirm" and p.slot is not None and ans.kind == "yes":
            ans = clarify.Answer("choose", p.suggested)  # "Do you mean the bookcase?" - "yes"
        if p.kind == "confirm" and p.slot is None:
            if ans.kind in ("yes", "choose"):
                if p.reading.observation is not None:  # the user confirmed: learn it (online learning)
                    self.model.learn(p.reading.observation, p.reading.inference.label)
                return self._complete(text, p.draft, p.reading)
            if ans.kind == "no":
                self.pending = None
                return self._say(text, "Okay, I won't. What would you like me to do?")
        elif ans.kind == "no" and "other" not in text.lower():
            self.pending = None
            return self._say(text, f"Okay, I'll leave the {p.noun or 'it'} for now. What would you like me to do?")
        elif ans.kind == "choose" and ans.choice is not None:
            fixed = reinterpret(p.reading, p.slot, ans.choice, p.reading.context, self.model)
            why = explanation(fixed, self.kb)
            if why is not None:  # the chosen one cannot be moved: say so, the question is closed
                self.pending = None
                return self._say(text, why)
            if fixed.valid and p.reading.constraint_of is not None:  # the answer named a constraint's reference
                self.refs = self.refs.add(self.turn, [ans.choice])
                filled = replace(p.draft, constraints=p.draft.constraints + (constraint_from(fixed, avoid=p.reading.avoid),))
                goal = p.reading.constraint_of
                follow = self._question_for(goal) if goal.flags == {MULTIPLE} else None
                if follow is not None:  # "take the cup to the kitchen, avoiding the table": now which cup
                    self._answer_text = text
                    try:
                        return self._ask(p.work, filled, goal, follow)
                    finally:
                        self._answer_text = None
                return self._complete(text, filled, goal)
            if fixed.valid:
                self.refs = self.refs.add(self.turn, [ans.choice])
                extra = [c for c in p.draft.constraints if c not in p.reading.constraints]  # the goal's own
                return self._complete(text, reading_instruction(fixed, p.draft.text, extra), fixed)
            follow = self._question_for(fixed)
            if fixed.flags == {MULTIPLE} and follow is not None:
                self.refs = self.refs.add(self.turn, [ans.choice])
                p.work.refs = p.work.refs.add(self.turn, [ans.choice])
                self._answer_text = text
                try:
                    return self._ask(p.work, p.draft, fixed, follow)
                finally:
                    self._answer_text = None
        elif ans.kind == "all" and p.slot is not None:
            group = reinterpret_group(p.reading, p.slot, ans.narrowed, p.reading.context, self.model)
            if group.valid and len(group.figures) > 1 and p.reading.constraint_of is None:
                self.refs = self.refs.add(self.turn, list(ans.narrowed))
                extra = [c for c in p.draft.constraints if c not in p.reading.constraints]
                return self._complete(text, reading_instruction(group, p.draft.text, extra), group)
            follow = self._question_for(group) if group.flags == {MULTIPLE} else None
            if follow is not None and p.reading.constraint_of is None:  # "all of them" - "which sink?"
                self.refs = self.refs.add(self.turn, list(ans.narrowed))
                p.work.refs = p.work.refs.add(self.turn, list(ans.narrowed))
                self._answer_text = text
                try:
                    return self._ask(p.work, p.draft, group, follow)
                finally:
                    self._answer_text = None
        if ans.kind == "narrow":
            p.candidates = phrasing.spoken_order(self.kb, p.noun or "one", ans.narrowed)
            p.question = phrasing.which_question(self.kb, p.noun or "one", p.candidates)
        p.queries += 1
        if p.queries > clarify.MAX_QUERIES:
            self.pending = None
            noun = p.noun or "one"
            return self._say(text, f"I'm sorry, I still can't tell which {noun} you mean, so I'll leave it for now. "
                                   "What else can I do for you?")
        hint = "" if ans.kind == "narrow" else (" Please say, for example, \"the first one\"." if p.candidates else "")
        clar = Clarification(kind=p.kind, text=p.question + hint, candidates=p.candidates)
        return Interpretation(utterance=text, clarification=clar, reply=clar.text, turn=self.turn)

    def _complete(self, text: str, filled: Instruction, reading: Reading) -> Interpretation:
        """The question is settled: record the instruction and read the rest of the utterance."""
        p = self.pending
        assert p is not None
        self.pending = None
        work = p.work
        figures = referent_order(reading.figures, self.kb) if len(reading.figures) > 1 else [filled.figure]
        work.done.extend(replace(filled, figure=f) for f in figures)  # a plural figure: one per referent
        work.done_readings.extend([reading] * len(figures))
        work.refs = work.refs.add(self.turn, reading.mentioned)
        work.room = _room_after(reading, self.kb, work.room)
        work.held, work.held_known = _held_after(reading, work.held), True
        self._answer_text = text
        try:
            return self._continue(work)
        finally:
            self._answer_text = None

    def _parses_as_instruction(self, tokens) -> bool:
        ctx = SequenceContext(self.kb, self.model, self.refs, self.turn, self._robot_room())
        cand = extract_segment(tokens, ctx)
        return any(r.observation is not None and self.model.known_verb(r.observation.verb) for r in cand.readings)

    # ------------------------------------------------------------------ output
    def _issue(self, work: _Work) -> Interpretation:
        instructions = list(work.done)
        before = self._robot_room()
        if before is not None and work.room != before and any(
                i.command in ("robot_movement", "object_movement", "object_retrieval") for i in instructions):
            self._came_from.append(before)
        self.refs = work.refs
        self._expected_room = work.room
        if work.room is not None and any(i.command in ("robot_movement", "object_movement", "object_retrieval")
                                         for i in instructions):
            self._sent_room = work.room
        self._expected_held, self._held_known = work.held, work.held_known
        self.last_instructions = tuple(instructions)
        self._last_readings = list(work.done_readings)
        self._last_tokens, self._before_last = work.tokens, work.before
        phrases = [phrasing.verb_phrase(i, self.kb) for i in instructions]
        prefix = "Ok, " if self._answer_text else "Okay, "
        reply = prefix + "I'll " + ", then ".join(phrases) + "." + "".join(" " + e for e in work.explained) + work.note
        return Interpretation(utterance=self._answer_text or work.utterance, instructions=tuple(instructions),
                              reply=reply, turn=self.turn)

    def _say(self, text: str, reply: str) -> Interpretation:
        return Interpretation(utterance=text, reply=reply, turn=self.turn)

    def _not_understood(self, tokens) -> str:
        words = [t.text for t in tokens]
        if any(w in ("thanks", "thank") for w in words):
            return "You're welcome."
        if words and words[0] in clarify.YES | clarify.NO and len(words) <= 3:
            return "I haven't asked anything. What would you like me to do?"
        return ("Sorry, I didn't understand that as something I can do. You could say, for example, "
                "\"go to the kitchen\" or \"bring me the cup\".")

    def _remember_origins(self, readings: list[Reading]) -> None:
        for r in readings:
            for g in r.grounds:
                for gid in g.ids:
                    if gid in self.origins or gid == ROBOT:
                        continue
                    try:
                        info = self.kb.entity(gid)
                    except KeyError:
                        continue
                    if info.kind == "mobile" and (info.on or info.room):
                        self.origins[gid] = info.on or info.room


_ALSO_LEADS = frozenset({"and", "also", "plus"})
_ALSO_TAILS = (("too",), ("as", "well"), ("also",), ("aswell",))


def _additive(tokens: list[Token]) -> list[Token] | None:
    """The noun phrase of "and the remote too" / "the remote as well" / "also the jug" (no verb),
    else None."""
    rest = [t for t in tokens if t.tags != ("END",) and t.text not in ("please", "thanks")]
    lead = bool(rest) and rest[0].text in _ALSO_LEADS
    if lead:
        rest = rest[1:]
    tail = next((p for p in _ALSO_TAILS if [t.text for t in rest[-len(p):]] == list(p)), None)
    if tail is not None:
        rest = rest[:-len(tail)]
    if not (lead or tail) or not rest or rest[0].tags[0] not in ("DET", "POSS"):
        return None
    if any("V" in t.tags and t.text in lx.VERBS for t in rest) or any(t.text in ("one", "ones") for t in rest):
        return None
    return rest


def _answer_like(tokens: list[Token]) -> bool:
    """"the left one", "the one nearer the door", "the second one": a choice, without a verb."""
    words = [t.text for t in tokens]
    return bool(words) and words[0] in ("the", "that", "this") and any(
        w in ("one", "ones", "other") or w in lx.ORDINALS for w in words) and not any(
        t.tags == ("V",) for t in tokens)


def _join(tokens: list[Token]) -> str:
    """Words back into text that tokenizes to the same words ("do" + "n't" → "don't")."""
    out: list[str] = []
    for t in tokens:
        if t.text in ("n't", "'s", "'d", "'ll", "'re", "'ve") and out:
            out[-1] += t.text
        elif t.tags == ("END",) and out:
            out[-1] += t.text
        else:
            out.append(t.text)
    return " ".join(out)


def cancel_instruction(text: str) -> Instruction:
    """First instruction of an utterance that calls off what the robot was doing or about to do
    ("forget it", "no wait, the living room"): whoever runs instructions stops the running task
    and drops the queued ones, and runs nothing for this one itself."""
    return Instruction(command="robot_movement", alteration=CANCEL, text=text, probability=1.0)


def is_cancel(ins: Instruction) -> bool:
    return ins.alteration == CANCEL
