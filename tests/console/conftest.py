"""Fixtures for the web console: a real server (``python -m pupper_bt.console``) in a subprocess,
Debian's chromium driven by Playwright, and espeak-ng speech for chromium's fake microphone."""

from __future__ import annotations

import queue
import shutil
import subprocess
import sys
import threading
import wave
from pathlib import Path

import pytest

from pupper_bt.history import fold_records
from tests.conftest import ROOT, subprocess_env


class ConsoleServer:
    """One console process; ``url`` is what it printed, ``history`` its utterance log."""

    def __init__(self, *args: str, history: Path, env: dict[str, str] | None = None) -> None:
        self.history = history
        self.process = subprocess.Popen(
            [sys.executable, "-m", "pupper_bt.console", "--port", "0", *args],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True,
            cwd=ROOT, env=subprocess_env(PUPPER_BT_HISTORY=str(history), **(env or {})))
        lines: queue.Queue[str] = queue.Queue()
        threading.Thread(target=lambda: [lines.put(l) for l in self.process.stdout], daemon=True).start()
        self.stderr: list[str] = []
        threading.Thread(target=lambda: [self.stderr.append(l) for l in self.process.stderr],
                         daemon=True).start()
        try:
            first = lines.get(timeout=60)
        except queue.Empty:
            self.close()
            raise RuntimeError(f"the console did not start: {''.join(self.stderr)}") from None
        self.url = first.split("open ", 1)[1].strip()
        self.base = self.url.split("?", 1)[0]
        self.lines = lines

    def records(self) -> list[dict]:
        if not self.history.exists():
            return []
        text = self.history.read_text(encoding="utf-8")
        complete = text[: text.rfind("\n") + 1]   # a line being written right now is not read yet
        return fold_records(complete)  # one record per utterance (STARTED + its outcome)

    def close(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


@pytest.fixture(scope="module")
def console_server(tmp_path_factory):
    server = ConsoleServer("--backend", "sim", "--parser", "rules",
                           history=tmp_path_factory.mktemp("console") / "history.jsonl")
    yield server
    server.close()


def _launch(playwright, *extra: str):
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.skip("Debian's chromium is not installed: bash scripts/setup.sh all")
    return playwright.chromium.launch(executable_path=chromium, args=["--no-sandbox", *extra])


@pytest.fixture(scope="module")
def playwright_instance():
    sync_api = pytest.importorskip("playwright.sync_api", reason="pip install 'pupper_bt[console]'")
    with sync_api.sync_playwright() as playwright:
        yield playwright


@pytest.fixture(scope="module")
def browser(playwright_instance):
    browser = _launch(playwright_instance)
    yield browser
    browser.close()


@pytest.fixture(scope="module")
def spoken_wav(tmp_path_factory) -> Path:
    """espeak-ng saying "turn left and sit", then silence (chromium's fake microphone loops it)."""
    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng is not installed: bash scripts/setup.sh all")
    folder = tmp_path_factory.mktemp("speech")
    raw = folder / "raw.wav"
    subprocess.run(["espeak-ng", "-v", "en-us", "-w", str(raw), "turn left and sit"], check=True)
    with wave.open(str(raw), "rb") as source:
        params, frames = source.getparams(), source.readframes(source.getnframes())
    padded = folder / "turn_left_and_sit.wav"
    silence = b"\0" * (params.sampwidth * params.nchannels * params.framerate * 4)
    with wave.open(str(padded), "wb") as target:
        target.setparams(params)
        target.writeframes(b"\0" * (params.sampwidth * params.framerate // 5) + frames + silence)
    return padded


@pytest.fixture(scope="module")
def microphone_browser(playwright_instance, spoken_wav):
    browser = _launch(playwright_instance, "--use-fake-ui-for-media-stream",
                      "--use-fake-device-for-media-stream",
                      f"--use-file-for-fake-audio-capture={spoken_wav}")
    yield browser
    browser.close()
