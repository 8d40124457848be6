"""The mock parser: a simple local keyword baseline standing in for a language model.

mock_llm_response(user_text) returns raw command text, one per line, exactly as a real LLM would;
it still goes through sanitize_commands(). It knows nothing of negation or paraphrase: compare it
with real_llm.py in the lab's table (python run_evaluation.py).
"""

import _pupper_path  # noqa: F401
from pupper_bt import MockParser

from _pupper_path import load_lab_config

__all__ = ["mock_llm_response"]

_PARSER = MockParser(config=load_lab_config())  # spots only what commands_config.json allows


def mock_llm_response(user_text):
    """Raw mock 'LLM' output for user_text: command names, one per line."""
    return _PARSER.respond(user_text)
