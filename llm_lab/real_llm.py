"""The lab's real LLM call, built on pupper_bt: ``real_llm_response(user_text) -> raw output``.

Reads this folder's ``llm_prompt.txt`` and asks Ollama at OLLAMA_URL (default
http://localhost:11434/api/generate) with OLLAMA_MODEL (default llama3.2:3b), exactly as the lab's
example does, plus a JSON schema of the allowed commands. The answer is *raw*: pass it through
``sanitize_commands()`` before anything reaches the robot. When the server cannot answer, a
``pupper_bt.ParserError`` says why and what to do.

    python llm_lab/real_llm.py "turn left and sit"
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent
PROMPT_PATH = ROOT / "llm_prompt.txt"

try:
    import pupper_bt  # noqa: F401
except ImportError:  # run from a checkout without installing: the package is one folder up
    sys.path.insert(0, str(ROOT.parent))

from pupper_bt.parsers.ollama import OllamaParser  # noqa: E402
from pupper_bt.prompt import load_prompt  # noqa: E402


def real_llm_response(user_text):
    """
    Sends user_text to a real LLM and returns the raw model output.
    The model output must contain only commands, one per line.
    """
    parser = OllamaParser(prompt=load_prompt(PROMPT_PATH))
    return parser.respond(user_text)


if __name__ == "__main__":
    from pupper_bt import ParserError, sanitize_commands

    text = " ".join(sys.argv[1:]) or "Please move forward and then turn left."
    try:
        raw = real_llm_response(text)
    except ParserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(1)
    print("raw:", raw)
    print("validated:", sanitize_commands(raw.splitlines()).names)
