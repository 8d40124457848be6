"""Listening benchmark: spoken "stop" -> backend.stop(), end of a command -> first motion, false
triggers, and the CPU cost of idle listening. espeak-ng speech streamed in REAL TIME.

    python bench/bench_listen.py [--runs 3] [--trials 10] [--pin] [--noise-s 60] [--idle-s 20] [--voices ...]

Everything runs as ``--listen --audio-stream`` does: a WavStreamSource on the wall clock, the real
Silero VAD, the real tiny.en model (full decode for commands, short-context decode for stop words),
the rule parser, and a mock robot whose start()/stop() calls are timestamped on the same clock.

- **stop**: ``runs`` streams of ``trials`` cycles "walk forward four steps", 1 s silence, a stop
  phrase (the STOP command's phrases in the commands config, and "Pupper stop", rotating; voices
  rotating), 2.5 s silence. Latency = the robot's stop() call minus the moment the stop word's last
  voiced sample was streamed. Median and p90 are over all runs.
- **command**: in the same streams, the end of "walk forward four steps" -> the first move's start().
- **false triggers**: ``noise_s`` of espeak-ng reading ordinary paragraphs and sox pink noise, with
  ``--wake-word pupper`` and without one: motions (start() of any motion) and stops (stop words
  heard: stop() calls and STOPPED records).
- **idle CPU**: process CPU time over wall time while streaming ``idle_s`` of quiet room noise.

``--pin``: everything on one core (``taskset -c 0``) with a CPU burner on the other, as a stand-in
for a Pi-class machine. Prints markdown with the conditions (load average included): timing on a
machine shared with other work is pessimistic.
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

from bench.pinning import conditions, pinned  # noqa: E402
from pupper_bt import KarelPupper, MockBackend, MonotonicClock, Pipeline, RuleParser  # noqa: E402
from pupper_bt.audio import load_audio  # noqa: E402
from pupper_bt.speech import Transcriber  # noqa: E402
from pupper_bt.voice import ListenOptions, Listener, WavStreamSource  # noqa: E402
from pupper_bt.voice.spotter import stop_phrases  # noqa: E402

#: The five voices of bench_speech.py, plus en-gb-x-rp and en-us-nyc (issue 20: the stop words in seven voices).
VOICES = ("en-us", "en-gb", "en-us+f3", "en-gb-scotland", "en-029", "en-gb-x-rp", "en-us-nyc")
STOPS = (*stop_phrases(), "Pupper stop")
PARAGRAPHS = (
    "Yesterday I went to the library to return some books, and on the way back I bought bread.",
    "The meeting moved to Thursday afternoon because half of the team was travelling this week.",
    "My grandmother grows tomatoes and beans in her garden, and she always gives us too many.",
    "If the weather stays nice we could walk along the river and have lunch near the bridge.",
    "The new software update changed the menus, so it took me a while to find the settings.",
    "He turned the page, read the last chapter slowly, and then sat quietly by the window.",
)
RATE = 16000
COMMAND = "walk forward four steps"
#: The listener's per-command timings (the plan record's ``voice``), printed as medians.
TIMING_KEYS = ("endpointed_after_s", "transcribe_s", "plan_s", "ready_after_s", "started_after_s")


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


def cycles(folder: Path, voices, trials: int, offset: int):
    """One walk-then-stop stream: samples, where each command and stop word ends, their labels."""
    z = lambda s: np.zeros(int(s * RATE), dtype=np.float32)  # noqa: E731
    parts, command_ends, stop_ends, labels = [z(0.5)], [], [], []
    n = len(parts[0])
    for k in range(trials):
        i = offset + k
        # The stop phrase advances once more per round of voices, so every voice meets every phrase
        # (with as many voices as phrases, i % len(STOPS) would pair each voice with one phrase).
        voice, word = voices[i % len(voices)], STOPS[(i + i // len(voices)) % len(STOPS)]
        walk = speak(folder, COMMAND, voice)
        stop = speak(folder, word, voice)
        command_ends.append(n + voiced_end(walk))
        parts += [walk, z(1.0)]
        n += len(walk) + int(1.0 * RATE)
        stop_ends.append(n + voiced_end(stop))
        labels.append(f"{word} ({voice})")
        parts += [stop, z(2.5)]
        n += len(stop) + int(2.5 * RATE)
    return np.concatenate(parts), command_ends, stop_ends, labels


def measure_cycles(samples, command_ends, stop_ends, labels, transcriber):
    records, backend, source, _ = run(samples, transcriber)
    stop_lat, motion_lat, missed, moved = [], [], [], [0, 0]  # moved: cycles that moved, then stopped
    for i, (c_end, s_end) in enumerate(zip(command_ends, stop_ends)):
        c_time, s_time = source.time_of(c_end), source.time_of(s_end)
        nxt = source.time_of(command_ends[i + 1]) if i + 1 < len(command_ends) else float("inf")
        # a refused command runs its [STOP] plan: that is no motion
        first = next((t for t, cmd in backend.starts if c_time <= t < s_time and cmd != "STOP"), None)
        if first is not None:
            motion_lat.append(first - c_time)
        stopped = next((t for t in backend.stops if s_time - 0.5 <= t < nxt), None)
        if first is not None:
            moved[0] += 1
            moved[1] += stopped is not None
        if stopped is None:
            missed.append(labels[i])
        else:  # a stop word while the command is still being decided stops the robot too
            stop_lat.append(stopped - s_time)
    preempted = sum(r["status"] == "PREEMPTED" and (r.get("voice") or {}).get("preempted_by") == "voice"
                    for r in records)
    plans = [r for r in records if r.get("commands") and r["status"] not in ("IGNORED", "BUSY", "STALE", "STOPPED")]
    early = sum(bool((r.get("voice") or {}).get("decoded_early")) for r in plans)
    odd = [r["status"] for r in records if r["status"] in ("BUSY", "STALE")]
    odd += ["cancelled before it started" for r in records
            if r["status"] == "IGNORED" and r["reason"].startswith("cancelled")]
    # Where a command's time went, and what it was heard as (a misheard command never moves, so the
    # stop word after it has nothing to pre-empt: the first thing to look at when a stop is missed).
    parts = {k: [r["voice"][k] for r in plans if k in (r.get("voice") or {})] for k in TIMING_KEYS}
    ends_s = [c / RATE for c in command_ends]
    heard = [r.get("text") or "" for r in records if not (r.get("reason") or "").startswith("cancelled")
             and any(abs((r.get("voice") or {}).get("speech_end_s", -9.0) - e) < 0.3 for e in ends_s)]
    return stop_lat, motion_lat, missed, preempted, early, len(plans), odd, parts, heard, moved


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--pin", action="store_true", help="one core (taskset -c 0), a CPU burner on the other")
    ap.add_argument("--noise-s", type=float, default=60.0)
    ap.add_argument("--idle-s", type=float, default=20.0)
    ap.add_argument("--voices", default=",".join(VOICES))
    args = ap.parse_args()
    for tool in ("espeak-ng", "sox"):
        if shutil.which(tool) is None:
            sys.exit(f"{tool} is not installed: sudo apt install {tool}")
    with pinned(args.pin):
        bench(args, [v for v in args.voices.split(",") if v])


def bench(args, voices) -> None:
    transcriber = Transcriber().load()
    z = lambda s: np.zeros(int(s * RATE), dtype=np.float32)  # noqa: E731

    with tempfile.TemporaryDirectory(prefix="bench_listen_") as tmp:
        folder = Path(tmp)
        # 1+2: command -> motion and stop -> stop(), runs x trials cycles (1 s from command to stop
        # word, as before: on a loaded machine the command may still be being decided then)
        stop_lat, motion_lat, missed, preempted, early, plans, odd = [], [], [], 0, 0, 0, []
        parts, heard, moved = {k: [] for k in TIMING_KEYS}, [], [0, 0]
        for r in range(args.runs):
            got = measure_cycles(*cycles(folder, voices, args.trials, r * args.trials), transcriber)
            stop_lat += got[0]
            motion_lat += got[1]
            missed += got[2]
            preempted += got[3]
            early += got[4]
            plans += got[5]
            odd += got[6]
            for k in TIMING_KEYS:
                parts[k] += got[7][k]
            heard += got[8]
            moved = [moved[0] + got[9][0], moved[1] + got[9][1]]

        # 3: false triggers, with and without a wake word
        noise_parts, total = [], 0.0
        i = 0
        while total < args.noise_s / 2:
            speech = speak(folder, PARAGRAPHS[i % len(PARAGRAPHS)], voices[i % len(voices)])
            noise_parts += [speech, z(0.7)]
            total += len(speech) / RATE + 0.7
            i += 1
        noise_parts.append(pink_noise(folder, args.noise_s - total, -20.0))
        ordinary = np.concatenate(noise_parts)
        false = {}
        for wake in ("pupper", None):
            nrecords, nbackend, _, _ = run(ordinary, transcriber, wake_word=wake)
            false[wake] = ([c for _, c in nbackend.starts if c != "STOP"],
                           sum(r["status"] == "STOPPED" for r in nrecords), len(nbackend.stops),
                           sum(r["status"] in ("IGNORED", "BUSY") for r in nrecords))

        # 4: idle CPU
        _, _, _, idle_cpu = run(pink_noise(folder, args.idle_s, -45.0), transcriber)

    n = args.runs * args.trials
    print("## Listening (`python bench/bench_listen.py" + (" --pin" if args.pin else "") + "`)\n")
    print(f"espeak-ng speech streamed in real time, voices {', '.join(voices)}; real Silero VAD and tiny.en; "
          f"{args.runs} runs x {args.trials} walk-then-stop cycles; {conditions(args.pin)}.\n")
    print("| measure | median | p90 | n |")
    print("|---|---|---|---|")
    if stop_lat:
        print(f"| end of spoken stop word -> backend.stop() | {statistics.median(stop_lat) * 1000:.0f} ms "
              f"| {pct(stop_lat, 0.9) * 1000:.0f} ms | {len(stop_lat)} |")
    if motion_lat:
        print(f"| end of command utterance -> first motion | {statistics.median(motion_lat) * 1000:.0f} ms "
              f"| {pct(motion_lat, 0.9) * 1000:.0f} ms | {len(motion_lat)} |")
    print()
    print(f"- plans pre-empted by voice: {preempted}/{n} ({100 * preempted / n:.0f}%); "
          f"missed: {', '.join(missed) or 'none'}")
    # A misheard command never moves, so its stop word has nothing to pre-empt: the stop path itself
    # is judged on the cycles whose command did move the robot.
    print(f"- of the cycles whose command moved the robot: stopped by the spoken stop {moved[1]}/{moved[0]}")
    counts = ", ".join(f"{k}: {odd.count(k)}" for k in dict.fromkeys(odd)) or "none"
    print(f"- commands decoded early (at the pause): {early}/{plans}; not run (busy, stale, or the stop word came "
          f"before the command was decided): {counts}")
    print("- where a command's time went (medians of the listener's `voice` timings, s after the end of the "
          "utterance unless a duration): " + ", ".join(f"{k} {statistics.median(v):.3f}" for k, v in parts.items() if v))
    want = RuleParser().parse(COMMAND).commands
    wrong = {h: heard.count(h) for h in heard if RuleParser().parse(h).commands != want}
    print(f"- commands heard as {COMMAND!r} (the rule parser's plan): {len(heard) - sum(wrong.values())}/{len(heard)}"
          + (f"; otherwise: {', '.join(f'{h!r} x{n}' for h, n in wrong.items())}" if wrong else ""))
    for wake, (motions, heard_stops, stops, ignored) in false.items():
        print(f"- false triggers over {args.noise_s:.0f} s of ordinary speech ({i} paragraphs) and pink noise, "
              f"{'--wake-word ' + wake if wake else 'no wake word'}: {len(motions)} motions"
              f"{' (' + ', '.join(motions) + ')' if motions else ''}, {heard_stops} stop words heard "
              f"({stops} backend stops); utterances ignored: {ignored}")
    print(f"- idle listening (quiet pink noise, {args.idle_s:.0f} s): {idle_cpu * 100:.1f}% of one core")


if __name__ == "__main__":
    main()
