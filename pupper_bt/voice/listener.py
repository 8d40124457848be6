"""The listening loop: audio in, utterances out, plans run, a spoken "stop" pre-empts them.

    source -> StreamingVad -> Endpointer --pause--> StopWordSpotter --"stop"--> robot.request_stop()
                                         --end---> Transcriber -> Pipeline.plan_text -> PlanRunner

Everything on this thread is audio work; the plan runs in :class:`~.runner.PlanRunner`'s thread.

What happens to an utterance (each one gets exactly one record in the utterance log):

- a stop word anywhere in it while a plan runs or is about to (heard by the spotter about 0.1 s
  after the word ends, with no parser and no language model): the plan is pre-empted (or never
  starts); the plan's record says PREEMPTED with ``voice.preempted_by``; the stop utterance's own
  record has status STOPPED. This works with or without the wake word. When nothing runs there is
  nothing to pre-empt: "stop" takes the command path and becomes a STOP plan;
- other speech while a plan runs is **dropped** (status IGNORED, shown on the status line): it is
  never merged into the running plan, and never queued to surprise the person later;
- with a wake word, speech that does not start with it is IGNORED;
- otherwise it is transcribed in full and goes through the same guard, parser and
  ``sanitize_commands()`` as typed text. A plan that needs confirmation (an unverified model plan
  that moves the robot) is refused unless ``allow_unverified``: nobody is asked in listen mode.
"""

from __future__ import annotations

import difflib
import logging
import re
import threading
from dataclasses import dataclass, field, replace
from typing import Any, Callable

import numpy as np

from ..errors import TranscriptionError
from ..history import append_record
from ..sanitize import Plan
from .decoder import Decoder
from .endpoint import Endpointer, SpotRequest, Utterance
from .runner import PlanRunner
from .source import AudioSource
from .spotter import Spot, StopWordSpotter, words_of
from .vad import StreamingVad

__all__ = ["Listener", "ListenOptions", "strip_wake_word"]

log = logging.getLogger("pupper_bt")


@dataclass(frozen=True)
class ListenOptions:
    """``wake_word``: utterances must start with it (stop words excepted); ``push_to_talk``: an
    utterance is what is said between two presses of Enter (``toggle()``); ``allow_unverified``:
    run plans that need confirmation instead of refusing them."""

    wake_word: str | None = None
    push_to_talk: bool = False
    allow_unverified: bool = False
    wake_similarity: float = 0.8


def strip_wake_word(text: str, wake_word: str, *, similarity: float = 0.8) -> str | None:
    """``text`` after its leading wake word ("Pupper, turn left" -> "turn left"), or None if it
    does not start with it. A near miss of the recogniser ("Popper") counts (``similarity``, 0..1):
    what follows must still be a complete command, so this can only ever make speech *ignored*."""
    wake = words_of(wake_word)
    said = words_of(text)
    if not wake or len(said) < len(wake):
        return None
    head = " ".join(said[: len(wake)])
    if head != " ".join(wake) and difflib.SequenceMatcher(None, head, " ".join(wake)).ratio() < similarity:
        return None
    # Drop the same number of words from the original text, keeping its punctuation for the parser.
    rest = text
    for _ in wake:
        match = re.search(r"[A-Za-z]+(?:'[A-Za-z]+)?", rest)
        rest = rest[match.end():] if match else ""
    return rest.lstrip(" ,.!?;:-")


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
        self.spotter = spotter if spotter is not None else StopWordSpotter(
            transcriber=pipeline.transcriber, clock=self.clock)
        self.vad = vad if vad is not None else StreamingVad()
        self.endpointer = endpointer if endpointer is not None else Endpointer()
        self.runner = PlanRunner(pipeline=pipeline)
        self._on_status = on_status
        self._on_record = on_record
        self.records: list[dict] = []
        self._segment: _Segment | None = None
        self._last_status = ""
        self._last_progress: tuple | None = None
        self._ptt_lock = threading.Lock()
        self._ptt_pressed = 0
        self._ptt_talking = False
        self._ptt_audio: list[np.ndarray] = []
        self._ptt_start = 0
        self._plan_info: dict | None = None
        self.decoder = Decoder(pipeline=pipeline)
        self._decoded: dict = {}              # (start, voiced_end) -> (turn, decode_s)
        self._pending: tuple | None = None    # (key, utterance, timing): waiting for its decode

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
            while self.runner.running:  # the stream ended: let the plan finish, still stoppable
                self.runner.keep_stopping()
                self.clock.sleep(self.source.chunk_frames / self.source.sample_rate_hz)
                self._after_chunk()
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
        with self._ptt_lock:
            self._ptt_pressed += 1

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
            elif isinstance(event, Utterance):
                self._utterance(event)
            else:  # too short to be a word
                self._segment = None
        self.runner.keep_stopping()
        self._after_chunk()

    def _after_chunk(self) -> None:
        progress = self.runner.progress()
        if progress is not None and progress != self._last_progress:
            command, number, total = progress
            self._status(f"running {command} {number}/{total}")
        self._last_progress = progress
        if self.runner.result is not None:
            result, self.runner.result = self.runner.result, None
            self._finished(result)
        for key, turn, decode_s in self.decoder.poll():
            self._decoded = {key: (turn, decode_s)}  # only the latest decode can still be wanted
        if self._pending is not None and self._pending[0] in self._decoded:
            key, utterance, timing = self._pending
            self._pending = None
            turn, decode_s = self._decoded.pop(key)
            timing["transcribe_s"] = round(decode_s, 3)
            if isinstance(turn, BaseException):
                raise turn
            self._act(turn, utterance, timing)

    def _push_to_talk(self, chunk: np.ndarray, position: int) -> None:
        with self._ptt_lock:
            presses, self._ptt_pressed = self._ptt_pressed, 0
        for _ in range(presses):
            if not self._ptt_talking:
                self._ptt_talking, self._ptt_audio, self._ptt_start = True, [], position
                self._status("talking (press Enter when done)")
            else:
                self._ptt_talking = False
                samples = np.concatenate(self._ptt_audio) if self._ptt_audio else np.zeros(0, np.float32)
                end = self._ptt_start + len(samples)
                self._command(Utterance(samples, self._ptt_start, end, len(samples) / 16000.0), _Segment(self._ptt_start))
        if self._ptt_talking:
            self._ptt_audio.append(chunk)

    # -- stop words ----------------------------------------------------------------------------
    def _spot(self, request: SpotRequest, *, full_window: bool = False) -> None:
        segment = self._segment or _Segment(request.utterance_start)
        self._segment = segment
        try:
            spot = self.spotter.spot(request.samples, full_window=full_window)
        except TranscriptionError as exc:
            # Cannot check for a stop word: stopping is the safe answer (a false stop is harmless).
            log.warning("%s", exc)
            spot = Spot(text="", stop_word="stop", no_speech_prob=0.0, decode_s=0.0,
                        window_s=len(request.samples) / 16000)
        segment.spot = spot
        if not self._busy:
            # Nothing to pre-empt: the utterance takes the command path (a spoken "stop" becomes a
            # STOP plan there). The short decode, prompted with stop words, hears "Wait." in a lone
            # "Pupper," far too readily to let it claim a command when nothing is running.
            if request.at_pause and request.utterance is not None:
                self._decode_early(request)
            return
        if spot.stop_word is None or segment.stop is not None:
            return
        segment.stop, segment.stop_end = spot, request.end
        heard_at = self.clock.now()
        if self._pending is not None:  # a command still being decoded never starts after a stop
            _, pending, timing = self._pending
            self._pending = None
            self._record(text="", commands=[], status="IGNORED", voice=timing,
                         reason=f"cancelled: the stop word {spot.stop_word!r} came before it could start")
        info = self._plan_info if self._plan_info is not None else {}
        # Filled in before the stop request, so the plan's record (written when the executive
        # returns) says who stopped it.
        info["preempted_by"] = "voice"
        info["stop_word"] = spot.stop_word
        info["stop_heard"] = spot.first_sentence
        info["stop_spotted_after_s"] = round(heard_at - self._speech_end_time(request), 3)
        if self.runner.running:
            self.runner.request_stop()
            segment.stopped_plan = True
        self._status(f'stop: heard "{spot.first_sentence}", stopping the robot')
        segment.extras["stop_spotted_at_s"] = round(heard_at - self.source.time_of(0), 3)

    def _decode_early(self, request: SpotRequest) -> None:
        """At a pause, when idle, start transcribing the utterance so far: if the person has in
        fact finished (no more speech within end_silence_s), the transcript is ready about when the
        utterance ends, which saves most of the endpointing wait. If they go on, it is thrown away."""
        if self._busy or self.options.push_to_talk or request.voiced_end <= request.utterance_start:
            return
        samples = request.utterance[: request.voiced_end - request.utterance_start + int(0.15 * 16000)]
        self.decoder.submit((request.utterance_start, request.voiced_end), samples, request.utterance_start)

    @property
    def _busy(self) -> bool:
        """A plan runs, or a command is being decoded to run: new speech is dropped."""
        return self.runner.running or self._pending is not None

    def _speech_end_time(self, request: SpotRequest) -> float:
        # The request comes after pause_s of silence; the speech ended that much earlier.
        return self.source.time_of(max(request.start, self.endpointer.last_voiced_end))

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
            heard = segment.spot.first_sentence if segment.spot is not None else ""
            self._record(text=heard, commands=[], status="IGNORED",
                         reason='spoken while a plan was running: say "stop" first, then the new command',
                         voice=timing)
            self._status(f'ignored "{heard}" (busy: say "stop" first)')
            return
        self._command(utterance, segment, timing)

    def _command(self, utterance: Utterance, segment: _Segment, timing: dict | None = None) -> None:
        timing = timing if timing is not None else self._timing(utterance)
        if self._busy:
            self._record(text="", commands=[], status="IGNORED", voice=timing,
                         reason='spoken while a plan was running: say "stop" first, then the new command')
            self._status('ignored (busy: say "stop" first)')
            return
        key = (utterance.start, utterance.end)
        if key in self._decoded:
            timing["decoded_early"] = True  # at the pause, and nothing was said since
        elif self.decoder.submitted(key):
            timing["decoded_early"] = True  # the pause's decode is still running: wait for it
        else:
            self.decoder.submit(key, utterance.samples, utterance.start)
        self._pending = (key, utterance, timing)
        self._after_chunk()

    def _act(self, turn: Any, utterance: Utterance, timing: dict) -> None:
        """A command's transcript is ready: wake word, confirmation, then run it."""
        started = self.clock.now()
        transcript = turn.transcript
        heard = transcript.text if transcript is not None else (turn.text or "")
        if transcript is None or not transcript.understood:
            # The robot is still (nothing runs between plans): a mumble or a noise is ignored, not a STOP.
            why = getattr(transcript, "problem", None) or turn.error or "no speech"
            self._record(text=heard, commands=[], status="IGNORED", voice=timing, transcript=transcript,
                         reason=f"didn't catch that ({why})")
            self._status(f"didn't catch that ({why}); listening")
            return
        if self.options.wake_word:
            rest = strip_wake_word(transcript.text, self.options.wake_word,
                                   similarity=self.options.wake_similarity)
            if rest is None:
                self._record(text=heard, commands=[], status="IGNORED", voice=timing, transcript=transcript,
                             reason=f"does not start with the wake word {self.options.wake_word!r}")
                self._status(f'ignored "{heard}" (no wake word "{self.options.wake_word}")')
                return
            if not words_of(rest):
                self._record(text=heard, commands=[], status="IGNORED", voice=timing, transcript=transcript,
                             reason="only the wake word: say the command after it")
                self._status(f'heard "{heard}": say the command after "{self.options.wake_word}"')
                return
            turn = self.pipeline.plan_text(rest, input="audio", transcript=transcript)
        timing["plan_s"] = round(self.clock.now() - started, 3)
        if getattr(turn, "needs_confirmation", False) and not self.options.allow_unverified:
            turn = replace(turn, plan=Plan.stop(
                "an unverified model plan would move the robot and nobody can confirm it in listen "
                "mode: rephrase it, or pass --allow-unverified"))
            self._status("refused: unverified plan (pass --allow-unverified to run such plans)")
        self._status(f'heard "{heard}" -> {", ".join(turn.plan.names)}'
                     + (f" (refused: {turn.plan.reason})" if turn.plan.refused else ""))
        info = {**timing}
        self._plan_info = info
        turn = replace(turn, extra={**turn.extra, "voice": info})
        root = self.pipeline.tree(turn)
        info["started_after_s"] = round(self.clock.now() - self.source.time_of(utterance.end), 3)
        self.runner.start(turn, root)

    def _finished(self, turn: Any) -> None:
        self._keep(turn.record())
        self._plan_info = None
        if turn.status == "PREEMPTED":
            self._status("stopped by voice; listening")
        elif turn.status == "SUCCESS":
            self._status("done; listening")
        else:
            self._status(f"{(turn.status or 'ended').lower()}; listening")

    # -- records -------------------------------------------------------------------------------
    def _timing(self, utterance: Utterance) -> dict:
        origin = self.source.time_of(0)
        end_time = self.source.time_of(utterance.end)
        return {"speech_start_s": round(utterance.start / 16000, 3), "speech_end_s": round(utterance.end / 16000, 3),
                "endpointed_after_s": round(self.clock.now() - end_time, 3),
                "heard_at_s": round(self.clock.now() - origin, 3), "cut": utterance.cut}

    def _record(self, *, text: str, commands: list[str], status: str, reason: str,
                voice: dict, transcript: Any = None) -> None:
        t = transcript
        record = {
            "input": "voice", "text": text,
            "transcript": t.to_dict() if t is not None and hasattr(t, "to_dict") else None,
            "parser": None, "raw": None, "commands": commands, "rejected": [], "reason": reason,
            "status": status, "events": [], "outcomes": [], "error": None, "voice": voice,
        }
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
