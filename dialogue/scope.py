"""Requests the robot cannot do: found before interpretation, declined aloud, never acted on.

The robot can go places, turn, pick things up, put them down, carry and hand them over. Anything
else must not be bent into one of those ("switch on the lamp" is not a turn toward the lamp,
"follow me" is not "go to me", "find my keys in the bedroom" is not a put). So each clause of an
utterance — split where "and" / "then" start a new verb — is classified by what it asks for:

  * **device control**: open / close / switch / lock / plug …, and "turn/put X on|off";
  * **search** for something the map does not have ("find my keys", "look for my glasses");
    searching for something on the map is the seed's "find the remote" = go to it;
  * **accompanying a person**: follow / accompany / lead / guide me, "come with me";
  * **questions** (a wh-word or auxiliary first, and no action verb): "what time is it",
    "where are my glasses" — a "where is X" about a thing on the map is answered from the map;
  * **requests worded with our own verbs** that are still not ours: moving a room or fixed
    furniture ("move the kitchen to the left", "shift the wardrobe"), carrying a person or a pet
    the map does not have ("bring my husband home", "put the dog in his basket", "fetch Mrs
    Jones"), going outside the home ("go to the shops", "pop next door") and the errand run
    there ("… and get some bread"), a device setting said mid-sentence ("turn the oven down to
    180", "put the heating on in the bedroom"), a chore whose noun the map does not have ("take
    a picture of the garden", "give my son a ring"). In doubt the screen declines: a decline
    costs a repeat, a wrong action costs trust;
  * **other activities**: a clause headed by a verb of cooking, cleaning, communicating,
    entertaining, caring (call, cook, wash, read, sing, help …), or by a verb neither the lexicon
    nor the training data knows and followed by no spatial preposition ("vacuum the rug").
    An unknown verb with a path ("scoot to the kitchen") is left to interpretation, which asks
    the user to confirm an unfamiliar verb.

A declined clause is removed from the tokens, with its connector; the rest is interpreted as
usual, so in "go to the radio and switch it on" the robot goes and says it cannot switch it on.
Every reply is one sentence and offers what the robot can do; none does anything.
"""
from __future__ import annotations

from collections.abc import Sequence

from dialogue import lexicon as lx
from dialogue.kb import KnowledgeBase
from dialogue.pos_tagger import Token
from dialogue.synonyms import PLURALIA_TANTUM

OFFER = "I can go places, and fetch, carry or put things down for you."

DEVICE_VERBS = frozenset("switch open close shut lock unlock plug unplug dim brighten start boil heat "
                         "microwave unmute mute charge defrost".split())
DEVICE_WITH_PARTICLE = frozenset({"turn", "put", "flip", "power", "shut", "leave", "keep", "get", "have", "want",
                                   "need", "like"})  # "turn X on", "leave it on", "I want the radio on"
SEARCH_VERBS = frozenset({"find", "locate", "search", "seek"})
SEARCH_PHRASES = (("look", "for"), ("search", "for"), ("hunt", "for"), ("look", "around", "for"))
ACCOMPANY_VERBS = frozenset({"follow", "accompany", "lead", "guide", "escort", "chase"})
ACTIVITY_VERBS = frozenset("""
call phone ring text email e-mail message tell remind ask say speak talk chat sing play read write
dance hug kiss wake cook make prepare bake fry brew microwave feed water wash clean vacuum hoover
sweep mop dust tidy iron fold help fix repair mend order buy book pay record photograph film send contact
watch listen count check show teach explain translate lock dress undress bathe shower shave comb
massage kill destroy break eat drink smoke milk pour unload load pack unpack sew knit
paint draw type print scan search google tweet post schedule note fill peel warm chop slice stir mix
taste eat rinse scrub polish wipe
""".split())
ACTIVITY_REPLIES = {
    "I can't check on things for you": "check",
    "I can't show you around; I can go to a place you name, or come to you": "show",
    "I can't make calls or pass on messages": "call phone ring text email e-mail message tell remind ask say "
                                              "speak talk chat tweet post schedule note send contact",
    "I can't cook or make drinks": "cook make prepare bake fry brew microwave boil heat pour fill peel warm chop "
                                   "slice stir mix taste eat",
    "I can't clean or tidy up": "wash clean vacuum hoover sweep mop dust tidy iron fold sew knit rinse scrub "
                                "polish wipe",
    "I can't play, read or sing for you": "sing play read dance watch listen count teach explain translate "
                                          "record photograph film paint draw write type print scan google",
    "I can't help with personal care": "help dress undress bathe shower shave comb massage hug kiss wake",
    "I can't buy or order things": "order buy book pay",
    "I can't repair things": "fix repair mend",
    "I can't look after plants or pets": "water feed",
}
_ACTIVITY_REPLY = {v: reply for reply, verbs in ACTIVITY_REPLIES.items() for v in verbs.split()}
QUESTION_WORDS = frozenset("what when who whom whose why how where which".split())
AUXILIARIES = frozenset("is are am was were do does did have has will would can could should shall may "
                        "might".split())
POLITE_LEAD = frozenset({"please", "could", "would", "can", "will", "you", "u", "kindly", "just", "now", "hey",
                         "robot", "ok", "okay", "so", "then", "and", "also", "first", "i", "need", "want",
                         "like", "to", "'d", "mind", "maybe", "perhaps", "quickly", "um", "uh", "er", "well"})
_NOT_A_QUESTION_AFTER = frozenset({"n't", "not", "never"})  # "don't go through the hall": a request


_OUT_OF_SCOPE = DEVICE_VERBS | SEARCH_VERBS | ACCOMPANY_VERBS | ACTIVITY_VERBS


def _lemma(word: str) -> str:
    """Cheap verb lemma for matching the lists: "opening" → "open", "switches" → "switch"."""
    for suffix, repl in (("ing", ""), ("es", ""), ("s", "")):
        if word.endswith(suffix) and len(word) - len(suffix) >= 3:
            base = word[: -len(suffix)] + repl
            if base in DEVICE_VERBS | SEARCH_VERBS | ACCOMPANY_VERBS | ACTIVITY_VERBS or base in lx.VERBS:
                return base
            if len(base) > 3 and base[-1] == base[-2] and base[:-1] in DEVICE_VERBS | ACTIVITY_VERBS:
                return base[:-1]  # "shopping", "stopping"
    return word


def _clauses(tokens: Sequence[Token]) -> list[tuple[int, int, int]]:
    """(connector start, clause start, end) per clause: a new clause starts after "and" / "then"
    / sentence end when a verb follows ("…and switch it on"); "the cup and the plate" is one."""
    cuts = [0]
    for k, t in enumerate(tokens):
        if t.tags == ("END",) or t.text in ("and", "&", "then"):
            j = k + 1
            while j < len(tokens) and tokens[j].text in ("then", "and", "also", "please", "after", "that"):
                j += 1
            if t.tags == ("END",) or (j < len(tokens) and (("V" in tokens[j].tags and tokens[j].tags[0] != "N")
                                                           or _lemma(tokens[j].text) in _OUT_OF_SCOPE
                                                           or tokens[j].text in CHORES)):
                cuts.append(k)
        elif 0 < k and k + 1 < len(tokens) and tokens[k - 1].tags[0] in ("N", "PRO") \
                and _lemma(t.text) in _OUT_OF_SCOPE - {"ring", "call", "book", "order"} and t.tags[0] != "DET" \
                and tokens[k + 1].tags[0] in ("DET", "POSS", "PRO"):
            cuts.append(k)  # "go to the kitchen, wash the cup": the comma is lost, the verb is not
    cuts.append(len(tokens))
    out = []
    for a, b in zip(cuts, cuts[1:]):
        start = a
        while start < b and (tokens[start].tags == ("END",) or tokens[start].text in ("and", "&", "then")):
            start += 1
        if start < b:
            out.append((a, start, b))
    return out


def _head(words: list[str]) -> int:
    """Index of the clause's main verb: after politeness and "I need you to", "would you mind"."""
    k = 0
    while k < len(words):
        if words[k:k + 3] == ["go", "ahead", "and"]:
            k += 3
        elif words[k] in POLITE_LEAD:
            k += 1
        else:
            break
    return min(k, len(words) - 1)


def _thing_phrase(words: list[str], start: int) -> str:
    """"my keys" of "find my keys in the bedroom": the noun phrase, up to a preposition."""
    rest = []
    for w in words[start:]:
        if w in lx.PREPOSITIONS or w in lx.CONJUNCTIONS or w in ("please", "for", "now", "thanks", "thank", "?"):
            break
        if w != "me":
            rest.append(w)
    return " ".join(rest)


INTERJECTIONS = frozenset("sorry oops actually wait hmm hang cheers perfect lovely brilliant fine cool instead rather "
                          "excellent super wonderful alright whoops silly".split())


QUESTION_REPLY = "Sorry, I can't answer questions like that; " + OFFER
DEVICE_REPLY = "Sorry, I can't operate things like doors, windows, lights or switches; " + OFFER
SWITCH_REPLY = "Sorry, I can't switch things on or off; " + OFFER
ACCOMPANY_REPLY = "Sorry, I can't walk with you, follow or guide you; I can go to a place you name, or come to you."
DEVICE_OBJECTS = frozenset("curtains curtain blinds blind shutters window windows door doors light lights lamp "
                           "heating radiator tap taps volume thermostat fan kettle oven stove tv telly radio "
                           "television music alarm".split())
SUBJECTS = frozenset({"i", "we", "you", "it", "he", "she", "they", "that", "this", "there"})
GREETINGS = frozenset({"hello", "hi", "hey", "morning", "evening", "afternoon", "goodnight", "night", "bye",
                       "goodbye", "cheerio", "hiya", "howdy"})


def classify(tokens: Sequence[Token], kb: KnowledgeBase, known_verb, *, question: bool = False) -> str | None:
    """The reply declining one clause, or None when the clause is something the robot can do.
    ``question``: the clause ended with a question mark."""
    words = [t.text for t in tokens if t.tags != ("END",)]
    if not words:
        return None
    if words[0] in GREETINGS or words[:2] in (["good", "morning"], ["good", "night"], ["good", "evening"],
                                              ["good", "afternoon"], ["see", "you"]):
        if len(words) <= 3:
            return "Hello! " + OFFER[0].upper() + OFFER[1:] if words[0] not in ("bye", "goodbye", "cheerio") \
                and words[:2] != ["good", "night"] else "Goodbye! Call me whenever you need something."
    h = _head(words)
    if _repair(words, h):
        return None  # "better make it the kitchen": a correction of the last request, read later
    verb = _lemma(words[h])
    nxt = words[h + 1] if h + 1 < len(words) else ""
    acts = any(w in lx.VERBS and w not in ("see", "show", "watch", "check") for w in words)
    away = _idiom(words, h, kb) or _own_need(words) or _partless(words, h, kb) or _turn_thing(words, h, kb) \
        or _away(words, h) or _no_place(words, h) or _onto_person(words, h, kb) or _outside(words, kb) \
        or _carry_living(words, h, kb) or _titled(words, h, kb) or _move_fixed(words, h, kb) \
        or _device_set(words, h)
    if away is not None:
        return away
    # household chores and idioms worded with verbs the robot knows ("take out the rubbish", "get the door")
    chore = _chore(words, h, kb)
    if chore is not None:
        return chore
    # questions: "what time is it", "is it raining", "where are my glasses", "have you seen my keys"
    first = words[0].split("'")[0]
    if first in QUESTION_WORDS and not (first in ("how", "what") and words[1:2] == ["about"]) and len(words) > 1:
        second = words[1] if words[0] == first else "'s"
        if first == "where":
            return _where(words[1:], kb)
        if not acts or second in AUXILIARIES or second in ("time", "day", "date", "weather", "'s", "old", "far"):
            return QUESTION_REPLY
    if words[0] in AUXILIARIES and len(words) > 1 and words[1] not in _NOT_A_QUESTION_AFTER and not (
            words[0] in ("can", "could", "would", "will") and words[1] in ("you", "u")):
        if words[1] in ("you", "u") and any(w in ("seen", "know", "find", "found") for w in words[2:4]):
            return _where(words[2:], kb)  # "have you seen my keys", "do you know where my phone is"
        return QUESTION_REPLY
    if question and not acts:
        return QUESTION_REPLY
    # device control: "switch on the lamp", "open the window", "turn the tv off", "put the kettle on"
    if verb in DEVICE_VERBS and not (verb == "close" and nxt in ("to", "by", "next", "in")) \
            and not (verb == "start" and nxt in ("at", "from", "by")):
        return DEVICE_REPLY
    if verb in DEVICE_WITH_PARTICLE:
        if (nxt in ("on", "off") and verb != "put" and not _direction_after(words, h + 2)) \
                or (words[-1] in ("on", "off") and len(words) - h > 2):
            return SWITCH_REPLY
        if verb == "turn" and (nxt in ("up", "down") and not _room_after(words[h + 2:], kb)
                               or words[-1] in ("up", "down") and len(words) - h > 2):
            return SWITCH_REPLY  # "turn up the volume", "turn the radio down" (not "turn down the hall")
    said = list(words)
    while said and said[-1] in ("please", "now", "thanks", "for", "me", "again", "?", ".", "!"):
        said.pop()
    if len(said) - h > 3 and said[-1] in ("on", "off") and said[-2] not in lx.PREPOSITIONS \
            and said[-2] not in ("it", "them", "that", "this"):
        return SWITCH_REPLY  # "bring me the radio on" (from "I want the radio on"): a device left on or off
    if verb in ("pull", "draw", "shut", "push") and any(w in DEVICE_OBJECTS for w in words[h + 1:h + 4]):
        return DEVICE_REPLY
    # checking on things, and postures the robot has not got
    if verb in ("see", "check", "look", "find") and nxt in ("who", "what", "if", "whether", "why", "how", "when"):
        return "Sorry, I can't check on things for you; " + OFFER
    if words[h:h + 2] in (["sit", "down"], ["stand", "up"], ["lie", "down"], ["get", "up"], ["sit", "up"]) \
            and all(w in ("please", "now") for w in words[h + 2:]):
        return "Sorry, I can't sit, stand up or lie down; " + OFFER
    # accompanying a person: "follow me", "come with me", "walk me to the bathroom", "stay with me"
    if verb in ACCOMPANY_VERBS or (verb in ("come", "walk", "go", "stay", "sit", "wait", "be") and nxt == "with"):
        return ACCOMPANY_REPLY
    if verb in ("walk", "lead", "help", "guide", "show") and nxt in ("me", "us") \
            and h + 2 < len(words) and words[h + 2] in ("to", "into", "through", "over", "up", "down", "back", "out"):
        return ACCOMPANY_REPLY
    # search: for something the map does not have, or an object (said where it is, if known)
    if verb in SEARCH_VERBS or tuple(words[h:h + 2]) in SEARCH_PHRASES:
        start = h + (2 if tuple(words[h:h + 2]) in SEARCH_PHRASES else 1)
        if "for" in words[start:]:  # "search the bedroom for my slippers"
            start = start + words[start:].index("for") + 1
        found = _on_map(words[start:], kb)
        if found is None or found:
            thing = _thing_phrase(words, start) or "that"
            thing = "your " + thing[3:] if thing.startswith("my ") else thing
            if found:
                return f"Sorry, I can't search the house, but {_where_is(found[0], kb)}"
            verb_be = "are" if thing.endswith("s") and not thing.endswith("ss") else "is"
            return f"Sorry, I can't search the house; I don't know where {thing} {verb_be}, only what is on my map."
        return None
    # other activities, and verbs nobody taught the robot
    if verb in ACTIVITY_VERBS and (verb not in lx.VERBS or not _spatial_after(tokens, words[h])):
        reply = _ACTIVITY_REPLY.get(verb, "I can't do that")
        return f"Sorry, {reply}." if ";" in reply else f"Sorry, {reply}; " + OFFER
    if (verb not in lx.VERBS and not known_verb(verb) and verb not in INTERJECTIONS and _unlisted(verb)
            and (nxt == "" or nxt in lx.DETERMINERS or nxt in lx.POSSESSIVES or nxt in lx.PRONOUNS)
            and len(words) > 1 and not _path_after(words, h) and not kb.lookup(verb)
            and verb not in kb.vocabulary() and not (h > 0 and words[0] in SUBJECTS)):
        return f"Sorry, I don't know how to {verb}; " + OFFER
    return None


_REPAIRS = (("make", "it"), ("make", "that"), ("better", "make", "it"), ("better", "make", "that"))


def _repair(words: list[str], h: int) -> bool:
    """"(better) make it the kitchen", "make that the study": a correction naming a phrase, not
    the activity verb "make"."""
    for p in _REPAIRS:
        n = len(p)
        if tuple(words[h:h + n]) == p and h + n < len(words) and (
                words[h + n] in lx.DETERMINERS or words[h + n] in lx.POSSESSIVES or words[h + n] in lx.PREPOSITIONS):
            return True
    return False


def _room_after(words: list[str], kb: KnowledgeBase) -> bool:
    """Whether the words name a room ("turn down the hall" moves; "turn down the radio" does not)."""
    ws = [w for w in words if w not in lx.DETERMINERS and w not in lx.POSSESSIVES]
    for n in range(len(ws), 0, -1):
        for gid in kb.lookup(" ".join(ws[:n])):
            try:
                if kb.entity(gid).kind == "room":
                    return True
            except KeyError:
                continue
    return False


HOUSEWORK_REPLY = "Sorry, I can't do housework like that; " + OFFER
CHORES: dict[str, dict[str, str]] = {  # verb -> object -> reply: a chore or idiom, not a carry or a goal
    "take": {**dict.fromkeys("rubbish trash garbage bin bins recycling sheets sheet bedding".split(), HOUSEWORK_REPLY),
             **dict.fromkeys("break rest nap seat look peek photo photograph picture selfie walk stroll shower "
                             "bath bow blood temperature pulse note notes message".split(),
                             "Sorry, I can't do that; " + OFFER)},
    "put": {**dict.fromkeys("rubbish trash garbage bin bins recycling washing".split(), HOUSEWORK_REPLY),
            "kettle": SWITCH_REPLY},
    "bring": dict.fromkeys("washing bins".split(), HOUSEWORK_REPLY),
    "set": {"table": HOUSEWORK_REPLY, **dict.fromkeys("alarm timer reminder".split(),
                                                      "Sorry, I can't set alarms or reminders; " + OFFER)},
    "lay": {"table": HOUSEWORK_REPLY},
    "clear": dict.fromkeys("table dishes plates".split(), HOUSEWORK_REPLY),
    "make": {**dict.fromkeys("bed beds".split(), HOUSEWORK_REPLY),
             **dict.fromkeys("tea coffee dinner lunch breakfast cup sandwich toast".split(),
                             "Sorry, I can't cook or make drinks; " + OFFER)},
    "do": dict.fromkeys("dishes laundry washing ironing hoovering vacuuming cleaning shopping washing-up "
                        "housework".split(), HOUSEWORK_REPLY),
    "empty": dict.fromkeys("bin bins dishwasher rubbish trash".split(), HOUSEWORK_REPLY),
    "load": dict.fromkeys("dishwasher washing machine".split(), HOUSEWORK_REPLY),
    "walk": {"dog": HOUSEWORK_REPLY},
    "change": {**dict.fromkeys("sheets bed bulb".split(), HOUSEWORK_REPLY), "channel": SWITCH_REPLY},
    "get": dict.fromkeys("door phone".split(), "Sorry, I can't answer the door or the phone; " + OFFER),
    "answer": dict.fromkeys("door phone".split(), "Sorry, I can't answer the door or the phone; " + OFFER),
    "give": dict.fromkeys("hand hug kiss cuddle massage lift call ring bath bell buzz shout tinkle".split(),
                          "Sorry, I can't help with that myself; " + OFFER),
    "keep": {"company": ACCOMPANY_REPLY},
    "hold": {"hand": ACCOMPANY_REPLY},
}


def _chore(words: list[str], h: int, kb: KnowledgeBase) -> str | None:
    """"take out the rubbish", "set the table", "get the door": the reply, when nothing that names a
    place follows (then it is a carry: "take the bin to the hall")."""
    objects = CHORES.get(words[h])
    if objects is None:
        return None
    said = words[h + 1:]
    if "for" in said[1:]:  # "put the kettle on for a cup of tea": the purpose does not matter
        said = said[:said.index("for", 1)]
    rest = [w for w in said if w not in lx.DETERMINERS and w not in lx.POSSESSIVES
            and w not in ("out", "up", "please", "me", "us", "now")]
    if rest and rest[-1] in ("on", "off"):
        rest = rest[:-1]  # "put the kettle on"
    if rest and (rest[0] in lx.PRONOUNS or rest[0] in PEOPLE_WORDS
                 or any(_kind(kb, g) == "person" for g in kb.lookup(rest[0]))):
        rest = rest[1:]  # "give juan a hug", "give my son a ring"
    if not rest or rest[0] not in objects:
        return None
    named = any(kb.lookup(" ".join(rest[:n])) for n in (1, 2, 3))  # "photo album" is a thing of the map
    if (named or objects[rest[0]] == SWITCH_REPLY) \
            and any(w.split()[-1] in lx.PREPOSITIONS and w not in ("out", "up") for w in rest[1:]):
        return None  # a thing taken to a place: a carry ("take the bin to the hall", "put the kettle on the hob")
    return objects[rest[0]]


# People and animals the map does not have: nobody carries, fetches or puts them ("bring my
# husband home", "put the dog in his basket"), and a phone call is not a hand-over ("give my son a ring").
PEOPLE_WORDS = frozenset("""husband wife son daughter grandson granddaughter grandchild grandchildren grandkids
kids kid children child baby mum mom mother dad father brother sister friend friends neighbour neighbor
neighbours neighbors boyfriend girlfriend partner grandma grandpa granny grandad granddad nan nana auntie aunt
uncle cousin visitor visitors guest guests postman doctor gp vicar family""".split())
ANIMAL_WORDS = frozenset("dog dogs cat cats puppy kitten pet pets budgie parrot rabbit hamster bird fish".split())
CARRY_VERBS = frozenset("""bring fetch get take carry put place set pick lift move grab hand pass lug haul drag
shift pop stick leave drop collect""".split())
LIVING_REPLY = "Sorry, I can't carry or fetch people or pets; I can only carry things, and I can come to you."


def _np_head(words: list[str], k: int) -> tuple[int, int]:
    """(start, end) of the noun phrase at ``k`` (determiners and possessives skipped), up to a
    preposition, a conjunction or the end."""
    while k < len(words) and (words[k] in lx.DETERMINERS or words[k] in lx.POSSESSIVES or words[k] == "her"):
        k += 1
    end = k
    while end < len(words) and (words[end] not in lx.PREPOSITIONS or words[end] == "of") \
            and words[end] not in lx.CONJUNCTIONS \
            and words[end] not in ("please", "now", "home", "a", "an", "for", "?", ".", "!", "back", "away", "here",
                                   "there", "upstairs", "downstairs", "inside", "outside", "over"):
        end += 1
    return k, end


def _known_start(words: list[str], a: int, b: int, kb: KnowledgeBase) -> tuple[tuple[str, ...], int]:
    """The ids of the longest start of ``words[a:b]`` the map knows ("the wardrobe a bit"), and its end."""
    while b > a:
        ids = kb.lookup(" ".join(words[a:b]))
        if ids:
            return ids, b
        b -= 1
    return (), b


def _carry_living(words: list[str], h: int, kb: KnowledgeBase) -> str | None:
    """"bring my husband home", "put the dog in his basket": a person or pet as the thing carried."""
    if words[h] not in CARRY_VERBS:
        return None
    k = h + 1 + (h + 1 < len(words) and words[h + 1] == "up")
    if k >= len(words) or not (words[k] in lx.DETERMINERS or words[k] in lx.POSSESSIVES or words[k] == "her"):
        return None
    a, b = _np_head(words, k)
    head = words[b - 1] if b > a else ""
    if (head in PEOPLE_WORDS or head in ANIMAL_WORDS) and not kb.lookup(" ".join(words[a:b])) \
            and not kb.lookup(head):
        return LIVING_REPLY
    return None


TITLES = frozenset({"mr", "mrs", "ms", "miss", "dr", "doctor", "nurse", "auntie", "aunt", "uncle", "granny", "grandma",
                    "grandpa", "mister", "missus"})


def _titled(words: list[str], h: int, kb: KnowledgeBase) -> str | None:
    """"fetch Mrs Jones", "bring Dr Patel here": a titled name the map does not have is a person."""
    if words[h] not in CARRY_VERBS or h + 1 >= len(words) or words[h + 1].split()[0] not in TITLES:
        return None
    if kb.lookup(" ".join(words[h + 1:h + 3])) or kb.lookup(words[h + 1]):
        return None
    return LIVING_REPLY


# Places outside the home: the robot stays indoors ("go to the shops", "a pint of milk from the shop").
OUTSIDE_PLACES = frozenset("""shop shops supermarket chemist chemists pharmacy post bank town market pub church
village station hospital park garden gardens yard street road surgery library""".split())
OUTSIDE_REPLY = "Sorry, I can only go to places inside the home; " + OFFER


def _outside(words: list[str], kb: KnowledgeBase) -> str | None:
    """A place named after "to"/"from"/"at"/"round"/"into" (and its determiners) that is outside
    the home and not on the map; "next door" as a place ("go next door", not "next to the door")."""
    for k, w in enumerate(words):
        if w == "next" and words[k + 1:k + 2] == ["door"] and k > 0 and words[k - 1] not in lx.DETERMINERS \
                and not kb.lookup("next door"):
            return OUTSIDE_REPLY
        base = w[:-2] if w.endswith("'s") else w
        if base not in OUTSIDE_PLACES or kb.lookup(base) or (k and kb.lookup(f"{words[k - 1]} {base}")):
            continue
        j = k - 1
        while j >= 0 and (words[j] in lx.DETERMINERS or words[j] in lx.POSSESSIVES or words[j] in ("local", "corner")):
            j -= 1
        if j >= 0 and words[j] in ("to", "from", "at", "round", "into", "in", "down", "outside", "out"):
            return OUTSIDE_REPLY
        if j >= 0 and words[j] in ("go", "pop", "nip", "run", "walk", "head", "dash") and j == k - 1:
            return OUTSIDE_REPLY  # "you go shop, buy bread" (the preposition left out)
    return None


# Idioms of going that name no place of ours: "go to bed" (sleep), "go home", "go away", "move over".
BARE_GOALS = frozenset("bed sleep work school church town hospital college university market".split())
NO_PLACE_REPLY = "Sorry, I need a place for that; tell me where to go, for example \"go to the kitchen\"."
LOOK_OUT_REPLY = "Sorry, I can't look out and tell you what I see; " + OFFER


def _idiom(words: list[str], h: int, kb: KnowledgeBase) -> str | None:
    """"go to bed" (no determiner: sleep, not the bed), "go home", "go away" or "move over" said
    alone, "look out of the window": no place of ours is named, so no movement or turn is made."""
    for k in range(h, min(h + 4, len(words) - 2)):  # "off you go to bed", "time to go to bed"
        if words[k] in ("go", "get", "head") and words[k + 1] == "to" and words[k + 2] in BARE_GOALS:
            h = k
            break
    verb, rest = words[h], [w for w in words[h + 1:] if w not in ("please", "now", "then", "a bit", "a little")]
    if verb in ("go", "get", "head") and len(rest) == 2 and rest[0] == "to" and rest[1] in BARE_GOALS \
            and (rest[1] == "bed" or not kb.lookup(rest[1])):
        if rest[1] == "bed" and kb.lookup("bed"):
            return "Sorry, I don't sleep; if you would like me by the bed, say \"go to the bed\"."
        return NO_PLACE_REPLY
    if verb in ("go", "move", "get", "clear") and rest in (["home"], ["away"], ["over"], ["along"], ["off"], ["up"],
                                                           ["out"], ["lost"], ["out", "of", "the", "way"]):
        return NO_PLACE_REPLY
    if verb in ("look", "peek", "peep", "glance") and rest[:1] in (["out"], ["outside"], ["out of"]):
        return LOOK_OUT_REPLY
    return None


PLACING_VERBS = frozenset("put place set pop stick leave lay drop move take bring carry rest stand".split())
_SIDES = frozenset({"left", "right", "front", "back", "behind"})  # a side of the robot itself is a place


def _partless(words: list[str], h: int, kb: KnowledgeBase) -> str | None:
    """"put the remote on the cushion", "leave it at the end": a part of a landmark with no
    landmark said and none on the map by that name — the robot would put it nowhere, so it says
    what it needs instead."""
    if words[h] not in PLACING_VERBS:
        return None
    for k in range(h + 2, len(words) - 1):
        if words[k] not in PLACE_PREPOSITIONS or words[k + 1] not in ("the", "its"):
            continue
        noun = words[k + 2] if k + 2 < len(words) else ""
        after = words[k + 3] if k + 3 < len(words) else ""
        if noun in lx.DIRECTION_NOUNS and noun not in _SIDES and not kb.lookup(noun) \
                and after not in ("of",) and (after == "" or after in ("please", "now", "for", "and", "then")):
            return (f"Sorry, I don't know which {noun} you mean; tell me what it is the {noun} of, "
                    f"for example \"the {noun} of the table\".")
    return None


TURN_VERBS = frozenset({"turn", "spin", "rotate", "swing", "twist", "swivel"})
TURN_THING_REPLY = "Sorry, I can't turn things round; I can turn myself, or carry small things for you."


def _turn_thing(words: list[str], h: int, kb: KnowledgeBase) -> str | None:
    """"turn the sofa to face the telly", "spin the radio round": the thing is turned, not the
    robot (a device setting, "turn the radio off", is left to the switch rule)."""
    if words[h] not in TURN_VERBS or h + 1 >= len(words) or words[h + 1] not in ("the", "my", "that", "this", "his",
                                                                                  "her", "our"):
        return None
    a, b = _np_head(words, h + 1)
    phrase = words[a:b]
    if not phrase or phrase[0] in ("other", "corner", "way") or any(w in _SETTINGS for w in words[b:b + 1]) \
            or any(w in ("on", "off", "up", "down") for w in words[b:]):
        return None
    if _known_start(words, a, b, kb)[0] or phrase[-1] in DEVICE_OBJECTS or phrase[0] in DEVICE_OBJECTS:
        return TURN_THING_REPLY
    return None


_OWN_NEEDS = (("i", "need", "to"), ("i", "have", "to"), ("i", "'ve", "got", "to"), ("i", "got", "to"),
              ("i", "must"), ("i", "want", "to"), ("i", "wanna"), ("i", "gotta"), ("we", "need", "to"))
OWN_NEED_REPLY = "Sorry, I can't help you get about myself; I can fetch or carry things for you."


def _own_need(words: list[str]) -> str | None:
    """"I need to go to the toilet", "I want to get to the kitchen": the speaker's own going, not
    an instruction to the robot (which "I need you to …" is)."""
    for lead in _OWN_NEEDS:
        n = len(lead)
        if tuple(words[:n]) == lead and words[n:n + 1] and words[n] in ("go", "get", "walk", "use", "sit", "lie"):
            return OWN_NEED_REPLY
    return None


# Verbs of moving a thing whose object the robot could never move: a room or furniture.
SHIFT_VERBS = frozenset("move shift relocate lug haul drag heave slide nudge budge wheel carry lift raise tote cart "
                        "ferry hump schlep".split())


def _move_fixed(words: list[str], h: int, kb: KnowledgeBase) -> str | None:
    """"move the kitchen to the left", "move the sofa": the object is a room or fixed furniture,
    so it is neither a movement of the robot nor a carry."""
    if words[h] not in SHIFT_VERBS or h + 1 >= len(words) or not (
            words[h + 1] in lx.DETERMINERS or words[h + 1] in lx.POSSESSIVES):
        return None
    a, b = _np_head(words, h + 1)
    ids, b = _known_start(words, a, b, kb)
    kinds = {_kind(kb, g) for g in ids}
    if not ids or not kinds <= {"room", "static"}:
        return None
    from dialogue import phrasing

    what = phrasing.name(kb, ids[0]) if len(ids) == 1 else f"the {' '.join(words[a:b])}"
    why = "it's a room" if kinds == {"room"} else "it's fixed in place"
    return f"Sorry, I can't move {what}; {why}."


_SETTINGS = frozenset({"on", "off", "up", "down", "over", "low", "high"})


def _device_set(words: list[str], h: int) -> str | None:
    """"turn the oven down to 180", "put the heating on in the bedroom", "turn the tap off in the
    kitchen": a device noun phrase, then a setting word that no noun phrase follows (a place or an
    amount may)."""
    verb = words[h]
    if verb not in DEVICE_WITH_PARTICLE or h + 1 >= len(words):
        return None
    if not (words[h + 1] in lx.DETERMINERS or words[h + 1] in lx.POSSESSIVES):
        return None
    a, b = _np_head(words, h + 1)
    settings = _SETTINGS if verb == "turn" else {"on", "off"}
    if b >= len(words) or words[b] not in settings or not any(w in DEVICE_OBJECTS for w in words[a:b]):
        return None
    after = words[b + 1] if b + 1 < len(words) else ""
    if after in lx.DETERMINERS or after in lx.POSSESSIVES or after in lx.PRONOUNS:
        return None  # "put the kettle on the stove": a place
    return SWITCH_REPLY


DISPOSAL_VERBS = frozenset({"throw", "chuck", "toss", "bin", "dump", "discard", "ditch", "scrap", "junk"})
AWAY_VERBS = frozenset({"put", "tidy", "clear", "pack", "stow", "tuck"}) | DISPOSAL_VERBS
PLACE_PREPOSITIONS = frozenset({"in", "into", "on", "onto", "to", "at", "by", "near", "next", "under", "inside",
                                "beside", "behind"})
DISPOSAL_REPLY = "Sorry, I can't throw things away; I can put it somewhere you name, or put it back where it was."
PUT_AWAY_REPLY = "I don't know where that belongs; tell me where to put it, or say \"put it back\"."


def _away(words: list[str], h: int) -> str | None:
    """"throw the magazine away", "bin it", "put the jug away": no place of ours is named, so the
    robot must not guess one (a pick-up would be acting on a request it cannot finish). With a
    place ("put it away in the wardrobe", "toss it on the bed") the clause is a put as usual."""
    verb = words[h]
    rest = words[h + 1:]
    if any(w in PLACE_PREPOSITIONS for w in rest):
        return None
    if verb in DISPOSAL_VERBS and (verb in ("bin", "dump", "discard", "ditch", "scrap", "junk")
                                   or "away" in rest or "out" in rest):
        return DISPOSAL_REPLY
    if verb in AWAY_VERBS and "away" in rest:
        return PUT_AWAY_REPLY
    return None


PLACE_NEEDING_VERBS = frozenset({"push", "pull", "shove", "drag", "hide", "hang", "pour", "stick", "tip", "knock",
                                 "tuck", "stash", "prop", "lean"})
_DIRECTION_WORDS = frozenset("left right forward forwards back backward backwards ahead here there along".split())
_FINAL_PARTICLES = frozenset({"on", "off", "over", "up", "down", "out", "away", "around", "round", "in"})


def _no_place(words: list[str], h: int) -> str | None:
    """"push the armchair", "hide the remote", "pour the jug": verbs that are one of our commands
    only with a place ("hide the remote under the cushion" is a put, "pull up to the table" a
    movement). Without one they name something else the robot cannot do, so it declines rather
    than bend them into a pick-up or a turn."""
    if words[h] not in PLACE_NEEDING_VERBS:
        return None
    rest = words[h + 1:]
    while rest and rest[-1] in _FINAL_PARTICLES | {"please", "now", "for", "me"}:
        rest = rest[:-1]
    if any(w.split()[0] in lx.PREPOSITIONS and w not in ("of", "with") for w in rest) \
            or any(w in _DIRECTION_WORDS for w in rest):  # ("up to" is one token)
        return None
    return f"Sorry, I can't {words[h]} things like that; " + OFFER


ONTO_PERSON_REPLY = "Sorry, I can't put things on people or help you dress; I can hand it to you."


def _onto_person(words: list[str], h: int, kb: KnowledgeBase) -> str | None:
    """"put the glasses on me", "put my slippers on for me": dressing a person is not a put."""
    if words[h] not in ("put", "place", "set", "pop", "stick", "lay", "slip"):
        return None
    for k in range(h + 1, len(words) - 1):
        if words[k] in ("on", "onto"):
            rest = [w for w in words[k + 1:] if w not in lx.DETERMINERS and w not in ("please", "now")]
            if rest and (rest[0] in ("me", "us", "him", "her", "them") or
                         any(_kind(kb, g) == "person" for g in kb.lookup(rest[0]))):
                return ONTO_PERSON_REPLY
    return None


def _direction_after(words: list[str], k: int) -> bool:
    """"turn on your left": a direction, not a device."""
    return k < len(words) and words[k] in ("left", "right", "your", "the") and \
        any(w in ("left", "right", "spot", "heel") for w in words[k:k + 3])


PATH_WORDS = frozenset({"to", "into", "onto", "toward", "towards", "through", "thru", "past", "across", "along",
                        "via", "over to", "up to", "away from", "out of", "around", "round", "back", "away"})


def _path_after(words: list[str], h: int) -> bool:
    """Whether a path preposition follows the verb: "scoot over to the couch" may be a movement
    (the robot asks), "lick the remote on the couch" is only about the remote (declined)."""
    return any(w in PATH_WORDS for w in words[h + 1:])


def _spatial_after(tokens: Sequence[Token], verb: str) -> bool:
    """Whether a path or static preposition follows the verb ("water the plant on the desk" is
    still watering; "scoot to the kitchen" moves)."""
    seen = False
    for t in tokens:
        if t.text == verb:
            seen = True
            continue
        if seen and t.tags[0].startswith("P") and t.tags[0] not in ("PRO", "POSS") and t.text not in ("up", "down", "out", "off", "over"):
            return True
    return False


def _unlisted(word: str) -> bool:
    return not any(word in table for table in (lx.AMBIGUOUS, lx.PREPOSITIONS, lx.PRONOUNS, lx.DETERMINERS,
                                                lx.POSSESSIVES, lx.CONJUNCTIONS, lx.NEGATIONS, lx.NUMBERS,
                                                lx.ORDINALS, lx.FILLERS, lx.ADJECTIVES))


def _on_map(words: list[str], kb: KnowledgeBase) -> tuple[str, ...] | None:
    """What the phrase names: None for nothing on the map, () for a place or person (searching
    for it is going there, the seed's "find the bathroom"), else the ids of the objects."""
    stop = ("in", "on", "at", "by", "under", "near", "from", "inside", "for", "and", "then")
    np = []
    for w in words:
        if w in stop:
            break
        np.append(w)
    np = [w for w in np if w not in lx.DETERMINERS and w not in ("please", "?")]
    if not np or np[-1] in ("me", "you", "him", "her", "us"):
        return ()
    ids = kb.lookup(" ".join(np)) or kb.lookup(" ".join(w for w in np if w not in lx.POSSESSIVES)) \
        or kb.lookup(np[-1])
    if not ids:
        return None
    objects = []
    for gid in ids:
        try:
            if kb.entity(gid).kind == "mobile":
                objects.append(gid)
        except KeyError:
            continue
    return tuple(objects) if len(objects) == len(ids) else ()


def _where_is(gid: str, kb: KnowledgeBase) -> str:
    """"your keys are on the console in the hall; I can bring them to you." (an object)"""
    from dialogue import phrasing

    info = kb.entity(gid)
    what = phrasing.name(kb, gid)
    plural = what.endswith("s") and not what.endswith("ss")
    where = []
    if info.on:
        where.append(f"on {phrasing.name(kb, info.on)}")
    if info.room:
        where.append(f"in {phrasing.name(kb, info.room)}")
    it = "them" if plural else "it"
    be = "are" if plural else "is"
    if not where:
        return f"I don't know where {what} {be} now."
    return f"{what} {be} {' '.join(where)}; I can bring {it} to you if you like."


def _where(words: list[str], kb: KnowledgeBase) -> str:
    """Answer "where is the remote?", "where did I leave my glasses", "have you seen my keys" from
    the map, else decline. Only the thing's place is said; nothing is done."""
    from dialogue import phrasing

    ws = [w for w in words if w not in lx.DETERMINERS and w not in ("?", "please", "now")]
    ids: tuple[str, ...] = ()
    for n in range(min(3, len(ws)), 0, -1):  # the longest phrase the map knows
        for i in range(len(ws) - n, -1, -1):
            phrase = ws[i:i + n]
            if phrase[0] in lx.POSSESSIVES:
                continue
            ids = kb.lookup(" ".join(phrase))
            if phrase[-1] in PLURALIA_TANTUM:  # "glasses" are not two drinking glasses
                ids = tuple(g for g in ids if phrase[-1] in kb.entity(g).names or kb.entity(g).type == phrase[-1])
            if ids:
                break
        if ids:
            break
    objects = [g for g in ids if _kind(kb, g) == "mobile"]
    if len(objects) == 1:
        return phrasing.sentence_case(_where_is(objects[0], kb))
    if objects:
        places = list(dict.fromkeys(f"on {phrasing.name(kb, kb.entity(g).on)}" if kb.entity(g).on else
                                    f"in {phrasing.name(kb, kb.entity(g).room)}" for g in objects[:4]
                                    if kb.entity(g).on or kb.entity(g).room))
        if places:
            where = places[0] if len(places) == 1 else ", ".join(places[:-1]) + " and " + places[-1]
            return f"I know of {len(objects)}, {'all ' if len(places) == 1 else ''}{where}; " \
                   "tell me which one you would like."
    if len(ids) == 1 and _kind(kb, ids[0]) == "room":
        return f"{phrasing.sentence_case(phrasing.name(kb, ids[0]))} is one of the rooms I know; " \
               "I can go there if you like."
    if len(ids) == 1 and _kind(kb, ids[0]) in ("static", "person"):
        info = kb.entity(ids[0])
        if info.room:
            return f"{phrasing.sentence_case(phrasing.name(kb, ids[0]))} is in {phrasing.name(kb, info.room)}."
    if not ids and any(w in ("my", "your", "our", "the") for w in words):
        k = max(i for i, w in enumerate(words) if w in ("my", "your", "our", "the"))
        thing = []
        for w in words[k + 1:]:
            if w in AUXILIARIES or w in lx.VERBS or w in lx.PREPOSITIONS or w in ("?", "."):
                break
            thing.append(w)
        if thing:
            owner = {"my": "your", "your": "my", "our": "your", "the": "the"}[words[k]]
            be = "are" if thing[-1].endswith("s") and not thing[-1].endswith("ss") else "is"
            return f"Sorry, I don't know where {owner} {' '.join(thing)} {be}; I only know what is on my map."
    return QUESTION_REPLY



def _errand(tokens: Sequence[Token], kb: KnowledgeBase) -> bool:
    """Whether a clause after a trip outside fetches something the map does not have."""
    words = [t.text for t in tokens if t.tags != ("END",)]
    if not words:
        return False
    h = _head(words)
    return words[h] in CARRY_VERBS | {"buy", "grab", "collect", "pick"} and _on_map(words[h + 1:], kb) is None


def _kind(kb: KnowledgeBase, gid: str) -> str | None:
    try:
        return kb.entity(gid).kind
    except KeyError:
        return None


def screen(tokens: Sequence[Token], kb: KnowledgeBase, known_verb) -> tuple[list[Token], list[str]]:
    """Remove the clauses the robot cannot do; return the rest and one reply per removed clause."""
    kept: list[Token] = []
    replies: list[str] = []
    clauses = _clauses(tokens)
    for n, (a, start, end) in enumerate(clauses):
        asked = end < len(tokens) and tokens[end].text == "?"
        reply = classify(tokens[start:end], kb, known_verb, question=asked)
        if reply is None and OUTSIDE_REPLY in replies and _errand(tokens[start:end], kb):
            reply = OUTSIDE_REPLY  # "go to the shops and get some bread": the bread is bought there
        if reply is None:
            kept.extend(tokens[a:end] if kept or n == 0 else tokens[start:end])
            continue
        if reply not in replies:
            replies.append(reply)
    while kept and kept[-1].text in ("and", "&", "then"):
        kept.pop()
    if replies and [t.text for t in kept if t.tags[0] != "FIL"] in (["go"], ["come"], ["run"], ["please", "go"]):
        kept = []  # "go and see who is at the door": the going was only for what is declined
    return kept, replies
