"""The command grammar's automaton on its own: size, compile time, match time; hassil alongside.

    python bench/bench_grammar_match.py [--repeat N]

- the automaton compiled from pupper_bt/data/grammar.yaml: states, time to read the file, and
  time to read, fill (the vocabulary's tricks) and compile it as the rule parser does;
- match time per sentence (median, p99) over the 324-case table, tokens prepared as the rule
  parser prepares them (so this is the grammar's share of ``RuleParser.parse``);
- when the ``hassil`` package is importable (it is not a dependency: ``pip install hassil``), the
  time hassil takes to recognise one clause against a three-intent toy grammar, for comparison.

bench/bench_grammar.py measures the whole rule parser, the natural corpus and the attacks.
"""

from __future__ import annotations

import argparse
import csv
import gc
import statistics
import sys
from importlib import resources
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from pupper_bt.clock import MonotonicClock  # noqa: E402
from pupper_bt.parsers import vocabulary as V  # noqa: E402
from pupper_bt.parsers.grammar import load_grammar  # noqa: E402
from pupper_bt.parsers.grammar_plan import grammar_reader, sentence_mark  # noqa: E402
from pupper_bt.parsers.rule_lexer import normalise, prepare, tokenise  # noqa: E402


def _ms(samples: list[float]) -> str:
    samples = sorted(samples)
    p99 = samples[min(len(samples) - 1, int(0.99 * len(samples)))]
    return f"{1000 * statistics.median(samples):.3f} | {1000 * p99:.3f}"


def _hassil(clock: MonotonicClock, repeat: int) -> str:
    try:
        from hassil import Intents, recognize
    except ImportError:
        return "hassil is not installed (pip install hassil to compare)"
    intents = Intents.from_dict({
        "language": "en",
        "intents": {
            "Move": {"data": [{"sentences": [
                "[(please|could you|can you)] <verb> {dir} [{count}] [(slowly|carefully)]"]}]},
            "Sit": {"data": [{"sentences": ["[(please|could you)] (sit [down]|take a seat)"]}]},
            "Wave": {"data": [{"sentences": ["[please] (wave [hello]|say hello) [to {who}]"]}]}},
        "expansion_rules": {"verb": "(walk|move|go|step|march|advance|head|trot)"},
        "lists": {"dir": {"values": [{"in": w, "out": w} for w in
                                     ("forward", "ahead", "back", "backward", "left", "right")]},
                  "count": {"values": [{"in": w, "out": w} for w in
                                       ("twice", "once", "two times", "three times")]},
                  "who": {"values": ["me", "the kids", "grandma", "everyone"]}}})
    text = "could you walk forward twice slowly"
    recognize(text, intents)
    samples = []
    for _ in range(repeat * 50):
        start = clock.now()
        recognize(text, intents)
        samples.append(clock.now() - start)
    return f"hassil, one clause ({text!r}), three-intent toy grammar: median | p99 ms: {_ms(samples)}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    clock = MonotonicClock()
    start = clock.now()
    grammar = load_grammar()
    read_s = clock.now() - start
    start = clock.now()
    automaton = grammar_reader.__wrapped__(()).automaton  # as the rule parser fills and compiles it
    compile_s = clock.now() - start
    with (resources.files("pupper_bt") / "data" / "rule_cases.csv").open(encoding="utf-8") as f:
        texts = [row["command"] for row in csv.DictReader(f)]
    token_lists = [[sentence_mark(t) for t in
                    prepare(tokenise(normalise(text)), V.MOTION_VERBS)[0]] for text in texts]
    derived = sum(automaton.match(tokens).derives for tokens in token_lists)  # warm the steps
    samples = []
    gc.disable()  # the collector's pauses are the machine's, not the matcher's
    try:
        for _ in range(args.repeat):
            for tokens in token_lists:
                begin = clock.now()
                automaton.match(tokens)
                samples.append(clock.now() - begin)
    finally:
        gc.enable()
    print("| grammar | states | read ms | compile ms | table sentences derived | match median ms "
          "| match p99 ms |")
    print("|---|---|---|---|---|---|---|")
    print(f"| pupper_bt/data/grammar.yaml | {automaton.states} | {1000 * read_s:.1f} | "
          f"{1000 * compile_s:.1f} | {derived}/{len(texts)} | {_ms(samples)} |")
    print()
    print(_hassil(clock, args.repeat))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
