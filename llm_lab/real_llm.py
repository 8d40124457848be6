"""The lab's real LLM call, built on pupper_bt: ``real_llm_response(user_text) -> raw output``.

Reads this folder's ``llm_prompt.txt`` (filled in from ``commands_config.json``) and asks Ollama at
OLLAMA_URL (default http://localhost:11434/api/generate) with OLLAMA_MODEL (default llama3.2:3b),
exactly as the lab's example does, plus a JSON schema of the allowed commands. The model answers
``{"commands": [...]}``; ``real_llm_response`` returns those commands one per line, as the handout
asks (``real_llm_json(user_text)`` gives the model's own text). The answer is *raw*: pass it
through ``sanitize_commands()`` before anything reaches the robot. When the server cannot answer,
ParserError says why and what to do.

    python3 real_llm.py "turn left and sit"
    python3 real_llm.py --verbose "turn left and sit"     # also the model's raw text

Run as a script it also shows what the safety guard would let run for that request (the two
channels: the model's plan runs only when it equals the rule parser's verified reading; see
README.md); nothing moves.
"""

import sys

import _pupper_path  # noqa: F401
from _pupper_path import PROMPT_PATH
from command_parser import CONFIG
from pupper_bt import ParserError, PupperError, SafetyGuard, answer_items, clean_utterance, make_parser
from _lab import print  # noqa: A004 - escapes control characters in what the model said

_PARSER = None


def _parser():
    global _PARSER
    if _PARSER is None:
        _PARSER = make_parser("ollama", prompt_path=PROMPT_PATH, config=CONFIG)
    return _PARSER


def real_llm_json(user_text):
    """The model's own answer text (JSON, ``{"commands": [...]}``), unvalidated."""
    return _parser().respond(user_text)


def _one_line_errors(previous):
    """Report a pupper_bt error nobody caught (no Ollama, a bad URL) as its one line, not a
    traceback: a student calling real_llm_response() from their own script sees what to do."""
    def hook(kind, exc, tb):
        if isinstance(exc, PupperError):
            print(f"error: {exc}", file=sys.stderr)
        else:
            previous(kind, exc, tb)
    return hook


sys.excepthook = _one_line_errors(sys.excepthook)


def real_llm_response(user_text):
    """
    Sends user_text to a real LLM and returns the raw model output.
    The model output must contain only commands, one per line.
    """
    return "\n".join(answer_items(real_llm_json(user_text)))


if __name__ == "__main__":
    args = sys.argv[1:]
    verbose = any(a in ("-v", "--verbose") for a in args)
    text = " ".join(a for a in args if a not in ("-v", "--verbose")) or "Please move forward and then turn left."
    try:
        decision = SafetyGuard(config=CONFIG).decide(clean_utterance(text), _parser())  # one request
    except ParserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(1)
    except PupperError as exc:  # unusable input, a bad config
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    if verbose:
        print("Raw model text:", decision.raw.encode("unicode_escape").decode("ascii"))
    print("LLM output:", ", ".join(answer_items(decision.raw)) or "(empty)")
    plan = decision.plan
    if decision.needs_confirmation:  # nothing here asks anyone: say what a script would do
        print(f"Validated commands: STOP  (refused: {decision.question[:-1]}; a script refuses "
              "it, run_sim_llm_pipeline.py at a terminal asks)")
        print(f"refused: {decision.question}", file=sys.stderr)
    else:
        refused = f"  (refused: {plan.reason})" if plan.refused else ""
        print(f"Validated commands: {', '.join(plan.names)}{refused}")
        if refused:
            print(f"refused: {plan.reason}", file=sys.stderr)
