"""Reading an utterance's events into sentences and clauses: the middle of the rule parser.

:mod:`.rule_lexer` turns text into events; this module groups them into sentences (split at
``. ! ?``) and clauses (split at commas and connectives), marks the sentences that are questions,
and reads each clause into a :class:`Reading`: its commands with their counts, and what it does to
the steps around it (a count for a neighbour, a correction, a cancel). :mod:`.rules` plans the
steps from the readings.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from . import vocabulary as V
from .rule_lexer import AMBIGUOUS, UNSUPPORTED, WORD, Ev, show

__all__ = ["Clause", "Reading", "sentences", "read_clause", "FILLER", "POSTURES"]

_INTERJECTIONS = frozenset({"no", "nope", "nah"})
_COMMANDING = frozenset({V.ACT, V.DIR, V.MOVE, V.TURN})
FILLER = frozenset({"pupper", "puppy", "robot", "doggy", "doggo", "buddy", "um", "umm", "uh",
                    "uhh", "er", "erm", "hmm", "ok", "okay", "well", "oh", "like", "yo", "dude"})
POSTURES = frozenset({"SIT", "STAND", "WAVE"})


@dataclass
class Clause:
    intro: str
    events: list[Ev] = field(default_factory=list)


@dataclass
class Reading:
    """What one clause says: commands with their counts, and what it does to the steps around it."""

    units: list[list] = field(default_factory=list)  # [commands tuple, multiplicity]
    problems: list[tuple[str, str]] = field(default_factory=list)
    count: int | None = None      # a clause that is only a count ("twice") applies to a neighbour
    dangling: Ev | None = None    # a verb left without a direction ("turn")
    greet: bool = False
    cancel: bool = False
    correct: bool = False
    again: bool = False
    more: bool = False
    negated_any: bool = False
    ends_negated: bool = False
    verbs: bool = False
    lone_no: bool = False


def sentences(events: list[Ev]) -> list[tuple[bool, list[Clause]]]:
    """Split into sentences of clauses; mark the sentences that are questions."""
    found: list[tuple[bool, list[Clause]]] = []
    clauses = [Clause("start")]
    for ev in events + [Ev(V.BOUND, "sentence", "")]:
        if ev.kind in (V.CORRECT, V.CANCEL) or ev.kind == V.NEG and ev.text in _INTERJECTIONS \
                and any(e.kind in _COMMANDING for e in clauses[-1].events):
            # "turn left i mean right", "turn left never mind", "sit no stand": a correction is a
            # clause of its own even when nothing marks it off (speech has no commas)
            clauses += [Clause("comma", [ev]), Clause("comma")]
        elif ev.kind != V.BOUND:
            clauses[-1].events.append(ev)
        elif ev.value in ("sentence", "question"):
            found.append((_is_question(clauses, ev.value == "question"), clauses))
            clauses = [Clause("start")]
        else:
            clauses.append(Clause(str(ev.value)))
    return [(q, [c for c in cs if c.events]) for q, cs in found if any(c.events for c in cs)]


def _is_question(clauses: list[Clause], mark: bool) -> bool:
    for clause in clauses:
        lead = [e for e in clause.events if e.kind not in (V.SKIP, V.GREET)
                and not (e.kind == WORD and e.value in FILLER)]
        if lead:
            return lead[0].kind == V.QWORD or (lead[0].kind == V.QAUX and mark)
    return False


def read_clause(clause: Clause, *, negated: bool = False) -> Reading:
    """One clause's commands (with counts) and flags; its problems are unsupported or ambiguous.

    Verbs wait for the direction that follows; a count binds to the command before it, or to the
    next one when none came yet; a negation drops the rest of the clause.
    """
    r = Reading()
    units = r.units
    neg, pending, pending_count = negated, None, 1
    neg_done = False  # the negated command is complete: the next verb is not negated
    step_unit = had_count = motion_verb = False
    events = clause.events
    kinds = [e.kind for e in events]
    r.verbs = any(k in (V.ACT, V.MOVE, V.TURN, V.GREET) for k in kinds)
    r.lone_no = all(k in (V.NEG, V.SKIP, WORD) for k in kinds) and V.NEG in kinds

    def emit(cmds: tuple[str, ...]) -> None:
        nonlocal pending_count
        units.append([cmds, pending_count])
        pending_count = 1

    def settle_pending() -> None:
        nonlocal pending
        if pending is not None and pending.value == "forward":
            emit(("MOVE_FORWARD",))
        pending = None

    for k, ev in enumerate(events):
        if ev.kind == V.NUM and k + 1 < len(events) and events[k + 1].kind == V.MEASURE:
            continue  # "90 degrees", "2 m": a measure, refused below, not a repetition count
        if ev.kind == V.CANCEL:
            r.cancel, neg = True, True
            continue
        if ev.kind == V.NEG:
            neg, neg_done = True, False
            continue
        if neg and neg_done and ev.kind in (V.ACT, V.MOVE, V.TURN) and not negated:
            neg = False  # "don't sit wave instead": a negation covers one command, not the next
        if neg:
            r.negated_any |= ev.kind in (V.ACT, V.MOVE, V.TURN, V.DIR, V.GREET, V.REF, V.STEP)
            neg_done |= ev.kind in (V.ACT, V.DIR, V.GREET, V.REF)
            continue
        if ev.kind == V.ACT:
            settle_pending()
            emit(ev.value)  # type: ignore[arg-type]
        elif ev.kind == V.TURN and units and pending is None and k and events[k - 1].kind == V.ACT \
                and set(units[-1][0]) <= {"TURN_LEFT", "TURN_RIGHT"}:
            continue  # "make a left turn": the noun "turn", not another verb
        elif ev.kind in (V.MOVE, V.TURN):
            settle_pending()
            pending, motion_verb = ev, True
        elif ev.kind == V.DIR:
            where, bare_ok = ev.value  # type: ignore[misc]
            cmds = _direction(pending, where, bare_ok, units, events[k - 1] if k else None)
            if cmds == "wander":
                r.problems.append((AMBIGUOUS, f"{show(pending.text + ' ' + ev.text)} has no "
                                      "direction the robot can follow"))
                pending = None
            elif cmds:
                emit(cmds)
                pending = None
        elif ev.kind in (V.NUM, V.STEP):
            count = 1 if ev.value is None else int(ev.value)  # type: ignore[call-overload]
            had_count |= ev.kind == V.NUM or ev.value is not None
            step_unit |= ev.kind == V.STEP
            r.negated_any |= count == 0  # "wave zero times" asks for nothing
            if units and pending is None and pending_count == 1 and ev.kind == V.NUM:
                units[-1][1] = min(units[-1][1] * count, V.HUGE)
            else:
                pending_count = min(pending_count * count, V.HUGE)
        elif ev.kind == V.GREET:
            r.greet = True
        elif ev.kind == V.AGAIN:
            r.again = True
        elif ev.kind == V.MORE:
            r.more = True
        elif ev.kind == V.CORRECT:
            r.correct = True
        elif ev.kind == V.UNSUPPORTED:
            r.problems.append((UNSUPPORTED, f"{show(ev.text)} ({ev.value} the robot cannot do)"))
        elif ev.kind == V.MEASURE and (ev.value == "strict" or (k and events[k - 1].kind == V.NUM)):
            r.problems.append((UNSUPPORTED, f"{show(ev.text)}: commands move a fixed step; "
                                  "say a number of steps or times"))
        elif ev.kind == WORD and ev.value in V.NAV_PREPS and motion_verb:
            target = next((e for e in events[k + 1:k + 4]
                           if not (e.kind == WORD and e.value in V.DETERMINERS)), None)
            if target is not None and target.kind == WORD and target.value not in V.LIVING \
                    and target.value not in V.OBSTACLES:
                r.problems.append((UNSUPPORTED, f"{show(ev.text + ' ' + target.text)} "
                                      "(navigation the robot cannot do)"))
    if pending is not None and pending.value != "forward" and not neg:
        r.dangling = pending
    settle_pending()
    if step_unit and not units:  # "take two steps": walking is implied
        emit(("MOVE_FORWARD",))
    if not units and had_count and not neg:
        r.count = pending_count
    r.ends_negated = neg
    return r


def _direction(pending: Ev | None, where: str, bare_ok: bool, units: list, previous: Ev | None):
    """Commands for a direction word, given the verb it follows (or none); "" when it adds none."""
    if pending is not None:
        if where == "around":
            return ("TURN_LEFT", "TURN_LEFT") if pending.kind == V.TURN else "wander"
        if where in ("left", "right"):
            return (f"TURN_{where.upper()}",)
        if pending.kind == V.TURN:
            return ("TURN_LEFT", "TURN_LEFT") if where == "backward" else ""
        return (f"MOVE_{where.upper()}",)
    if not bare_ok or where == "around":
        return ""
    if where == "backward" and units and previous is not None and previous.kind == V.ACT \
            and set(units[-1][0]) <= POSTURES:
        return ""  # "sit back", "wave back": a particle, not a direction
    if where in ("left", "right"):
        return (f"TURN_{where.upper()}",)
    return (f"MOVE_{where.upper()}",)
