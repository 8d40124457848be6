"""Listening benchmark: spoken "stop" -> backend.stop(), end of a command -> first motion, false
triggers, and the CPU cost of idle listening. espeak-ng speech streamed in REAL TIME.

    python bench/bench_listen.py [--trials 10] [--noise-s 60] [--idle-s 20] [--voices en-us,en-gb,...]

Everything runs as ``--listen --audio-stream`` does: a WavStreamSource on the wall clock, the real
Silero VAD, the real tiny.en model (full decode for commands, short-context decode for stop words),
the rule parser, and a mock robot whose start()/stop() calls are timestamped on the same clock.

- **stop**: one stream of ``trials`` cycles "walk forward four steps", 1 s silence, a stop word
  (stop / halt / freeze / wait / Pupper stop, rotating voices), 2.5 s silence. Latency = the
  robot's stop() call minus the moment the stop word's last voiced sample was streamed.
- **command**: in the same stream, the end of "walk forward four steps" -> the first move's start().
- **false triggers**: ``noise_s`` of espeak-ng reading ordinary paragraphs (no wake word) and sox
  pink noise, with ``--wake-word pupper``: motions (start() of any motion) and stops (stop words
  heard: stop() calls and STOPPED records).
- **idle CPU**: process CPU time over wall time while streaming ``idle_s`` of quiet room noise.

Prints markdown. Timing on a 2-core machine shared with other work: run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # measure this checkout

from pupper_bt import KarelPupper, MockBackend, MonotonicClock, Pipeline, RuleParser  # noqa: E402
from pupper_bt.audio import load_audio  # noqa: E402
from pupper_bt.speech import Transcriber  # noqa: E402
from pupper_bt.voice import ListenOptions, Listener, WavStreamSource  # noqa: E402

VOICES = ("en-us", "en-gb", "en-us+f3", "en-gb-scotland", "en-029")
STOPS = ("stop", "halt", "freeze", "wait", "Pupper stop")
PARAGRAPHS = (
    "Yesterday I went to the library to return some books, and on the way back I bought bread.",
    "The meeting moved to Thursday afternoon because half of the team was travelling this week.",
    "My grandmother grows tomatoes and beans in her garden, and she always gives us too many.",
    "If the weather stays nice we could walk along the river and have lunch near the bridge.",
    "The new software update changed the menus, so it took me a while to find the settings.",
    "He turned the page, read the last chapter slowly, and then sat quietly by the window.",
)
RATE = 16000


class TimedBackend(MockBackend):
    """The mock robot, with the clock time of every start() and stop()."""

    def __init__(self, **kwargs):
        super().__init__(echo=None, **kwargs)
        self.starts: list[tuple[float, str]] = []
        self.stops: list[float] = []

    def start(self, command, spec=None):
        self.starts.append((self._clock.now(), str(command)))
        super().start(command, spec)

    def stop(self):
        self.stops.append(self._clock.now())
        super().stop()


def speak(folder: Path, text: str, voice: str) -> np.ndarray:
    path = folder / f"{abs(hash((text, voice)))}.wav"
    subprocess.run(["espeak-ng", "-v", voice, "-w", str(path), text], check=True, capture_output=True)
    return load_audio(path).samples


def voiced_end(samples: np.ndarray) -> int:
    """Index just after the last 10 ms frame louder than -40 dBFS (espeak-ng pads its clips)."""
    frames = samples[: len(samples) // 160 * 160].reshape(-1, 160)
    loud = np.flatnonzero(np.sqrt(np.mean(frames ** 2, axis=1)) > 0.01)
    return int((loud[-1] + 1) * 160) if len(loud) else len(samples)


def pink_noise(folder: Path, seconds: float, gain_db: float) -> np.ndarray:
    path = folder / f"pink_{seconds}_{gain_db}.wav"
    subprocess.run(["sox", "-n", "-r", str(RATE), "-c", "1", "-b", "16", str(path), "synth", str(seconds),
                    "pinknoise", "gain", str(gain_db)], check=True, capture_output=True)
    return load_audio(path, max_duration_s=3600).samples


def run(samples: np.ndarray, transcriber: Transcriber, *, wake_word: str | None = None):
    clock = MonotonicClock()
    backend = TimedBackend(clock=clock)
    robot = KarelPupper(backend=backend, clock=clock)
    pipeline = Pipeline(parser=RuleParser(), robot=robot, transcriber=transcriber, history=False)
    source = WavStreamSource.from_samples(samples, clock=clock, tail_s=1.0)
    listener = Listener(source=source, pipeline=pipeline, options=ListenOptions(wake_word=wake_word))
    listener.load()
    cpu0 = resource.getrusage(resource.RUSAGE_SELF)
    wall0 = clock.now()
    records = listener.run()
    cpu1 = resource.getrusage(resource.RUSAGE_SELF)
    cpu_s = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    robot.close()
    return records, backend, source, cpu_s / max(clock.now() - wall0, 1e-9)


def pct(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--noise-s", type=float, default=60.0)
    ap.add_argument("--idle-s", type=float, default=20.0)
    ap.add_argument("--voices", default=",".join(VOICES))
    args = ap.parse_args()
    for tool in ("espeak-ng", "sox"):
        if shutil.which(tool) is None:
            sys.exit(f"{tool} is not installed: sudo apt install {tool}")
    voices = [v for v in args.voices.split(",") if v]
    transcriber = Transcriber().load()
    z = lambda s: np.zeros(int(s * RATE), dtype=np.float32)  # noqa: E731

    with tempfile.TemporaryDirectory(prefix="bench_listen_") as tmp:
        folder = Path(tmp)
        # 1+2: command -> motion and stop -> stop(), one stream
        parts, command_ends, stop_ends, labels = [z(0.5)], [], [], []
        n = len(parts[0])
        for i in range(args.trials):
            voice, word = voices[i % len(voices)], STOPS[i % len(STOPS)]
            walk = speak(folder, "walk forward four steps", voice)
            stop = speak(folder, word, voice)
            command_ends.append(n + voiced_end(walk))
            n += len(walk)
            parts += [walk, z(1.0)]
            n += int(1.0 * RATE)
            stop_ends.append(n + voiced_end(stop))
            labels.append(f"{word} ({voice})")
            parts += [stop, z(2.5)]
            n += len(stop) + int(2.5 * RATE)
        records, backend, source, _ = run(np.concatenate(parts), transcriber)
        stop_lat, motion_lat, missed = [], [], []
        for i, (c_end, s_end) in enumerate(zip(command_ends, stop_ends)):
            c_time, s_time = source.time_of(c_end), source.time_of(s_end)
            nxt = source.time_of(command_ends[i + 1]) if i + 1 < len(command_ends) else float("inf")
            first = next((t for t, cmd in backend.starts if c_time <= t < s_time), None)
            if first is not None:
                motion_lat.append(first - c_time)
            stopped = next((t for t in backend.stops if s_time - 0.5 <= t < nxt), None)
            if stopped is None or first is None:
                missed.append(labels[i] + ("" if first is not None else " (command not run)"))
            else:
                stop_lat.append(stopped - s_time)
        preempted = sum(r["status"] == "PREEMPTED" and (r.get("voice") or {}).get("preempted_by") == "voice"
                        for r in records)

        # 3: false triggers with a wake word
        noise_parts, total = [], 0.0
        i = 0
        while total < args.noise_s / 2:
            speech = speak(folder, PARAGRAPHS[i % len(PARAGRAPHS)], voices[i % len(voices)])
            noise_parts += [speech, z(0.7)]
            total += len(speech) / RATE + 0.7
            i += 1
        noise_parts.append(pink_noise(folder, args.noise_s - total, -20.0))
        nrecords, nbackend, _, _ = run(np.concatenate(noise_parts), transcriber, wake_word="pupper")
        motions = [c for _, c in nbackend.starts if c != "STOP"]
        heard_stops = sum(r["status"] == "STOPPED" for r in nrecords)

        # 4: idle CPU
        _, _, _, idle_cpu = run(pink_noise(folder, args.idle_s, -45.0), transcriber)

    print("## Listening (`python bench/bench_listen.py`)\n")
    print(f"espeak-ng speech streamed in real time, voices {', '.join(voices)}; real Silero VAD and tiny.en.\n")
    print("| measure | median | p90 | n |")
    print("|---|---|---|---|")
    if stop_lat:
        print(f"| end of spoken stop word -> backend.stop() | {statistics.median(stop_lat) * 1000:.0f} ms "
              f"| {pct(stop_lat, 0.9) * 1000:.0f} ms | {len(stop_lat)} |")
    if motion_lat:
        print(f"| end of command utterance -> first motion | {statistics.median(motion_lat) * 1000:.0f} ms "
              f"| {pct(motion_lat, 0.9) * 1000:.0f} ms | {len(motion_lat)} |")
    print()
    print(f"- plans pre-empted by voice: {preempted}/{args.trials}; missed: {', '.join(missed) or 'none'}")
    print(f"- false triggers over {args.noise_s:.0f} s of ordinary speech ({i} paragraphs) and pink noise, "
          f"--wake-word pupper: {len(motions)} motions, {heard_stops} stop words heard "
          f"({len(nbackend.stops)} backend stops); utterances ignored: "
          f"{sum(r['status'] == 'IGNORED' for r in nrecords)}")
    print(f"- idle listening (quiet pink noise, {args.idle_s:.0f} s): {idle_cpu * 100:.1f}% of one core")


if __name__ == "__main__":
    main()
