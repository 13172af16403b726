"""Phrase banks (seed-coach §7.5). Lines marked ``# TEXT`` are verbatim from the dissertation;
the rest are IMPL starter banks in the same spirit (the source says there are "more than ten"
praise phrasings and that greetings, transitions, rules and farewells all vary).

Placeholders: ``{name}`` the user's name, ``{game}`` a game's spoken name, ``{n}``/``{best}``
numbers, ``{k}`` a Memory position word. Relational-only banks use the name, humor or continuity;
the plain (non-relational) condition draws from the ``*_plain`` banks (ch. 5 §5.1).
"""
from __future__ import annotations

from typing import Mapping

# Say.category values.
CATEGORIES: frozenset[str] = frozenset({
    "greeting", "game_intro", "transition", "instruction", "your_turn", "demo", "correction", "praise",
    "empathy", "prompt", "count", "score", "reminder", "redemo", "commentary", "break_offer",
    "break_start", "break_end", "choice_offer", "choice_question", "farewell", "presence", "check_in",
})
FEEDBACK_CATEGORIES: frozenset[str] = frozenset({
    "correction", "praise", "empathy", "prompt", "score", "reminder", "redemo", "commentary",
})

GAME_TITLES: Mapping[str, str] = {
    "workout": "the Workout game", "sequence": "the Sequence game",
    "imitation": "the Imitation game", "memory": "the Memory game",
}
GAME_NAMES: Mapping[str, str] = {
    "workout": "Workout", "sequence": "Sequence", "imitation": "Imitation", "memory": "Memory",
}

PRAISE = (
    "Awesome!", "Nice job!", "Fantastic!", "Great job!",  # TEXT
    "Excellent!", "Well done!", "Perfect!", "Wonderful!", "You're doing great!", "That's it!",
    "Super!", "Terrific!", "Beautiful!", "Lovely!", "Very good!", "Brilliant!", "Good work!",
    "Marvellous!", "Spot on!", "Splendid!",
)
# Praise tied to what the user just did (the schedule in ``feedback.PraiseSchedule`` picks one).
PRAISE_EFFORT = (  # succeeded after a correction or a re-demonstration
    "There you go!", "Yes, that's it now!", "You got it!", "That's right, well done!",
    "Nicely fixed!", "Much better!", "Good correction!", "That's the way!", "You fixed it!",
    "Right on now!",
)
PRAISE_IMPROVED = (  # faster than this user's own recent times
    "That was quicker!", "You're getting faster!", "Quick work!", "That was your fastest in a while!",
    "Now you've got the hang of it.",  # TEXT
    "Faster than before!", "That was snappy!", "You're quicker each time!", "Nice and quick!",
    "Speedy work!",
)
PRAISE_BOTH = (  # a gesture with both arms in the same pose
    "Both arms together, nice!", "Good, both arms at once!", "Both arms, well done!",
    "Lovely, both arms the same!",
)
PRAISE_STEADY = (  # a run of successes
    "You're on a roll!", "Keep that up, it looks great!", "You're really good at this!",
    "Steady and strong!",
)
EMPATHY = (
    "Oh, that's too bad!",  # TEXT
    "Don't worry, that was a tricky one.", "That's okay.", "Nice try!", "Almost had it!",
    "No problem, these take practice.", "That one was hard.", "Don't worry about it.",
    "Good effort!", "That's alright.",
)
# A movement prompt goes to someone who has not moved: an invitation, never "keep going" or
# "don't stop now" (she may be tired or unwell; the safety check-in follows if she stays still).
PROMPT_MOVE = (
    "Try moving your arms like mine.", "Have a go at this one when you're ready.",
    "Can you copy my arms?", "Take your time, and copy my pose.", "Let's try this one together.",
    "Whenever you're ready, copy me.", "See if you can match my arms.", "Give this one a try.",
    "Follow my arms, nice and easy.", "Let's do this one together.",
)
PROMPT_IMITATION = (
    "Show me a new move!", "What should we do next?", "Make up a new exercise for me.",
    "Lead the way, show me another one.", "Let's try something new.",
    "Move your arms, and I'll follow.", "Your turn, show me a move.", "Give me another pose.",
    "Let's see a new gesture.", "I'm ready for your next move.",
)
IMITATION_COMMENT = (  # relational: general commentary and humor, true whatever the user does (§4.3.3)
    "I'm following your lead!", "This one's tough for a robot!", "I like this one.", "Am I doing it right?",
    "My arms are getting a workout too!", "Good thing robots don't get tired.", "I could do this all day.",
    "I'm watching closely.", "Robots love copying people.", "Let's see where this goes.",
)
IMITATION_COMMENT_MOVING = (  # said only while the user is moving freely: never to someone struggling
    "You're a great teacher!", "You're very creative!", "You make this look easy.", "What a fun move!",
    "You've got lots of ideas!", "Great moves!",
)
IMITATION_PLAIN = (
    "Continue making new gestures.", "Keep creating new exercises.", "Continue the exercise.",
    "Make another gesture.", "Continue moving your arms.", "Show a different gesture.",
    "Keep going.", "Continue.", "Make a new pose.", "Try another gesture.",
)
WORKOUT_DEMO = (
    "Do this.", "Now this one.", "Try this.", "Copy me.", "Like this.", "Follow me.",
    "Here's the next one.", "How about this?", "Next one.", "Your turn.", "Watch me.",
    "And this one.", "Let's try this.", "This one now.", "See if you can do this.",
    "Here's another.", "Can you do this one?", "Let's do this one.", "Have a go at this.",
    "Try this one.", "Copy this one.", "Here we go.", "Another one.", "Now like this.",
)
WORKOUT_REDEMO = (  # after two corrections: show the gesture again instead of a third
    "Let me show you again.", "Watch me once more.", "Here it is again.", "Let's look at it again.",
)
SCORE = (
    "That's {n} exercises!", "You've done {n} exercises.", "{n} exercises so far!",
    "Your score is {n}.", "Exercise count: {n}.", "You're up to {n}.", "That makes {n}.",
    "{n} done!", "That's number {n}.", "We're at {n} exercises.",
)
SCORE_BEST = (  # {best} is the best ever (the high score), never "last time"
    "Your best ever is {best}.", "Your record is {best}.", "Can you beat your record of {best}?",
    "Your high score is {best}.",
)
TRANSITION = (
    "Let's play something different.", "Time for a new game.", "Let's switch things up.",
    "Now for something new.", "Let's change games.", "Okay, on to the next game.",
    "Let's try another game.", "How about a different game?", "Let's move on.",
    "Time to mix it up.", "Ready for a change?", "Let's do something else now.",
    "On to something new.", "Here comes another game.",
)
GREETING_FIRST = (
    "Hello {name}, I'm Bandit. I'm your exercise coach today.",
    "Hi {name}! My name is Bandit, and I'll be your exercise coach.",
    "Welcome, {name}. I'm Bandit, let's exercise together.",
    "Good to meet you, {name}. I'm Bandit, your exercise coach.",
    "Hello, {name}! I'm Bandit. We're going to do some arm exercises together.",
)
GREETING_RETURN = (  # continuity (§4.6.1)
    "It's nice to see you again, {name}; last time was fun.",  # TEXT
    "Welcome back, {name}! I'm glad you came again.",
    "Hello again, {name}. I've been looking forward to our session.",
    "Good to see you, {name}! Ready for another workout?",
    "How nice to see you again, {name}.",
)
# One concrete fact of the last session (continuity that is true): filled from its measures.
LAST_TIME_FACTS: Mapping[str, tuple[str, ...]] = {
    "total_exercises": ("Last time you did {v} exercises.", "Last session you completed {v} exercises."),
    "memory_max": ("Last time your best Memory score was {v}.", "Last session you remembered {v} gestures in a row."),
    "sequences": ("Last time you finished {v} sequences.", "Last session you did {v} full sequences."),
}
GREETING_PLAIN = (
    "Hello. This is the exercise session.", "Welcome to the exercise session.",
    "The exercise session will now begin.",
)
FAREWELL = (  # {next}: ", on Thursday" when the next session is planned, else ""
    "Great work today, {name}. I'll see you next time{next}!",
    "That's all for today, {name}. I look forward to exercising with you again{next}.",
    "Thank you, {name}, that was fun. See you at our next session{next}!",
    "You did wonderfully today, {name}. Until next time{next}!",
    "Thank you for exercising with me, {name}. See you again{next}!",
)
FAREWELL_CONCERN = (  # the session ends while the user did not answer a check-in: no praise
    "We'll stop here for today, {name}. Please rest; someone will check on you.",
    "Let's stop for today, {name}. Take it easy; I've asked someone to check on you.",
)
FAREWELL_PLAIN = (
    "The session is over. Goodbye.", "This concludes the exercise session.",
    "That is the end of the session. Goodbye.",
)
BREAK_OFFER = (
    "Would you like to take a short break? Press Yes or No.",
    "Time for a rest? Press Yes to take a break or No to keep going.",
    "Do you want a break? Press Yes or No.",
    "Shall we rest for a moment? Press Yes or No.",
)
BREAK_START = (
    "Let's take a short break.", "Okay, let's rest for a little while.", "Break time. Relax your arms.",
    "Good idea, let's rest.",
)
BREAK_UNANSWERED = (  # no answer to a break offer: a break, not a "no"
    "Let's take a short break anyway. Relax your arms.", "I think a little rest will do us good.",
    "Let's rest for a moment.",
)
BREAK_BUTTON = (  # the break button: rest until the user is ready
    "Of course. Rest as long as you like, and press Yes when you're ready.",
    "Sure, let's take a break. Press Yes when you're ready to go on.",
    "Okay, time for a rest. Press Yes when you want to carry on.",
)
BREAK_WAITING = (  # a requested break goes on: the reminder
    "Take your time. Press Yes when you're ready.", "No rush. Press Yes when you want to go on.",
    "I'm here when you're ready. Just press Yes.",
)
BREAK_END = (
    "Ready to continue? Let's go.", "Break's over, let's get back to it.", "Okay, let's continue.",
    "Feeling rested? Let's carry on.", "Alright, back to it.",
)
BREAK_DECLINED = (
    "Okay, let's keep going.", "Alright, no break then.", "Great, let's continue.",
    "Okay, on we go.",
)
CHECK_IN = "Are you all right? Press Yes if you're fine, or Break to rest."
CHECK_IN_OK = ("Good. Let's carry on gently.", "Glad to hear it. Let's go on.", "Okay, good. Let's continue.")
ALERT_PAUSE = (  # said once when the check-in went unanswered and the alert is raised
    "I'm pausing our session and letting someone know. Press Yes when you'd like to go on.",
)
ALERT_WAITING = ("I'm still here. Press Yes when you'd like to go on.",
                 "Take your time. Press Yes whenever you're ready.")
ALERT_RESUMED = ("There you are. Let's go on gently.", "Welcome back. Let's take it easy.")
GAME_CUT = ("Let's leave that one there.", "We'll stop that game there.", "Let's stop there.")
CHOICE_INSTRUCTION = (
    "Press Yes when you hear the game you want to play.",
    "Which game would you like? Press Yes when you hear it.",
)
CHOICE_ANOTHER = (
    "Would you like to play a different game? Press Yes or No.",
    "Do you want to switch to another game? Press Yes or No.",
)
COUNT_WORDS = ("One", "Two", "Three", "Four", "Five", "Six", "Seven", "Eight", "Nine", "Ten")
ORDINALS = ("one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
            "eleven", "twelve", "thirteen", "fourteen", "fifteen", "sixteen")
FILLERS = ("try to", "just")  # TEXT: fillers are "try", "just" and the user's name


def number_word(k: int) -> str:
    return ORDINALS[k - 1] if 1 <= k <= len(ORDINALS) else str(k)


def count_word(k: int) -> str:
    return COUNT_WORDS[k - 1] if 1 <= k <= len(COUNT_WORDS) else str(k)


INTRO_FULL: Mapping[str, str] = {
    "workout": ("Let's play the Workout game. I will show you an exercise with my arms, and you "
                "copy it. I'll help you if you need it."),
    "sequence": ("Let's play the Sequence game. I will show you two gestures. Do them in order, "
                 "one after the other, three times, and I'll count along."),
    "imitation": ("Let's play the Imitation game. This time you are the coach. Make up your own "
                  "arm exercises and I will copy you."),
    "memory": ("Let's play the Memory game. I will show you some gestures to remember. Then do the "
               "whole sequence from the start, and press the attempt button when you are in each "
               "pose. Every time you get them all, I'll add two more."),
}
INTRO_SHORT: Mapping[str, tuple[str, ...]] = {
    "workout": ("Time for the Workout game. You know how it goes: copy me.",
                "Let's do the Workout game again. Copy my moves.",
                "Back to the Workout game. Follow my lead."),
    "sequence": ("Now the Sequence game: two gestures, in order, three times.",
                 "Let's do the Sequence game again. Remember the pair, three times.",
                 "Back to the Sequence game. Watch the two gestures."),
    "imitation": ("Now the Imitation game. You lead, I'll follow.",
                  "Imitation game time. Show me your moves.",
                  "Back to the Imitation game. You're the coach."),
    "memory": ("Now the Memory game. Watch, remember, and press the button at each pose.",
               "Let's play the Memory game again. Remember the gestures in order.",
               "Back to the Memory game. Let's see how many you can remember."),
}

# Memory and Sequence wording that recurs every round, in several phrasings.
MEMORY_YOUR_TURN = (
    "Now show me the whole sequence, from gesture one. Press the button at each pose.",
    "Your turn: the whole sequence from the start, pressing the button at each pose.",
    "Now you. Start from gesture one, and press the button in each pose.",
    "Let's see it: all of them in order, with a press at each pose.",
    "Off you go, from the first gesture. Press at each pose.",
    "Now the whole sequence, please. Press the button when you're in each pose.",
    "Show me all of them, starting with gesture one.",
    "From the beginning now, and press the button at each pose.",
    "Your go. The sequence from gesture one, with a press at each.",
    "Let's hear those presses: the whole sequence from the start.",
)
MEMORY_RETRY = (
    "Let's try the whole sequence again from the start.", "One more time, from the beginning.",
    "Let's go through them again from gesture one.", "Again from the start, you can do it.",
)
MEMORY_ALL = ("You remembered all {n}!", "All {n} right!", "That's all {n} in a row!",
              "{n} out of {n}!", "Every one of the {n}!")
MEMORY_PLAIN_ALL = ("{n} correct.", "All {n} correct.", "{n} of {n} correct.")
MEMORY_AGAIN = ("Here is gesture {k} again.", "Gesture {k} is this one.", "This is gesture {k}.",
                "Watch gesture {k} again.")
MEMORY_REMIND = ("Show me gesture {k}.", "What is gesture {k}?", "Now gesture {k}.", "Can you show me gesture {k}?",
                 "Which one is gesture {k}?", "Gesture {k}, please.", "Do you remember gesture {k}?",
                 "Let's see gesture {k}.")
MEMORY_TIME_UP_WRONG = ("Not quite; gesture {k} was this one. We'll stop the Memory game here.",
                        "Gesture {k} was this one. That's the end of the Memory game for now.")
MEMORY_RESHOW = ("Here is the sequence again, from the start.", "Let me show you the gestures again.",
                 "Let's go over the gestures once more.")
MEMORY_BEST = ("Your best score so far is {best}. Let's see if you can beat it!",
               "Your record is {best}. Can you beat it today?")
SEQUENCE_FIRST = ("First, this one.", "Watch. First this.", "Here's the first one.", "This one comes first.",
                  "Number one is this.", "Start with this one.", "Watch the first one.", "First, like this.")
SEQUENCE_SECOND = ("Then this one.", "And then this.", "Followed by this one.", "Then this.",
                   "And the second one is this.", "Next, this one.", "After that, this.", "Then like this.")
SEQUENCE_GO = ("Now you do them, three times.", "Your turn: both, in order, three times.",
               "Now do the pair three times.", "Off you go, three times through.",
               "Both of them now, three times.", "Your go: the pair, three times.",
               "Now you, three times in a row.", "Let's see the pair three times.")
SEQUENCE_REDEMO = ("Remember, gesture {k} is this one.", "Gesture {k} looks like this.",
                   "This is gesture {k}.", "Watch, gesture {k} is this.")
SEQUENCE_NEW_PAIR = ("Let's try a new pair.", "Let's do a different pair.", "How about another pair?")
SEQUENCE_RESUME = ("Here is our pair again.", "Let's pick up the same pair again.",
                   "Same pair as before, here it is.")
GAME_RESUME = ("Let's get back to {title}.", "Back to {title}.", "Let's carry on with {title}.",
               "Now, where were we? {title_cap}.")
WORKOUT_FAILED = ("Let's try a different one.", "Let's move on to another one.", "Let's do a different one.",
                  "We'll try another one.")

