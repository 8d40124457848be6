"""Listening end to end: espeak-ng speech with silences, streamed through the real Silero VAD and the
real tiny.en model, with the plan in its own thread. Time is a LockstepClock: the stream and the tick
loop advance together in virtual time, so nothing sleeps and the outcome does not depend on load.
One test runs the real command line in real time."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pupper_bt import KarelPupper, LockstepClock, MockBackend, Pipeline, RuleParser
from pupper_bt.audio import load_audio, write_wav
from pupper_bt.history import read_history
from pupper_bt.voice import ListenOptions, Listener, WavStreamSource
from tests.conftest import run_cli

pytestmark = pytest.mark.slow


@pytest.fixture
def stream(speak):
    """``stream("walk forward", 1.5, "stop")``: espeak-ng speech and seconds of silence, as samples,
    plus where each spoken part ends (sample index)."""

    def _stream(*parts, voice: str = "en-us"):
        pieces, ends, n = [np.zeros(8000, dtype=np.float32)], [], 8000
        for part in parts:
            if isinstance(part, str):
                samples = load_audio(speak(part, voice)).samples
            else:
                samples = np.zeros(int(part * 16000), dtype=np.float32)
            pieces.append(samples)
            n += len(samples)
            if isinstance(part, str):
                ends.append(n)
        return np.concatenate(pieces), ends

    return _stream


def listen(samples, transcriber, tmp_path, *, options=ListenOptions(), pipeline_class=Pipeline):
    clock = LockstepClock()
    lines: list[str] = []
    backend = MockBackend(clock=clock, echo=lines.append)
    robot = KarelPupper(backend=backend, clock=clock)
    history = tmp_path / "history.jsonl"
    pipeline = pipeline_class(parser=RuleParser(), robot=robot, transcriber=transcriber, history=history,
                              allow_unverified=options.allow_unverified)
    statuses: list[str] = []
    listener = Listener(source=WavStreamSource.from_samples(samples, clock=clock), pipeline=pipeline,
                        options=options, on_status=statuses.append)
    records = listener.run()
    logged = read_history(history) if history.exists() else []  # one per utterance (write-ahead)
    return records, logged, backend, statuses


def test_spoken_stop_preempts_a_four_step_walk(stream, transcriber, tmp_path):
    samples, ends = stream("walk forward four steps", 1.5, "stop", 1.0)
    records, logged, backend, statuses = listen(samples, transcriber, tmp_path)

    plan = next(r for r in records if r["commands"] == ["MOVE_FORWARD"] * 4)
    assert plan["status"] == "PREEMPTED"
    assert plan["voice"]["preempted_by"] == "voice" and plan["voice"]["stop_word"] == "stop"
    assert plan["events"][-1] == "stop" and plan["events"].count("move forward") < 4   # cut short
    assert backend.events[-1] == "stop"
    stop = next(r for r in records if r["status"] == "STOPPED")
    assert stop["commands"] == ["STOP"] and stop["voice"]["fast_path"] is True
    # one record per utterance, in the utterance log too, with timings
    assert len(records) == 2 and sorted(r["status"] for r in logged) == ["PREEMPTED", "STOPPED"]
    # espeak-ng ends its clips with ~0.25 s of silence: speech ended a little before the clip did
    assert ends[0] / 16000 - 0.5 <= plan["voice"]["speech_end_s"] <= ends[0] / 16000
    assert any(s.startswith("running MOVE_FORWARD 1/4") for s in statuses)
    assert any(s.startswith("stop: heard") for s in statuses)


@pytest.mark.parametrize("word", ["halt", "freeze", "Pupper stop"])
def test_other_stop_words_preempt_too(word, stream, transcriber, tmp_path):
    samples, _ = stream("turn left four times", 0.8, word, 1.0)
    records, _, backend, _ = listen(samples, transcriber, tmp_path)
    plan = records[0] if records[0]["commands"] else records[1]
    assert plan["status"] == "PREEMPTED", records
    assert backend.events.count("turn left") < 4


def test_other_speech_during_a_run_is_dropped_not_merged(stream, transcriber, tmp_path):
    samples, _ = stream("walk forward four steps", 0.6, "turn right", 6.0)
    records, logged, backend, statuses = listen(samples, transcriber, tmp_path)
    plan = next(r for r in records if r["commands"] and r["commands"][0] == "MOVE_FORWARD")
    assert plan["status"] == "SUCCESS" and plan["commands"] == ["MOVE_FORWARD"] * 4
    assert "turn right" not in backend.events                    # never merged, never queued
    ignored = [r for r in records if r["status"] == "IGNORED"]
    assert len(ignored) == 1 and "running" in ignored[0]["reason"]
    assert any(s.startswith("ignored") for s in statuses)
    assert len(logged) == 2


def test_with_a_wake_word_ordinary_speech_moves_nothing(stream, tmp_path):
    from pupper_bt.speech import Transcriber

    transcriber = Transcriber(prompt_prefix="Pupper,")
    paragraph = ("I walked to the market this morning and turned left at the bakery. "
                 "Then I sat down for a while, and later we moved the table forward a little.")
    samples, _ = stream(paragraph, 1.0, "turn left", 1.0, "Pupper, turn left", 2.0)
    records, _, backend, _ = listen(samples, transcriber, tmp_path, options=ListenOptions(wake_word="pupper"))
    # The paragraph is ignored (a stop word heard in it would only stop a still robot: harmless).
    assert all(r["status"] in ("IGNORED", "STOPPED") for r in records[:-1]), records
    assert any(r["status"] == "IGNORED" and "wake word" in r["reason"] for r in records)  # "turn left"
    assert records[-1]["commands"] == ["TURN_LEFT"] and records[-1]["status"] == "SUCCESS"
    assert backend.events == ("turn left",)                        # only the wake-word command moved


class _UnverifiedPipeline(Pipeline):
    """Every plan comes back as an unverified model plan (Turn.needs_confirmation), as if a
    language model had answered a request the grammar could not verify."""

    def plan_text(self, text, **kwargs):
        from dataclasses import replace

        turn = super().plan_text(text, **kwargs)
        return replace(turn, parser="ollama",
                       decision=replace(turn.decision, stage="ollama", verified=False))


def test_a_plan_that_needs_confirmation_is_refused_in_listen_mode(stream, transcriber, tmp_path, cli_flags):
    samples, _ = stream("turn left", 1.0)
    records, _, backend, statuses = listen(samples, transcriber, tmp_path, pipeline_class=_UnverifiedPipeline)
    assert records[0]["status"] == "REFUSED" and "--allow-unverified" in records[0]["reason"]
    assert "turn left" not in backend.events
    assert any("--allow-unverified" in s for s in statuses)
    records, _, backend, _ = listen(samples, transcriber, tmp_path, pipeline_class=_UnverifiedPipeline,
                                    options=ListenOptions(allow_unverified=True))
    assert backend.events == ("turn left",)


def test_ctrl_c_while_a_plan_runs_stops_the_robot_and_keeps_the_record(stream, transcriber, tmp_path):
    samples, _ = stream("walk forward four steps", 3.0)

    class InterruptedSource(WavStreamSource):
        def read(self):
            if self._next >= len(self._samples) - 16000 * 2:  # 1 s into the walk
                raise KeyboardInterrupt
            return super().read()

    clock = LockstepClock()
    backend = MockBackend(clock=clock, echo=None)
    robot = KarelPupper(backend=backend, clock=clock)
    history = tmp_path / "h.jsonl"
    pipeline = Pipeline(parser=RuleParser(), robot=robot, transcriber=transcriber, history=history)
    listener = Listener(source=InterruptedSource.from_samples(samples, clock=clock), pipeline=pipeline)
    with pytest.raises(KeyboardInterrupt):
        listener.run()
    assert backend.events[0] == "move forward" and backend.events[-1] == "stop"
    assert read_history(history)[-1]["status"] == "PREEMPTED"


def test_cli_listen_from_a_wav_in_real_time(stream, tmp_path):
    # In real time: an 8 s walk, and "stop" 5 s after the command, leave the full decode up to ~4.8 s
    # at load 8-10 (a stop heard while the command is still being decided cancels it, rightly).
    samples, _ = stream("walk forward eight steps", 5.0, "stop", 1.0)
    path = write_wav(tmp_path / "session.wav", samples)
    history = tmp_path / "h.jsonl"
    # --max-command-age 60: this test is about pre-emption; at load 8 a full decode may take 4-5 s.
    result = run_cli("--listen", "--audio-stream", str(path), "--parser", "rules", "--json",
                     "--history", str(history), "--max-command-age", "60", timeout=120)
    assert result.returncode == 0, result.stderr
    records = [json.loads(line) for line in result.stdout.splitlines()]
    plan = next(r for r in records if r["commands"] == ["MOVE_FORWARD"] * 8)
    assert plan["status"] == "PREEMPTED" and plan["voice"]["preempted_by"] == "voice"
    assert plan["events"][-1] == "stop"
    assert "[listen] listening" in result.stderr and "[listen] stop: heard" in result.stderr
    assert len(read_history(history)) == len(records) == 2


@pytest.mark.parametrize("args, says", [
    (["--text", "sit", "--audio-stream", "x.wav"], "only with --listen"),
    (["--listen", "--wake-word", "123"], "--wake-word needs a word"),
    (["--listen", "--dry-run"], "--dry-run does not combine"),
    (["--text", "sit", "--max-command-age", "3"], "--max-command-age works only with --listen"),
    (["--listen", "--max-command-age", "0"], "--max-command-age must be 0.5 to 120 seconds"),
    (["--listen", "--max-command-age", "nan"], "--max-command-age must be 0.5 to 120 seconds"),
])
def test_listen_flag_mistakes_are_one_line_errors(args, says, tmp_path):
    (tmp_path / "x.wav").write_bytes(b"RIFF")
    result = run_cli(*args, "--no-history", cwd=tmp_path)
    assert result.returncode == 2
    assert says in result.stderr and len(result.stderr.strip().splitlines()) == 1, result.stderr


def test_listen_on_a_file_that_is_not_audio_says_so_before_loading_a_model(tmp_path):
    bad = tmp_path / "notes.wav"
    bad.write_text("these are notes, not a recording")
    result = run_cli("--listen", "--audio-stream", str(bad), "--parser", "rules", "--no-history")
    assert result.returncode == 2
    errors = [l for l in result.stderr.splitlines() if l.startswith("error:")]
    assert len(errors) == 1 and "record again" in errors[0]
    assert "loading the speech model" not in result.stderr


def test_push_to_talk_only_what_is_said_between_two_presses_of_enter(stream, transcriber, tmp_path):
    samples, ends = stream("sit down", 1.0, "turn left", 1.0)
    presses = [ends[0] + 8000, ends[1] + 4000]      # after "sit down", and after "turn left"

    class Presses(WavStreamSource):
        def read(self):
            chunk = super().read()
            if presses and self._next >= presses[0]:
                presses.pop(0)
                listener.toggle()
            return chunk

    clock = LockstepClock()
    backend = MockBackend(clock=clock, echo=None)
    robot = KarelPupper(backend=backend, clock=clock)
    pipeline = Pipeline(parser=RuleParser(), robot=robot, transcriber=transcriber, history=False)
    listener = Listener(source=Presses.from_samples(samples, clock=clock), pipeline=pipeline,
                        options=ListenOptions(push_to_talk=True))
    records = listener.run()
    assert backend.events == ("turn left",)           # "sit down" came before Enter: not a command
    assert [r["commands"] for r in records] == [["TURN_LEFT"]]


def test_lab_voice_script_listens_to_a_streamed_wav(stream, tmp_path):
    import subprocess
    import sys

    from tests.conftest import ROOT, subprocess_env

    # In real time, as above (the lab script keeps the default --max-command-age: 5 s).
    samples, _ = stream("walk forward eight steps", 4.5, "stop", 1.0)
    path = write_wav(tmp_path / "session.wav", samples)
    result = subprocess.run([sys.executable, "run_voice_sim_pipeline.py", "--listen", "--audio-stream", str(path),
                             "--mode", "mock", "--parser", "rules"], cwd=ROOT / "llm_lab", env=subprocess_env(),
                            stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    robot = [line for line in result.stdout.splitlines() if line.startswith("[MOCK PUPPER]")]
    assert robot[0] == "[MOCK PUPPER] move forward" and robot[-1] == "[MOCK PUPPER] stop"
    assert robot.count("[MOCK PUPPER] move forward") < 8
    assert "[listen] stop: heard" in result.stderr


class SlowModel:
    """A language model that takes ``delays_s`` (virtual seconds, one per request) to answer, then
    answers as the rules would: the guard's two channels agree, so only its lateness matters."""

    name = "slow-model"

    def __init__(self, clock, *delays_s):
        self.clock, self.delays_s, self.asked = clock, list(delays_s), []
        self.rules = RuleParser()

    def respond(self, text):
        self.asked.append(text)
        delay_s = self.delays_s.pop(0) if self.delays_s else 0.0
        if delay_s:
            self.clock.sleep(delay_s)  # the decoder's thread follows the LockstepClock: no real wait
        return self.rules.respond(text)


def listen_with_model(samples, transcriber, tmp_path, *delays_s, options=ListenOptions()):
    clock = LockstepClock()
    backend = MockBackend(clock=clock, echo=None)
    model = SlowModel(clock, *delays_s)
    pipeline = Pipeline(parser=model, robot=KarelPupper(backend=backend, clock=clock), transcriber=transcriber,
                        history=tmp_path / "history.jsonl")
    statuses: list[str] = []
    listener = Listener(source=WavStreamSource.from_samples(samples, clock=clock), pipeline=pipeline,
                        options=options, on_status=statuses.append)
    records = listener.run()
    return records, backend, statuses, model, read_history(tmp_path / "history.jsonl")


def test_a_model_answering_after_the_max_command_age_moves_nothing(stream, transcriber, tmp_path, cli_flags):
    samples, _ = stream("turn left", 9.0)
    records, backend, statuses, model, logged = listen_with_model(
        samples, transcriber, tmp_path, 6.0, options=ListenOptions(max_command_age_s=4.0))
    assert model.asked == ["Turn left."]                     # it was asked, and answered at 6 s
    assert "turn left" not in backend.events                 # ... too late to move the robot
    assert [r["status"] for r in records] == ["STALE"]
    assert "--max-command-age 4 s" in records[0]["reason"] and "say it again" in records[0]["reason"]
    assert [r["status"] for r in logged] == ["STALE"]       # in the utterance log too
    assert sum(s.startswith("dropped") for s in statuses) == 1
    assert any(s.startswith("busy: deciding") for s in statuses)   # said while it was waiting


def test_a_model_answering_within_the_max_command_age_runs(stream, transcriber, tmp_path):
    samples, _ = stream("turn left", 6.0)
    records, backend, statuses, _, _ = listen_with_model(samples, transcriber, tmp_path, 2.0)
    assert backend.events == ("turn left",)
    assert records[0]["status"] == "SUCCESS" and 2.0 <= records[0]["voice"]["ready_after_s"] < 2.5
    assert any(s.startswith("busy: deciding") for s in statuses)


def test_a_stop_word_while_a_model_answers_stops_at_once_and_the_next_command_is_heard(
        stream, transcriber, tmp_path):
    samples, ends = stream("turn left", 1.0, "stop", 1.0, "sit down", 9.0)
    records, backend, statuses, model, _ = listen_with_model(samples, transcriber, tmp_path, 30.0)
    # The stop word did not wait for the model: backend.stop() right away, the late plan dropped.
    assert backend.events[0] == "stop" and "turn left" not in backend.events
    statuses_of = {r["status"] for r in records}
    assert "STOPPED" in statuses_of and "STALE" not in statuses_of
    cancelled = next(r for r in records if r["status"] == "IGNORED")
    assert "cancelled: the stop word 'stop'" in cancelled["reason"]
    # The listener was ready again at once: "sit down" was asked while the first request still ran,
    # and moved the robot within a second of being said (virtual time: not a timing claim).
    sit = next(r for r in records if r["commands"] == ["SIT"])
    assert sit["status"] == "SUCCESS" and sit["voice"]["started_after_s"] < 1.0
    assert model.asked == ["Turn left.", "Sit down."]
    assert backend.events[-1] == "sit"


def test_speech_while_the_last_command_is_decided_is_busy_not_silently_dropped(stream, transcriber, tmp_path):
    samples, _ = stream("turn left", 0.6, "sit down", 6.0)
    records, backend, statuses, model, logged = listen_with_model(samples, transcriber, tmp_path, 2.5)
    assert backend.events == ("turn left",)                  # the first command, and only it, ran
    busy = [r for r in records if r["status"] == "BUSY"]
    assert len(busy) == 1 and "still being decided" in busy[0]["reason"]
    assert any(s.startswith("busy: still deciding") for s in statuses)
    assert model.asked == ["Turn left."]
    assert sorted(r["status"] for r in logged) == ["BUSY", "SUCCESS"]
