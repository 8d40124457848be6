"""The listening loop: audio in, utterances out, plans run, a spoken "stop" pre-empts them.

    source -> StreamingVad -> Endpointer --pause--> StopWordSpotter --"stop"--> robot.request_stop()
                                         --end---> Transcriber -> Pipeline.plan_text -> PlanRunner

Everything on this thread is audio work; the plan runs in :class:`~.runner.PlanRunner`'s thread.

Each utterance gets exactly one record in the utterance log:

- a stop word in it while a plan runs or is being decided (the spotter hears it about 0.1 s after
  the word ends; no parser, no language model): the plan is pre-empted (PREEMPTED, with
  ``voice.preempted_by``) or never starts, the robot is told to stop, and the stop's own record is
  STOPPED. With or without the wake word. When nothing runs or is pending, "stop" is a command;
- other speech while a plan runs is IGNORED, while the last command is still being decided BUSY:
  never merged, never queued to surprise the person later;
- with a wake word, speech that does not start with it is IGNORED;
- otherwise it is transcribed and planned on the decoder's thread, by the same guard, parser and
  ``sanitize_commands()`` as typed text (a model may take seconds; stop words stay live). An
  unverified model plan that moves the robot is refused unless ``allow_unverified``;
- a command whose plan is not ready within ``max_command_age_s`` of the end of its utterance is
  STALE and dropped, and the request still running is abandoned, so the next command is heard at once.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace
from typing import Any, Callable

import numpy as np

from ..errors import BackendError, TranscriptionError
from ..hints import flag_hint
from ..history import append_record, utterance_record
from .decoder import Decoder
from .options import MAX_COMMAND_AGE_S, ListenOptions
from .endpoint import Endpointer, Pause, SpotRequest, Utterance
from .runner import PlanRunner
from .source import AudioSource
from .spotter import Spot, StopWordSpotter, stop_phrases
from .talk import PushToTalk
from .vad import StreamingVad
from .heard import Planned, Skip, plan_transcript, strip_wake_word

__all__ = ["Listener", "ListenOptions", "strip_wake_word", "MAX_COMMAND_AGE_S"]

log = logging.getLogger("pupper_bt")

@dataclass
class _Segment:
    """Book-keeping for the utterance being heard."""

    start: int
    spot: Spot | None = None
    stop: Spot | None = None
    stop_end: int = 0
    stopped_plan: bool = False
    extras: dict = field(default_factory=dict)


class Listener:
    """Listen on ``source`` until it ends (or Ctrl+C), running what is said through ``pipeline``.

    ``on_status(line)`` receives the status line's states (listening, heard "...", running
    TURN_LEFT 1/2, stopped, ...). ``records`` holds every utterance record written, in order.
    """

    def __init__(
        self,
        *,
        source: AudioSource,
        pipeline: Any,
        options: ListenOptions = ListenOptions(),
        spotter: StopWordSpotter | None = None,
        vad: StreamingVad | None = None,
        endpointer: Endpointer | None = None,
        on_status: Callable[[str], None] | None = None,
        on_record: Callable[[dict], None] | None = None,
    ) -> None:
        if pipeline.transcriber is None:
            raise ValueError("listening needs a pipeline with a transcriber")
        self.source = source
        self.pipeline = pipeline
        self.options = options
        self.clock = pipeline.robot.clock
        self.spotter = spotter if spotter is not None else StopWordSpotter(  # own model: never queued
            transcriber=pipeline.transcriber, clock=self.clock, phrases=stop_phrases(pipeline.robot.config), own_model=True)
        self.vad = vad if vad is not None else StreamingVad()
        self.endpointer = endpointer if endpointer is not None else Endpointer()
        self.runner = PlanRunner(pipeline=pipeline)
        self._on_status, self._on_record = on_status, on_record
        self.records: list[dict] = []
        self._segment: _Segment | None = None
        self._last_status = ""
        self._last_progress: tuple | None = None
        self._talk = PushToTalk(sample_rate_hz=source.sample_rate_hz)
        self._plan_info: dict | None = None
        self.decoder = Decoder(pipeline=pipeline, planner=self._plan)
        self._transcripts: dict = {}          # (start, voiced_end) -> (transcript, transcribe_s): early decodes
        self._pending: tuple | None = None    # (key, utterance, timing): waiting for its plan
        self._noted: Any = None               # the pending key the status line called busy

    # -- the loop ------------------------------------------------------------------------------
    def load(self) -> "Listener":
        """Load the models now (a second or so), so the first utterance is answered promptly."""
        self.vad.load()
        self.pipeline.transcriber.load()
        self.spotter.load()
        # The first decode of each kind is several times slower (allocation, caches): pay it now,
        # on a second of faint noise, not on the person's first "stop".
        noise = (np.random.default_rng(0).standard_normal(16000) * 0.003).astype(np.float32)
        self.spotter.spot(noise)
        warm = getattr(self.pipeline.transcriber, "warm_up", None)
        if callable(warm):
            warm()
        return self

    def run(self) -> list[dict]:
        """Listen until the source ends; returns the records. Ctrl+C stops the robot, then propagates."""
        self.load()
        self.decoder.start()
        self.source.start()
        self._status("listening" + (" (press Enter to talk)" if self.options.push_to_talk else ""))
        try:
            while True:
                chunk = self.source.read()
                if chunk is None:
                    break
                self._on_chunk(chunk)
            while self._pending is not None or not self.decoder.idle:  # the last decode
                self.clock.sleep(self.source.chunk_frames / self.source.sample_rate_hz)
                self._after_chunk()
            while self.runner.running or self.runner.result is not None:  # let the plan finish, stoppable
                self.runner.keep_stopping()
                self.clock.sleep(self.source.chunk_frames / self.source.sample_rate_hz)
                self._after_chunk()
        except BaseException:
            if self.runner.running:
                self.runner.request_stop()
                while self.runner.running:  # the executive stops the robot, then logs the record
                    self.runner.keep_stopping()
                    # On the clock (not a bare join): a LockstepClock's follower wakes only when time moves.
                    self.clock.sleep(self.source.chunk_frames / self.source.sample_rate_hz)
            raise
        finally:
            self.decoder.close()
            self.source.close()
        return self.records

    def toggle(self) -> None:
        """Push-to-talk: Enter pressed (safe from another thread)."""
        self._talk.press()

    # -- per chunk -----------------------------------------------------------------------------
    def _on_chunk(self, chunk: np.ndarray) -> None:
        position = self.endpointer.position
        if self.options.push_to_talk:
            self._push_to_talk(chunk, position)
        probability = self.vad.probability(chunk)
        for event in self.endpointer.push(chunk, probability):
            name = type(event).__name__
            if name == "SpeechStarted":
                self._segment = _Segment(event.start)
            elif isinstance(event, SpotRequest):
                self._spot(event)
            elif isinstance(event, Pause):
                self._decode_early(event)
            elif isinstance(event, Utterance):
                self._utterance(event)
            else:  # too short to be a word
                self._segment = None
        self.runner.keep_stopping()
        self._after_chunk()

    def _after_chunk(self) -> None:
        progress = self.runner.progress()
        if progress is not None and progress != self._last_progress:
            self._status("running {} {}/{}".format(*progress))
        self._last_progress = progress
        if self.runner.result is not None:
            result, self.runner.result = self.runner.result, None
            self._finished(result)
        self._collect()
        if self._pending is None:
            return
        key, utterance, timing = self._pending
        age_s = self.clock.now() - self.source.time_of(utterance.end)
        if age_s > self.options.max_command_age_s:
            self._pending = None
            self.decoder.abandon()  # a model still thinking about it must not hold up the next command
            self._stale(utterance, timing, age_s, None)
        elif age_s >= self.options.busy_note_after_s and self._noted != key:
            self._noted = key
            self._status(f'busy: deciding the last command ({age_s:.1f} s); say "stop" to cancel it')

    def _collect(self) -> None:
        """Take the decoder's finished work: keep early transcripts, act on the pending command."""
        for kind, key, value, transcribe_s, ready_at in self.decoder.poll():
            pending = self._pending
            if pending is None or key != pending[0]:
                if kind == "transcript":
                    self._transcripts = {key: (value, transcribe_s)}  # only the latest can be wanted
                continue
            timing = pending[2]
            if transcribe_s:
                timing["transcribe_s"] = round(transcribe_s, 3)
            if kind == "transcript":  # it became final while being transcribed: plan it now
                self.decoder.submit_plan(key, value)
                continue
            self._pending = None
            if isinstance(value, BaseException):
                raise value
            self._act(value, pending[1], timing, ready_at)

    def _push_to_talk(self, chunk: np.ndarray, position: int) -> None:
        for event in self._talk.feed(chunk, position):
            if isinstance(event, Utterance):
                self._command(event, _Segment(event.start))
            else:
                self._status("talking (press Enter when done)")

    # -- stop words ----------------------------------------------------------------------------
    def _spot(self, request: SpotRequest, *, full_window: bool = False) -> None:
        segment = self._segment or _Segment(request.utterance_start)
        self._segment = segment
        if not self._busy or segment.stop is not None:
            # Nothing to pre-empt: the utterance takes the command path (a spoken "stop" becomes a
            # STOP plan there), and the CPU goes to its decode. The short decode, prompted with stop
            # words, hears "Wait." in a lone "Pupper," far too readily to let it claim a command.
            return
        try:
            spot = self.spotter.spot(request.samples, full_window=full_window)
        except TranscriptionError as exc:
            # Cannot check for a stop word: stopping is the safe answer (a false stop is harmless).
            log.warning("%s", exc)
            spot = Spot(text="", stop_word="stop", no_speech_prob=0.0, decode_s=0.0,
                        window_s=len(request.samples) / 16000)
        segment.spot = spot
        if spot.stop_word is None:
            return
        segment.stop, segment.stop_end = spot, request.end
        heard_at = self.clock.now()
        if self._pending is not None:  # a command still being decided never starts after a stop
            _, pending, timing = self._pending
            self._pending = None
            self.decoder.abandon()  # and the model still answering it does not delay the next one
            self._record(text="", commands=[], status="IGNORED", voice=timing,
                         reason=f"cancelled: the stop word {spot.stop_word!r} came before it could start")
        info = self._plan_info if self._plan_info is not None else {}
        # Filled in before the stop request, so the plan's record (written when the executive
        # returns) says who stopped it.
        info["preempted_by"] = "voice"
        info["stop_word"] = spot.stop_word
        info["stop_heard"] = spot.first_sentence
        # The request comes pause_s after the speech ended.
        end_s = self.source.time_of(max(request.start, self.endpointer.last_voiced_end))
        info["stop_spotted_after_s"] = round(heard_at - end_s, 3)
        if self.runner.running:
            self.runner.request_stop()
            segment.stopped_plan = True
        else:
            self._stop_robot()  # nothing moves yet; a stop is always safe, and says it was heard
        self._status(f'stop: heard "{spot.first_sentence}", stopping the robot')
        segment.extras["stop_spotted_at_s"] = round(heard_at - self.source.time_of(0), 3)

    def _decode_early(self, pause: Pause) -> None:
        """At a pause, when idle, start transcribing the utterance so far: if the person has in
        fact finished, the transcript is ready about when the utterance ends, which saves most of
        the endpointing wait. If they go on, it is replaced. Only transcribed: a model is asked
        once the utterance is over, not about half of it. Never queued behind another decode."""
        if self._busy or self.options.push_to_talk or not self.decoder.idle:
            return
        self.decoder.submit((pause.start, pause.voiced_end), pause.samples, pause.start, speech_s=pause.speech_s)

    def _stop_robot(self) -> None:
        try:
            self.pipeline.robot.backend.stop()
        except BackendError as exc:  # nothing was moving; the next plan starts from a stop anyway
            log.warning("stop word heard, but the robot's stop failed: %s", exc)

    @property
    def _busy(self) -> bool:
        """A plan runs, or a command is being decoded to run: new speech is dropped."""
        return self.runner.running or self._pending is not None

    # -- whole utterances ----------------------------------------------------------------------
    def _utterance(self, utterance: Utterance) -> None:
        segment = self._segment or _Segment(utterance.start)
        self._segment = None
        timing = self._timing(utterance)
        if segment.stop is not None:
            spot = segment.stop
            self._record(text=spot.text, commands=["STOP"], status="STOPPED",
                         reason=f"stop word {spot.stop_word!r}" + (" pre-empted the running plan"
                                                                    if segment.stopped_plan else ""),
                         voice={**timing, **segment.extras, "stop_word": spot.stop_word,
                                "fast_path": True, "decode_s": round(spot.decode_s, 3)})
            if not self.runner.running:
                self._status("stopped; listening")
            return
        if self.options.push_to_talk:
            return  # in push-to-talk mode only Enter makes utterances (stop words always count)
        if self._busy:
            # A second, full-window look before dropping it: the short decode misses some stops.
            request = SpotRequest(utterance.samples, utterance.start, utterance.end, utterance.start)
            self._spot(request, full_window=True)
            if segment.stop is not None:
                self._segment = segment
                return self._utterance(utterance)
            return self._drop_busy(segment.spot.first_sentence if segment.spot is not None else "", timing)
        self._command(utterance, segment, timing)

    def _drop_busy(self, heard: str, timing: dict) -> None:
        """Speech while a plan runs (IGNORED) or while the last command is being decided (BUSY)."""
        if self._pending is None:
            self._record(text=heard, commands=[], status="IGNORED", voice=timing,
                         reason='spoken while a plan was running: say "stop" first, then the new command')
            return self._status(f'ignored "{heard}" (busy: say "stop" first)')
        age_s = self.clock.now() - self.source.time_of(self._pending[1].end)
        self._record(text=heard, commands=[], status="BUSY", voice=timing, reason=(
            f'spoken while the last command was still being decided ({age_s:.1f} s): say it again once that '
            'one has run, or say "stop"'))
        what = '"' + heard + '"' if heard else "this one"
        self._status(f"busy: still deciding the last command; say {what} again in a moment")

    def _command(self, utterance: Utterance, segment: _Segment, timing: dict | None = None) -> None:
        timing = timing if timing is not None else self._timing(utterance)
        if self._busy:  # push-to-talk comes here directly
            return self._drop_busy("", timing)
        key = (utterance.start, utterance.end)
        if self.decoder.finalize(key):
            timing["decoded_early"] = True  # the pause's decode is running: it goes on to plan
        else:
            self._collect()  # its transcript may have just come back
            early = self._transcripts.pop(key, None)
            if early is not None:
                timing["decoded_early"] = True  # at the pause, and nothing was said since
                timing["transcribe_s"] = round(early[1], 3)
                self.decoder.submit_plan(key, early[0])
            else:
                self.decoder.abandon()  # an early decode of an earlier part of it: not wanted now
                # The endpointer's voice activity stands for the speech check; push-to-talk measured none.
                measured = None if self.options.push_to_talk else utterance.speech_s
                self.decoder.submit(key, utterance.samples, utterance.start, final=True, speech_s=measured)
        self._transcripts = {}
        self._pending = (key, utterance, timing)
        self._after_chunk()

    def _plan(self, transcript: Any) -> Skip | Planned:
        """On the decoder's thread: the parser may be a model taking seconds; stop words stay live."""
        return plan_transcript(transcript, pipeline=self.pipeline, wake_word=self.options.wake_word,
                               similarity=self.options.wake_similarity,
                               allow_unverified=self.options.allow_unverified)

    def _act(self, result: Skip | Planned, utterance: Utterance, timing: dict, ready_at: float) -> None:
        """A command's plan is ready: too old, refused, or run."""
        if isinstance(result, Skip):
            self._record(text=result.text, commands=[], status="IGNORED", voice=timing,
                         transcript=result.transcript, reason=result.reason)
            self._status(result.line)
            return
        turn = result.turn
        timing["plan_s"] = round(result.plan_s, 3)
        age_s = ready_at - self.source.time_of(utterance.end)
        timing["ready_after_s"] = round(age_s, 3)
        if age_s > self.options.max_command_age_s:
            return self._stale(utterance, timing, age_s, turn)
        heard = turn.transcript.text if turn.transcript is not None else (turn.text or "")
        if result.note:
            self._status(result.note)
        self._status(f'heard "{heard}" -> {", ".join(turn.plan.names)}'
                     + (f" (refused: {turn.plan.reason})" if turn.plan.refused else ""))
        info = {**timing}
        self._plan_info = info
        turn = replace(turn, extra={**turn.extra, "voice": info})
        root = self.pipeline.tree(turn)
        info["started_after_s"] = round(self.clock.now() - self.source.time_of(utterance.end), 3)
        self.runner.start(turn, root)

    def _stale(self, utterance: Utterance, timing: dict, age_s: float, turn: Any) -> None:
        """Drop a command too old to act on, with a record and a status line saying so."""
        limit, t = self.options.max_command_age_s, None if turn is None else turn.transcript
        heard = t.text if t is not None else (turn.text or "") if turn is not None else ""
        if turn is not None:
            timing["stale_plan"] = turn.plan.names
        self._record(text=heard, commands=[], status="STALE", voice=timing, transcript=t, reason=(
            f"stale: its plan was not ready {age_s:.1f} s after it was said ("
            + flag_hint("--max-command-age", f"--max-command-age {limit:g} s",
                        f"the maximum command age is {limit:g} s") + "): say it again"))
        what = '"' + heard + '"' if heard else "the last command"
        self._status(f"dropped {what}: not decided within {limit:g} s; say it again")

    def _finished(self, turn: Any) -> None:
        self._keep(turn.record())
        self._plan_info = None
        said = {"PREEMPTED": "stopped by voice", "SUCCESS": "done"}.get(turn.status, (turn.status or "ended").lower())
        self._status(f"{said}; listening")

    # -- records -------------------------------------------------------------------------------
    def _timing(self, utterance: Utterance) -> dict:
        now = self.clock.now()
        return {"speech_start_s": round(utterance.start / 16000, 3), "speech_end_s": round(utterance.end / 16000, 3),
                "endpointed_after_s": round(now - self.source.time_of(utterance.end), 3),
                "heard_at_s": round(now - self.source.time_of(0), 3), "cut": utterance.cut}

    def _record(self, *, text: str, commands: list[str], status: str, reason: str,
                voice: dict, transcript: Any = None) -> None:
        record = utterance_record(input="voice", text=text, transcript=transcript,
                                  commands=commands, status=status, reason=reason, voice=voice)
        self._keep(record)
        history = self.pipeline.history
        if history is not False:
            append_record(record, None if history in (None, True) else history)

    def _keep(self, record: dict) -> None:
        self.records.append(record)
        if self._on_record is not None:
            self._on_record(record)

    def _status(self, line: str) -> None:
        if line == self._last_status:
            return
        self._last_status = line
        log.info("listen: %s", line)
        if self._on_status is not None:
            self._on_status(line)
