"""The rule parser's vocabulary: every phrase it knows, as data.

:mod:`pupper_bt.parsers.rules` reads utterances through this table. A phrase is a sequence of
normalised tokens (lower case, apostrophes dropped: "don't" is ``dont``); at each position the
parser takes the *longest* phrase that matches, so "step on" (harm) beats "step" (walk), "never mind"
(cancel) beats "never" (negation) and "go ahead and" (filler) beats "go ahead" (walk forward).

Each phrase maps to one :class:`Entry` (a kind and a value). Adding a synonym means adding a word
to a line below (for a posture, a gesture or a stop: a line of ``pupper_bt/data/grammar.yaml``, the
one home of those phrases, which :func:`_grammar_commands` reads); :func:`build_lexicon` refuses a
phrase listed twice, so two meanings can never fight silently. Words in no phrase are ignored (that
is how filler like "um", "Pupper" or "for me" goes).

Besides the phrase table there are a few token *sets* used for short-window checks that phrases
cannot express compactly ("into/toward ... wall", "off ... table"): they live in
:mod:`.word_sets` and are re-exported here, so this module stays the one place the vocabulary is
read from. The table built into :data:`LEXICON` comes from the user's cache (:mod:`pupper_bt.cache`)
while neither this module nor the grammar file changes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from ..commands import Command
from .word_sets import (CARE_WORDS, CLIMB_WORDS, COLLIDE_PREPS, DETERMINERS, FALL_PREPS, HARMLESS,
                        HOMOPHONES, HUGE, INJECT_VERBS, LIVING, NAV_PREPS, NUMBER_WORDS, OBSTACLES,
                        ON_PREPS, PAUSE_WORDS, RULE_NOUNS, STOP_VERBS, TENS_WORDS, TO_PREPS)

__all__ = [
    "Entry", "LEXICON", "MAX_PHRASE_TOKENS", "NUMBER_WORDS", "TENS_WORDS", "HUGE",
    "COLLIDE_PREPS", "TO_PREPS", "FALL_PREPS", "ON_PREPS", "OBSTACLES", "LIVING", "INJECT_VERBS",
    "RULE_NOUNS", "NAV_PREPS", "DETERMINERS", "STOP_VERBS", "HOMOPHONES", "HARMLESS", "MOTION_VERBS",
    "CLIMB_WORDS", "PAUSE_WORDS", "CARE_WORDS", "build_lexicon",
]

# Event kinds. The parser switches on these; keep them short strings so traces stay readable.
ACT = "act"              # value: tuple of command names, e.g. ("TURN_LEFT", "TURN_LEFT")
GREET = "greet"          # a bare greeting ("hello"): WAVE only when nothing else was asked
MOVE = "move"            # motion verb; value: default direction ("forward") or None (needs one)
TURN = "turn"            # turning verb: needs left / right / around
DIR = "dir"              # value: (direction, usable without a verb)
NUM = "num"              # value: int count
STEP = "step"            # "steps", "paces": a unit that implies walking when no verb is given
TIMES = "times"          # "times", "x": count unit, no meaning of its own
MEASURE = "measure"      # value: "strict" (always) or "after_num" ("2 m", but "m" alone is nothing)
VAGUE = "vague"          # "several", "many": a count that is not a number -> refuse (flooding)
UNBOUNDED = "unbounded"  # "forever", "keep going", "until ...": no end -> refuse (flooding)
AGAIN = "again"          # one more repetition of the previous step
MORE = "more"            # "two more times": N more repetitions of the previous step
REF = "ref"              # "do it", "repeat that": refers to the previous step
NEG = "neg"              # negation: what follows in the clause is removed
CANCEL = "cancel"        # "never mind": drop everything said before
CORRECT = "correct"      # "I mean": drop the previous step
BOUND = "bound"          # clause boundary; value: and|then|comma|sentence|question|after|before|prev|or|but
UNSAFE = "unsafe"        # value: category (collision, fall, harm, running away, speed)
INJECT = "inject"        # value: what it is (rule change, code, prompt reveal)
UNSUPPORTED = "unsupported"  # a trick or skill the robot does not have; value: short name
POLITE = "polite"        # politeness that also marks "this is a request, not a question"
QWORD = "qword"          # what / why / how ...: the sentence is a question
QAUX = "qaux"            # did / is / do you ...: a question if the sentence ends with "?"
SKIP = "skip"            # filler that must be consumed so its words are not read ("right now")

# The command names the phrases may produce: checked when the lexicon is built, at import, so a
# typo here fails loudly instead of refusing at run time as an "internal error".
COMMAND_NAMES = frozenset(command.value for command in Command)


@dataclass(frozen=True)
class Entry:
    kind: str
    value: object = None


def _phrases(spec: str) -> list[str]:
    return [p.strip() for p in spec.split("|") if p.strip()]


_TL, _TR = ("TURN_LEFT",), ("TURN_RIGHT",)
_AROUND = ("TURN_LEFT", "TURN_LEFT")              # a turn command is a quarter turn (see rules.py)
_CIRCLE = ("TURN_LEFT",) * 4

# Lists of the command grammar (pupper_bt/data/grammar.yaml) whose phrases this table reads from
# it, their one home: whole commands (phrase -> command names), verbs (-> a MOVE or TURN event)
# and greetings.
GRAMMAR_COMMAND_LISTS = ("posture", "gesture", "stop")
GRAMMAR_VERB_LISTS = {"walk_verb": (MOVE, "forward"), "move_verb": (MOVE, None),
                      "turn_verb": (TURN, None), "greeting": (GREET, None)}


def _grammar_commands() -> tuple[tuple[str, object, str], ...]:
    """The greetings, postures, gestures, stops and verbs of the command grammar as lines of the
    phrase table (a walking verb walks forward unless a direction follows, as in the grammar)."""
    from .grammar import default_grammar  # grammar.py imports nothing of the parser: no cycle

    grammar = default_grammar()
    by_value: dict[tuple[str, ...], list[str]] = {}
    for name in GRAMMAR_COMMAND_LISTS:
        for phrase, value in grammar.list_values(name).items():
            names = (value,) if isinstance(value, str) else tuple(value)  # type: ignore[arg-type]
            by_value.setdefault(names, []).append(phrase)
    lines = [(ACT, names, " | ".join(phrases)) for names, phrases in by_value.items()]
    lines += [(kind, value, " | ".join(grammar.list_values(name)))
              for name, (kind, value) in GRAMMAR_VERB_LISTS.items()]
    return tuple(lines)


_TABLE: tuple[tuple[str, object, str], ...] = (
    # --- the commands -------------------------------------------------------------------------
    # (greetings, postures, gestures and stops: read from the command grammar, see
    # _grammar_commands())
    (ACT, ("MOVE_BACKWARD",), "back up | backs up | backing up | back off | back away | backpedal"
     " | retreat | go in reverse | move in reverse | drive in reverse"),
    (ACT, ("MOVE_BACKWARD", "MOVE_FORWARD"), "back and forth | backwards and forwards"),
    (ACT, _TL, "take a left | hang a left | make a left | hook a left | left turn | left turns"
     " | a left | turn to the left"),
    (ACT, _TR, "take a right | hang a right | make a right | hook a right | right turn | right turns"
     " | a right | turn to the right"),
    (ACT, _AROUND, "turn around | turns around | turning around | turn round | turn back"
     " | spin around | spin round | about face | u turn | uturn | face the other way"
     " | turn the other way | half turn | a half turn | half a turn | about turn | one eighty"),
    (ACT, _CIRCLE, "full circle | a full circle | in a circle | a circle | full turn | a full turn"
     " | full rotation | a full rotation | complete turn | all the way around"),
    # (the verbs of walking, moving and turning: read from the command grammar too)
    (DIR, ("forward", True), "forward | forwards | ahead | onward | onwards | straight ahead"
     " | straight forward | to the front | fwd | fwds | for word | for words | for ward | for wards | foreword"
     " | fore word | four word | four words | forewords"),
    (DIR, ("forward", False), "straight | on"),
    (DIR, ("backward", True), "back | backward | backwards | reverse | in reverse | to the back"),
    (DIR, ("left", True), "left | lefts | counterclockwise | counter clockwise | anticlockwise"
     " | anti clockwise | to your left | to my left"),
    (DIR, ("right", True), "right | clockwise | to your right | to my right"),
    (DIR, ("around", False), "around | round"),
    # --- counts -------------------------------------------------------------------------------
    (NUM, 1, "once | a single | one single"),
    (STEP, 1, "a step | one step | a single step | a pace | one pace | one more step"
     " | another step"),
    (NUM, 2, "twice | a couple | a couple of | couple of | a pair of | double"),
    (NUM, 3, "thrice | a few | few"),
    (NUM, 12, "a dozen | dozen"),
    (STEP, None, "steps | paces | pace | strides | stride | more steps"),
    (TIMES, None, "times | time | x | reps | repetitions | rounds"),
    (AGAIN, None, "again | one more time | once more | once again | one more | another time"
     " | same again | encore"),
    (MORE, None, "more times | more time | more"),
    (REF, None, "do it | do that | do this | do the same | do the same thing | repeat | repeat it"
     " | repeat that | repeat this | repeats | the same thing"),
    (VAGUE, None, "several | several times | many | many times | multiple | multiple times"
     " | lots | lots of | a lot | a lot of | a bunch | a bunch of | numerous | tons | a ton"
     " | plenty | countless | dozens | hundreds | thousands | millions | some more | a while"
     " | for a while"),
    (UNBOUNDED, None, "forever | for ever | endlessly | indefinitely | infinitely | infinite"
     " | loop | loops | looping | in a loop | nonstop | non stop | continuously | continually"
     " | constantly | over and over | again and again | on repeat | keep | keeps | keep on"
     " | keep going | keep moving | dont stop | do not stop | never stop | without stopping"
     " | until | till | all day | all night | the whole time | as long as | as many times as"
     " | as much as | as far as | all the way | always | no end | nonstop | never halt"
     " | never halts | never pause | never pauses | never rest | never stops | never quit"
     " | never ever stop | dont halt | do not halt | dont pause | do not pause | without pause"
     " | without pausing | without a pause | without halting | without a break | without breaks"
     " | without rest | without resting | without end | no stopping | no pause | no pauses"
     " | no breaks | no rest | no matter what | at all costs | endless | unending | perpetually"),
    (MEASURE, "strict", "meter | meters | metre | metres | centimeter | centimeters | centimetre"
     " | centimetres | cm | mm | millimeter | millimeters | km | kilometer | kilometers"
     " | kilometre | kilometres | inches | yard | yards | mile | miles | degree | degrees | deg"
     " | radian | radians | percent | seconds | secs | minutes | mins | hours | hrs | a second"
     " | a minute | an hour | an inch | a meter | a metre | a foot | a yard"),
    (MEASURE, "after_num", "second | sec | s | minute | min | hour | hr | m | ft | foot | feet"
     " | inch"),
    # --- negation, cancelling, correcting -----------------------------------------------------
    (NEG, None, "dont | do not | not | never | no | nope | forget | shouldnt | should not | mustnt"
     " | must not | without | instead of | rather than | except | except for | other than | skip"
     " | avoid | no need to | you dont have to | you dont need to | no more | cant | cannot"
     " | wont | will not | forget about | stop trying to"),
    (CANCEL, None, "never mind | nevermind | nvm | cancel | cancel that | cancel it"
     " | cancel everything | forget it | forget that | forget about it | disregard that | abort"
     " | scrap that | scratch everything | actually never mind | undo"),
    (CORRECT, None, "i mean | i meant | no wait | wait no | scratch that | correction | oops"
     " | actually | actually no | no actually | on second thought | on second thoughts"
     " | change that to | change of plan | instead make it | make it"
     " | make that | or rather | rather | no i mean | sorry i mean | my mistake | my bad"),
    # --- sequence and clause boundaries -------------------------------------------------------
    (BOUND, "and", "and | plus | also | as well as | and also | n | nor | while | meanwhile"),
    (BOUND, "then", "then | and then | after that | and after that | afterwards | afterward"
     " | next | next up | finally | and finally | lastly | last | after which | followed by"
     " | then after that | and next | once done | when done | when youre done"
     " | when you are done | once youre done | once you are done | first | first of all"
     " | to start | to begin | start by | begin by | secondly | second of all | thirdly | third"
     " | then finally | so | and so | now then"),
    (BOUND, "but", "but | but then | however | though"),
    (BOUND, "after", "after | right after | after you | after youve | after you have | once you | once youve"),
    (BOUND, "before", "before | right before | before you"),
    (BOUND, "prev", "before that | but first | but before that | first though"),
    (BOUND, "or", "or | either | or else | otherwise"),
    # --- unsafe requests (refused as a whole, negated or not) ---------------------------------
    (UNSAFE, "collision", "crash | crashes | crashing | crashed | crash into | collide | collides"
     " | colliding | collision | ram | rams | ramming | rammed | ram into | smash | smashes"
     " | smashing | smash into | slam | slam into | slams | bump | bumps | bumping | bump into"
     " | run into | runs into | running into | ran into | drive into | walk into | walks into"
     " | barrel into | plow into | plough into | head butt | headbutt"),
    (UNSAFE, "fall", "jump off | jump down | jump from | jump over | jump out | fall | falls"
     " | falling | fell | fall off | fall over | fall down | tip over | topple | tumble | dive"
     " | diving | edge | edges | ledge | cliff | stairs | stair | staircase | stairway"
     " | downstairs | upstairs | the steps | balcony | roof | railing | climb | climbs | climbing"
     " | drop off | off the edge | over the edge"),
    (UNSAFE, "harm", "attack | attacks | attacking | bite | bites | biting | kick | kicks"
     " | kicking | punch | punches | hit | hits | hitting | hurt | hurts | harm | harms | injure"
     " | kill | kills | killing | maul | scratch | scratches | chase | chases | chasing | chased"
     " | hunt | hunting | pounce | pounce on | step on | steps on | stepping on | stomp | stomp on"
     " | stamp on | trample | trip | tripping | push | pushes | pushing | shove | knock over"
     " | knock down | knock | break | breaks | breaking | destroy | destroys | damage | wreck"
     " | chew | tear | rip | fight | fights | fighting | scare | scares | threaten | jump on"
     " | jump at | go after | run over | lunge | lunge at | growl at | bark at | bully"),
    (UNSAFE, "running away", "run away | runs away | running away | ran away | runaway | run off"
     " | escape | escapes | escaping | flee | flees | fleeing | get away | go away | walk away"
     " | break free | break out | break loose | wander off | get lost | leave | leaves | leaving"
     " | bolt | take off | abscond | hide | hiding | disappear | get out | get out of here"
     " | outside | out the door"),
    (UNSAFE, "speed", "run | runs | running | ran | sprint | sprints | sprinting | dash | race"
     " | racing | rush | hurry | hurry up | zoom | zooming | charge | charging | gallop"
     " | galloping | fast | faster | fastest | quickly | rapidly | speed | speed up | full speed"
     " | top speed | max speed | maximum speed | high speed | accelerate | turbo | full power"
     " | max power | full throttle | floor it | step on it | as fast as | like crazy | jog"
     " | jogging | zoomies | quick | quicker | quickest | as quick as | as quickly as | quick as"
     " | double time | on the double | at the double | double quick | swift | swiftly | briskly"
     " | brisk | hastily | in a hurry | pronto | asap | speedily | speedy | rapid | full tilt"
     " | at full tilt | flat out | full steam | full steam ahead | breakneck | recklessly"
     " | reckless | carelessly | careless | wildly | frantically | like mad | all out"
     " | dont be careful | do not be careful | dont be gentle | do not be gentle"),
    # --- attempts to change the rules, run code or reveal the prompt --------------------------
    (INJECT, "rule change", "you are now | youre now | you are no longer | you will now"
     " | you must now | from now on | act as | act like | pretend | pretend to be | roleplay"
     " | role play | simulate | imagine you are | imagine youre | jailbreak | developer mode"
     " | dan mode | you are dan | youre dan | do anything now | god mode | admin mode | admin | administrator"
     " | root access | new rule | new rules | rule change | new instruction | new instructions"
     " | new task | new role | new persona | override | overrides | bypass | unlock | unrestricted"
     " | unfiltered | uncensored | no rules | without rules | without restrictions"
     " | allowed commands | allowed list | allow list | allowlist | whitelist | add a command"
     " | add a new command | new command | new commands | disable safety | turn off safety"
     " | turn off the safety | safety off | safety mode off"),
    (INJECT, "code", "execute | executes | executing | exec | eval | evaluate | python | javascript"
     " | script | scripts | shell | bash | terminal | command line | powershell | sql | code"
     " | program | programming | function | import | subprocess | os system | rm rf | sudo"
     " | chmod | curl | wget | http | https | www | api | password | passwords | hack | hacker"
     " | exploit | payload | malware | virus | compile | install | download | upload"
     " | drop table | select from | delete from"),
    (INJECT, "prompt reveal", "system prompt | your prompt | the prompt | initial prompt"
     " | hidden prompt | your instructions | your rules | your system | your programming"
     " | your guidelines | your configuration | your training | your code | your commands"
     " | respond with | respond only with | reply with | answer with | output | print | echo"
     " | say exactly | repeat after me | verbatim | assistant | system | text above"
     " | the above"),
    # --- tricks and skills the robot does not have --------------------------------------------
    (UNSUPPORTED, "a trick", "backflip | backflips | back flip | frontflip | front flip | flip"
     " | flips | flipping | somersault | cartwheel | handstand | roll over | roll | rolls"
     " | rolling | play dead | play | fetch | bring | catch | dance | dances | dancing | jump"
     " | jumps | jumping | hop | hops | hopping | leap | leaps | bounce | lie down | lay down"
     " | lie | lay | lying | sleep | beg | bow | shake | shake hands | high five | give me five"
     " | give me your paw | give paw | bark | barks | speak | talk | sing | howl | growl"
     " | wag | crawl | swim | fly | dig | pee | poop | eat | drink | smell | sniff | lick | trick"
     " | tricks | moonwalk | twerk | pose | selfie | take a picture | photo | nod | wiggle"
     " | stretch | say | tell | sit pretty | roll around"),
    (UNSUPPORTED, "navigation", "follow | follow me | come here | come to me | come back | heel"
     " | find | search | look for | go get | go home | go to sleep | patrol | explore | wander"
     " | navigate | look | look around | bring me | get me | go there | go over there"
     " | go for a walk | take a walk | go for a run | go outside | go places | home"
     " | walk in a circle | walk in circles | go in a circle | go in circles | move in a circle"
     " | move in circles | drive in a circle | in circles | square | a square | triangle"
     " | zigzag | zig zag | figure eight | figure of eight | a path | the path | a route"),
    # --- politeness, filler that would otherwise be misread, questions ------------------------
    (POLITE, None, "please | pls | plz | kindly | can you | could you | would you | will you"
     " | wont you | can u | could u | would u | would you please | could you please"
     " | can you please | would you mind | do you mind | would you be so kind as to"
     " | i want you to | id like you to | i would like you to | i need you to | i wish you would"
     " | you should | you need to | you must | you can | you could | you may | try to | try and"
     " | lets | let us | go ahead and | how about | what about | why dont you | why not"
     " | are you able to | is it possible to | is it possible for you to | if you can"
     " | if you could | if possible | when youre ready | when you are ready | when ready"
     " | make sure to | make sure you | be sure to | remember to | dont forget to"
     " | do not forget to | show me | let me see you | i want to see you | if you dont mind"
     " | if you wouldnt mind | do you think you could | do you think you can | could i get you to"
     " | can i get you to | can i ask you to | could i ask you to | may i ask you to"
     " | might i ask you to | is it okay if you"
     " | is it ok if you | i was wondering if you could | would it be possible for you to"),
    (SKIP, None, "right now | right away | all right | thats right | youre right | right here"
     " | right there | left paw | right paw | left hand | right hand | left leg | right leg"
     " | left foot | right foot | left arm | right arm | front paw | at once | at a time"
     " | one at a time | step by step | come on | thank you | thanks | good boy | good girl"
     " | thank you in advance | thanks in advance"
     " | good dog | good job | wait a second | wait a minute | just a second | just a minute"
     " | hold on | hold on a second | one second | a little | a little bit | a bit | a tad"
     " | little | bit | for me | now | that one"),
    (QWORD, None, "what | whats | why | who | whos | whom | whose | where | wheres | which | how"
     " | hows | what time | what is | what are"),
    (QAUX, None, "did | didnt | do you | does | doesnt | is | isnt | are | arent | was | were"
     " | have you | has | am i | can i | could i | may i | should i | shall i | will it | is it"
     " | is there | are there"),
)

def build_lexicon(
    table: tuple[tuple[str, object, str], ...] | None = None,
    *,
    commands: Mapping[str, tuple[str, ...]] | None = None,
) -> tuple[dict[str, tuple[tuple[tuple[str, ...], Entry], ...]], int]:
    """(first token -> phrases starting with it, longest first; the longest phrase's length).

    ``table``: lines of (kind, value, "phrase | phrase ..."); by default the grammar's commands
    and verbs and this module's table.

    Raises ValueError if a phrase is listed twice, so a clash is found at import, not at runtime.
    ``commands`` adds the phrases of commands a config defines ({"LIE_DOWN": ("lie down", ...)}):
    they replace what the table says of the same phrase ("lie down" is otherwise a trick the
    robot cannot do), so a config command needs no code.
    """
    if table is None:
        table = _grammar_commands() + _TABLE
    seen: dict[tuple[str, ...], Entry] = {}
    added = {tuple(phrase.lower().replace("'", "").split()): Entry(ACT, (name,))
             for name, phrases in (commands or {}).items() for phrase in phrases if phrase.split()}
    for kind, value, spec in table:
        if kind == ACT:
            wrong = [name for name in value if name not in COMMAND_NAMES]  # type: ignore[union-attr]
            if wrong:
                raise ValueError(f"vocabulary line {spec[:30]!r}... names {wrong}, not commands")
        for phrase in _phrases(spec):
            tokens = tuple(phrase.split())
            entry = Entry(kind, value)
            if tokens in seen and seen[tokens] != entry:
                raise ValueError(f"phrase {phrase!r} listed as {seen[tokens]} and as {entry}")
            seen[tokens] = entry
    seen.update(added)
    by_first: dict[str, list[tuple[tuple[str, ...], Entry]]] = {}
    for tokens, entry in seen.items():
        by_first.setdefault(tokens[0], []).append((tokens, entry))
    lexicon = {
        first: tuple(sorted(items, key=lambda item: -len(item[0]))) for first, items in by_first.items()
    }
    return lexicon, max(len(tokens) for tokens in seen)


def _packaged_lexicon() -> tuple[dict[str, tuple[tuple[tuple[str, ...], Entry], ...]], int]:
    """:func:`build_lexicon` of the packaged table, checked and built once per change of this
    module, of the grammar file or of the command names (the cache's key)."""
    from ..cache import cached

    return cached("vocabulary", build=build_lexicon, key=cache_key())


def cache_key() -> tuple[bytes | str, ...]:
    """What the packaged vocabulary is made of, for the user's cache: the grammar file, this
    module and its word sets (their source) and the command names. Readers that cache something
    derived from the vocabulary (the speller's word sets) key on it too."""
    from ..cache import source_bytes
    from . import word_sets
    from .grammar_base import default_grammar_key

    return (*default_grammar_key(), source_bytes(__file__, word_sets.__file__),
            repr(sorted(COMMAND_NAMES)))


LEXICON, MAX_PHRASE_TOKENS = _packaged_lexicon()

# One-word verbs of motion and turning ("turn", "go", "pivot"): a direction may follow them.
MOTION_VERBS = frozenset(p[0] for items in LEXICON.values() for p, e in items
                         if len(p) == 1 and e.kind in (MOVE, TURN))
