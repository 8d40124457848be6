"""The lab's real LLM call, built on pupper_bt: ``real_llm_response(user_text) -> raw output``.

Reads this folder's ``llm_prompt.txt`` and asks Ollama at OLLAMA_URL (default
http://localhost:11434/api/generate) with OLLAMA_MODEL (default llama3.2:3b), exactly as the lab's
example does, plus a JSON schema of the allowed commands. The answer is *raw*: pass it through
``sanitize_commands()`` before anything reaches the robot. When the server cannot answer,
ParserError says why and what to do.

    python3 real_llm.py "turn left and sit"
"""

import sys

import _pupper_path  # noqa: F401
from _pupper_path import PROMPT_PATH
from pupper_bt import ParserError, PupperError, make_parser, sanitize_commands
from _lab import print  # noqa: A004 - escapes control characters in what the model said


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
    return make_parser("ollama", prompt_path=PROMPT_PATH).respond(user_text)


if __name__ == "__main__":
    text = " ".join(sys.argv[1:]) or "Please move forward and then turn left."
    try:
        raw = real_llm_response(text)
    except ParserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(1)
    print("Real LLM output:", ", ".join(raw.split()))
    print("Validated commands:", ", ".join(sanitize_commands(raw.splitlines()).names))
