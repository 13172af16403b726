"""Spoken language cleaned up before it is read: disfluency, self-corrections, synonyms.

People, older adults especially, do not speak in the sentences our grammar was written for:
"um, could you, you know, go, go to the kitchen for me, thanks". None of that changes what is
asked, so it goes before tagging. Everything here works on tokens, which keep their character
offsets into the original text: the words the user said stay what the robot quotes back.

In order (``clean``):
 1. **fillers and asides**: "um", "uh", "er", "oh", "you know" (not "do you know"), "I guess",
    "what's it called", a placeholder ("the thingy, the remote"), "like" (not "I'd like");
 2. **restarts**: a fragment broken off at a dash or "..." that ends in a word that cannot end
    a phrase is dropped when a verb follows ("take the — bring me the cup") and repaired when
    the phrase is said again ("put it on the — on the counter"); a noun phrase said again after
    a dash corrects it ("this plate- er, this cup"); a determiner followed straight by a verb
    ("take the bring me the cup") starts over too; an ellipsis ends no sentence;
 3. **repeats**: a run of up to six words said twice in a row ("go, go to the", "to the, to
    the kitchen") is said once;
 4. **indirect requests**: "would you mind bringing …", "I'd like you to …", "could I have X"
    (= bring me X), "be a dear and …" read as the plain imperative;
 5. **synonyms** (``dialogue.synonyms``): a word the map does not use ("settee", "telly",
    "kitchenette") becomes the map's word for the same thing ("couch", "tv", "kitchen");
 6. **self-corrections inside the utterance**: "go to the kitchen, no wait, the living room",
    "bring me the cup — sorry, I mean the mug", "put it on the table, actually on the desk":
    the phrase after the marker replaces the phrase of the same kind before it (a preposition
    phrase replaces the last preposition phrase; a noun phrase the last noun phrase naming the
    same kind of thing: a room for a room, furniture for furniture, an object for an object);
    after a marker a new verb starts the instruction over;
 7. **put it back** phrasings: "return it to where it was", "put that back where you found
    it", "take it back to where it came from" read as "put it back" (its recorded origin);
 8. **trailing politeness**: "please", "thanks", "thank you", "for me", "if you don't mind",
    "that'd be great" at the end of an instruction;
 9. **verbs** training has hardly seen, read as the common verb of their frame ("hang X in Y"
    → put, "nip to the kitchen" → go), when the model's verb counts are given.

Cancellations ("forget it", "oh, never mind, leave it", "forget that, put it back", "scrap that,
I've found it", "stop right there") are found by ``is_cancel`` / ``split_cancel`` on the cleaned
tokens; a remark after one that asks for nothing ("it doesn't matter", "she's got it") keeps it a
cancellation. Each step is one pass over the
tokens: a short utterance is cleaned in about a tenth of a millisecond.
"""
from __future__ import annotations

import re
from collections.abc import Sequence

from dialogue import lexicon as lx
from dialogue.kb import KnowledgeBase
from dialogue.pos_tagger import Token, tokenize
from dialogue.synonyms import first_words, in_lexicon, known_words, map_verb, map_word

FILLER_WORDS = frozenset("um umm uh uhh uhm er erm err hmm hm mm mmm ah eh ahh oh ooh".split())
# Placeholder nouns said while searching for a word; before another noun phrase they are an aside.
PLACEHOLDERS = frozenset("thingy thingummy thingamajig thingamabob whatsit whatchamacallit doodah doohickey "
                         "gizmo thing".split())
FILLER_PHRASES: tuple[tuple[str, ...], ...] = tuple(sorted((
    ("you", "know", "what"), ("you", "know"), ("i", "guess"), ("let", "me", "see"), ("let", "me", "think"), ("kind", "of"), ("sort", "of"),
    ("what", "'s", "it", "called"), ("what", "is", "it", "called"), ("what", "do", "you", "call", "it"),
    ("what", "'s", "the", "word"), ("what", "do", "you", "call", "them"), ("what", "'s", "its", "name"),
    ("whatchamacallit",), ("whatsit",), ("how", "do", "you", "say"), ("where", "was", "i"),
    ("what", "was", "i", "saying"), ("if", "you", "see", "what", "i", "mean"), ("bless", "you"),
), key=len, reverse=True))
_NOT_FILLER_BEFORE = frozenset({"do", "did", "if", "what", "would", "will", "can", "could", "a", "the", "that",
                                "this", "some", "any", "what's"})
RESTART_MARKS = ("—", "–", "--", " - ", "..", "…")
# Markers of a self-correction; the longest match is taken.
CORRECTION_MARKERS: tuple[tuple[str, ...], ...] = tuple(sorted((
    ("no", "wait"), ("wait", "no"), ("no", "sorry"), ("sorry", "i", "mean"), ("sorry", "i", "meant"),
    ("i", "mean"), ("i", "meant"), ("sorry",), ("actually",), ("or", "rather"), ("rather",), ("oops",), ("whoops",), ("oopsie",),
    ("no", "no"), ("no",), ("make", "that"), ("i", "said"), ("correction",), ("scratch", "that"),
    ("sorry", "no"), ("no", "i", "mean"), ("no", "i", "meant"), ("no", "actually"), ("actually", "no"),
    ("hang", "on"), ("oh", "no"), ("um", "no"), ("or", "actually"), ("sorry", "not"),
    ("i", "meant", "to", "say"), ("what", "i", "meant", "was"), ("i", "should", "have", "said"),
    ("i", "am", "sorry"), ("i", "'m", "sorry"), ("i", "am", "so", "sorry"), ("so", "sorry"),
    ("how", "about"), ("what", "about"), ("make", "it"), ("better", "make", "that"), ("better", "make", "it"), ("let", "'s", "say"),
    ("let", "us", "say"), ("change", "that", "to"), ("change", "it", "to"),
    ("hold", "on"), ("no", "hold", "on"), ("my", "mistake"), ("my", "bad"), ("silly", "me"), ("my", "error"),
    ("wait", "a", "minute"), ("wait", "a", "sec"), ("hang", "on", "a", "minute"), ("hold", "on", "a", "minute"),
    ("on", "second", "thoughts"), ("on", "second", "thought"), ("second", "thoughts"),
    ("wrong", "room"), ("wrong", "one"), ("wrong", "place"), ("wrong", "table"), ("wrong", "thing"),
    ("that", "'s", "wrong"), ("that", "'s", "the", "wrong", "one"), ("that", "'s", "the", "wrong", "room"),
    ("that's", "wrong"), ("that's", "the", "wrong", "one"), ("that's", "the", "wrong", "room"),
    ("that", "'s", "not", "right"), ("that's", "not", "right"),
), key=len, reverse=True))
_END_OF_PHRASE_BAD = ("DET", "POSS", "CC", "OF")
_PUT_BACK_TAILS: tuple[tuple[str, ...], ...] = tuple(sorted((
    ("to", "where", "it", "was"), ("where", "it", "was"), ("back", "where", "it", "was"),
    ("back", "to", "where", "it", "was"), ("to", "where", "you", "found", "it"), ("where", "you", "found", "it"),
    ("back", "where", "you", "found", "it"), ("back", "to", "where", "you", "found", "it"),
    ("to", "where", "it", "came", "from"), ("where", "it", "came", "from"), ("back", "where", "it", "came", "from"),
    ("back", "to", "where", "it", "came", "from"), ("to", "its", "place"), ("back", "to", "its", "place"),
    ("back", "in", "its", "place"), ("in", "its", "place"), ("to", "where", "it", "belongs"),
    ("where", "it", "belongs"), ("back", "where", "it", "belongs"), ("to", "where", "you", "got", "it"),
    ("where", "you", "got", "it"), ("back", "where", "you", "got", "it"), ("back", "to", "where", "you", "got", "it"),
    ("to", "where", "it", "was", "before"), ("where", "it", "was", "before"), ("to", "its", "original", "place"),
    ("back", "to", "its", "original", "place"), ("to", "where", "it", "used", "to", "be"),
    ("where", "it", "used", "to", "be"), ("back", "to", "where", "it", "was", "before"),
    ("back", "where", "it", "was", "before"), ("to", "where", "it", "came", "from", "originally"),
), key=len, reverse=True))
_POLITE_TAILS: tuple[tuple[str, ...], ...] = tuple(sorted((
    ("please",), ("thanks",), ("thank", "you"), ("thankyou",), ("for", "me"), ("if", "you", "would"),
    ("if", "you", "could"), ("if", "you", "can"), ("if", "you", "do", "n't", "mind"), ("if", "you", "please"),
    ("would", "you"), ("could", "you"), ("will", "you"), ("thanks", "a", "lot"), ("thank", "you", "very", "much"),
    ("cheers",), ("dear",), ("love",), ("ta",), ("now",), ("for", "me", "please"), ("when", "you", "can"),
    ("ok",), ("okay",), ("alright",), ("right", "away"), ("many", "thanks"), ("thanks", "so", "much"),
    ("if", "possible"), ("that", "would", "be", "great"), ("that", "'d", "be", "great"), ("my", "dear"),
    ("that'd", "be", "great"), ("that'd", "be", "lovely"), ("that'd", "be", "nice"), ("that", "would", "be", "lovely"),
    ("that", "would", "be", "nice"), ("if", "you", "would", "be", "so", "kind"), ("ta", "very", "much"),
    ("pet",), ("darling",), ("sweetheart",), ("sweetie",), ("dearie",), ("duck",), ("hun",), ("honey",),
    ("mate",), ("my", "love"), ("my", "darling"), ("love", "of", "mine"),  # endearments said to the robot
), key=len, reverse=True))
# Cancellations: optional lead words, a core phrase, optional trailing politeness. A core that may
# be followed by what to do instead ("forget that, put it back") is a lead core; "leave it",
# "stop" or "don't" only cancel on their own ("leave it on the table" is a put).
_CANCEL_LEAD_WORDS = frozenset("oh ah actually no nah ok okay sorry well um erm er wait hmm right look just "
                               "please oops whoops oopsie honestly alright".split())
_CANCEL_LEAD_PHRASES: tuple[tuple[str, ...], ...] = (("on", "second", "thought"), ("on", "second", "thoughts"),
                                                     ("hang", "on"), ("hold", "on"), ("you", "know", "what"))
_CANCEL_CORES: tuple[tuple[str, ...], ...] = tuple(sorted({tuple(p.split()) for p in """
forget it|forget that|forget this|forget about it|forget about that|forget about this|forget the last one
forget what i said|forget the whole thing|forget all that|forget all of that|forget everything|forget the last thing
never mind|never mind that|never mind it|nevermind|nevermind that|cancel it|cancel that|cancel this
cancel the last one|cancel everything|cancel the request|cancel the last request|cancel my request
scrap it|scrap that|scrap this|scratch it|scratch that|scratch this|ignore it|ignore that|ignore this
ignore me|ignore what i said|do n't bother|do n't do it|do n't do that|do n't worry|do n't worry about it
do n't worry about that|abort|abort that|undo it|undo that|call it off|skip it|skip that|drop that
belay that|belay it|scrub that|strike that|disregard that|disregard it|do n't go|do n't go there
i changed my mind|i 've changed my mind|i have changed my mind|changed my mind|i change my mind
let 's not|let us not|no need|there 's no need|not needed|that 's not needed|no need for that
""".replace("\n", "|").split("|") if p.strip()}, key=len, reverse=True))
_CANCEL_ALONE = frozenset({("leave", "it"), ("leave", "it", "for", "now"), ("stop",), ("stop", "it"),
                           ("stop", "that"), ("cancel",), ("do", "n't"), ("no", "thanks"), ("not", "now"),
                           ("no", "thank", "you"), ("leave", "that"), ("do", "n't", "then"),
                           ("stop", "right", "there"), ("stop", "there"), ("stop", "where", "you", "are"),
                           ("hold", "it"), ("halt",), ("stay", "where", "you", "are"), ("stop", "stop")})
_CANCEL_TAIL_WORDS = frozenset("please then thanks thank you for now after all anyway love dear actually instead "
                               "sorry ok okay too either".split())


def _cancel_core(words: Sequence[str], k: int) -> tuple[int, bool] | None:
    """(index after the cancellation, whether something may follow) for a cancellation at ``k``."""
    while k < len(words):
        if _match(words, k, _CANCEL_CORES) is not None:
            break  # "no need": the core, not the lead word "no"
        lead = _match(words, k, _CANCEL_LEAD_PHRASES)
        if lead is not None:
            k += len(lead)
        elif words[k] in _CANCEL_LEAD_WORDS:
            k += 1
        else:
            break
    core = _match(words, k, _CANCEL_CORES)
    if core is not None:
        return k + len(core), True
    alone = next((p for p in sorted(_CANCEL_ALONE, key=len, reverse=True) if tuple(words[k:k + len(p)]) == p), None)
    if alone is not None:
        return k + len(alone), False
    return None


def _only_tail(words: Sequence[str]) -> bool:
    return all(w in _CANCEL_TAIL_WORDS or w in (".", "!", ";", "?") for w in words)


_SYNONYM_WORDS = known_words() - lx.FILLERS - lx.DETERMINERS - lx.POSSESSIVES - frozenset(lx.PREPOSITIONS) \
    - frozenset(lx.PRONOUNS)  # "telly": the suffix rules tag it a filler adverb
_FIRST_WORDS = first_words()  # words a synonym phrase may start with (and their plurals' singulars)


def _is_prep(tag: str) -> bool:
    """Preposition tags are P + flags (Pp, Psp, Ppt…); PRO and POSS only look alike."""
    return tag.startswith("P") and tag not in ("PRO", "POSS")


def _retag(text: str, start: int, end: int, vocab: frozenset[str]) -> list[Token]:
    """Tokens for replacement words, placed at the span of the words they replace."""
    return [Token(t.text, start, end, t.tags, t.owner, t.amount) for t in tokenize(text, vocab)]


def _words(tokens: Sequence[Token]) -> list[str]:
    return [t.text for t in tokens]


_BY_FIRST: dict[int, dict[str, tuple[tuple[str, ...], ...]]] = {}


def _match(words: Sequence[str], k: int, phrases: Sequence[tuple[str, ...]]) -> tuple[str, ...] | None:
    """The longest of ``phrases`` that starts at word ``k`` (phrases indexed by their first word)."""
    if k >= len(words):
        return None
    index = _BY_FIRST.get(id(phrases))  # phrases are module constants: their ids stay theirs
    if index is None:
        grouped: dict[str, list[tuple[str, ...]]] = {}
        for p in phrases:
            grouped.setdefault(p[0], []).append(p)
        index = _BY_FIRST[id(phrases)] = {w: tuple(sorted(ps, key=len, reverse=True)) for w, ps in grouped.items()}
    for p in index.get(words[k], ()):
        if tuple(words[k:k + len(p)]) == p:
            return p
    return None


# --------------------------------------------------------------------------- steps
# Idioms of self-correction said as a clause of their own, read as the marker "I mean".
_MARKER_IDIOMS: tuple[tuple[str, ...], ...] = (("i", "tell", "a", "lie"), ("i", "'m", "telling", "a", "lie"),
                                              ("i", "am", "telling", "a", "lie"))


def drop_fillers(tokens: Sequence[Token]) -> list[Token]:
    out: list[Token] = []
    words = _words(tokens)
    k = 0
    while k < len(tokens):
        w = words[k]
        idiom = _match(words, k, _MARKER_IDIOMS)
        if idiom is not None:  # "sorry, I tell a lie, the magazine"
            span = tokens[k:k + len(idiom)]
            out += [Token("i", span[0].start, span[0].end, ("PRO",)), Token("mean", span[-1].start, span[-1].end, ("V",))]
            k += len(idiom)
            continue
        if w in FILLER_WORDS:
            k += 1
            continue
        p = _match(words, k, FILLER_PHRASES)
        restated = p == ("you", "know") and k > 0 and tokens[k - 1].tags[0] in ("DET", "POSS") \
            and k + 2 < len(words) and tokens[k + 2].tags[0] in ("DET", "POSS")  # "the, you know, the cup"
        if p is not None and (k == 0 or words[k - 1] not in _NOT_FILLER_BEFORE or len(p) > 2 or restated) and \
                not (p[0] in ("kind", "sort") and (k == 0 or words[k - 1] in lx.DETERMINERS)):
            if not (p == ("you", "know") and k + 2 < len(words) and words[k + 2] in ("where", "what", "how")):
                k += len(p)
                continue
        if w in PLACEHOLDERS and k + 1 < len(words) and tokens[k + 1].tags[0] in ("DET", "POSS") \
                and k > 0 and tokens[k - 1].tags[0] in ("DET", "POSS"):
            k += 1  # "get me the thingy, the remote"
            continue
        if w == "hand" and k > 0 and words[k - 1] in ("left", "right") and k + 1 < len(words) \
                and words[k + 1] not in lx.PRONOUNS:
            k += 1  # "the right-hand one", "the left hand side"
            continue
        if w == "like" and (k == 0 or words[k - 1] not in ("would", "'d", "i", "you", "looks", "look")):
            k += 1  # "bring me, like, the cup"; "I'd like the cup" keeps it
            continue
        out.append(tokens[k])
        k += 1
    return out


_SPACED_HYPHEN = re.compile(r"\s-|-\s")  # "this plate- er, this cup"; not "right-hand"


def _restart_at(text: str, prev: Token, nxt: Token) -> bool:
    gap = text[prev.end:nxt.start]
    return any(m in gap for m in RESTART_MARKS) or bool(_SPACED_HYPHEN.search(gap))


def drop_restarts(tokens: Sequence[Token], text: str) -> list[Token]:
    """"take the — bring me the cup" → "bring me the cup"."""
    out: list[Token] = []
    frag = 0  # where the current fragment starts in ``out``
    for k, t in enumerate(tokens):
        if t.tags == ("END",):
            if t.text == "." and (text[t.start - 1:t.start] == "." or text[t.end:t.end + 1] == "."):
                continue  # an ellipsis ("go to the... the bathroom") ends no sentence
            out.append(t)
            frag = len(out)
            continue
        if out and k > 0 and _restart_at(text, tokens[k - 1], t) and len(out) > frag \
                and out[-1].tags[0] == "N" and t.tags[0] == "N" and t.text.startswith(out[-1].text) \
                and t.text != out[-1].text:
            out[-1] = t  # "go to the hall- hallway": the word said again, whole
            frag = len(out)
            continue
        if out and k > 0 and _restart_at(text, tokens[k - 1], t) and len(out) > frag:
            last = out[-1]
            broken = last.tags[0] in _END_OF_PHRASE_BAD or _is_prep(last.tags[0]) and "t" not in last.tags[0] \
                or (last.tags == ("V",) and len(out) - frag == 1 and "V" in t.tags)
            if broken and t.tags[0] == "V":
                del out[frag:]  # "take the — bring me the cup": start over
            elif not broken and last.tags[0] == "N" and t.tags[0] in ("DET", "POSS") and k + 1 < len(tokens) \
                    and "one" not in [x.text for x in tokens[k:k + 4]]:
                # "put this plate — this cup on the table": the noun phrase said again, differently
                out += _retag("i mean", t.start, t.start, frozenset())
            elif broken and (_is_prep(t.tags[0]) or t.tags[0] in ("DET", "POSS")):
                # "put the jug on the — on the counter", "bring me the — the remote": the phrase again
                while len(out) > frag and out[-1].tags[0] in ("DET", "POSS", "A", "NUM"):
                    out.pop()
                if _is_prep(t.tags[0]) and len(out) > frag and _is_prep(out[-1].tags[0]):
                    out.pop()
            frag = len(out)
        elif out and len(out) > frag and out[-1].tags[0] in ("DET", "POSS") and t.tags == ("V",) \
                and t.text in lx.VERBS and out[-1].text not in ("that", "this"):
            j = len(out) - 1  # "take the bring me the cup": back to the broken-off verb
            while j > frag and "V" not in out[j].tags:
                j -= 1
            del out[j:]
        out.append(t)
    return out


def drop_repeats(tokens: Sequence[Token]) -> list[Token]:
    """"go, go to the", "to the, to the kitchen", "the the cup": said once."""
    out = list(tokens)
    words = _words(out)
    i = 0
    while i < len(out):
        for n in (6, 5, 4, 3, 2, 1):
            if words[i:i + n] == words[i + n:i + 2 * n] and len(words) >= i + 2 * n \
                    and all(t.tags != ("END",) for t in out[i:i + n]) \
                    and not (n == 1 and words[i] in ("no", "very", "far", "bye", "ha")) \
                    and not _step_again(words, i, n):
                del out[i:i + n]
                del words[i:i + n]
                i = max(0, i - 2)  # a repeat may complete an earlier one ("go, go, go to")
                break
        else:
            i += 1
    return out


def _step_again(words: Sequence[str], i: int, n: int) -> bool:
    """A whole step said twice on purpose: "…then turn left then turn left", "turn left, turn left
    again" (a connector starts the run, or "again" follows it), not a stammer ("go, go to the")."""
    return n >= 2 and (words[i] in ("then", "and") or words[i + 2 * n:i + 2 * n + 1] == ["again"])


_INDIRECT_LEADS: tuple[tuple[str, ...], ...] = tuple(sorted((
    ("would", "you", "be", "able", "to"), ("would", "you", "be", "so", "kind", "as", "to"),
    ("do", "you", "think", "you", "could"), ("i", "was", "wondering", "if", "you", "could"),
    ("i", "wonder", "if", "you", "could"), ("is", "it", "possible", "for", "you", "to"),
    ("is", "it", "possible", "to"), ("be", "a", "dear", "and"), ("be", "a", "love", "and"),
    ("i", "'d", "like", "you", "to"), ("i", "would", "like", "you", "to"), ("i", "want", "you", "to"),
    ("i", "need", "you", "to"), ("i", "'d", "like", "to"), ("i", "would", "like", "to"),
    ("could", "you", "possibly"), ("would", "you", "kindly"), ("can", "you", "please"),
    ("could", "you", "please"), ("would", "you", "please"), ("will", "you", "please"), ("do", "me", "a", "favour", "and"),
    ("do", "me", "a", "favor", "and"), ("i", "'d", "be", "grateful", "if", "you", "could"),
    ("would", "you", "mind"), ("do", "you", "mind"), ("if", "you", "could"), ("if", "you", "would"),
), key=len, reverse=True))
_GIVE_ME_LEADS: tuple[tuple[str, ...], ...] = tuple(sorted((
    ("can", "i", "have"), ("could", "i", "have"), ("may", "i", "have"), ("can", "i", "get"), ("could", "i", "get"),
    ("can", "we", "have"), ("could", "we", "have"), ("i", "'d", "like"), ("i", "would", "like"),
    ("i", "'d", "love"), ("i", "could", "do", "with"), ("i", "could", "use"),
    ("can", "i", "please", "have"), ("could", "i", "please", "have"), ("may", "i", "please", "have"),
    ("i", "want"),
), key=len, reverse=True))
# Idioms of going: read as "go" / "turn around".
_GO_IDIOMS: dict[tuple[str, ...], str] = {
    ("make", "your", "way"): "go", ("find", "your", "way"): "go", ("make", "tracks"): "go",
    ("turn", "on", "the", "spot"): "turn around", ("spin", "on", "the", "spot"): "turn around",
    ("turn", "around", "on", "the", "spot"): "turn around", ("spin", "around", "on", "the", "spot"): "turn around",
}
_GO_IDIOM_PHRASES = tuple(_GO_IDIOMS)


def _base_verb(word: str) -> str | None:
    """"bringing" → "bring", "putting" → "put", "taking" → "take": a known verb's -ing form."""
    if not word.endswith("ing") or len(word) < 5:
        return None
    stem = word[:-3]
    for cand in (stem, stem + "e", stem[:-1] if len(stem) > 2 and stem[-1] == stem[-2] else None):
        if cand and cand in lx.VERBS:
            return cand
    return None


def indirect_requests(tokens: Sequence[Token], vocab: frozenset[str]) -> list[Token]:
    """"Would you mind bringing me the cup" → "bringing me the cup" read as "bring me the cup";
    "could I have my book" / "I'd like the paper" → "bring me my book" / "bring me the paper"."""
    out: list[Token] = []
    words = _words(tokens)
    k = 0
    start = True
    gerunds = False  # "would you mind gathering up the books and putting them …": every -ing verb
    while k < len(tokens):
        t = tokens[k]
        if t.tags == ("END",) or t.text in ("and", "then"):
            out.append(t)
            start = True
            k += 1
            if gerunds and k < len(tokens) and (base := _base_verb(tokens[k].text)) is not None:
                out.append(Token(base, tokens[k].start, tokens[k].end, ("V",)))
                k += 1
                start = False
            continue
        idiom = _match(words, k, _GO_IDIOM_PHRASES)
        if idiom is not None:  # "make your way to the kitchen", "turn on the spot"
            span = tokens[k:k + len(idiom)]
            out += [Token(x.text, x.start, x.end, ("V",) if x.text in lx.VERBS else x.tags)
                    for x in _retag(_GO_IDIOMS[idiom], span[0].start, span[-1].end, vocab)]
            k += len(idiom)
            start = False
            continue
        if start:
            lead = _match(words, k, _INDIRECT_LEADS)
            if lead is not None and k + len(lead) < len(words):
                k += len(lead)
                nxt = tokens[k]
                base = _base_verb(nxt.text)
                if base is not None:
                    out.append(Token(base, nxt.start, nxt.end, ("V",)))
                    k += 1
                    gerunds = True
                start = False
                continue
            give = _match(words, k, _GIVE_ME_LEADS)
            if give is not None and k + len(give) < len(words):
                nxt = tokens[k + len(give)]
                if nxt.tags[0] in ("DET", "POSS", "N", "A", "NUM") or nxt.text in ("it", "that", "them", "this"):
                    span = tokens[k:k + len(give)]
                    out += _retag("bring me", span[0].start, span[-1].end, vocab)
                    k += len(give)
                    start = False
                    continue
        if t.tags[0] != "FIL" and t.text not in ("please", "you"):
            start = False
        out.append(t)
        k += 1
    return out


def says_put_back(text: str) -> bool:
    """Whether an instruction's words ask for the object's old place: "put it back (on the table)",
    "return the mug", "replace it" (``put_back_phrases`` has already turned "to where it was" into
    "back"). The planner reads the resulting ``Instruction.put_back``, never the words."""
    words = text.lower().replace(",", " ").split()
    return "back" in words or (bool(words) and words[0] in ("return", "replace"))


def put_back_phrases(tokens: Sequence[Token], vocab: frozenset[str]) -> list[Token]:
    """"return it to where it was" → "return it back"; "put it back where you found it" → "put it back"."""
    out: list[Token] = []
    words = _words(tokens)
    k = 0
    while k < len(tokens):
        p = _match(words, k, _PUT_BACK_TAILS)
        if p is not None:
            span = tokens[k:k + len(p)]
            if not any(t.text == "back" for t in out[-3:]):
                out += _retag("back", span[0].start, span[-1].end, vocab)
            k += len(p)
            continue
        out.append(tokens[k])
        k += 1
    for i, t in enumerate(out):  # "put that back": "that" is the thing, not a determiner
        if t.text in ("that", "this") and i + 1 < len(out) and out[i + 1].text == "back" and i > 0 \
                and "V" in out[i - 1].tags:
            out[i] = Token(t.text, t.start, t.end, ("PRO",))
            b = out[i + 1]
            out[i + 1] = Token(b.text, b.start, b.end, ("Ppt",))
    # "return it back" / "take it back": the verb of putting back is "put"
    for i, t in enumerate(out):
        if t.text in ("return", "take", "bring", "move", "carry", "get") and i + 2 < len(out) \
                and out[i + 2].text == "back" and out[i + 1].tags[0] in ("PRO", "N") \
                and (i + 3 == len(out) or out[i + 3].tags in (("END",),) or out[i + 3].text in ("and", "then")):
            out[i] = _retag("put", t.start, t.end, vocab)[0]
    return out


def drop_polite_tails(tokens: Sequence[Token]) -> list[Token]:
    """Trailing "please" / "thanks" / "for me" before a sentence end or the end of the utterance."""
    out = list(tokens)
    e = len(out)
    while e > 0:
        words = _words(out[:e])
        p = next((p for p in _POLITE_TAILS if e - len(p) > 0 and tuple(words[e - len(p):e]) == p
                  and out[e - len(p) - 1].tags != ("END",)
                  and not (p == ("for", "me") and out[e - len(p) - 1].text in lx.PREPOSITIONS)), None)
        if p is not None:
            del out[e - len(p):e]
            e -= len(p)
            continue
        e -= 1  # look at the end of the previous sentence
        while e > 0 and out[e].tags != ("END",):
            e -= 1
    return out


def synonyms(tokens: Sequence[Token], kb: KnowledgeBase, vocab: frozenset[str]) -> list[Token]:
    """Words the map does not know, replaced by the map's word for the same thing."""
    out: list[Token] = []
    words = _words(tokens)
    k = 0
    while k < len(tokens):
        t = tokens[k]
        if t.text in vocab and k + 1 < len(tokens) and (words[k + 1] in vocab or words[k + 1] == "of"):
            # a longer name the map uses ("glass of water", "rubbish bin") stays whole
            n = next((n for n in (4, 3, 2) if k + n <= len(tokens) and words[k + n - 1] in vocab
                      and kb.lookup(" ".join(words[k:k + n]))), 0)
            if n:
                out += tokens[k:k + n]
                k += n
                continue
        verb_here = "V" in t.tags and (k == 0 or tokens[k - 1].tags[0] not in ("DET", "POSS", "A", "N", "NUM"))
        if t.text in _FIRST_WORDS and ("N" in t.tags or t.text in _SYNONYM_WORDS) and not verb_here \
                and t.text not in lx.VERBS and t.text not in lx.PREPOSITIONS:
            hit = None
            for n in (3, 2, 1):
                if k + n > len(tokens):
                    continue
                phrase = " ".join(words[k:k + n])
                if not in_lexicon(phrase):
                    continue
                mapped = map_word(phrase, kb, vocab)  # None also when the map uses the phrase itself
                if mapped is not None:
                    hit = (n, mapped)
                break
            if hit is not None:
                n, mapped = hit
                span = tokens[k:k + n]
                # a map name is one noun phrase: its words are nouns, never verbs ("water glass")
                said = _retag(mapped, span[0].start, span[-1].end, vocab)
                if [x.text for x in said] != mapped.split():  # "washing machine" is no verb "wash"
                    said = [Token(w, span[0].start, span[-1].end, ("OF",) if w == "of" else ("N",))
                            for w in mapped.split()]
                out += [Token(x.text, x.start, x.end, ("N",)) if "N" in x.tags else x for x in said]
                k += n
                continue
        out.append(t)
        k += 1
    return out


# --------------------------------------------------------------------------- corrections
def correction_marker(words: Sequence[str], k: int) -> tuple[str, ...] | None:
    """The correction marker starting at word ``k`` ("no wait", "sorry, I meant"), if any."""
    p = _match(words, k, CORRECTION_MARKERS)
    if p is None:
        return None
    rest = words[k + len(p):]
    if p in (("no",), ("wait",), ("no", "no")) and (not rest or rest[0] in ("more", "closer", "further", "thanks")):
        return None
    if p[-1] == "on" and rest[:1] in (["to"], ["tight"], ["tightly"]):
        return None  # "hold on to the cup" is a grasp
    if p[0] in ("my", "wrong") and k > 0 and (words[k - 1] in lx.VERBS or words[k - 1] in lx.DETERMINERS):
        return None  # "bring me my bad …", "bring me the wrong one" are no markers
    return p


def _kind_of(tokens: Sequence[Token], kb: KnowledgeBase) -> str | None:
    """The kind (room / static / mobile / person) of what a noun phrase names, from its last noun."""
    words = [t.text for t in tokens if t.tags[0] in ("N", "A", "PRO") or "N" in t.tags]
    for n in range(len(words), 0, -1):
        for i in range(len(words) - n, -1, -1):
            ids = kb.lookup(" ".join(words[i:i + n]))
            if ids:
                kinds = set()
                for gid in ids:
                    try:
                        kinds.add(kb.entity(gid).kind)
                    except KeyError:
                        pass
                if len(kinds) == 1:
                    return kinds.pop()
    if words and words[-1] in ("room",):
        return "room"
    return None


def _np_starts(tokens: Sequence[Token]) -> list[int]:
    """Where noun phrases start: a determiner or possessive, or a noun after a verb/preposition."""
    out = []
    for k, t in enumerate(tokens):
        prev = tokens[k - 1].tags[0] if k else "V"
        if t.tags[0] in ("DET", "POSS") and (k == 0 or tokens[k - 1].tags[0] not in ("DET", "POSS")):
            out.append(k)
        elif t.tags[0] in ("N", "A", "NUM") and (prev == "V" or _is_prep(prev) or prev == "CC"):
            out.append(k)
        elif t.tags[0] == "PRO" and t.text not in ("you", "u", "i"):
            out.append(k)
    return out


def _np_end(tokens: Sequence[Token], k: int) -> int:
    j = k + 1
    while j < len(tokens) and (tokens[j].tags[0] in ("N", "A", "NUM", "OF") or
                               (tokens[j].tags[0] in ("DET", "POSS") and tokens[j - 1].tags[0] == "OF")):
        j += 1
    return j


def replace_phrase(before: list[Token], fix: list[Token], kb: KnowledgeBase, *,
                   one_is_head: bool = False) -> list[Token] | None:
    """``before`` with the phrase ``fix`` corrects put in place of the one it corrects, or None
    when ``fix`` starts a new instruction (a verb), which then replaces ``before`` entirely.
    ``one_is_head``: "the left one" refines the noun phrase whose head the map has several of,
    and "one" becomes that head ("the left cup")."""
    content = [t for t in fix if t.tags[0] != "FIL"]
    if one_is_head and any(t.text in ("one", "ones") for t in content):
        return _refine_one(before, content, kb)
    if not content:
        return list(before)
    first = content[0]
    if first.tags[0] == "V" and first.text in lx.VERBS or first.tags == ("V",):
        return None
    if _is_prep(first.tags[0]) and first.tags[0] != "Ppt":
        # a preposition phrase replaces the last preposition phrase
        for k in range(len(before) - 1, -1, -1):
            if _is_prep(before[k].tags[0]) and before[k].text not in ("up", "down"):
                return before[:k] + content
        return before + content
    if first.tags[0] == "NEG" or first.text == "not":
        return list(before)
    starts = _np_starts(before)
    if not starts:
        return before + content
    want = _kind_of(content, kb)
    pick = None
    if want is not None:
        for k in reversed(starts):
            if _kind_of(before[k:_np_end(before, k)], kb) == want:
                pick = k
                break
        if pick is None and want in ("mobile",):
            pick = next((k for k in starts if before[k].tags[0] != "PRO"), None)
    if pick is None:
        pick = starts[-1]
    end = _np_end(before, pick)
    if before[pick].tags[0] == "PRO":
        end = pick + 1
    return before[:pick] + content + before[end:]


def _refine_one(before: list[Token], content: list[Token], kb: KnowledgeBase) -> list[Token] | None:
    starts = [k for k in _np_starts(before) if before[k].tags[0] != "PRO"]
    best = None
    for k in starts:
        end = _np_end(before, k)
        heads = [t for t in before[k:end] if t.tags[0] == "N" or "N" in t.tags]
        if heads and len(kb.lookup(heads[-1].text)) > 1:
            best = (k, end, heads[-1])
    if best is None:
        return None
    k, end, head = best
    swapped = [Token(head.text, t.start, t.end, head.tags) if t.text in ("one", "ones") else t for t in content]
    return before[:k] + swapped + before[end:]


def apply_corrections(tokens: Sequence[Token], kb: KnowledgeBase) -> list[Token]:
    """Self-corrections inside one utterance (``replace_phrase``), left to right."""
    out: list[Token] = []
    words = _words(tokens)
    k = 0
    seg_start = 0
    while k < len(tokens):
        t = tokens[k]
        if t.tags == ("END",):
            out.append(t)
            seg_start = len(out)
            k += 1
            continue
        marker = correction_marker(words, k) if len(out) > seg_start else None
        if marker is not None and _has_content(out[seg_start:]):
            j = k + len(marker)
            while (more := correction_marker(words, j)) is not None:  # "no, sorry, I meant"
                j += len(more)
            end = j
            while end < len(tokens) and tokens[end].tags != ("END",) and correction_marker(words, end) is None:
                end += 1
            if words[k + len(marker) - 1] == "not" or (j < len(words) and words[j] == "not"):
                # "the cup, not the mug": the phrase after "not" is what was not meant
                k = end
                continue
            fixed = replace_phrase(out[seg_start:], list(tokens[j:end]), kb)
            if fixed is None:
                out = out[:seg_start] + list(tokens[j:end])
            else:
                out = out[:seg_start] + fixed
            k = end
            continue
        out.append(t)
        k += 1
    return out


_INTERJECTIONS = frozenset("sorry oops actually no wait hmm well oh ok okay right whoops hang".split())


def _has_content(tokens: Sequence[Token]) -> bool:
    """Whether there is an instruction to correct (not just "sorry" before "I meant")."""
    return any(t.tags[0] == "V" and t.text not in _INTERJECTIONS for t in tokens)


def is_cancel(tokens: Sequence[Token]) -> bool:
    """"forget it", "never mind", "oh, cancel that, please": the utterance calls the last request off."""
    words = _words(tokens)
    got = _cancel_core(words, 0)
    if got is None:
        return False
    end, _ = got
    if _only_tail(words[end:]):
        return True
    tail = [w for w in words[end:] if w not in (".", "!", ";")]
    if tail[:1] in (["i"], ["we"]) and len(tail) > 1 and tail[1] in ("will", "'ll", "can", "am", "'m", "shall"):
        return True  # "don't bother, I'll get them myself later"
    if _aside(tail):
        return True  # "scrap that, I've found it", "leave it, it doesn't matter"
    rest = [w for w in words[end:] if w not in ("and", "just", ".", "!", ";")]
    again = _cancel_core(rest, 0)  # "never mind, leave it"
    return again is not None and _only_tail(rest[again[0]:])


_ASIDE_SUBJECTS = frozenset({"i", "we", "it", "that", "there", "this", "he", "she", "they"})


def _aside(tail: Sequence[str]) -> bool:
    """A remark after a cancellation that asks for nothing: a subject first ("I've found it", "it
    doesn't matter", "that's fine"), no noun phrase (a determiner) and no place in it."""
    if tail[:2] in (["does", "n't"], ["do", "n't"]) and tail[-1:] == ["matter"]:
        return True  # "leave it, it doesn't matter" (the repeated "it" said once)
    return bool(tail) and tail[0].split("'")[0] in _ASIDE_SUBJECTS and len(tail) <= 8 and not any(
        w in lx.DETERMINERS or w in lx.POSSESSIVES or w in ("to", "into", "onto", "on", "in", "at", "by")
        for w in tail[1:])


def split_cancel(tokens: Sequence[Token]) -> tuple[bool, list[Token]]:
    """"forget that — return it to where it was": (True, the tokens after the cancellation)."""
    words = _words(tokens)
    got = _cancel_core(words, 0)
    if got is None or not got[1] or got[0] >= len(words):
        return False, list(tokens)
    rest = list(tokens[got[0]:])
    while rest and (rest[0].tags == ("END",) or rest[0].text in ("and", "just", "instead", "then", "please")):
        rest.pop(0)
    if rest and ("V" in rest[0].tags or rest[0].tags[0] == "FIL"):
        while len(rest) > 1 and rest[-1].text in ("instead", "rather"):  # "scratch that, go to the bedroom instead"
            rest.pop()
        return True, rest
    return False, list(tokens)


def verbs(tokens: Sequence[Token], support, vocab: frozenset[str]) -> list[Token]:
    """An unfamiliar verb first in its instruction read as the common verb of its frame
    ("hang my slippers in the closet" → put; "nip to the kitchen" → go)."""
    out = list(tokens)
    first = True
    for k, t in enumerate(out):
        if t.tags == ("END",) or t.text in ("and", "then"):
            first = True
            continue
        if t.tags[0] == "FIL" or t.text in ("you", "please"):
            continue
        if first and k + 1 < len(out):
            nxt = out[k + 1].tags[0]
            if out[k + 1].text == "up" and k + 2 < len(out) and out[k + 2].tags[0] in ("DET", "POSS", "PRO"):
                nxt = "DET"  # "scoop up the remote": a particle, then the object
            frame = "object" if nxt in ("DET", "POSS", "PRO", "N", "A", "NUM") else "path" if _is_prep(nxt) else ""
            mapped = map_verb(t.text, frame, support) if frame else None
            if mapped is not None:
                out[k] = Token(mapped, t.start, t.end, ("V",))
        first = False
    return out


def clean(tokens: Sequence[Token], text: str, kb: KnowledgeBase, vocab: frozenset[str],
          verb_support=None) -> list[Token]:
    """All steps of the module docstring, in order (and ``verbs`` when ``verb_support`` is given)."""
    out = drop_fillers(tokens)
    out = drop_restarts(out, text)
    out = indirect_requests(out, vocab)
    out = drop_repeats(out)
    once = synonyms(out, kb, vocab)
    out = synonyms(once, kb, vocab) if once != out else once  # "telly remote" → "tv remote" → "remote"
    out = apply_corrections(out, kb)
    out = put_back_phrases(out, vocab)
    out = drop_polite_tails(out)
    if verb_support is not None:
        out = verbs(out, verb_support, vocab)
    return out


__all__ = ["apply_corrections", "clean", "correction_marker", "is_cancel", "replace_phrase", "split_cancel"]
