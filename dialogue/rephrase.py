"""Everyday phrasings rewritten into the forms the grammar reads (before tagging; word level).

The Table 7.4 grammar has imperatives with NP and PP parameters only. People also say "let go of
it", "can I have the remote", "turn right by 90 degrees", "the magazine sitting on the sofa", "the
shelf the vase is on", "all of the books", "…, then the slippers", "the mug in the study, bring it
to me", "I'd like the jug taken to the kitchen", "the mug you're holding", "the jar that's got the red
lid", "the chairs round it", "both the jug and the radio", "the remote, the coke and the white mug",
"the red mug and the white one", "jug on the left-hand side of the table" (a note with no verb), "in
the middle of the table, set it down" (the place said first). Each rewrite below maps one such family onto the
grammar's own form, keeping every word's character span, so the rest of the pipeline (tags,
parses, grounding) is unchanged. Each is written for a class of sentences, not for one sentence.
"""
from __future__ import annotations

from dialogue import lexicon as lx

_Word = tuple[str, int, int]  # (word, start, end) in the utterance


def rephrase(words: list[_Word], text: str, known_nouns: frozenset[str] = frozenset()) -> list[_Word]:
    """All rewrites, in the order they depend on each other. ``known_nouns``: the words of the
    map's labels, for the rewrites that must know a word names a thing."""
    out = _in_time_order(_dislocated(_placed_note(_right_hand(_after_that(_fronted_place(_mind_the(words), text))), known_nouns),
                                     text), text)
    out = _intensifiers(_here_there(_angles(_ellipsis(_gerunds(_verb_phrases(_wanted_placed(_wanted_done(out))))))))
    out = _come_back(_fetch_to_place(out))
    out = _coordination(_appositive(_dative_first(_telegraphic(_part_phrases(out))), text), text)
    out = _contact_relative(_held_relative(_round_as_around(out)), known_nouns)
    out = _relatives(_room_last(out), known_nouns)
    return _quantifiers(_feature_to_head(_errand_carry(_source_and_goal(out))))


_PART_NOUNS = frozenset({"edge", "end", "side", "corner", "half", "top", "middle", "front", "back", "left", "right"})
_SEPARATORS = frozenset({".", ",", ";", ":", "-"})


def _telegraphic(words: list[_Word]) -> list[_Word]:
    """"Mug. Back edge of the desk." — a terse note with no verb: a thing, then where it goes,
    is a put ("put the mug on the back edge of the desk"). Only when no word is a verb, the
    first fragment is a bare noun phrase and the second names a place with a preposition, a
    determiner or a part of a landmark; anything else is left to be read (or not understood)."""
    w = [x[0] for x in words]
    while w and w[-1] in _SEPARATORS | {"!", "?"}:
        w, words = w[:-1], words[:-1]
    if any(v in lx.VERBS for v in w):
        return words
    s = next((k for k, v in enumerate(w) if v in _SEPARATORS), -1)
    if not 1 <= s <= 4 or s + 2 > len(w):
        return words
    first, second = words[:s], words[s + 1:]
    if any(_is_p(v) or v in _SEPARATORS for v, _, _ in first):
        return words
    lead = second[0][0]
    if not (_is_p(lead) or lead in lx.DETERMINERS or lead in lx.POSSESSIVES or lead in _PART_NOUNS):
        return words
    at = words[0][1]
    out = [("put", at, at)]
    if first[0][0] not in lx.DETERMINERS and first[0][0] not in lx.POSSESSIVES:
        out.append(("the", at, at))
    out.extend(first)
    if lead in _PART_NOUNS or not _is_p(lead):  # "back edge of the desk": a part, not the particle "back"
        out.append(("on", second[0][1], second[0][1]))
        if lead in _PART_NOUNS:
            out.append(("the", second[0][1], second[0][1]))
    return out + second


_GIVING = frozenset({"bring", "give", "hand", "pass", "fetch", "get", "carry", "take"})
_FRONTED = frozenset({"on", "onto", "in", "into", "inside", "at", "on top of"})


def _mind_the(words: list[_Word]) -> list[_Word]:
    """"…but mind the chairs", "and mind the step": a warning about a thing on the way is "avoid"
    it. Only "mind" before a determiner after "but"/"and"/"just"/"please" ("would you mind bringing
    …" asks, "never mind" cancels)."""
    w = [x[0] for x in words]
    out = list(words)
    for k in range(1, len(w) - 1):
        if w[k] == "mind" and w[k - 1] in ("but", "and", "just", "please", "though") \
                and (w[k + 1] in lx.DETERMINERS or w[k + 1] in lx.POSSESSIVES):
            out[k] = ("avoid", words[k][1], words[k][2])
    return out


def _fronted_place(words: list[_Word], text: str) -> list[_Word]:
    """"In the middle of the counter, please, set the oil down": a place said first, before a
    comma and an imperative, is where the imperative ends; it moves behind it, where the grammar
    reads a destination. Nothing moves without the comma or without a verb after it."""
    w = [x[0] for x in words]
    if len(w) < 4 or w[0] not in _FRONTED:
        return words
    for j in range(2, min(len(w) - 1, 12)):
        if "," not in text[words[j - 1][2]:words[j][1]]:
            continue
        k = j + (1 if w[j] == "please" else 0)
        if k < len(w) and w[k] in lx.VERBS and not any(v in lx.VERBS for v in w[:j]):
            return words[k:] + words[:j]
        return words
    return words
_PLACING_PREPS = frozenset({"on", "onto", "to", "into", "in", "at"})
_BELONG = frozenset({"go", "goes", "belong", "belongs", "live", "lives"})
_NOT_A_NOTE = frozenset({"you", "i", "we", "they", "he", "she", "it", "could", "can", "would", "will", "should",
                         "shall", "may", "might", "must", "let", "lets", "do", "does", "did", "please", "just",
                         "first", "then", "now", "and", "or", "but", "so", "ok", "okay", "yes", "no", "not", "n't",
                         "robot", "hey", "hi", "hello", "oh", "well", "right", "also", "pr2", "hearth"})


def _placed_note(words: list[_Word], known_nouns: frozenset[str] = frozenset()) -> list[_Word]:
    """"Jug on the left-hand side of the kitchen table", "glass of water to the back of the
    nightstand", "keys go at the back of the hall table": a bare noun (no determiner: the
    telegraphic style of a note) then where it goes, with no verb — or with "go(es)" / "belong(s)"
    as the only verb — is a put. A phrase that starts with a determiner ("the one on the table")
    is left alone: it answers a question or restricts a noun; so is a first word the map does not
    name ("switch on the lamp")."""
    w = [x[0] for x in words]
    if not w or w[0] in lx.DETERMINERS or w[0] in lx.POSSESSIVES or w[0] in lx.VERBS or _is_p(w[0]) \
            or w[0] in lx.PRONOUNS or w[0] in ("one", "ones", "please", "and", "then", "now"):
        return words
    s = 1
    while s < len(w) and s <= 4 and not _is_p(w[s]) and w[s] not in lx.VERBS and w[s] not in _BELONG:
        s += 1
    if s < len(w) - 1 and w[s] == "of" and w[s + 1] not in lx.DETERMINERS:  # "glass of water"
        s += 2
        while s < len(w) and s <= 5 and not _is_p(w[s]) and w[s] not in lx.VERBS:
            s += 1
    if any(v in _NOT_A_NOTE or v in lx.PRONOUNS or v in lx.FILLERS or v in lx.DETERMINERS or v in lx.POSSESSIVES
           or v in _WANTS or v == "her" for v in w[:s]):
        return words  # "could you go to …", "play some music on …": a request or a statement, not a note
    head = w[w.index("of") - 1] if "of" in w[:s] else w[s - 1]  # "glass of water": the glass
    if head not in known_nouns and _singular_word(head) not in known_nouns:
        return words  # "switch on the lamp": no thing of the map is named first
    verb = s < len(w) and w[s] in _BELONG
    at = s + 1 if verb else s
    if at + 1 >= len(w) or w[at] not in _PLACING_PREPS:
        return words
    if any(v in lx.VERBS for v in w[at:]) or (not verb and any(v in lx.VERBS for v in w[:s])):
        return words
    lead = w[at + 1]
    if not (lead in lx.DETERMINERS or lead in lx.POSSESSIVES or lead in _PART_NOUNS):
        return words
    part = any(v in _PART_NOUNS or v in lx.DIRECTION_NOUNS for v in w[at + 1:at + 3])  # "to the arm of the sofa"
    if w[at] in ("to", "into") and not verb and not part and "of" not in w[:s]:
        return words  # "nip to the corridor": an unknown verb of going, not a noun
    first = words[0][1]
    return [("put", first, first), ("the", first, first)] + words[:s] + words[at:]


def _come_back(words: list[_Word]) -> list[_Word]:
    """"…, then come back and turn around": "come" is toward the speaker, so a bare "come back"
    is "come back here" ("go back" stays a return to where the robot came from)."""
    out: list[_Word] = []
    for k, x in enumerate(words):
        out.append(x)
        nxt = words[k + 1][0] if k + 1 < len(words) else ""
        if x[0] == "back" and k > 0 and words[k - 1][0] == "come" \
                and (nxt == "" or nxt in ("and", "then", ".", "!", ";", "please", "now", "again", "soon")):
            out.append(("here", x[2], x[2]))
    return out


_FETCHING = frozenset({"fetch", "get", "bring"})
_PLACING = frozenset({"put", "pop", "place", "set", "leave", "stick", "take", "carry", "bring", "move", "drop"})


def _fetch_to_place(words: list[_Word]) -> list[_Word]:
    """"fetch the jug from the sideboard and pop it on the table": the fetching is the pick-up of
    what the next step places ("it"), not a hand-over to the speaker first. Only when no
    recipient follows the first verb ("fetch me the jug and …" stays a fetch)."""
    w = [x[0] for x in words]
    if len(w) < 6 or w[0] not in _FETCHING or not (w[1] in lx.DETERMINERS or w[1] in lx.POSSESSIVES):
        return words
    for k in range(2, len(w) - 2):
        if w[k] in ("and", "then") and w[k + 1] in _PLACING and w[k + 2] in ("it", "them"):
            return [("pick", words[0][1], words[0][2]), ("up", words[0][2], words[0][2])] + words[1:]
        if w[k] in lx.VERBS and w[k - 1] not in ("and", "then"):
            return words
    return words


def _dative_first(words: list[_Word]) -> list[_Word]:
    """"bring to me the newspaper" (the order of many other languages) = "bring me the newspaper":
    the recipient said before the thing, with "to"."""
    w = [x[0] for x in words]
    for k in range(len(w) - 3):
        if w[k] in _GIVING and w[k + 1] == "to" and w[k + 2] in ("me", "us") \
                and (w[k + 3] in lx.DETERMINERS or w[k + 3] in lx.POSSESSIVES):
            return words[:k + 1] + words[k + 2:]
    for k in range(1, len(w) - 2):  # "take the paper and give to me": the object left out is "it"
        if w[k] in ("give", "bring", "hand", "pass") and w[k - 1] in ("and", "then") and w[k + 1] == "to" \
                and w[k + 2] in ("me", "us") and (k + 3 == len(w) or w[k + 3] in ("please", ".", "!", "now")):
            return words[:k + 1] + [("it", words[k][2], words[k][2])] + words[k + 1:]
    return words


def _in_time_order(words: list[_Word], text: str) -> list[_Word]:
    """Steps said out of order, put in the order they are done: "go to the kitchen, but first
    pick up the remote" and "before going to the kitchen, pick up the remote" are "pick up the
    remote, then go to the kitchen"; "once you have picked up X, …" / "after picking up X, …"
    are already in order and lose only their conjunction."""
    w = [x[0] for x in words]
    then = lambda at: ("then", at, at)  # noqa: E731 - a word with no span of its own
    for k in range(1, len(w) - 1):
        if w[k] == "first" and w[k - 1] in ("but", "and") and k >= 3:
            return words[k + 1:] + [then(words[k + 1][1])] + words[:k - 1]
        # "go to the window, but before that turn around": the step said second is done first
        n = _before_that(w, k)
        if n and k >= 3 and k + n < len(w):
            lead = k - 1 if w[k - 1] in ("but", "and") else k
            return words[k + n:] + [then(words[k + n][1])] + words[:lead]
    # "go to the bathroom after you've been to the kitchen": the step after "after" comes first
    for k in range(3, len(w) - 3):
        if w[k] in ("after", "once") and w[k + 1] in ("you", "you've", "you'd"):
            j = k + 2
            while j < len(w) and w[j] in ("have", "'ve", "'d", "had"):
                j += 1
            if j < len(w) and w[j] in ("been", "gone") and j + 1 < len(w) and w[j + 1] in ("to", "into"):
                rest = [("go", words[j][1], words[j][2])] + words[j + 1:]
                return rest + [then(words[k][1])] + words[:k]
    comma = text.find(",")
    if w and (w[0] in ("before", "after", "once") or w[:2] in (["when", "you"], ["when", "you've"])) and comma > 0:
        head = [x for x in words if x[2] <= comma]
        rest = words[len(head):]
        clause = [x for x in head[1:] if x[0] not in ("you", "have", "'ve", "you've", "'re", "are")]
        if not clause or not rest:
            return words
        stem = lx.past_stem(clause[0][0]) or lx.gerund_stem(clause[0][0])
        if stem is not None:  # "picked up", "going": the verb itself
            clause[0] = (stem, clause[0][1], clause[0][2])
        if clause[0][0] in ("been", "gone", "got") and len(clause) > 1 and _is_p(clause[1][0]):
            clause[0] = ("go", clause[0][1], clause[0][2])  # "after you've been to the bathroom, …"
        if w[0] in ("once", "when") and clause[0][0] in ("in", "at", "by", "into", "near", "next"):
            clause.insert(0, ("go", clause[0][1], clause[0][1]))  # "once you're in the kitchen, …"
        if clause[0][0] not in lx.VERBS:  # "after lunch, …", "after that, …": no step of its own
            return words
        if w[0] == "before":
            return rest + [then(rest[-1][2])] + clause
        return clause + [then(clause[-1][2])] + rest
    return words


_AFTER = frozenset({"that", "this", "which"})
_BEFORE_THAT = (("before", "you", "do", "that"), ("before", "doing", "that"), ("before", "that"), ("before", "this"))


_THEN_TAILS = tuple(sorted((tuple(p.split()) for p in (
    "get there", "'re there", "are there", "arrive", "'re done there", "'re done", "are done", "'ve done that",
    "have done that", "'re finished", "'ve finished", "are finished", "finish", "'ve got there", "'ve done it")),
    key=len, reverse=True))


def _then_phrase(w: list[str], k: int) -> int:
    """Length of "once you get there" / "when you're done (there)" at ``k`` — a plain "then"
    before the next step's verb — else 0."""
    lead = 3 if w[k:k + 3] == ["as", "soon", "as"] else 1  # "as soon as you get there"
    if (lead == 1 and w[k] not in ("when", "once")) or k + lead >= len(w) \
            or w[k + lead] not in ("you", "you've", "you're"):
        return 0
    k += lead - 1
    subj = w[k + 1]
    said = ({"you've": ["'ve"], "you're": ["'re"]}.get(subj, [])) + w[k + 2:k + 6]
    for tail in _THEN_TAILS:
        if tuple(said[:len(tail)]) == tail:
            end = k + 2 + len(tail) - (subj != "you")
            if end < len(w) and (w[end] in lx.VERBS or w[end] == "then"):
                return end - k + lead - 1
    return 0


def _before_that(w: list[str], k: int) -> int:
    """Length of "before that" / "before you do that" at ``k`` (a step to do first), else 0."""
    for p in _BEFORE_THAT:
        if tuple(w[k:k + len(p)]) == p:
            return len(p)
    return 0
_NP_START = frozenset({"the", "my", "your", "his", "her", "our", "their", "a", "an"})  # "…, after that the paper"


def _after_that(words: list[_Word]) -> list[_Word]:
    """"…, after that set it on the table" / "and after this put it away": "after that" between two
    steps is "then". Left alone, "that" reads as a determiner and makes a verb that is also a noun
    ("set", "place", "leave", "hand") the noun of an NP "that set", so the second step was lost."""
    out, k = [], 0
    w_all = [x[0] for x in words]
    while k < len(words):
        w = words[k][0]
        n = _then_phrase(w_all, k) if k > 0 else 0
        if n:  # "…, once you get there turn right": the second step follows the first
            if not out or out[-1][0] != "then":
                out.append(("then", words[k][1], words[k + n - 1][2]))
            k += n
            continue
        if (w == "after" and k > 0 and k + 2 < len(words) and words[k + 1][0] in _AFTER
                and (words[k + 2][0] in lx.VERBS or words[k + 2][0] in _NP_START
                     or words[k + 2][0] in ("to", "into", "onto", "back"))):
            out.append(("then", words[k][1], words[k + 1][2]))
            k += 2
            continue
        out.append(words[k])
        k += 1
    return out


def _right_hand(words: list[_Word]) -> list[_Word]:
    """"The right-hand side" is "the right side": "hand" here is no noun (nor the verb "hand")."""
    return [x for k, x in enumerate(words)
            if not (x[0] == "hand" and 0 < k < len(words) - 1 and words[k - 1][0] in ("left", "right")
                    and words[k + 1][0] in ("side", "end", "corner", "edge"))]


_DONE = frozenset({"brought", "taken", "put", "moved", "carried", "placed", "set", "left"})
_WANT = (("i", "'d", "like"), ("i", "would", "like"), ("i", "want"), ("i", "need"), ("we", "need"),
         ("she", "wants"), ("he", "wants"), ("mum", "wants"), ("dad", "wants"))


def _wanted_done(words: list[_Word]) -> list[_Word]:
    """"I'd like the bottle brought to the dining table" = "take the bottle to the dining table"."""
    w = [x[0] for x in words]
    for k in range(len(w)):
        for phrase in _WANT:
            n = len(phrase)
            if tuple(w[k:k + n]) != phrase:
                continue
            j = next((j for j in range(k + n + 1, len(w) - 1) if w[j] in _DONE and _is_p(w[j + 1])), None)
            if j is None:
                return words
            a, b = words[k][1], words[k + n - 1][2]
            return words[:k] + [("take", a, b)] + words[k + n:j] + words[j + 1:]
    return words


_WANTS = frozenset({"want", "wants", "need", "needs", "like", "likes"})
_DESTINATION_PS = frozenset({"on", "onto", "in", "into", "by", "beside", "next", "near", "under", "behind",
                             "in front of", "next to", "on top of"})


def _wanted_placed(words: list[_Word]) -> list[_Word]:
    """"Grandma wants her pills on the top shelf", "I'd like the jug on the table": a wish for a
    thing to be somewhere is the put that makes it so. Only with a destination preposition (or
    "at" a part of a landmark: "at the back of her nightstand"; "I need the pills from the nightstand" is a fetch, "I want to go" a movement) and a noun
    phrase between the wish and it; "I want/need X on Y" is left alone, as it may name the X
    that is on Y (the seed's robot asks to confirm "I need the bottle on the coffee table")."""
    w = [x[0] for x in words]
    if any(v in lx.VERBS and v not in ("want", "need") for v in w):
        return words
    k = next((k for k, v in enumerate(w) if v in _WANTS and 0 < k <= 3), None)
    if k is None or k + 2 >= len(w) or not (w[k + 1] in lx.DETERMINERS or w[k + 1] in lx.POSSESSIVES | {"her"}):
        return words
    if w[k - 1] in ("you", "u"):  # "would you like the jug on the table?" is a question to answer
        return words
    if w[k - 1] in ("i", "we") and w[k] in ("want", "need"):  # "I need the bottle on the coffee table" may
        return words                                          # name the bottle that is there: left to read
    j = next((j for j in range(k + 2, min(len(w), k + 7)) if _is_p(w[j]) or w[j] in _RELATIVE | _COPULA), None)
    at_part = j is not None and w[j] == "at" and any(v in _PART_NOUNS or v in lx.DIRECTION_NOUNS for v in w[j + 1:j + 3])
    if j is None or (w[j] not in _DESTINATION_PS and not at_part) or j + 1 >= len(w):  # "I want the one that's on …":
        return words                                                                  # a restriction
    a = words[0][1]
    return [("put", a, words[k][2])] + words[k + 1:]


def _dislocated(words: list[_Word], text: str) -> list[_Word]:
    """"The mug that's in the study, bring it to me": a noun phrase said first and taken up by
    "it" later is read in the pronoun's place ("bring the mug that's in the study to me")."""
    clause = _SUBJECTS | {"you"} | _RELATIVE  # "the medicine I keep …": a relative's verb is not the command
    verb_at = next((x[1] for k, x in enumerate(words) if x[0] in lx.VERBS
                    and not (k > 0 and words[k - 1][0] in clause)), len(text))
    comma = text.rfind(",", 0, verb_at)  # "the, er, the glasses, bring them here": the last comma before the verb
    if comma < 0:
        return words
    head = [x for x in words if x[2] <= comma]
    rest = words[len(head):]
    if len(head) < 2 or head[0][0] not in lx.DETERMINERS | lx.POSSESSIVES or not rest:
        return words
    hw = [x[0] for x in head]
    if any(w in lx.VERBS and w not in ("left", "set") and not (k > 0 and hw[k - 1] in _SUBJECTS | {"you"} | _RELATIVE)
           for k, w in enumerate(hw)):  # "the medicine I keep in the bathroom, bring it": a verb of the relative
        return words
    k = next((i for i, x in enumerate(rest) if x[0] in ("it", "them") and i > 0), None)
    if k is None:
        return words
    return rest[:k] + head + rest[k + 1:]


def _ellipsis(words: list[_Word]) -> list[_Word]:
    """"go to the living room and then to the bedroom", "grab the brush, then the slippers": a
    goal with no verb of its own after "then" repeats the last verb (and its "to"), said where
    "then" ends."""
    out: list[_Word] = []
    verb: _Word | None = None
    path: _Word | None = None  # the path preposition right after that verb ("go to")
    for k, x in enumerate(words):
        out.append(x)
        if x[0] in lx.VERBS:
            verb = x
            nxt = words[k + 1][0] if k + 1 < len(words) else ""
            path = words[k + 1] if nxt in ("to", "into", "onto", "towards", "toward") else None
        nxt = words[k + 1][0] if k + 1 < len(words) else ""
        if nxt in ("straight", "just") and k + 2 < len(words):  # "then straight back here"
            nxt = words[k + 2][0]
        if x[0] == "then" and verb is not None and nxt in ("to", "into", "onto", "over", "back"):
            out.append((verb[0], x[2], x[2]))
        elif x[0] == "then" and verb is not None and (nxt in lx.DETERMINERS or nxt in lx.POSSESSIVES):
            # "grab the hairbrush, then the slippers"; "go to the bathroom, then the kitchen"
            out.append((verb[0], x[2], x[2]))
            if path is not None:
                out.append((path[0], x[2], x[2]))
    return out


_INTENSIFIERS = frozenset({"well", "just", "directly", "straight", "exactly", "right", "immediately", "safely"})


def _gerunds(words: list[_Word]) -> list[_Word]:
    """"…gathering up both books and putting them on the chest", "…, going through the hall": a
    gerund of a known verb that no determiner, adjective or preposition makes a noun ("the
    meeting room", "the sitting room") is that verb; participles of relatives ("sitting on",
    "holding the cup") are left to ``_relatives``."""
    out: list[_Word] = []
    for k, x in enumerate(words):
        stem = lx.gerund_stem(x[0])
        prev = words[k - 1][0] if k > 0 else ""
        if stem is not None and x[0] not in _PARTICIPLES | _HOLDING and prev not in lx.DETERMINERS | lx.POSSESSIVES | lx.ADJECTIVES \
                and prev not in lx.PREPOSITIONS and prev not in ("living", "dining", "sitting", "meeting"):
            out.append((stem, x[1], x[2]))
            continue
        out.append(x)
    return out


_PUT_DOWN = frozenset({"put", "set", "pop", "lay", "place", "leave", "stick", "plonk"})


def _here_there(words: list[_Word]) -> list[_Word]:
    """"Put it over there on the couch", "leave it here by the door": the PP says where; the
    pointing word before it adds nothing the robot can see."""
    out: list[_Word] = []
    for k, x in enumerate(words):
        nxt = words[k + 1][0] if k + 1 < len(words) else ""
        if x[0] == "down" and nxt == "here" and any(w[0] in _PUT_DOWN for w in out[-5:]):
            continue  # "put it down here" is "put it here" (by the speaker), not a path "down"
        if x[0] in ("here", "there") and _is_p(nxt) and out and out[-1][0] not in lx.VERBS:
            if out[-1][0] == "over":
                out.pop()
            continue
        out.append(x)
    return out


def _intensifiers(words: list[_Word]) -> list[_Word]:
    """Degree words in front of a preposition say nothing the grammar reads: "well clear of",
    "right next to", "just by", "straight to". "Right" after a verb is a direction ("turn right
    into the hall") and stays."""
    out: list[_Word] = []
    for k, x in enumerate(words):
        nxt = words[k + 1][0] if k + 1 < len(words) else ""
        prev = out[-1][0] if out else ""
        if x[0] in _INTENSIFIERS and (_is_p(nxt) or nxt == "clear") and nxt not in ("of",) \
                and not (x[0] == "right" and (prev in lx.VERBS or prev in lx.AMBIGUOUS or prev in ("the", "your", "my"))):
            continue
        out.append(x)
    return out


def _singular_word(word: str) -> str:
    return word[:-1] if len(word) > 3 and word.endswith("s") and not word.endswith("ss") else word


def _both_and(words: list[_Word]) -> list[_Word]:
    """"both the jug and the radio": "both … and" coordinates two noun phrases; "both" is no
    quantifier of the first ("both jugs") and goes, leaving "the jug and the radio"."""
    w = [x[0] for x in words]
    for k, x in enumerate(words):
        if x[0] != "both":
            continue
        j = k + 1 + (1 if k + 1 < len(w) and w[k + 1] == "of" else 0)
        while j < len(w) and j < k + 7 and w[j] != "and" and not _is_p(w[j]) and w[j] not in lx.VERBS \
                and w[j] not in (",", ".", "!", "?", ";", "them", "it"):
            j += 1
        plural = w[j - 1] != _singular_word(w[j - 1])  # "both jars and the brush": "both" counts the jars
        if j < len(w) and j > k + 1 and w[j] == "and" and j + 1 < len(w) and w[j + 1] not in lx.VERBS and not plural:
            return words[:k] + [y for y in words[k + 1:] if y is not words[k + 1] or y[0] != "of"]
    return words


def _quantifiers(words: list[_Word]) -> list[_Word]:
    """"all (of) the books", "both of the cups": the quantifier is the NP's determiner; "everything"
    is "all the things"."""
    words = _both_and(words)
    words = [y for x in words for y in ((("all", x[1], x[1]), ("the", x[1], x[1]), ("things", x[1], x[2]))
                                        if x[0] == "everything" else (x,))]  # "everything on the desk"
    w = [x[0] for x in words]
    for k in range(len(w) - 2):  # "a couple of (the) books": two of them
        if w[k:k + 3] == ["a", "couple", "of"]:
            skip = 4 if k + 3 < len(w) and w[k + 3] in ("the", "my", "your") else 3
            return words[:k] + [("two", words[k][1], words[k + skip - 1][2])] + _quantifiers(words[k + skip:])
    out: list[_Word] = []
    for k, x in enumerate(words):
        if k + 1 < len(words) and words[k + 1][0] == "way":  # "all the way around"
            out.append(x)
            continue
        if out and x[0] in ("the", "of", "my", "your", "these", "those") and out[-1][0] in lx.QUANTIFIERS:
            continue
        if len(out) > 1 and x[0] in ("the", "my", "your") and out[-1][0] == "of" and out[-2][0] in lx.QUANTIFIERS:
            out.pop()
            continue
        out.append(x)
    return out


_PHRASES_BY_FIRST: dict[str, list[tuple[tuple[str, ...], str]]] = {}
for _phrase, _verb in lx.VERB_PHRASES.items():  # by first word, in the table's order (the first match wins)
    _PHRASES_BY_FIRST.setdefault(_phrase[0], []).append((_phrase, _verb))


def _verb_phrases(words: list[_Word]) -> list[_Word]:
    """Multi-word verbs the grammar has no rule for become their sense: "let go of" is "release"
    (its object follows), "let go" alone "release it", "can I have" "bring me"."""
    out: list[_Word] = []
    k = 0
    while k < len(words):
        let_go = _let_go(words, k)
        if let_go:  # "let the cup go", "let it go": release it
            out.append(("release", words[k][1], words[k][2]))
            out.extend(words[k + 1:let_go])
            k = let_go + 1
            continue
        for phrase, verb in _PHRASES_BY_FIRST.get(words[k][0], ()):
            n = len(phrase)
            if tuple(w for w, _, _ in words[k:k + n]) == phrase:
                a, b = words[k][1], words[k + n - 1][2]
                out.extend((v, a, b) for v in verb.split())
                k += n
                break
        else:
            out.append(words[k])
            k += 1
    return out


_ANGLE_WORDS = frozenset("a one two three four five fifteen twenty thirty forty fifty sixty seventy eighty ninety "
                         "hundred and".split())


_CLOCK = {"clockwise": "right", "anticlockwise": "left", "counterclockwise": "left", "anti-clockwise": "left",
          "counter-clockwise": "left"}


def _angle_word(word: str) -> bool:
    """A word of a spoken angle: "90", "ninety", "forty-five", "a hundred and eighty"."""
    return word.isdigit() or word in lx.NUMBERS or all(p in _ANGLE_WORDS for p in word.split("-") if p)


def _let_go(words: list[_Word], k: int) -> int:
    """Index of "go" in "let <it / the cup / my glasses> go" starting at ``k``, else 0."""
    if words[k][0] != "let" or k + 2 >= len(words):
        return 0
    first = words[k + 1][0]
    if first in ("it", "them", "that", "this") and words[k + 2][0] == "go":
        return k + 2
    if first in lx.DETERMINERS or first in lx.POSSESSIVES:
        for j in range(k + 2, min(len(words), k + 6)):
            if words[j][0] == "go":
                return j
            if _is_p(words[j][0]) or words[j][0] in lx.VERBS:
                return 0
    return 0


def _angles(words: list[_Word]) -> list[_Word]:
    """"turn (right) (by) 90 degrees": the angle is the turn the direction already names (a right
    or left turn is a quarter turn); "180 degrees" is turning around. Other angles are dropped.
    The angle may be said in words ("ninety degrees", "a hundred and eighty degrees")."""
    out: list[_Word] = []
    turning = any(x[0] in ("turn", "rotate", "spin", "swing", "swivel", "face") for x in words)
    for x in words:
        if turning and x[0] in _CLOCK:  # "rotate ninety degrees clockwise": a right turn
            out.append((_CLOCK[x[0]], x[1], x[2]))
            continue
        if x[0] not in ("degrees", "degree", "deg"):
            out.append(x)
            continue
        j = len(out)
        while j > 0 and _angle_word(out[j - 1][0]) and len(out) - j < 5:
            j -= 1
        said = [w for w, _, _ in out[j:]]
        if not said or said == ["a"]:
            out.append(x)
            continue
        spoken = " ".join(said).replace("-", " ")
        half = "180" in said or "eighty" in spoken and ("hundred" in spoken or said[0] == "one")
        at = out[j][1]
        del out[j:]
        if out and out[-1][0] == "by":
            out.pop()
        if half:
            out.append(("around", at, x[2]))
    return out


_COPULA = frozenset({"is", "are", "'s", "sits", "stands", "lies", "was"})
_RELATIVE = frozenset({"that", "which", "who"})
_LEFT_VERBS = frozenset({"left", "put", "placed", "set", "dropped", "keeps", "keep", "kept", "stored", "leaves",
                         "puts", "hid", "hides"})
_HOLDING = frozenset({"holding", "having", "carrying", "containing", "supporting", "bearing"})
_PARTICIPLES = frozenset({"sitting", "lying", "standing", "resting", "placed", "located", "kept",
                          "sat", "stored", "laying", "hanging", "waiting"})


def _is_p(word: str) -> bool:
    return word != "of" and (word in lx.PREPOSITIONS or any(k[0] == word for k in lx.MULTIWORD_PREPOSITIONS))


_EXTREME = frozenset({"far", "very", "extreme"})


def _part_phrases(words: list[_Word]) -> list[_Word]:
    """Parts of a landmark said other ways: "the table's edge" is "the edge of the table"; "the
    far right of the desk", "the very end of the bookcase" are its right, its end ("far end" keeps
    its "far", which names the end away from the speaker); "in the inside of the wardrobe" is
    "inside the wardrobe"; "on the far left of the counter" is on its left side (not "to the
    left of" it)."""
    out: list[_Word] = []
    k = 0
    while k < len(words):
        x = words[k]
        nxt = words[k + 1][0] if k + 1 < len(words) else ""
        ahead = [y[0] for y in words[k + 1:k + 5]]
        # "on the far left of the counter": its left end, a part of it (the seed's "on the left of
        # the lamp", with no "far", stays beside it: left_of)
        if x[0] in ("on", "onto") and ahead[:1] == ["the"] and ahead[1:2] and ahead[1] in _EXTREME \
                and ahead[2:4] in (["left", "of"], ["right", "of"]):
            part = words[k + 3]
            out.extend([x, words[k + 1], part, ("side", part[2], part[2])])
            k += 4
            continue
        if x[0] in ("in", "into", "on", "to") and [y[0] for y in words[k + 1:k + 4]] == ["the", "inside", "of"]:
            out.append(("inside", x[1], words[k + 3][2]))  # "in the inside of the wardrobe": inside it
            k += 4
            continue
        if x[0] in _EXTREME and (nxt in ("left", "right") or (x[0] == "very" and nxt in _PART_NOUNS)):
            k += 1
            continue
        if x[0].endswith("'s") and len(x[0]) > 3 and (nxt in _PART_NOUNS or nxt in lx.DIRECTION_NOUNS) \
                and out and out[-1][0] in lx.DETERMINERS:
            owner = (x[0][:-2], x[1], x[2] - 2)
            part = words[k + 1]
            out.extend([part, ("of", part[2], part[2]), ("the", part[2], part[2]), owner])
            k += 2
            continue
        out.append(x)
        k += 1
    return out


def _appositive(words: list[_Word], text: str) -> list[_Word]:
    """"… on her nightstand, the one with the tylenol on it": "the one" after a comma, followed by
    what restricts it, names again the noun just said; the restriction joins that noun."""
    w = [x[0] for x in words]
    for k in range(1, len(w) - 2):
        if w[k] == "the" and w[k + 1] in ("one", "ones") and "," in text[words[k - 1][2]:words[k][1]] \
                and w[k - 1] not in lx.VERBS and not _is_p(w[k - 1]) and w[k - 1] not in lx.DETERMINERS \
                and (_is_p(w[k + 2]) or w[k + 2] in _RELATIVE or w[k + 2] in ("with", "where", "nearest", "closest")):
            return words[:k] + _appositive(words[k + 2:], text)
    return words


_LIST_DETS = frozenset({"the", "my", "your", "his", "her", "our", "that", "this", "both"})
_SIZES = frozenset({"big", "small", "little", "large", "tall", "short", "long", "bigger", "smaller"})


def _coordination(words: list[_Word], text: str = "") -> list[_Word]:
    """Noun phrases joined as people join them, spelt out as the grammar's "NP and NP":
    "the remote, the coke and the white mug" (a comma list), "the red mug and the white one"
    (the second conjunct's "one" is the first's noun), "the red and the white cups" (two
    adjectives sharing one noun: "the red cups and the white cups")."""
    w = [x[0] for x in words]
    out = list(words)
    # a comma list: "…, the …" later closed by "and the …", with no verb or preposition in between
    for k in range(len(words) - 1, 0, -1):
        x = words[k]
        if x[0] not in _LIST_DETS or "," not in text[words[k - 1][2]:x[1]] or w[k - 1] in lx.VERBS \
                or _is_p(w[k - 1]) or w[k - 1] in lx.DETERMINERS:
            continue
        j = k + 1
        while j < len(w) and w[j] not in ("and", ".", ";") and w[j] not in lx.VERBS and not _is_p(w[j]) \
                and "," not in text[words[j - 1][2]:words[j][1]]:
            j += 1
        if j < len(w) and w[j] in ("and", *_LIST_DETS) and j + 1 < len(w) and (w[j] != "and" or w[j + 1] in _LIST_DETS):
            out.insert(k, ("and", x[1], x[1]))
    words, w = out, [x[0] for x in out]
    adjective = lambda v: v in lx.COLORS or v in _SIZES  # noqa: E731
    for k in range(len(w) - 4):
        # "the red and the white cups" / "the red and white cups"? only with a determiner each side
        if w[k] in _LIST_DETS and adjective(w[k + 1]) and w[k + 2] == "and" and w[k + 3] in _LIST_DETS \
                and adjective(w[k + 4]) and k + 5 < len(w) and w[k + 5] not in lx.VERBS and not _is_p(w[k + 5]) \
                and w[k + 5] not in ("and", ",", ".", "one", "ones"):
            noun = words[k + 5]
            return words[:k + 2] + [(noun[0], noun[1], noun[1])] + words[k + 2:]
    for k in range(len(w) - 3):
        # "the red mug and the white one": "one" is the noun said before the "and"
        if w[k] == "and" and k >= 2 and w[k + 1] in _LIST_DETS and w[k - 1] not in lx.VERBS \
                and not _is_p(w[k - 1]) and w[k - 1] not in ("one", "ones", "it", "them", ",") \
                and w[k - 2] not in ("and",) and (adjective(w[k - 2]) or w[k - 2] in _LIST_DETS):
            j = k + 2
            while j < len(w) and adjective(w[j]):
                j += 1
            if j > k + 2 and j < len(w) and w[j] in ("one", "ones"):
                x = words[j]
                return words[:j] + [(w[k - 1], x[1], x[2])] + words[j + 1:]
    return words


def _round_as_around(words: list[_Word]) -> list[_Word]:
    """British "round" for "around": "the chairs round it", "go round the table", "the table the
    chairs are round". Not the adjective: "the round table" (after a determiner, before its noun)
    and "the jar that is round" (a relative pronoun just before the copula) stay as they are."""
    w = [x[0] for x in words]
    out = list(words)
    for k, x in enumerate(words):
        if x[0] != "round" or k == 0:
            continue
        prev, nxt = w[k - 1], (w[k + 1] if k + 1 < len(w) else "")
        before_np = nxt in ("it", "them", "here", "there") or nxt in lx.DETERMINERS or nxt in lx.POSSESSIVES
        stranded = prev in _COPULA and k >= 2 and w[k - 2] not in _RELATIVE and \
            (not nxt or nxt in (".", ",", "!", "?", ";", "please") or nxt in lx.CONJUNCTIONS)
        if (before_np and prev not in lx.DETERMINERS) or stranded:
            out[k] = ("around", x[1], x[2])
    return out


_HELD_AUX = frozenset({"'re", "are", "'ve", "have"})
_HELD_VERBS = frozenset({"holding", "carrying", "got", "have", "hold", "carry"})
_PICKED = frozenset({"picked", "grabbed", "took", "taken", "fetched", "collected"})  # "… you (just) picked up"
_HELD_TAILS = ((("in", "your", "hand"), ("in", "your", "hands"), ("in", "your", "gripper"), ("there",), ("now",),
                ("right", "now"), ("at", "the", "moment")))


def _held_relative(words: list[_Word]) -> list[_Word]:
    """"the mug you're holding", "the one (that) you've got (in your hand)": a relative clause whose
    subject is the robot and whose verb is holding names the object in its gripper. The clause is
    dropped, so the noun is grounded with the held object first (``grounding._local_context``);
    "the one …" / "the thing …" become "it", which is the held object when nothing else was said."""
    w = [x[0] for x in words]
    k = 1
    while k < len(w):
        start = k + 1 if w[k] in _RELATIVE else k
        if not (start < len(w) and w[start] == "you" and w[k - 1] not in lx.VERBS and w[k - 1] not in lx.PREPOSITIONS
                and w[k - 1] not in lx.DETERMINERS):
            k += 1
            continue
        j = start + 1
        if j < len(w) and w[j] in _HELD_AUX:
            j += 1
        while j < len(w) and w[j] in ("just", "now", "already", "still"):
            j += 1
        if j + 1 < len(w) and w[j] in _PICKED and w[j + 1] == "up":  # "the cup you've just picked up"
            j += 1
        elif not (j < len(w) and (w[j] in _HELD_VERBS or w[j] in _PICKED)) or (j == start + 1 and w[j] in ("got",)):
            k += 1
            continue
        j += 1
        for tail in _HELD_TAILS:
            if tuple(w[j:j + len(tail)]) == tail:
                j += len(tail)
                break
        if w[k - 1] in ("one", "thing") and k >= 2 and w[k - 2] in lx.DETERMINERS:
            at = words[k - 2]
            return words[:k - 2] + [("it", at[1], words[k - 1][2])] + _held_relative(words[j:])
        return words[:k] + _held_relative(words[j:])
    return words


_ERRAND_VERBS = frozenset({"run", "pull", "drag", "push", "shift", "nip", "whip", "scoot", "bung", "ferry", "cart"})
_GOAL_PARTICLES = frozenset({"round", "around", "over", "across", "up", "down", "back", "along"})


_LID_WORDS = frozenset({"lid", "top", "cap", "handle", "label", "cover", "spout"})


def _feature_to_head(words: list[_Word]) -> list[_Word]:
    """"the jar on the counter with the red lid": a coloured lid (handle, cap) describes the thing,
    not the counter, so it moves next to the thing's noun ("the jar with the red lid on the counter")."""
    w = [x[0] for x in words]
    for k in range(4, len(w) - 3):
        if not (w[k] == "with" and w[k + 1] in ("the", "a") and w[k + 2] in lx.COLORS and w[k + 3] in _LID_WORDS):
            continue
        p = next((j for j in range(k - 1, 0, -1) if _is_p(w[j])), None)
        if p is None or p < 2 or not (w[p - 2] in lx.DETERMINERS or w[p - 2] in lx.POSSESSIVES or
                                      (p >= 3 and w[p - 3] in lx.DETERMINERS)):
            continue
        return words[:p] + words[k:k + 4] + words[p:k] + words[k + 4:]
    return words


def _errand_carry(words: list[_Word]) -> list[_Word]:
    """"run the keys round to the living room", "pull the watering can over to the plant": a verb
    of moving or hurrying with a thing and a goal is a carry, read as "take … to". "Hand over the
    remote" is "hand the remote"."""
    w = [x[0] for x in words]
    if len(w) > 3 and w[0] in ("hand", "pass", "give") and w[1] == "over" and (w[2] in lx.DETERMINERS
                                                                                 or w[2] in lx.POSSESSIVES):
        return words[:1] + words[2:]  # "hand over the remote to tom": the particle said before the thing
    if len(w) < 5 or w[0] not in _ERRAND_VERBS or not (w[1] in lx.DETERMINERS or w[1] in lx.POSSESSIVES):
        return words
    for k in range(2, min(len(w) - 1, 8)):
        if w[k] in ("to", "into", "onto") or (w[k] in _GOAL_PARTICLES and w[k + 1] in ("to", "into", "onto")):
            return [("take", words[0][1], words[0][2])] + words[1:]
        if _is_p(w[k]) or w[k] in lx.VERBS:
            return words
    return words


def _source_and_goal(words: list[_Word]) -> list[_Word]:
    """"take the powder out of the utility room (and) into the kitchen": a source followed by a
    goal is one path, "from … to …" (a carry from there), not a movement out of the source."""
    w = [x[0] for x in words]
    for j in range(1, len(w) - 3):
        n = 2 if w[j] == "out" and w[j + 1] == "of" else 1 if w[j] in ("off", "from") else 0
        if not n:
            continue
        k = j + n
        while k < len(w) and not _is_p(w[k]) and w[k] not in lx.VERBS and w[k] not in _SEPARATORS and w[k] != "and":
            k += 1
        goal = k + 1 if k < len(w) and w[k] == "and" else k
        if goal + 2 < len(w) and w[goal] in _GOAL_PARTICLES and w[goal + 1] in ("into", "to", "onto"):
            goal += 1  # "… and over to the dining table"
        if goal + 1 < len(w) and w[goal] in ("into", "to", "onto") and k > j + n:
            src = ("from", words[j][1], words[j + n - 1][2])
            return words[:j] + [src] + words[j + n:k] + words[goal:]
    return words


_SUBJECTS = frozenset({"i", "he", "she", "we", "they"})
_CLAUSE_AUX = frozenset({"was", "were", "had", "'d", "have", "'ve", "used"})
# present-tense verbs of a speaker's habit ("the pills I take in the morning"); not "I mean" (a correction)
_HABIT_VERBS = frozenset({"take", "use", "read", "wear", "drink", "need", "like", "love", "always", "usually",
                          "normally"})
_CLAUSE_END = frozenset({",", ".", "!", "?", ";", "and", "then", "please"})


def _contact_relative(words: list[_Word], known_nouns: frozenset[str] = frozenset()) -> list[_Word]:
    """"the cup I had my tea in", "the cup tom was drinking from", "the book I was reading last
    night": a relative clause with no relative pronoun, whose subject is a person (a pronoun or
    a name of the map) and whose verb is in the past or progressive, tells what was done with the
    thing, not where it goes. It says nothing the map can check, so it is dropped up to the end of
    the clause (a comma, "and", or a destination "to/into/onto …"); "the cup (that) my daughter
    left on the table" (a place the thing was left) and "the mug you're holding" are read
    elsewhere (``_relatives``, ``_held_relative``)."""
    w = [x[0] for x in words]
    for k in range(2, len(w) - 1):
        subj = w[k] in _SUBJECTS or (w[k] in known_nouns and w[k] not in lx.VERBS)
        verb = w[k + 1] in _CLAUSE_AUX or (w[k] in _SUBJECTS and w[k + 1] in _HABIT_VERBS)
        if not subj or not verb or w[k - 1] in lx.VERBS or _is_p(w[k - 1]) \
                or w[k - 1] in lx.DETERMINERS or w[k - 1] in lx.PRONOUNS or w[k - 1] in _CLAUSE_END:
            continue
        det = next((d for d in range(k - 2, max(-1, k - 4), -1) if w[d] in lx.DETERMINERS or w[d] in lx.POSSESSIVES), None)
        if det is None or any(v in lx.VERBS or _is_p(v) for v in w[det + 1:k]):
            continue  # a noun phrase "the (adjective) noun" must come just before the subject
        if w[k + 1] in _LEFT_VERBS or (k + 2 < len(w) and w[k + 2] in _LEFT_VERBS):
            continue  # "the cup I had left on the table": where it is (``_relatives``)
        j = k + 2
        while j < len(w) and w[j] not in _CLAUSE_END and not (w[j] in ("to", "into", "onto") and j + 1 < len(w)
                                                             and w[j + 1] not in _CLAUSE_END):
            j += 1
        return words[:k] + _contact_relative(words[j:], known_nouns)
    return words


_ROOM_HEADS = frozenset({"kitchen", "study", "bedroom", "bathroom", "hallway", "hall", "lounge", "corridor", "balcony",
                         "ensuite", "utility", "entryway", "room", "kitchenette", "office", "landing"})
_WHERE_P = frozenset({"on", "by", "beside", "near", "next", "at", "under", "behind"})


def _room_last(words: list[_Word]) -> list[_Word]:
    """"the mug that's in the study on the desk", "the mug sitting in the study on the desk": a
    relative whose chain names the room first and then the furniture is the grammar's "the mug on
    the desk in the study" (the furniture of that room), not a second PP left over for the verb (a
    path constraint or a destination). Without a relative the seed's greedy reading stands ("the
    bottle in the kitchen on the counter": the counter a leftover constraint, §10.4.3), and after
    a placing verb "in the study on the desk" may well be the destination."""
    w = [x[0] for x in words]
    for k in range(1, len(w) - 4):
        relative = w[k - 1] in _PARTICIPLES or (k >= 2 and w[k - 1] in _COPULA and w[k - 2] in _RELATIVE)
        if w[k] != "in" or w[k + 1] not in ("the", "my", "your") or not relative \
                or any(v in _PLACING - {"bring"} for v in w[:k]):
            continue
        r = next((j for j in range(k + 2, min(k + 5, len(w))) if w[j] in _ROOM_HEADS), None)
        if r is None or any(_is_p(v) for v in w[k + 2:r]) or r + 2 >= len(w) or w[r + 1] not in _WHERE_P:
            continue
        e = r + 3 if w[r + 1] == "next" else r + 2  # "next to"
        if w[r + 1] == "next" and w[r + 2] != "to":
            continue
        start = e
        while e < len(w) and not _is_p(w[e]) and w[e] not in lx.VERBS and w[e] not in lx.CONJUNCTIONS \
                and w[e] not in _SEPARATORS | {"!", "?", "please"}:
            e += 1
        if e == start:
            continue
        return words[:k] + words[r + 1:e] + words[k:r + 1] + _room_last(words[e:])
    return words


def _relatives(words: list[_Word], known_nouns: frozenset[str] = frozenset()) -> list[_Word]:
    """Relative clauses and reduced relatives that restrict a noun, as the PP the grammar reads:
    "the magazine sitting on the sofa" / "the one that's by the window" → "the magazine on the
    sofa" / "the one by the window"; "the shelf (that) the vase is on" → "the shelf with the
    vase" (what the vase is on; ``with`` is NP-internal, ``dialogue.grounding``)."""
    w = [x[0] for x in words]
    out: list[_Word] = []
    k = 0
    while k < len(words):
        x = words[k]
        prev = w[k - 1] if k > 0 else ""
        noun_before = bool(prev) and prev not in lx.VERBS and prev not in lx.PREPOSITIONS \
            and prev not in lx.DETERMINERS and prev not in lx.FILLERS and prev not in ("you", "i", "me")
        nxt = w[k + 1] if k + 1 < len(w) else ""
        # "the jar that is red": the colour said after the noun restricts it as before it
        if x[0] in _RELATIVE and noun_before and nxt in _COPULA and k + 2 < len(w) and w[k + 2] in lx.COLORS \
                and (k + 3 >= len(w) or _is_p(w[k + 3]) or w[k + 3] in lx.CONJUNCTIONS
                     or w[k + 3] in (".", "!", "?", ";", ",", "please")):
            out.insert(len(out) - 1, words[k + 2])
            k += 3
            continue
        # "that is by", "which are on", "that's near", "that's out in", "that's over by"
        if x[0] in _RELATIVE and noun_before and nxt in _COPULA and k + 3 < len(w) \
                and w[k + 2] in ("out", "over", "up", "down", "back", "still", "just", "now") and _is_p(w[k + 3]):
            k += 3
            continue
        if x[0] in _RELATIVE and noun_before and nxt in _COPULA and k + 2 < len(w) and _is_p(w[k + 2]):
            k += 2
            continue
        if x[0] in _RELATIVE and noun_before and nxt in _COPULA and k + 2 < len(w) \
                and w[k + 2] in ("nearest", "closest", "nearer", "closer"):
            to = k + 3 < len(w) and w[k + 3] == "to"
            out.append(("nearest to", words[k + 2][1], words[k + 3 if to else k + 2][2]))  # "that's closest to"
            k += 4 if to else 3
            continue
        # "the jar whose lid is blue": "the jar with the blue lid"
        if x[0] == "whose" and noun_before and k + 3 < len(w) and w[k + 2] in _COPULA and w[k + 3] in lx.COLORS:
            out.extend([("with", x[1], x[2]), ("the", x[1], x[2]), words[k + 3], words[k + 1]])
            k += 4
            continue
        # "whichever knife is closer to the sink": "the knife nearest to the sink"
        if x[0] in ("whichever", "whatever") and nxt not in _COPULA:
            j = k + 1
            while j < len(w) and j < k + 4 and w[j] not in _COPULA:
                j += 1
            if 1 < j - k < 4 and j + 1 < len(w) and w[j + 1] in ("nearest", "closest", "nearer", "closer"):
                to = j + 2 < len(w) and w[j + 2] == "to"
                out.append(("the", x[1], x[2]))
                out.extend(words[k + 1:j])
                out.append(("nearest to", words[j + 1][1], words[j + 2 if to else j + 1][2]))
                k = j + (3 if to else 2)
                continue
        if x[0] == "whatever" and nxt in _COPULA:  # "bring me whatever is on the armchair"
            out.extend([("the", x[1], x[1]), ("thing", x[1], x[2])])
            k += 2
            continue
        if x[0] in _RELATIVE and noun_before and nxt in _COPULA and k + 3 < len(w) and w[k + 2] in _PARTICIPLES \
                and _is_p(w[k + 3]):
            k += 3
            continue
        # "sitting on", "that is sitting on"
        if x[0] in _PARTICIPLES and k > 0 and (noun_before or prev in _COPULA) and _is_p(nxt) \
                and not (prev in lx.PRONOUNS and prev not in ("one",)):
            k += 1
            continue
        if x[0] in _COPULA and prev in _RELATIVE and nxt in _PARTICIPLES:
            k += 1
            continue
        # "the nightstand nearest (to) the wardrobe": a superlative relation (``dialogue.grounding``)
        if x[0] in ("nearest", "closest", "nearer", "closer") and noun_before and nxt not in ("one",):
            out.append(("nearest to", x[1], words[k + 1][2] if nxt == "to" else x[2]))
            k += 2 if nxt == "to" else 1
            continue
        # "the one holding the cup", "the shelf carrying the vase": "with"
        if x[0] in _HOLDING and noun_before:
            out.append(("with", x[1], x[2]))
            k += 1
            continue
        # "the jar that has (got) the red lid", "the side table that's got the cup on it": "with"
        got = nxt in ("'s", "has", "have", "'ve") and k + 2 < len(w) and w[k + 2] == "got"  # "that's got"
        if x[0] in _RELATIVE and noun_before and (nxt in ("has", "have", "holds", "carries") or got) and k + 2 < len(w):
            out.append(("with", x[1], words[k + 2 if got else k + 1][2]))
            j = k + 3 if got else k + 2
            while j < len(w) and not (_is_p(w[j]) and j + 1 < len(w) and w[j + 1] in ("it", "them")):
                if w[j] in lx.VERBS or w[j] in (".", "!", "?", ";") or w[j] in lx.CONJUNCTIONS:
                    break
                out.append(words[j])
                j += 1
            if j + 1 < len(w) and _is_p(w[j]) and w[j + 1] in ("it", "them"):
                j += 2  # "… on it"
            k = j
            continue
        # "the cup (that) my daughter left on the coffee table": the place it was left is where it is
        start2 = k + 1 if x[0] in _RELATIVE else k
        name = start2 + 1 < len(w) and w[start2] in known_nouns and w[start2] not in lx.VERBS \
            and w[start2 + 1] in _LEFT_VERBS - {"keep", "set", "put"}  # "the mug tom left on"
        if noun_before and start2 < len(w) and (name or w[start2] in ("the", "my", "a", "your", "his", "her", "our",
                                                                       "i", "you", "she", "he", "we", "they")):
            j = start2 + (1 if name or w[start2] in ("i", "you", "she", "he", "we", "they") else 2)
            while j < len(w) and j < start2 + 4 and w[j] not in _LEFT_VERBS and not _is_p(w[j]):
                j += 1
            if j + 1 < len(w) and w[j] in _LEFT_VERBS and _is_p(w[j + 1]) and w[j + 1] not in ("to", "into", "onto"):
                k = j + 1
                continue
        # "the cabinet with the tablets on it", "the table with the chairs round it": the "on it" only repeats the "with"
        if x[0] in ("already", "still") and nxt in ("on", "in") and k + 2 < len(w) and w[k + 2] in ("it", "them") \
                and "with" in [y[0] for y in out[-5:]]:
            k += 1  # "the one with the tylenol already on it"
            continue
        if x[0] in ("on", "in", "around") and nxt in ("it", "them") and "with" in [y[0] for y in out[-5:]]:
            k += 2
            continue
        # "the table where the remote is": what the remote is on or at
        if x[0] == "where" and noun_before and (nxt in ("the", "a", "her") or nxt in lx.POSSESSIVES):
            j = k + 2
            while j < len(w) and j < k + 6 and w[j] not in _COPULA:
                j += 1
            if j < len(w) and w[j] in _COPULA and (j + 1 >= len(w) or _is_p(w[j + 1]) or w[j + 1] in lx.CONJUNCTIONS
                                                   or w[j + 1] in lx.FILLERS or w[j + 1] in (".", "!", "?", ";", "please")):
                out.append(("with", x[1], x[2]))
                out.extend(words[k + 1:j])
                k = j + 1
                continue
        # object relative: "(that) the vase is on" closing the noun phrase
        start = k + 1 if x[0] in _RELATIVE else k
        if start < len(w) and w[start] in ("the", "my", "a", "your") and noun_before:
            j = start + 1
            while j < len(w) and j < start + 5 and w[j] not in _COPULA and not _is_p(w[j]) and w[j] not in lx.VERBS:
                j += 1
            if j + 1 < len(w) and w[j] in _COPULA and _is_p(w[j + 1]) and w[j + 1] not in ("to", "into", "onto") \
                    and (j + 2 >= len(w) or _is_p(w[j + 2]) or w[j + 2] in lx.CONJUNCTIONS
                         or w[j + 2] in (".", "!", "?", ";") or w[j + 2] in lx.FILLERS):
                out.append(("with", x[1], x[2]))
                out.extend(words[start:j])
                k = j + 2
                continue
        out.append(x)
        k += 1
    return out
