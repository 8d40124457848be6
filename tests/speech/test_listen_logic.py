"""The listening mode's parts that need no speech model: endpointing, stop words, the wake word,
the lock-step clock and the streamed source. Synthetic voice-activity decisions, no sleeping."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from pupper_bt import FakeClock, LockstepClock
from pupper_bt.errors import TranscriptionError
from pupper_bt.voice import Endpointer, SpotRequest, SpeechStarted, Utterance, WavStreamSource
from pupper_bt.voice.listener import strip_wake_word
from pupper_bt.voice.spotter import Spot, stop_word_in

CHUNK = np.zeros(512, dtype=np.float32)
CHUNK_S = 512 / 16000


def feed(endpointer, probabilities):
    """Push one chunk per probability; the events with the chunk number that caused them."""
    out = []
    for i, p in enumerate(probabilities):
        out.extend((i, e) for e in endpointer.push(CHUNK + i, p))  # chunk value = its number
    return out


def test_utterance_ends_after_about_0_4_s_of_silence_and_keeps_its_preroll():
    events = feed(Endpointer(), [0.0] * 20 + [0.9] * 30 + [0.0] * 20)
    kinds = [(i, type(e).__name__) for i, e in events]
    assert kinds[0] == (20, "SpeechStarted")
    ended = [(i, e) for i, e in events if isinstance(e, Utterance)]
    assert len(ended) == 1
    i, utterance = ended[0]
    assert (i - 49) * CHUNK_S == pytest.approx(0.4, abs=CHUNK_S)  # 0.4 s after the last voiced chunk
    assert utterance.end == 50 * 512
    assert utterance.start == 20 * 512 - int(0.3 * 16000)      # 0.3 s of pre-roll before the speech
    assert utterance.samples[-1] > 49                           # a little trailing audio is kept


def test_short_pause_asks_for_a_stop_word_check_long_before_the_end():
    events = feed(Endpointer(), [0.9] * 15 + [0.0] * 15)
    spots = [(i, e) for i, e in events if isinstance(e, SpotRequest)]
    ended = [i for i, e in events if isinstance(e, Utterance)]
    assert spots and spots[0][0] < ended[0] - 8                # ~0.1 s after the speech, not 0.4 s
    assert spots[0][1].samples[0] == 0 and spots[0][1].end == (spots[0][0] + 1) * 512


def test_an_early_decode_is_asked_for_at_a_real_pause_not_between_words():
    from pupper_bt.voice import Pause

    # two words 0.1 s apart (a gap between words), then 0.25 s (a pause), then the end
    events = feed(Endpointer(), [0.9] * 10 + [0.0] * 3 + [0.9] * 10 + [0.0] * 8 + [0.9] * 5 + [0.0] * 20)
    pauses = [(i, e) for i, e in events if isinstance(e, Pause)]
    assert [i for i, _ in pauses] == [28, 41]      # 6 chunks (0.19 s) after the 2nd word, and after the last
    i, pause = pauses[0]
    assert pause.voiced_end == 23 * 512 and pause.samples[0] == 0   # the utterance so far
    assert any(isinstance(e, SpotRequest) and e.at_pause for n, e in events if n == 12)  # stop words: 0.1 s


def test_hysteresis_keeps_a_quiet_consonant_inside_the_word():
    events = feed(Endpointer(), [0.9] * 10 + [0.4] * 20 + [0.9] * 5 + [0.0] * 20)
    assert sum(isinstance(e, Utterance) for _, e in events) == 1


def test_a_click_is_not_an_utterance_and_long_speech_is_cut_and_checked():
    events = feed(Endpointer(), [0.0, 0.9, 0.0] + [0.0] * 20)
    assert not any(isinstance(e, Utterance) for _, e in events)
    events = feed(Endpointer(max_utterance_s=2.0), [0.9] * 100)
    cut = [e for _, e in events if isinstance(e, Utterance)]
    assert cut and cut[0].cut and cut[0].duration_s == pytest.approx(2.0, abs=CHUNK_S)
    # continuous talk still gets looked at for a stop word, about every 0.5 s
    assert sum(isinstance(e, SpotRequest) for _, e in events) >= 3


@pytest.mark.parametrize("text, word", [
    ("Stop.", "stop"), ("Pupper, stop!", "stop"), ("Halt", "halt"), ("Freeze freeze", "freeze"),
    ("wait a second", "wait"), ("Hold on.", "hold"), ("it stopped", "stop"),
    ("Turn left.", None), ("Walk forward four steps.", None), ("", None), ("stopwatch", None),
])
def test_stop_words_are_whole_words_anywhere(text, word):
    assert stop_word_in(text) == word


def test_the_stop_words_are_the_stop_commands_phrases_in_the_config(tmp_path):
    import json

    from pupper_bt.commands import DEFAULT_CONFIG_PATH, load_config
    from pupper_bt.voice.spotter import stop_phrases

    assert stop_phrases() == ("stop", *load_config().spec("STOP").phrases)   # not a list of its own
    data = json.loads(DEFAULT_CONFIG_PATH.read_text())
    data["commands"]["STOP"]["phrases"] = ["whoa there", "enough"]
    path = tmp_path / "commands_config.json"
    path.write_text(json.dumps(data))
    phrases = stop_phrases(load_config(path))
    assert phrases == ("stop", "whoa there", "enough")
    assert stop_word_in("Whoa!", phrases=phrases) == "whoa" and stop_word_in("Enough.", phrases=phrases) == "enough"
    assert stop_word_in("Wait.", phrases=phrases) is None   # no longer one of them


def test_first_sentence_drops_the_short_decodes_repetitions():
    spot = Spot(text="Stop. Stop. Stop. Stop", stop_word="stop", no_speech_prob=0.1, decode_s=0.05, window_s=1.0)
    assert spot.first_sentence == "Stop."


@pytest.mark.parametrize("text, rest", [
    ("Pupper, turn left and sit.", "turn left and sit."), ("pupper walk forward", "walk forward"),
    ("Popper, sit down.", "sit down."), ("Pupper.", ""),
    ("Turn left.", None), ("The puppy ran away.", None), ("", None),
])
def test_wake_word_must_come_first(text, rest):
    assert strip_wake_word(text, "pupper") == rest


def test_two_word_wake_phrase():
    assert strip_wake_word("Hey Pupper, sit.", "hey pupper") == "sit."
    assert strip_wake_word("Pupper, sit.", "hey pupper") is None


def test_lockstep_clock_follower_waits_for_the_driver_and_the_driver_for_the_follower():
    clock = LockstepClock()
    seen = []
    follower = clock.enlist()

    def run():
        with follower:
            for _ in range(3):
                clock.sleep(0.05)
                seen.append(round(clock.now(), 3))

    thread = threading.Thread(target=run)
    thread.start()
    for _ in range(6):
        clock.sleep(0.025)        # the driver: each step returns once the follower is blocked again
    thread.join(5)
    assert seen == [0.05, 0.1, 0.15]
    assert not thread.is_alive()


def test_lockstep_clock_wait_wakes_on_the_event_at_the_next_step():
    clock = LockstepClock()
    event = threading.Event()
    result = []
    follower = clock.enlist()

    def run():
        with follower:
            result.append((clock.wait(event, 10.0), clock.now()))

    thread = threading.Thread(target=run)
    thread.start()
    clock.sleep(0.1)
    event.set()
    clock.sleep(0.1)
    thread.join(5)
    assert result == [(True, pytest.approx(0.2))]


def test_streamed_file_releases_each_chunk_when_it_has_been_spoken(wav):
    clock = FakeClock(start=100.0)
    samples = np.linspace(-0.5, 0.5, 16000, dtype=np.float32)
    source = WavStreamSource(wav("one_second.wav", samples), clock=clock, tail_s=0.0)
    source.start()
    chunks = []
    while (chunk := source.read()) is not None:
        chunks.append(chunk)
        assert clock.now() == pytest.approx(100.0 + len(chunks) * CHUNK_S)
    assert len(chunks) == 32 and all(len(c) == 512 for c in chunks)   # padded up to whole chunks
    assert source.time_of(16000) == pytest.approx(101.0)


def test_streamed_file_problems_are_one_line(tmp_path):
    empty = tmp_path / "empty.wav"
    empty.write_bytes(b"")
    text = tmp_path / "notes.wav"
    text.write_text("not audio at all, just words")
    for path in (tmp_path / "missing.wav", empty, text):
        with pytest.raises(TranscriptionError) as err:
            WavStreamSource(path, clock=FakeClock()).load()
        assert "\n" not in str(err.value) and ":" in str(err.value)


def test_long_recordings_can_be_streamed(wav):
    # load_audio refuses over 30 s (one command); a listening session may be much longer.
    source = WavStreamSource(wav("long.wav", np.zeros(16000 * 45, dtype=np.float32)), clock=FakeClock()).load()
    assert source.duration_s == pytest.approx(45.0)


class _FakeSoundDevice:
    """Stands in for the sound card (the one thing a test machine lacks); the stream is driven by hand."""

    class PortAudioError(Exception):
        pass

    def __init__(self, *, rate_ok: bool = True, present: bool = True):
        self.rate_ok, self.present, self.streams = rate_ok, present, []

    def query_devices(self, device, kind):
        if not self.present:
            raise self.PortAudioError("no default input device")
        return {"name": "fake mic", "default_samplerate": 48000.0}

    def check_input_settings(self, **settings):
        if not self.rate_ok and settings["samplerate"] != 48000:
            raise self.PortAudioError("invalid sample rate")

    def InputStream(self, **options):  # noqa: N802 (sounddevice's name)
        fake = self

        class Stream:
            def __init__(self):
                self.options, self.started, self.closed = options, False, False
                fake.streams.append(self)

            def start(self):
                self.started = True

            def stop(self):
                self.started = False

            def close(self):
                self.closed = True

        return Stream()


def test_microphone_chunks_arrive_from_the_device_callback_and_are_resampled():
    from pupper_bt.voice import MicrophoneSource

    sd = _FakeSoundDevice(rate_ok=False)
    mic = MicrophoneSource(clock=FakeClock(), sounddevice_module=sd)
    mic.start()
    stream = sd.streams[0]
    assert stream.started and stream.options["samplerate"] == 48000 and stream.options["channels"] == 1
    callback = stream.options["callback"]
    for _ in range(4):  # 4 device blocks of 1536 frames at 48 kHz = 4 chunks of 512 at 16 kHz
        callback(np.full((1536, 1), 0.25, dtype=np.float32), 1536, None, None)
    chunks = [mic.read() for _ in range(3)]
    assert all(len(c) == 512 for c in chunks) and float(np.median(chunks[1])) == pytest.approx(0.25, abs=0.01)
    mic.close()
    assert stream.closed and mic.read() is None


def test_no_microphone_is_a_one_line_error_that_suggests_a_recording():
    from pupper_bt.voice import MicrophoneSource

    with pytest.raises(TranscriptionError, match="--audio-stream FILE.wav") as err:
        MicrophoneSource(clock=FakeClock(), sounddevice_module=_FakeSoundDevice(present=False)).start()
    assert "\n" not in str(err.value)


def test_the_decoder_keeps_one_waiting_job_and_abandoned_work_never_comes_back():
    from types import SimpleNamespace

    from pupper_bt.speech import Transcript
    from pupper_bt.voice.decoder import Decoder

    clock = LockstepClock()
    heard = []

    class SlowTranscriber:  # each transcription takes 1 s of virtual time
        def transcribe(self, clip, *, speech_s=None):
            heard.append(clip.source)
            clock.sleep(1.0)
            return Transcript(text=clip.source, language="en", duration_s=1.0, confidence=0.9, no_speech_prob=0.0)

    pipeline = SimpleNamespace(robot=SimpleNamespace(clock=clock), transcriber=SlowTranscriber())
    decoder = Decoder(pipeline=pipeline, planner=lambda transcript: f"plan for {transcript.text}")
    decoder.start()
    audio = np.zeros(1600, dtype=np.float32)
    decoder.submit("A", audio, 16000)                 # starts at once
    clock.sleep(0.1)
    decoder.submit("B", audio, 32000)                 # waits ...
    decoder.submit("C", audio, 48000)                 # ... and is replaced: only the latest is wanted
    clock.sleep(0.4)
    assert decoder.submitted("A") and decoder.submitted("C") and not decoder.submitted("B")
    decoder.abandon()                                 # a stop word: drop everything, A included
    decoder.submit("D", audio, 64000, final=True)     # a fresh worker takes it now, not after A
    results = []
    for _ in range(40):
        clock.sleep(0.1)
        results += decoder.poll()
    decoder.close()
    assert heard == ["speech at 1.0 s", "speech at 4.0 s"]          # B and C were never decoded
    assert [(kind, key, value) for kind, key, value, _, _ in results] == [("turn", "D", "plan for speech at 4.0 s")]
    kind, key, value, transcribe_s, ready_at = results[0]
    assert transcribe_s == pytest.approx(1.0) and ready_at == pytest.approx(1.5, abs=0.11)  # A's 1 s did not delay it
    assert decoder.idle and not decoder.stalled
