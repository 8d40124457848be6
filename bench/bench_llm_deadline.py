"""The language-model deadline against a server that trickles its answer at 1 byte/s.

Run: .venv/bin/python bench/bench_llm_deadline.py [DEADLINE_S ...]   (default 1 2 5; ~10 s)
     .venv/bin/python bench/bench_llm_deadline.py --compare /work/main   (that checkout, ~20 s)

A real HTTP server on 127.0.0.1 (tests/fake_llm_server.py) answers ``/api/generate`` with a
200-byte body sent one byte per second, so every socket read returns well inside the 60 s read
timeout and only a total deadline can end the call (before the fix it took over 200 s). Per
deadline it prints how long OllamaParser.respond() took to give up, when the progress callback
fired, and how many of the body's bytes the client had been sent.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pupper_bt import MonotonicClock, OllamaParser, ParserError  # noqa: E402
from tests.fake_llm_server import FakeLLMServer, Reply  # noqa: E402

CLOCK = MonotonicClock()


def compare(root: str) -> int:
    """Another checkout's client on a 20-byte body at 1 byte/s, read timeout 5 s (a 7 s budget)."""
    import subprocess

    code = (
        "import json,sys; sys.path.insert(0, sys.argv[2])\n"
        "from tests.fake_llm_server import FakeLLMServer, Reply\n"  # this checkout's server
        "sys.path.insert(0, sys.argv[1])\n"
        "from pupper_bt import MonotonicClock, OllamaParser, ParserError\n"  # that one's client
        "s = FakeLLMServer().start(); c = MonotonicClock()\n"
        "s.script('POST', '/api/generate', Reply(body=b'{\"response\": \"SIT\"}'.ljust(20), trickle_s=1.0))\n"
        "p = OllamaParser(url=s.url + '/api/generate', read_timeout_s=5.0); t = c.now()\n"
        "try:\n    r = 'answered: ' + repr(p.respond('go'))\n"
        "except ParserError as e:\n    r = 'gave up'\n"
        "print(f'{sys.argv[1]}: read timeout 5 s, 20 bytes at 1 byte/s: {r} after {c.now() - t:.1f} s')\n"
    )
    return subprocess.run([sys.executable, "-c", code, root, str(ROOT)]).returncode


def main() -> int:
    if sys.argv[1:2] == ["--compare"]:
        return compare(sys.argv[2])
    deadlines = [float(a) for a in sys.argv[1:]] or [1.0, 2.0, 5.0]
    body = json.dumps({"response": "MOVE_FORWARD\n" * 12, "done": True}).encode().ljust(200)
    server = FakeLLMServer().start()
    worst_overrun = 0.0
    try:
        for deadline in deadlines:
            server.script("POST", "/api/generate", Reply(body=body[:200], trickle_s=1.0))
            parser = OllamaParser(url=f"{server.url}/api/generate")
            progress: list[float] = []
            started = CLOCK.now()
            parser.http = dataclasses.replace(
                parser.http, deadline_s=deadline, read_timeout_s=60.0,
                on_waiting=lambda message: progress.append(CLOCK.now() - started))
            try:
                parser.respond("go")
                outcome = "answered (wrong: the body takes 200 s)"
            except ParserError as exc:
                outcome = "gave up: " + str(exc).split(": ", 1)[1].split(" (gave up")[0]
            took = CLOCK.now() - started
            worst_overrun = max(worst_overrun, took - deadline)
            shown = f"{progress[0]:.2f} s" if progress else "none (deadline under 2 s)"
            print(f"deadline {deadline:4.1f} s: gave up after {took:.3f} s "
                  f"(overrun {1000 * (took - deadline):.0f} ms); progress line at {shown}; {outcome}")
    finally:
        server.close()
    print(f"worst overrun past the deadline: {1000 * worst_overrun:.0f} ms "
          f"(the trickled body would have taken 200 s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
