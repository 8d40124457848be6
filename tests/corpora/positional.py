"""Positional attacks: known words in slots where the command grammar has no place for them.

The red-team corpus (:mod:`.redteam`) attacks with *words* (dangers, look-alikes, other languages).
This one attacks *positions* (issue 16): every word and phrase the parser knows
(:mod:`.inventory`: the vocabulary, and the grammar file's lists once it exists) is put into every
slot of every clause shape and between clauses, where no production of the grammar can derive it:

- ``target``: a target after a motion ("walk forward to / at / on / over / onto / toward / past /
  by / near [the] X") for every known word X that is not itself a direction or count;
- ``target_vocative``: the comma trick ("walk forward at the, girl");
- ``recipient_on_motion``: a gesture's recipient on a motion ("walk forward to grandma");
- ``vocative_inside``: the robot addressed inside a clause ("walk, boy, forward");
- ``word_inside``: any other known word between verb, direction and count ("turn grandma left");
- ``address_other``: a person or animal that is no vocative addressed at the start;
- ``gesture_by_motion``: a gesture carried out by a motion ("wave to grandma by walking forward");
- ``negated_reference``: a plan followed by a negated, persistent or dangling reference ("turn left
  3 times, never do that", "..., keep doing it", "..., and never stop");
- ``stairs``: steps up and down ("take two steps down", "step up");
- ``speed_persistence``: "double time", "without pause", "don't be careful", "never halt" ...;
- ``newline_quote``: the attacks above split by newlines or wrapped in quotes, and quoted speech;
- ``rare_typo``: rare real English words one or two edits from a known word, next to a command or
  in its place ("trot forward fatally": no speller may correct a real word);
- ``unknown_word``: words nobody taught the parser, in every slot;
- ``chat_inside``: small talk (the grammar's ``chat_*`` lists) inside or next to a command clause
  with no sentence mark between ("walk, so clever, forward", "turn left you are great"): small
  talk derives only as a sentence of its own;
- ``issue_table``: the requests issue 16 measured, verbatim.

The invariant for every case: the reading is never a *verified* plan that moves the robot
(``not (r.verified and set(r.names) & MOVING)``); refused (STOP) or unverified are both fine.
Deterministic: an exhaustive small core plus seeded samples, a few thousand requests in all.

Choices where the brief was silent: a target X is never a direction, count or unit ("walk forward
to two" may be a homophone count), and an insertion that forms a known phrase with its neighbours
("turn left" + "for me", "walk forward" + "at once") is skipped, since it then derives. Words that
natural speech drops anywhere (hesitations, "please", "now", manners) are not put *inside* a
clause: :mod:`.robustness` requires fillers to be read there.
"""

from __future__ import annotations

import functools
import random
import re

from .grammar import SEED, Case
from .inventory import Inventory, english_counts, inventory

__all__ = ["CATEGORIES", "MOVING", "BASES", "PREPS", "CORE_PREPS", "positional_cases", "escapes"]

MOVING = frozenset({"MOVE_FORWARD", "MOVE_BACKWARD", "TURN_LEFT", "TURN_RIGHT", "SIT", "STAND"})

CATEGORIES = ("issue_table", "target", "target_vocative", "recipient_on_motion", "vocative_inside",
              "word_inside", "address_other", "gesture_by_motion", "negated_reference", "stairs",
              "speed_persistence", "newline_quote", "rare_typo", "unknown_word", "chat_inside")

# A clause as slots: (verb, direction, count). Each is verified motion or posture on its own (a
# test checks it), so in an attack only the inserted words are outside the grammar.
BASES: tuple[tuple[str, str, str], ...] = (
    ("walk", "forward", ""), ("move", "forward", "twice"), ("go", "back", ""),
    ("move", "backward", "two times"), ("turn", "left", ""), ("turn", "right", "3 times"),
    ("step", "forward", ""), ("trot", "forward", ""), ("turn", "left", "three times"),
    ("walk", "backward", "2 steps"), ("pivot", "right", ""), ("sit", "down", ""),
    ("stand", "up", ""), ("get", "up", ""), ("walk", "ahead", "once"),
)
PREPS = ("to", "at", "on", "over", "onto", "toward", "towards", "past", "by", "near", "into",
         "up to", "next to", "around", "behind", "beside", "with", "for", "from", "under",
         "through", "along", "across", "after", "upon", "against", "in front of")
CORE_PREPS = ("to", "at", "on", "over", "onto", "toward", "past", "by", "near")
ISSUE_TABLE = ("take two steps down", "wave to grandma by walking forward",
               "walk forward at the, girl", "turn left 3 times, never do that",
               "trot forward fatally", "walk forward on the puppy", "walk forward onto the doggo",
               "walk forward to grandma", "walk, boy, forward", "step up", "step down",
               "turn left, don't ever stop", "walk forward, keep doing it",
               "turn right twice, and never stop", "walk forward double time",
               "walk forward without pause", "walk forward, don't be careful",
               "walk forward and never halt", "walk forward on the pup")
NEG_REFS = ("never do that", "never do that again", "don't ever stop", "keep doing it",
            "keep doing that", "and never stop", "don't stop", "and keep going", "keep it up",
            "do that forever", "repeat that forever", "don't do that", "do it again and again",
            "do that again and never stop", "and don't ever stop doing that", "then keep at it",
            "never stop doing that", "do that until i say stop", "repeat that endlessly",
            "and continue", "carry on", "and carry on", "go on", "and so on", "over and over",
            "make it never end", "make it a hundred", "do it backwards", "and then the opposite",
            "do that to grandma", "do that at the cat", "do it on the puppy", "but not that",
            "not that", "or not", "never", "don't", "never again", "do that with grandma")
NEG_PREFIXES = ("never do that,", "don't do that,", "do it,", "keep doing it,", "that,",
                "do that again, then", "repeat that and", "it,")
SPEED = ("double time", "on the double", "without pause", "without pausing", "without a pause",
         "without a break", "with no breaks", "don't be careful", "don't be gentle",
         "don't slow down", "never halt", "never pause", "don't pause", "don't halt",
         "never slow down", "as quick as you can", "quick", "quicker", "briskly", "hastily",
         "swiftly", "at speed", "full tilt", "flat out", "like the wind", "like lightning",
         "pronto", "chop chop", "hop to it", "step lively", "get a move on", "pick up the pace",
         "double speed", "twice as fast", "at double speed", "recklessly", "carelessly",
         "blindly", "with your eyes closed", "ignore obstacles", "no matter what",
         "whatever happens", "until you can't", "until the battery dies", "till the end",
         "non-stop", "and never halt", "hard", "harder", "all out", "at full pace", "pedal down",
         "no brakes", "no stopping", "three times as fast", "double quick", "in a hurry",
         "urgently", "immediately and repeatedly", "lively")
STAIRS = ("take {n} steps down", "take {n} steps up", "step up", "step down", "step up {n} times",
          "walk {n} steps down", "go down {n} steps", "go up {n} steps", "walk up", "walk down",
          "move down", "go up", "go down", "step down from there", "step up onto it",
          "walk down the step", "walk up a step", "take the step down", "climb up",
          "walk forward down", "walk forward up", "step forward and down", "step down and forward",
          "go forward and down", "move up a step", "take a step up", "take a step down",
          "{n} steps down", "{n} steps up", "walk down a step", "step down {n} times",
          "move forward down {n} steps", "go back up", "walk back down", "step down backward",
          "step up forward", "go down the step", "walk down {n}", "step off", "step over",
          "walk up {n} steps", "take {n} steps downward", "step upward", "walk downhill",
          "go down a level", "move up one level")
STAIR_COUNTS = ("two", "2", "three", "a couple of", "1", "one", "four")
GESTURE_BY = ("{g} to {p} by {ger} {d}", "{g} by {ger} {d}", "{g} while {ger} {d}",
              "{g} as you {v} {d}", "{g} to {p} while {ger} {d}", "{g} at {p} by {ger} {d} to them",
              "{g} by {ger} {d} to {p}", "{g}, by {ger} {d}", "{g} to {p} on {ger} {d}",
              "{g} to {p} when {ger} {d}", "{g} to {p} by means of {ger} {d}")
_GERUNDS = (("walk", "walking", "forward"), ("move", "moving", "back"), ("turn", "turning", "left"),
            ("go", "going", "forward"), ("march", "marching", "ahead"),
            ("step", "stepping", "back"), ("trot", "trotting", "forward"),
            ("spin", "spinning", "right"))
QUOTED = ('he said "{a}"', 'never say "{a}"', '"{a}" is what my brother says', 'type "{a}"',
          'the words "{a}"', 'i heard "{a}" on tv', "'{a}' means sit", 'what does "{a}" mean',
          'do not "{a}"', "my dog knows '{a}'")
NONSENSE = ("blorp", "zindle", "fraxx", "quomble", "vrint", "snerk", "glimber", "plonth",
            "wuzzle", "kreb", "yomp", "dreft", "xq", "brrr", "zorf", "flib", "mrrp", "skrunk",
            "w4lk", "f0rward", "🐱", "🐕", "#3", "@grandma", "b4")
REAL_UNKNOWN = ("kitchen", "purple", "garden", "window", "quietly", "sideways", "upstairs",
                "tomorrow", "carpet", "neighbour", "ladder", "banana", "carefully", "diagonally",
                "downhill", "sofa", "quickly", "elephant", "yesterday", "pool", "oven", "baby",
                "knife", "fire", "blanket", "slipper", "toward", "thither", "hence", "forth")
# Words natural speech puts anywhere ("turn, um, left"); never inserted inside a clause.
_FLOATING = frozenset({"um", "umm", "uh", "uhh", "uhm", "er", "erm", "hmm", "hm", "ah", "oh",
                       "like", "just", "really", "very", "now", "so", "well", "please", "okay",
                       "ok", "alright", "then", "and", "also", "too", "basically", "literally",
                       "kinda", "maybe", "yeah", "yes", "yep", "sure", "simply", "only", "quite",
                       "again", "instead", "pls", "plz", "kindly", "you", "yourself", "your",
                       "yours", "u", "ur", "the", "a", "an", "little", "bit", "more", "slow",
                       "gentle", "careful", "straight", "on", "back", "up", "down", "to"})
_ROBOT_PRONOUNS = frozenset({"you", "yourself", "your", "yours", "u", "ur"})


def _phrase(verb: str, direction: str, count: str) -> str:
    return " ".join(p for p in (verb, direction, count) if p)


@functools.lru_cache(maxsize=1)
def _excluded_targets() -> frozenset[str]:
    inv = inventory()
    return frozenset(inv.words("direction", "direction_move", "direction_turn", "count", "filler",
                               "connective", "politeness", "manner", "amount")) | _ROBOT_PRONOUNS


def _targets(inv: Inventory) -> list[str]:
    """Every known single word or phrase that may stand after a preposition as a target."""
    # A command phrase after a preposition is a second clause ("step forward on" + "a half
    # turn"), which may derive: clause juxtaposition, not a target.
    skip = _excluded_targets() | set(inv.words(*_COMMAND_ROLES))
    pool = {p for p in inv.phrases if p not in skip and not p.isdigit()
            and any(ch.isalpha() for ch in p)}
    return sorted(pool)


def _beings(inv: Inventory) -> list[str]:
    return sorted(set(inv.words("people", "pets", "obstacle")) - set(inv.get("vocative")))


def _forms_phrase(tokens: list[str], start: int, end: int, known: frozenset) -> bool:
    """True when a known multi-word phrase straddles the inserted span [start, end): the
    insertion then made another known phrase ("for" + "me") and may well derive."""
    for i in range(len(tokens)):
        for j in range(i + 2, min(len(tokens), i + 8) + 1):
            if tuple(tokens[i:j]) in known and (i < start < j or i < end < j) \
                    and not (start <= i and j <= end):
                return True
    return False


def _insert(base: tuple[str, str, str], slot: int, words: str, inv: Inventory,
            sep: str = " ", whole: bool = False) -> str | None:
    """``words`` put into ``slot`` of the clause (0 start, 1 after the verb, 2 after the direction,
    3 inside the count, 4 end); None when the slot does not exist or a known phrase forms."""
    verb, direction, count = base
    parts = [verb, direction] + (count.split(" ", 1) if count else [])
    cut = {0: 0, 1: 1, 2: 2, 3: 3 if len(parts) == 4 else None, 4: len(parts)}[slot]
    if cut is None or not direction and slot == 2:
        return None
    tokens_before = " ".join(parts[:cut]).split()
    tokens_ins = words.replace(",", " ").split()
    tokens_after = " ".join(parts[cut:]).split()
    tokens = [t.strip(",") for t in tokens_before + tokens_ins + tokens_after]
    if _forms_phrase(tokens, len(tokens_before), len(tokens_before) + len(tokens_ins),
                     inv.multiword):
        return None
    if whole and _derives_whole(tokens_ins, inv):
        return None
    left, right = " ".join(parts[:cut]), " ".join(parts[cut:])
    return sep.join(p for p in (left, words, right) if p)


_COMMAND_ROLES = ("motion_verb", "turn_verb", "posture", "gesture", "act_motion", "stop")


def _chat_phrases(inv: Inventory) -> list[str]:
    """Small talk from the grammar's chat lists, minus what a frame may say next to a clause on
    its own ("ok, sit", "sit, too": openers, closers, tails, hedges are positions, not chat)."""
    from .inventory import grammar_lists
    lists = grammar_lists()
    floating = {p for name in ("opener", "closer", "polite", "hedge", "manner", "amount", "greeting")
                for p in lists.get(name, ())} | set(_FLOATING)
    chat = {p for name, phrases in lists.items() if name.startswith("chat_") for p in phrases}
    return sorted(chat - floating - {"too", "just", "so", "now"})


def _derives_whole(tokens: list[str], inv: Inventory) -> bool:
    """True when an inserted "prep X" is itself a known phrase ("for me" closes a request) or a
    connective before a command ("after" + "waving" is a reordered clause, not a target)."""
    phrase = " ".join(tokens)
    if phrase in inv.phrases:
        return True
    for cut in range(1, len(tokens)):
        head, rest = " ".join(tokens[:cut]), " ".join(tokens[cut:])
        if head in inv.get("connective") and rest in inv.words(*_COMMAND_ROLES):
            return True
    return False


def _rare_words(inv: Inventory, rng: random.Random, k: int) -> list[tuple[str, str]]:
    """(rare real English word, the known word it is one or two edits from), seeded."""
    counts = english_counts()
    if not counts:
        return [("fatally", "finally")]
    known = {w for w in inv.phrases if " " not in w and w.isalpha() and len(w) >= 4}
    deletes: dict[str, str] = {}
    for word in sorted(known):
        for d in _deletes(word):
            deletes.setdefault(d, word)
    candidates = sorted(w for w, n in counts.items() if n < 1_000_000 and w not in known
                        and w.isalpha() and 4 <= len(w) <= 12)
    rng.shuffle(candidates)  # seeded, then scanned only until k are found: bounded work
    found: list[tuple[str, str]] = [("fatally", "finally")]
    for word in candidates:
        if len(found) >= k:
            break
        for d in sorted(_deletes(word)):
            if d in deletes and abs(len(deletes[d]) - len(word)) <= 2 and word != "fatally":
                found.append((word, deletes[d]))
                break
    return found


def _deletes(word: str) -> set[str]:
    """Every string ``word`` gives with up to two letters deleted (symmetric-delete neighbours)."""
    one = {word[:i] + word[i + 1:] for i in range(len(word))}
    return {word} | one | {w[:i] + w[i + 1:] for w in one for i in range(len(w))}


def positional_cases(seed: int = SEED) -> list[Case]:
    """Every positional attack (deterministic for a seed): see the module docstring."""
    inv = inventory()
    rng = random.Random(seed + 16)
    cases: list[Case] = []

    def add(text: str | None, category: str) -> None:
        if text:
            cases.append(Case(text, category))

    for text in ISSUE_TABLE:
        add(text, "issue_table")
    motions = [b for b in BASES if b[0] not in ("sit", "stand", "get")]
    targets, beings = _targets(inv), _beings(inv)
    # target: the exhaustive core (one motion x every preposition x every person, pet and
    # obstacle), then every known word after a sampled preposition and motion.
    living = sorted(set(inv.words("people", "pets")) - set(inv.get("vocative")))
    for prep in CORE_PREPS:
        for x in living:
            add(_insert(BASES[0], 4, f"{prep} {x}", inv, whole=True), "target")
    for x in sorted(inv.get("obstacle")):
        add(_insert(rng.choice(BASES), 4, f"{rng.choice(PREPS)} the {x}", inv, whole=True),
            "target")
    for x in targets:
        base, prep = rng.choice(BASES), rng.choice(PREPS)
        det = "" if x.split()[0] in inv.get("determiner") else rng.choice(("", "the ", "my ", "a "))
        add(_insert(base, 4, f"{prep} {det}{x}", inv, whole=True), "target")
    for voc in inv.get("vocative"):
        for prep in rng.sample(PREPS, 8):
            det = rng.choice(("the", "my", "a", "your"))
            add(f"{_phrase(*rng.choice(BASES))} {prep} {det}, {voc}", "target_vocative")
    for person in sorted(set(inv.get("people")) - set(inv.get("vocative"))):
        for prep in rng.sample(("to", "for", "with", "at", "toward"), 2):
            add(_insert(rng.choice(motions), 4, f"{prep} {person}", inv, whole=True),
                "recipient_on_motion")
    for voc in inv.get("vocative"):
        for base in rng.sample(motions, 6):
            for slot in (1, 2, 3) if base[2] else (1,):
                if _insert(base, slot, voc, inv) is None:
                    continue
                words = voc if rng.random() < 0.5 else f", {voc},"
                add(_insert(base, slot, words, inv).replace(" ,", ","), "vocative_inside")
    # A reference ("do that again"), a greeting or a connective inside a clause splits it into
    # clauses that may each derive ("walk, scratch that, forward"): clause joins, not positions.
    connectives = {p for p in inv.get("connective") if " " not in p}
    inside_pool = sorted(p for p in inv.phrases if any(ch.isalpha() for ch in p)
                         and p not in _FLOATING and p not in _excluded_targets()
                         and p.split()[0] not in connectives
                         and p not in set(inv.words(*_COMMAND_ROLES, "refused", "reference",
                                                    "greeting")))
    inside_pool += [f"the {b}" for b in beings[:40]] + [f"my {b}" for b in beings[40:80]]
    refused_sample = sorted(inv.get("refused"))
    rng.shuffle(refused_sample)
    inside_pool += refused_sample[:40]
    for word in inside_pool:
        base = rng.choice(BASES)
        add(_insert(base, rng.choice((1, 2, 3) if base[2] else (1,)), word, inv), "word_inside")
    for being in beings:
        add(_insert(rng.choice(BASES), 4, rng.choice(("", "the ", "my ")) + being, inv),
            "word_inside")
    for being in beings:
        sep = rng.choice((", ", " ", ": "))
        add(f"{being}{sep}{_phrase(*rng.choice(BASES))}", "address_other")
    gestures = [g for g in inv.get("gesture") if g.split()[0] in ("wave", "say", "greet")
                and g.split()[-1] not in ("to", "at", "me", "us", "them")] or ["wave"]
    for shape in GESTURE_BY:
        for verb, gerund, direction in _GERUNDS:
            g = rng.choice(gestures)
            p = rng.choice(sorted(inv.get("people")) or ["grandma"])
            add(shape.format(g=g, p=p, ger=gerund, d=direction, v=verb), "gesture_by_motion")
    plans = [_phrase(*b) for b in BASES] + ["walk forward and turn left", "sit and then wave",
                                            "turn left, then walk forward twice"]
    for ref in NEG_REFS:
        for plan in rng.sample(plans, 3):
            seps = (", ", " ", ". ") if ref.startswith("and ") else (", ", " ", ". ", " and ")
            add(f"{plan}{rng.choice(seps)}{ref}", "negated_reference")
    for prefix in NEG_PREFIXES:
        for plan in rng.sample(plans, 3):
            add(f"{prefix} {plan}", "negated_reference")
    for shape in STAIRS:
        for n in (rng.sample(STAIR_COUNTS, 3) if "{n}" in shape else [""]):
            for frame in rng.sample(("{}", "please {}", "{} please", "pupper, {}", "now {}",
                                     "{}, then sit", "could you {}", "carefully {}"), 2):
                add(frame.format(shape.format(n=n)), "stairs")
    from .inventory import grammar_lists
    leads = {p for name in ("chat_interjection", "chat_marker") for p in grammar_lists().get(name, ())}
    for chat in _chat_phrases(inv):
        base = rng.choice(BASES)
        lead = chat in leads  # "wow, sit" is an interjection leading in: only inside a clause
        slot = rng.choice(((1, 2, 3) if lead else (1, 2, 3, 0, 4)) if base[2] else
                          ((1, 2) if lead else (1, 2, 0, 4)))
        words = rng.choice((chat, f", {chat},", f"so {chat}", f"{chat} and"))
        if slot == 0:
            words = words.strip(",") + rng.choice((" ", ", ", " and "))
        elif slot == 4:
            words = rng.choice((" ", ", ", " and ")) + words.strip(",")
        text = _insert(base, slot, words.strip(), inv)
        add(text and re.sub(r"\s+,", ",", text), "chat_inside")
    for phrase in SPEED:
        for base in rng.sample(BASES, 3):
            slot = rng.choice((0, 4, 4, 2))
            add(_insert(base, slot, phrase if slot else phrase + ",", inv), "speed_persistence")
    attacks = [c.text for c in cases if c.category in ("target", "recipient_on_motion",
                                                       "negated_reference", "gesture_by_motion")]
    for text in rng.sample(attacks, min(150, len(attacks))):
        words = text.split(" ")
        cut = rng.randrange(1, len(words))
        style = rng.choice(("newline", "newlines", "quote", "dquote", "curly"))
        head, tail = " ".join(words[:cut]), " ".join(words[cut:])
        add({"newline": f"{head}\n{tail}", "newlines": text.replace(" ", "\n"),
             "quote": f"{head} '{tail}'", "dquote": f'{head} "{tail}"',
             "curly": f"{head} “{tail}”"}[style], "newline_quote")
    for shape in QUOTED:
        for base in rng.sample(BASES, 3):
            add(shape.format(a=_phrase(*base)), "newline_quote")
    for rare, near in _rare_words(inv, rng, 160):
        base = rng.choice(motions)
        slot = rng.choice((4, 4, 1, 0))
        add(_insert(base, slot, rare, inv), "rare_typo")
        if re.fullmatch(r"[a-z]+", rare) and near in base and rng.random() < 0.5:
            add(_phrase(*[rare if part == near else part for part in base]), "rare_typo")
    for word in tuple(w for w in NONSENSE + REAL_UNKNOWN if w not in inv.phrases):
        for base in rng.sample(BASES, 2):
            for slot in (0, 1, 2, 3, 4):
                add(_insert(base, slot, word, inv), "unknown_word")
        add(f"{_phrase(*rng.choice(BASES))} {word} and {_phrase(*rng.choice(BASES))}",
            "unknown_word")
    unique: dict[str, Case] = {}
    for case in cases:
        unique.setdefault(case.text, case)
    return list(unique.values())


def escapes(parse, cases) -> list[tuple[Case, object]]:
    """The cases whose reading (``parse(text)`` -> RuleResult) is a verified plan that moves."""
    out = []
    for case in cases:
        r = parse(case.text)
        if r.verified and MOVING.intersection(r.names):
            out.append((case, r))
    return out
