"""Speech end to end, all real: espeak-ng speaks, tiny.en transcribes, the rule parser and the
sanitizer plan, the executive runs the plan on the mock backend.

The model is loaded once for the session (``transcriber`` fixture). These tests take seconds each
on two cores, hence the ``slow`` mark; CI runs them.
"""

from __future__ import annotations

import numpy as np
import pytest

from pupper_bt import Command, Executive, FakeClock, LanguageToTree, MockBackend, RuleParser
from pupper_bt.audio import AudioClip, load_audio, write_wav
from pupper_bt.errors import TranscriptionError
from pupper_bt.speech import Transcriber, Transcript, speech_to_text
from pupper_bt.evaluate import SPOKEN_CASES, load_cases

pytestmark = pytest.mark.slow

#: The lab handout's spoken examples and the commands each must end in.
# The lab handout's spoken examples (pupper_bt/data/spoken_cases.csv).
LAB_EXAMPLES = {case.command: list(case.expected) for case in load_cases(SPOKEN_CASES)}

#: Voices every lab example must pass in. en-029 (Caribbean English) is measured by
#: bench/bench_speech.py but not asserted here: tiny.en hears its "Say hello" as "Sit along" or
#: "Sit down" depending on how much silence surrounds it, so it would make the suite flaky.
VOICES = ("en-us", "en-gb", "en-us+f3", "en-gb-scotland")


def run_spoken(transcript: Transcript):
    """What the CLI does with a transcript: not understood -> empty text -> [STOP]."""
    clock = FakeClock()
    lines: list[str] = []
    backend = MockBackend(clock=clock, echo=lines.append)
    text = transcript.text if transcript.understood else ""
    compiled = LanguageToTree(parser=RuleParser(), backend=backend, clock=clock).compile(text)
    report = Executive(backend=backend, clock=clock).run(compiled.root)
    return compiled.plan.names, report, lines


@pytest.mark.parametrize("voice", VOICES)
@pytest.mark.parametrize("phrase", list(LAB_EXAMPLES))
def test_lab_spoken_example_ends_in_the_right_commands(speak, transcriber, phrase, voice):
    transcript = transcriber.transcribe(speak(phrase, voice))
    names, report, lines = run_spoken(transcript)
    expected = LAB_EXAMPLES[phrase]
    assert names == expected, f"{voice} said {phrase!r}, model heard {transcript.text!r} ({transcript.problem or 'understood'})"
    assert report.status == "SUCCESS"
    assert lines == [f"[MOCK PUPPER] {Command(name).spoken}" for name in expected]
    if expected != ["STOP"]:  # a motion or trick must come from understood speech, never a guess
        assert transcript.understood and transcript.confidence >= transcript.min_confidence


def test_transcript_is_complete(speak, transcriber):
    transcript = transcriber.transcribe(speak("Turn left and sit.", "en-us"))
    assert transcript.text.lower().rstrip(".") == "turn left and sit"
    assert transcript.language == "en"
    assert transcript.duration_s == pytest.approx(load_audio(speak("Turn left and sit.", "en-us")).duration_s)
    assert 0.3 < transcript.confidence <= 1.0 and 0.0 <= transcript.no_speech_prob < 0.6
    assert transcript.avg_logprob is not None and transcript.avg_logprob < 0
    assert transcript.transcribe_s > 0 and transcript.model.startswith("tiny.en")


def test_vocabulary_bias_fixes_what_the_plain_model_mishears(speak, transcriber):
    """Per-call override: the same loaded model with and without the prompt."""
    path = speak("Turn left and sit.", "en-us")
    plain = transcriber.transcribe(path, vocabulary_bias=False)
    biased = transcriber.transcribe(path)
    assert "sit" not in plain.text.lower()  # tiny.en alone hears "turn left and hit"
    assert "sit" in biased.text.lower()
    assert biased.confidence > plain.confidence


def test_speech_to_text_has_the_labs_signature(speak):
    assert speech_to_text(str(speak("Stand up.", "en-gb"))).lower().rstrip(".") == "stand up"


def test_speech_to_text_returns_empty_for_silence(wav):
    assert speech_to_text(wav("quiet.wav", np.zeros(32000, dtype=np.float32))) == ""


# --- other rates, channels, levels ----------------------------------------------------------------

@pytest.mark.parametrize(
    ("name", "output_format", "effects", "rate_hz", "channels"),
    [
        ("8k", (), ("rate", "8000"), 8000, 1),
        ("48k", (), ("rate", "48000"), 48000, 1),
        ("stereo", (), ("channels", "2"), 22050, 2),  # espeak-ng speaks at 22.05 kHz
        ("48k-stereo-float", ("-e", "floating-point", "-b", "32"), ("rate", "48000", "channels", "2"), 48000, 2),
    ],
)
def test_other_rates_and_channels_are_resampled_and_understood(
    speak, sox, transcriber, tmp_path, name, output_format, effects, rate_hz, channels
):
    converted = sox(speak("Turn right.", "en-us"), tmp_path / f"{name}.wav", *effects, before=output_format)
    clip = load_audio(converted)
    assert (clip.source_rate_hz, clip.source_channels) == (rate_hz, channels)
    transcript = transcriber.transcribe(converted)
    assert transcript.understood, transcript.problem
    assert run_spoken(transcript)[0] == ["TURN_RIGHT"], transcript.text


def test_quiet_but_audible_speech_is_still_understood(speak, sox, transcriber, tmp_path):
    quiet = sox(speak("Sit down.", "en-gb"), tmp_path / "quiet.wav", "vol", "0.05")
    assert -50 < load_audio(quiet).rms_dbfs < -30
    assert run_spoken(transcriber.transcribe(quiet))[0] == ["SIT"]


def test_speech_in_moderate_noise_is_understood(speak, transcriber, tmp_path):
    clip = load_audio(speak("Stand up.", "en-us"))
    noise = np.random.default_rng(7).normal(0, 1, len(clip.samples)).astype(np.float32)
    noise *= np.sqrt(np.mean(clip.samples**2)) / np.sqrt(np.mean(noise**2)) / 10  # 20 dB SNR
    noisy = write_wav(tmp_path / "noisy.wav", clip.samples + noise)
    assert run_spoken(transcriber.transcribe(noisy))[0] == ["STAND"]


# --- audio with no command in it -> not understood -> [STOP], and the model never guesses ---------

def noise_cases(rate_hz: int = 16000, seconds: float = 4.0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(3)
    n = int(rate_hz * seconds)
    t = np.arange(n) / rate_hz
    brown = np.cumsum(rng.normal(size=n))
    brown -= np.linspace(brown[0], brown[-1], n)
    return {
        "white-loud": 0.3 * rng.normal(size=n),
        "white-soft": 0.03 * rng.normal(size=n),
        "brown": 0.3 * brown / np.max(np.abs(brown)),
        "mains-hum": 0.3 * np.sin(2 * np.pi * 50 * t),
        "tone-1k": 0.3 * np.sin(2 * np.pi * 1000 * t),
        "clicks": np.where(rng.random(n) < 0.001, 0.9, 0.0),
    }


@pytest.mark.parametrize("kind", list(noise_cases()))
def test_noise_is_not_understood_and_stops(wav, transcriber, kind):
    # With the command prompt, Whisper alone "hears" e.g. "Move forward." in a 1 kHz tone or in
    # clicks: the voice activity check is what keeps noise from moving the robot.
    transcript = transcriber.transcribe(wav(f"{kind}.wav", np.clip(noise_cases()[kind], -1, 1)))
    assert not transcript.understood
    assert run_spoken(transcript)[0] == ["STOP"]


@pytest.mark.parametrize("samples", [np.zeros(64000), np.full(64000, 1e-5)], ids=["digital-zero", "dither"])
def test_silence_is_not_understood_and_stops(wav, samples):
    fresh = Transcriber()
    transcript = fresh.transcribe(wav("silence.wav", samples.astype(np.float32)))
    assert transcript.problem.startswith("the audio is silent")
    assert run_spoken(transcript)[0] == ["STOP"]
    assert not fresh.loaded


def test_bad_files_raise_one_line_errors_before_the_model(tmp_path):
    fresh = Transcriber()
    empty = tmp_path / "empty.wav"
    empty.write_bytes(b"")
    for path, match in ((tmp_path / "missing.wav", "not found"), (empty, "empty")):
        with pytest.raises(TranscriptionError, match=match):
            fresh.transcribe(path)
    assert not fresh.loaded


def test_too_long_audio_is_refused(speak, sox, tmp_path):
    long = sox(speak("Stop.", "en-us"), tmp_path / "long.wav", "pad", "0", "31")
    fresh = Transcriber()
    with pytest.raises(TranscriptionError, match="limit 30 s"):
        fresh.transcribe(long)
    clip = load_audio(speak("Stop.", "en-us"))
    too_long = AudioClip(np.tile(clip.samples, 60), "tiled", 16000, 1)  # a clip built by hand
    assert too_long.duration_s > 30
    with pytest.raises(TranscriptionError, match="limit 30 s"):
        fresh.transcribe(too_long)
    assert not fresh.loaded
