"""load_audio: every kind of bad file gets one clear line; every good one becomes 16 kHz mono.

No speech model is involved here: these are the checks that run before one would be loaded.
"""

from __future__ import annotations

import logging
import struct
import wave

import numpy as np
import pytest
from scipy.io import wavfile

from pupper_bt.audio import MAX_DURATION_S, SAMPLE_RATE_HZ, AudioClip, load_audio, to_mono_16k, write_wav
from pupper_bt.errors import InputError, TranscriptionError


def dominant_hz(samples: np.ndarray, rate_hz: int = SAMPLE_RATE_HZ) -> float:
    spectrum = np.abs(np.fft.rfft(samples))
    return float(np.fft.rfftfreq(len(samples), 1 / rate_hz)[np.argmax(spectrum)])


def one_line_error(path, match: str) -> str:
    with pytest.raises(TranscriptionError, match=match) as info:
        load_audio(path)
    message = str(info.value)
    assert "\n" not in message and len(message) < 300
    assert isinstance(info.value, InputError)  # the CLI maps InputError to exit code 2
    return message


# --- files that cannot be used -----------------------------------------------------------------

def test_missing_file_says_check_the_path(tmp_path, cli_flags):
    message = one_line_error(tmp_path / "nope.wav", "not found")
    assert "--audio" in message


def test_directory_is_refused(tmp_path):
    one_line_error(tmp_path, "is a directory")


def test_zero_byte_file_is_refused(tmp_path):
    path = tmp_path / "empty.wav"
    path.write_bytes(b"")
    message = one_line_error(path, r"empty \(0 bytes\)")
    assert "record again" in message


def test_header_only_wav_is_refused(tmp_path):
    path = tmp_path / "header.wav"
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(16000)
    assert path.stat().st_size == 44
    one_line_error(path, "no audio samples")


@pytest.mark.parametrize(
    "content",
    [
        pytest.param(bytes(range(256)) * 20, id="random-bytes"),
        pytest.param(b"RIFF" + bytes(range(256)) * 20, id="riff-then-garbage"),
        pytest.param(b"RIFF\x24\x00\x00\x00WAVEfmt \x10\x00\x00\x00" + b"\xff" * 40, id="broken-fmt-chunk"),
        pytest.param("just some text, not audio\n".encode() * 50, id="text-file"),
    ],
)
def test_corrupt_data_is_refused(tmp_path, content):
    path = tmp_path / "corrupt.wav"
    path.write_bytes(content)
    message = one_line_error(path, "record again|not a readable WAV|cannot be decoded|corrupt")
    assert str(path) in message


def test_truncated_wav_keeps_the_audio_that_arrived(tmp_path, tone, caplog):
    full = write_wav(tmp_path / "full.wav", tone(440, 2.0, 16000))
    cut = tmp_path / "cut.wav"
    cut.write_bytes(full.read_bytes()[: 44 + 16000 * 2])  # header claims 2 s, 1 s arrived
    with caplog.at_level(logging.WARNING, logger="pupper_bt"):
        clip = load_audio(cut)
    assert clip.duration_s == pytest.approx(1.0, abs=0.01)
    assert "EOF" in caplog.text or "prematurely" in caplog.text


def test_over_30_seconds_is_refused_not_cut(wav, tone):
    path = wav("long.wav", tone(300, MAX_DURATION_S + 1.0, 8000), rate_hz=8000)
    message = one_line_error(path, r"31\.0 s long \(limit 30 s\)")
    assert "3-5 s" in message


def test_exactly_30_seconds_is_accepted(wav, tone):
    clip = load_audio(wav("thirty.wav", tone(300, MAX_DURATION_S, 8000), rate_hz=8000))
    assert clip.duration_s == pytest.approx(30.0)


def test_a_huge_file_is_refused_before_reading(tmp_path):
    path = tmp_path / "huge.wav"
    with path.open("wb") as handle:
        handle.write(b"RIFF")
        handle.truncate(200 * 1024 * 1024)  # sparse: costs no disk
    one_line_error(path, "far longer than one command")


def test_a_click_is_too_short(wav):
    one_line_error(wav("click.wav", np.full(400, 0.5, dtype=np.float32)), "too short")


def test_nan_samples_are_refused(tmp_path):
    path = tmp_path / "nan.wav"
    data = np.zeros(16000, dtype=np.float32)
    data[100] = np.nan
    wavfile.write(path, 16000, data)
    one_line_error(path, "NaN")


# --- rates, channels and sample formats ---------------------------------------------------------

@pytest.mark.parametrize("rate_hz", [8000, 11025, 22050, 44100, 48000])
def test_any_rate_is_resampled_to_16k_without_changing_pitch(wav, tone, rate_hz):
    clip = load_audio(wav(f"tone{rate_hz}.wav", tone(1000, 1.5, rate_hz), rate_hz=rate_hz))
    assert clip.sample_rate_hz == SAMPLE_RATE_HZ and clip.source_rate_hz == rate_hz
    assert clip.duration_s == pytest.approx(1.5, abs=0.002)
    assert dominant_hz(clip.samples) == pytest.approx(1000, abs=2)
    assert clip.samples.dtype == np.float32 and clip.samples.ndim == 1


def test_48k_content_above_8k_does_not_alias_into_speech_band(wav, tone):
    # 12 kHz cannot exist at 16 kHz; a naive decimation would fold it to 4 kHz, right in speech.
    clip = load_audio(wav("high.wav", tone(12000, 1.0, 48000), rate_hz=48000))
    assert np.sqrt(np.mean(clip.samples**2)) < 0.01


def test_stereo_is_mixed_to_mono(wav, tone):
    left = tone(500, 1.0, 16000)
    stereo = np.stack([left, np.zeros_like(left)], axis=1)
    clip = load_audio(wav("stereo.wav", stereo))
    assert clip.source_channels == 2 and clip.samples.ndim == 1
    assert np.max(np.abs(clip.samples)) == pytest.approx(0.25, abs=0.01)  # average of the two channels
    assert dominant_hz(clip.samples) == pytest.approx(500, abs=2)


@pytest.mark.parametrize("dtype", ["uint8", "int16", "int32", "float32", "float64"])
def test_every_pcm_format_is_scaled_to_unit_range(tmp_path, tone, dtype):
    signal = tone(440, 0.5, 16000, amplitude=0.5)
    if dtype == "uint8":
        data = np.round(signal * 127 + 128).astype(np.uint8)
    elif dtype.startswith("int"):
        data = np.round(signal * np.iinfo(dtype).max).astype(dtype)
    else:
        data = signal.astype(dtype)
    path = tmp_path / f"{dtype}.wav"
    wavfile.write(path, 16000, data)
    clip = load_audio(path)
    assert np.max(np.abs(clip.samples)) == pytest.approx(0.5, abs=0.01)


def test_24_bit_wav(tmp_path, tone):
    signal = np.round(tone(440, 0.5, 16000, amplitude=0.5) * (2**23 - 1)).astype(np.int32)
    frames = b"".join(struct.pack("<i", s)[:3] for s in signal)
    path = tmp_path / "24bit.wav"
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(3)
        out.setframerate(16000)
        out.writeframes(frames)
    assert np.max(np.abs(load_audio(path).samples)) == pytest.approx(0.5, abs=0.01)


def test_flac_is_decoded_too(tmp_path, tone, sox):
    src = write_wav(tmp_path / "src.wav", tone(700, 1.0, 44100), sample_rate_hz=44100)
    clip = load_audio(sox(src, tmp_path / "tone.flac"))
    assert clip.duration_s == pytest.approx(1.0, abs=0.01)
    assert dominant_hz(clip.samples) == pytest.approx(700, abs=2)


def test_silence_is_valid_audio_but_flagged_silent(wav):
    clip = load_audio(wav("quiet.wav", np.zeros(32000, dtype=np.float32)))
    assert clip.is_silent and clip.rms_dbfs == -np.inf


def test_speech_level_is_not_silent(speak):
    clip = load_audio(speak("stop"))
    assert not clip.is_silent and -40 < clip.rms_dbfs < 0


def test_write_wav_round_trip(tmp_path, tone):
    path = write_wav(tmp_path / "rt.wav", tone(440, 0.25, 16000))
    rate, data = wavfile.read(path)
    assert rate == 16000 and data.dtype == np.int16 and len(data) == 4000


def test_to_mono_16k_accepts_an_array_directly(tone):
    out = to_mono_16k(tone(440, 1.0, 48000), 48000)
    assert len(out) == 16000 and isinstance(AudioClip(out, "array", 48000, 1).duration_s, float)


# A RIFF header followed by anything: found by the lab's bad-audio test (scipy raised UnboundLocalError).
from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=150, deadline=None)
@given(st.binary(max_size=300))
def test_any_bytes_after_a_riff_header_are_a_clip_or_a_one_line_error(tmp_path_factory, body):
    from pupper_bt import TranscriptionError
    from pupper_bt.audio import load_audio

    path = tmp_path_factory.mktemp("fuzz") / "x.wav"
    path.write_bytes(b"RIFF" + len(body).to_bytes(4, "little") + b"WAVE" + body)
    try:
        clip = load_audio(path)
    except TranscriptionError as exc:
        assert "\n" not in str(exc)
    else:
        assert clip is not None
