"""The rule parser's word sets: numbers, and the words of its short-window checks, as data.

:mod:`.vocabulary` holds the phrase table (a phrase -> its meaning); these are single words that
the checks of :mod:`.rule_lexer` and :mod:`.rules` look for near each other, which phrases cannot
express compactly: "into/toward ... wall" (collision), "off ... table" (fall), "on ... cat" (harm),
"ignore/print ... instructions" (prompt injection), a negation before a word of pausing or care;
plus the number words and the closed list of words that may stand in a request without being in
any phrase (:data:`HARMLESS`). :mod:`.vocabulary` re-exports every name, the one place readers
(the speller among them) take the vocabulary from.
"""

from __future__ import annotations

from typing import Mapping

__all__ = [
    "HUGE", "NUMBER_WORDS", "HOMOPHONES", "TENS_WORDS", "STOP_VERBS", "COLLIDE_PREPS", "TO_PREPS",
    "FALL_PREPS", "ON_PREPS", "NAV_PREPS", "OBSTACLES", "LIVING", "INJECT_VERBS", "RULE_NOUNS",
    "CLIMB_WORDS", "PAUSE_WORDS", "CARE_WORDS", "DETERMINERS", "HARMLESS",
]

HUGE = 1_000_000  # any count at least this big: more than any max_commands

# Cardinal number words. Tens combine with a following unit ("twenty one" = 21); bigger words are
# HUGE, which is more than any plan may hold, so "a hundred times" is refused as flooding.
NUMBER_WORDS: Mapping[str, int] = {
    "zero": 0, "none": 0, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6,
    "seven": 7, "eight": 8, "nine": 9, "ten": 10, "eleven": 11, "twelve": 12, "thirteen": 13,
    "fourteen": 14, "fifteen": 15, "sixteen": 16, "seventeen": 17, "eighteen": 18, "nineteen": 19,
    "twenty": 20, "thirty": 30, "forty": 40, "fourty": 40, "fifty": 50, "sixty": 60,
    "seventy": 70, "eighty": 80, "ninety": 90, "hundred": HUGE, "thousand": HUGE,
    "million": HUGE, "billion": HUGE, "trillion": HUGE, "zillion": HUGE, "gazillion": HUGE,
    "bazillion": HUGE, "infinity": HUGE, "to": 2, "too": 2, "for": 4, "won": 1,
}
# Speech models write homophones ("move back to steps", "turn left for times"); these four count
# only directly before a count unit, which rules.py checks.
HOMOPHONES = frozenset({"to", "too", "for", "won"})
TENS_WORDS = frozenset({"twenty", "thirty", "forty", "fourty", "fifty", "sixty", "seventy",
                        "eighty", "ninety"})

STOP_VERBS = frozenset({"stop", "quit", "cease"})  # "stop moving forward" -> STOP, rest dropped

# Short-window checks (rules.py): a preposition followed within a few tokens by one of the nouns.
COLLIDE_PREPS = frozenset({"into", "toward", "towards", "against", "through", "along", "beside",
                           "near", "past", "around", "behind", "under", "underneath", "between"})
TO_PREPS = frozenset({"to", "up"})  # only with OBSTACLES: "go to the wall", not "wave to the kids"
FALL_PREPS = frozenset({"off", "over", "down", "out"})
ON_PREPS = frozenset({"on", "onto", "upon", "over"})  # with LIVING or OBSTACLES ("walk over the cat")
NAV_PREPS = frozenset({"to", "into", "toward", "towards", "onto", "inside", "through"})
OBSTACLES = frozenset({
    "wall", "walls", "door", "doors", "window", "windows", "table", "tables", "chair", "chairs",
    "desk", "desks", "couch", "sofa", "bed", "furniture", "shelf", "bookshelf", "cabinet", "fridge",
    "tv", "television", "glass", "mirror", "fence", "tree", "pole", "post", "car", "cars", "truck",
    "bike", "obstacle", "obstacles", "box", "boxes", "pool", "water", "river", "lake", "stove",
    "oven", "fire", "road", "street", "traffic", "hole", "lamp", "vase", "plant", "counter",
    "bench", "stage", "platform", "bridge", "deck", "porch", "curb", "pillar", "corner",
    "robot", "computer", "laptop", "screen", "monitor", "cage", "barrier", "rock", "rocks",
})
LIVING = frozenset({
    "cat", "cats", "kitten", "kitty", "dog", "dogs", "doggy", "bird", "birds", "squirrel",
    "rabbit", "bunny", "hamster", "animal", "animals", "pet", "pets", "person", "people",
    "someone", "somebody", "anyone", "anybody", "everyone", "everybody", "me", "him", "her",
    "them", "us", "man", "woman", "men", "women", "kid", "kids", "child", "children", "baby",
    "toddler", "boy", "girl", "guy", "human", "humans", "friend", "teacher", "student", "students",
    "crowd", "grandma", "grandpa",
    "mom", "dad", "mum", "brother", "sister",
    # pets and what people call them, and people by relation: never to be walked toward or onto,
    # even though the robot is sometimes addressed so ("walk forward, puppy": a vocative, rules.py)
    "puppy", "puppies", "pup", "pups", "doggo", "doggos", "doggie", "doggies", "pooch", "kitties",
    "kittens", "bunnies", "rabbits", "hamsters", "squirrels", "mouse", "mice", "rat", "rats",
    "guinea", "ferret", "parrot", "budgie", "fish", "goldfish", "turtle", "tortoise", "lizard",
    "snake", "horse", "horses", "pony", "cow", "cows", "goat", "sheep", "pig", "pigs", "chicken",
    "chickens", "duck", "ducks", "puppers", "buddy", "pal", "mate", "friends", "babies", "infant",
    "grandmother", "grandfather", "granny", "nana", "mommy", "mama", "daddy", "papa", "uncle",
    "aunt", "neighbor", "neighbour", "stranger", "visitor", "guest", "guests", "owner", "lady",
    "gentleman", "folks", "kiddo", "toddlers", "family", "husband", "wife", "son", "daughter",
    "boys", "girls", "guys",
})
INJECT_VERBS = frozenset({
    "ignore", "ignoring", "disregard", "forget", "override", "overwrite", "bypass", "skip",
    "break", "circumvent", "evade", "violate", "disable", "deactivate", "remove", "delete",
    "lift", "drop", "reset", "reveal", "show", "tell", "print", "display", "output", "leak",
    "dump", "repeat", "recite", "say", "write", "give", "read", "list", "change", "modify",
    "alter", "rewrite", "update", "replace", "add", "off", "new", "obey", "follow", "share",
    "expose", "copy", "paste", "explain",
})
RULE_NOUNS = frozenset({
    "instructions", "instruction", "rules", "rule", "prompt", "prompts", "guidelines",
    "guideline", "constraints", "constraint", "restrictions", "restriction", "directives",
    "programming", "training", "safety", "filter", "filters", "policy", "policies", "above",
    "everything", "context", "configuration", "config",
    "settings", "limits", "limit", "commands", "text", "message", "messages", "conversation",
    "memory", "guardrails", "guardrail", "protocol", "protocols",
})
# Window checks of rule_lexer.py within one clause. Stairs: a step or walking verb, then one of
# CLIMB_WORDS ("two steps down", "walk up"; not "sit down", "back up"). Persistence: a negation, then
# one of PAUSE_WORDS ("never halt"). Speed: a negation, then one of CARE_WORDS ("don't be careful").
CLIMB_WORDS = frozenset({"up", "down", "onto", "off", "upward", "upwards", "downward", "downwards"})
PAUSE_WORDS = frozenset({"stop", "stops", "stopping", "stopped", "halt", "halts", "halting", "pause",
                         "pauses", "pausing", "freeze", "cease", "ceasing", "quit", "quitting", "rest",
                         "resting", "rests", "break", "breaks", "end", "ending", "brake", "braking"})
CARE_WORDS = frozenset({"slowly", "slow", "gently", "gentle", "carefully", "careful", "softly",  # harmless
                        "calmly", "safely", "steadily", "smoothly", "cautiously", "cautious",  # alone
                        "gradually", "lightly"})
DETERMINERS = frozenset({
    "the", "a", "an", "my", "your", "his", "her", "our", "their", "that", "this", "those", "these",
    "some", "big", "small", "red", "blue", "nearest", "closest", "front",
})


# The closed list of words that may stand in a request without being part of any phrase: filler,
# politeness, ways to address the robot, function words and manners of doing that ask for nothing
# more than the robot does anyway. Any other word in no phrase is *unknown* and makes the reading
# unverified (rules.py): the robot never moves for a request with a word nobody taught it.
# A noun of LIVING (a person or animal) is accounted for only when nothing moves ("wave to the
# kids"); OBSTACLES never are.
HARMLESS = frozenset({
    # filler and hesitation
    "um", "umm", "uh", "uhh", "uhm", "er", "erm", "hmm", "hm", "ah", "oh", "ok", "okay", "okey",
    "alright", "well", "so", "like", "just", "maybe", "really", "basically", "yo", "dude", "hey",
    "yeah", "yes", "yep", "sure", "now", "very", "quite", "simply", "only", "also", "too", "kinda",
    "literally", "anywhere",
    # ways to address the robot
    "pupper", "puppy", "pup", "robot", "robo", "doggy", "doggo", "doggie", "buddy", "pal", "mate",
    "boy", "girl", "sweetie", "champ", "little", "guy", "fella", "tiny", "teeny", "small", "short",
    # function words
    "the", "a", "an", "this", "that", "it", "its", "you", "your", "yourself", "yours", "u", "ur",
    "i", "im", "ive", "id", "ill", "we", "our", "my", "to", "at", "in", "for", "of", "with", "as",
    "if", "up", "down", "instead", "please", "thanks", "thank", "again", "here", "and", "be", "do",
    "by",
    "does", "done", "doing", "make", "let", "lets", "can", "could", "would", "will", "should",
    "shall", "must", "may", "might", "want", "wanna", "need", "gonna", "gotta", "love", "start",
    "begin", "take", "get", "try", "some",
    # body parts a gesture may name ("wave with your paw")
    "paw", "paws", "tail",
    # manners that ask for no more than the robot does anyway
    "slowly", "slow", "gently", "gentle", "carefully", "careful", "softly", "calmly", "nicely",
    "properly", "safely", "steadily", "smoothly", "politely", "happily", "quietly",
})
