"""Shared fixtures: a fake clock, a silent recording mock backend, and subprocess helpers."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

# The start-up cache (pupper_bt.cache) of this test run: empty at first, as on a clean clone, so
# the suite builds it; never the user's own (set before pupper_bt is imported, and inherited by
# every subprocess the tests start).
_CACHE = tempfile.TemporaryDirectory(prefix="pupper_bt-tests-cache-")
os.environ["PUPPER_BT_CACHE"] = _CACHE.name

from pupper_bt import FakeClock, MockBackend, load_config  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def clock() -> FakeClock:
    return FakeClock()


@pytest.fixture
def config():
    return load_config()


@pytest.fixture
def cli_flags():
    """The CLI's flags declared, as ``python -m pupper_bt.run`` does at start-up: library
    messages may then name them (pupper_bt.hints); restored afterwards."""
    from pupper_bt import hints
    from pupper_bt.run import build_arg_parser

    before = hints.accepted_flags()
    hints.accept_flags(build_arg_parser())
    yield
    hints._accepted = before


@pytest.fixture
def lines() -> list[str]:
    """What the mock backend printed, captured instead of printed."""
    return []


@pytest.fixture
def backend(clock, lines) -> MockBackend:
    return MockBackend(clock=clock, echo=lines.append)


def subprocess_env(**extra: str) -> dict[str, str]:
    """The environment for running the project as a user would: this checkout first on the path."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.setdefault("OLLAMA_URL", "http://127.0.0.1:9/api/generate")  # never a real server
    # The tests' utterances never land in the user's own log.
    env.setdefault("PUPPER_BT_HISTORY", str(Path(tempfile.gettempdir()) / "pupper_bt-tests-history.jsonl"))
    env.update(extra)
    return env


def run_cli(*args: str, stdin: str | None = None, timeout: float = 60, cwd: Path | None = None,
            env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """``python -m pupper_bt.run ARGS`` in a subprocess, stdin closed unless given."""
    return subprocess.run(
        [sys.executable, "-m", "pupper_bt.run", *args],
        input=stdin,
        stdin=None if stdin is not None else subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd or ROOT,
        env=env or subprocess_env(),
    )
