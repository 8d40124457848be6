"""Fixtures for the voice tests: speech made by espeak-ng at test time, and one shared model.

Audio is synthesised into the session's temporary directory (nothing is committed). The real
tiny.en model is loaded once per session by the ``transcriber`` fixture; tests that must not load
a model build their own ``Transcriber`` and assert it stayed unloaded.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import Callable

import numpy as np
import pytest

from pupper_bt.audio import write_wav

#: espeak-ng voices the tests speak in (DESIGN section 4 lists them as working).
VOICES = ("en-us", "en-gb", "en-us+f3", "en-gb-scotland", "en-029")


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "slow: runs the real speech model (seconds, not milliseconds)")


@pytest.fixture(scope="session")
def speak(tmp_path_factory) -> Callable[..., Path]:
    """``speak(text, voice="en-us") -> Path``: a WAV of espeak-ng saying ``text`` (cached per session)."""
    if shutil.which("espeak-ng") is None:
        pytest.fail("espeak-ng is not installed: sudo apt install espeak-ng (the project's set-up does this)")
    folder = tmp_path_factory.mktemp("speech")
    made: dict[tuple[str, str], Path] = {}

    def _speak(text: str, voice: str = "en-us") -> Path:
        key = (text, voice)
        if key not in made:
            path = folder / f"{len(made):03d}_{voice.replace('+', '_')}.wav"
            subprocess.run(["espeak-ng", "-v", voice, "-w", str(path), text], check=True,
                           capture_output=True, timeout=30)
            made[key] = path
        return made[key]

    return _speak


@pytest.fixture(scope="session")
def sox() -> Callable[..., Path]:
    """``sox(src, dst, *effects_and_options)``: convert with Debian's sox (rate, channels, ...)."""
    if shutil.which("sox") is None:
        pytest.fail("sox is not installed: sudo apt install sox (the project's set-up does this)")

    def _sox(src: Path, dst: Path, *args: str, before: tuple[str, ...] = ()) -> Path:
        subprocess.run(["sox", str(src), *before, str(dst), *args], check=True, capture_output=True, timeout=30)
        return dst

    return _sox


@pytest.fixture(scope="session")
def transcriber():
    """The real bundled tiny.en model, loaded once for the whole session."""
    from pupper_bt.speech import Transcriber

    return Transcriber().load()


@pytest.fixture
def tone() -> Callable[..., np.ndarray]:
    def _tone(freq_hz: float, seconds: float, rate_hz: int, amplitude: float = 0.5) -> np.ndarray:
        t = np.arange(int(seconds * rate_hz)) / rate_hz
        return (amplitude * np.sin(2 * np.pi * freq_hz * t)).astype(np.float32)

    return _tone


@pytest.fixture
def wav(tmp_path) -> Callable[..., Path]:
    """``wav(name, samples, rate_hz)``: write samples (float or int16) as a WAV in tmp_path."""

    def _wav(name: str, samples: np.ndarray, rate_hz: int = 16000) -> Path:
        return write_wav(tmp_path / name, samples, sample_rate_hz=rate_hz)

    return _wav
