"""record_audio: only the sound card is replaced; the WAV written and everything after it are real."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.io import wavfile

from pupper_bt.audio import load_audio, record_audio
from pupper_bt.errors import TranscriptionError


class PortAudioError(Exception):
    """Stands in for sounddevice.PortAudioError."""


class FakeSoundDevice:
    """The narrowest stand-in for the ``sounddevice`` module: a microphone that plays ``source``.

    ``source`` is an int16 array at ``native_rate_hz``; ``rates`` are the rates the "card" accepts.
    """

    PortAudioError = PortAudioError

    def __init__(self, source: np.ndarray | None = None, *, native_rate_hz: int = 16000,
                 rates: tuple[int, ...] = (16000,), devices: bool = True, fail_rec: bool = False,
                 interrupt: bool = False) -> None:
        self.source = source if source is not None else np.zeros(0, dtype=np.int16)
        self.native_rate_hz = native_rate_hz
        self.rates = rates
        self.devices = devices
        self.fail_rec = fail_rec
        self.interrupt = interrupt
        self.calls: list[tuple] = []

    def query_devices(self, device=None, kind=None):
        self.calls.append(("query_devices", device, kind))
        if not self.devices:
            raise PortAudioError("Error querying device -1")
        return {"name": "fake mic", "default_samplerate": float(self.native_rate_hz), "max_input_channels": 1}

    def check_input_settings(self, device=None, channels=None, dtype=None, samplerate=None):
        self.calls.append(("check_input_settings", samplerate))
        if samplerate not in self.rates:
            raise PortAudioError("Invalid sample rate")

    def rec(self, frames, samplerate=None, channels=None, dtype=None, device=None):
        self.calls.append(("rec", frames, samplerate, channels, dtype))
        if self.fail_rec:
            raise PortAudioError("Input overflowed")
        out = np.zeros((frames, channels), dtype=np.int16)
        n = min(frames, len(self.source))
        out[:n, 0] = self.source[:n]
        return out

    def wait(self):
        self.calls.append(("wait",))
        if self.interrupt:
            raise KeyboardInterrupt

    def stop(self):
        self.calls.append(("stop",))


def spoken_int16(speak, text: str, rate_hz: int) -> np.ndarray:
    clip = load_audio(speak(text))  # 16 kHz float
    if rate_hz != 16000:
        from scipy.signal import resample_poly

        g = math.gcd(rate_hz, 16000)
        samples = resample_poly(clip.samples, rate_hz // g, 16000 // g)
    else:
        samples = clip.samples
    return np.round(np.clip(samples, -1, 1) * 32767).astype(np.int16)


def test_records_the_requested_length_at_16k_mono(tmp_path, speak):
    card = FakeSoundDevice(spoken_int16(speak, "turn left", 16000))
    path = record_audio(3, path=tmp_path / "mic.wav", sounddevice_module=card)
    rate, data = wavfile.read(path)
    assert rate == 16000 and data.dtype == np.int16 and data.shape == (48000,)
    assert ("rec", 48000, 16000, 1, "int16") in card.calls and ("wait",) in card.calls
    assert np.any(data != 0)  # the "microphone" signal really reached the file


def test_default_path_is_a_fresh_temporary_wav(speak):
    card = FakeSoundDevice(spoken_int16(speak, "stop", 16000))
    path = record_audio(1, sounddevice_module=card)
    try:
        assert path.suffix == ".wav" and path.name.startswith("pupper_")
        assert load_audio(path).duration_s == pytest.approx(1.0)
    finally:
        path.unlink()


def test_a_card_without_16k_records_at_its_own_rate_and_is_resampled_later(tmp_path, speak):
    card = FakeSoundDevice(spoken_int16(speak, "sit down", 48000), native_rate_hz=48000, rates=(44100, 48000))
    path = record_audio(2, path=tmp_path / "mic48.wav", sounddevice_module=card)
    assert wavfile.read(path)[0] == 48000
    clip = load_audio(path)
    assert clip.sample_rate_hz == 16000 and clip.duration_s == pytest.approx(2.0)


@pytest.mark.slow
def test_recorded_speech_is_transcribed_by_the_real_model(tmp_path, speak, transcriber):
    card = FakeSoundDevice(spoken_int16(speak, "Turn left.", 48000), native_rate_hz=48000, rates=(48000,))
    path = record_audio(4, path=tmp_path / "mic.wav", sounddevice_module=card)
    transcript = transcriber.transcribe(path)
    assert transcript.understood, transcript.problem
    assert "turn left" in transcript.text.lower()
    assert transcript.duration_s == pytest.approx(4.0)


def test_no_input_device_suggests_an_audio_file(cli_flags):
    card = FakeSoundDevice(devices=False)
    with pytest.raises(TranscriptionError, match=r"no microphone found.*--audio FILE\.wav"):
        record_audio(3, sounddevice_module=card)
    assert not any(call[0] == "rec" for call in card.calls)


def test_a_failed_recording_suggests_an_audio_file(cli_flags):
    with pytest.raises(TranscriptionError, match=r"recording from the microphone failed.*--audio"):
        record_audio(3, sounddevice_module=FakeSoundDevice(fail_rec=True))


def test_ctrl_c_while_recording_releases_the_device():
    card = FakeSoundDevice(interrupt=True)
    with pytest.raises(KeyboardInterrupt):
        record_audio(3, sounddevice_module=card)
    assert card.calls[-1] == ("stop",)


@pytest.mark.parametrize("seconds", [0, 0.5, 30.5, 120, -3, float("nan"), float("inf"), "abc", None])
def test_record_length_outside_1_to_30_s_is_refused_before_touching_the_device(seconds):
    card = FakeSoundDevice()
    with pytest.raises(TranscriptionError, match="seconds") as info:
        record_audio(seconds, sounddevice_module=card)
    assert "\n" not in str(info.value)
    assert card.calls == []


@pytest.mark.parametrize("seconds", [1, 3, 5, 30])
def test_record_lengths_in_range_are_accepted(tmp_path, seconds):
    path = record_audio(seconds, path=tmp_path / "ok.wav", sounddevice_module=FakeSoundDevice())
    assert len(wavfile.read(path)[1]) == seconds * 16000


def test_the_real_sounddevice_on_a_machine_without_a_microphone(cli_flags):
    """On this machine (and CI) PortAudio is installed but there is no input device."""
    sd = pytest.importorskip("sounddevice")
    try:
        sd.query_devices(kind="input")
    except sd.PortAudioError:
        pass
    else:
        pytest.skip("this machine has a microphone; the no-device path is covered by the fake above")
    with pytest.raises(TranscriptionError, match=r"no microphone found.*--audio FILE\.wav"):
        record_audio(3)
