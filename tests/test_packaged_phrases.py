"""The packaged config's phrases never read as a veto: the guard trusts them at start-up."""

from pupper_bt import RuleParser, load_config
from pupper_bt.guard import VETO_CATEGORIES


def test_no_packaged_phrase_reads_as_a_veto():
    rules = RuleParser()
    for name, spec in load_config().commands.items():
        for phrase in spec.phrases:
            reading = rules.parse(phrase)
            assert reading.category not in VETO_CATEGORIES, (name, phrase, reading.reason)
