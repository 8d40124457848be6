"""Speech benchmark: word error rate, command accuracy, model load time and real-time factor.

    python bench/bench_speech.py [--voices en-us,en-gb,...] [--model DIR_OR_NAME] [--no-held-out]

The spoken set is espeak-ng speech (synthesised now, into a temporary directory) of the lab's spoken
examples, plus a held-out set of other phrasings that the prompt was *not* tuned on, in every voice.
Each clip is transcribed with and without the vocabulary prompt, in two shapes:

- ``clip``: the WAV as espeak-ng writes it (about 1-2 s, speech from the first sample);
- ``4 s``: the same speech inside a 4 s recording (0.5 s lead-in), as ``--record 4`` would give.

Command accuracy is judged as the CLI judges it: a transcript that is not understood becomes
``[STOP]``; an understood one goes through the rule parser and ``sanitize_commands()``. WER is word
level (lower case, punctuation dropped) against the text espeak-ng was given. Real-time factor is
recognition time (voice activity check + decoding, model load excluded) over audio duration, on
this machine's monotonic clock. Noise clips (white, brown, hum, tone, clicks) must all come out
not understood. Prints markdown.
"""

from __future__ import annotations

import argparse
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # measure this checkout

from pupper_bt import MonotonicClock, RuleParser, sanitize_commands  # noqa: E402
from pupper_bt.audio import AudioClip, load_audio  # noqa: E402
from pupper_bt.speech import Transcriber, Transcript  # noqa: E402
from pupper_bt.evaluate import SPOKEN_CASES, load_cases  # noqa: E402

VOICES = ("en-us", "en-gb", "en-us+f3", "en-gb-scotland", "en-029")

# The lab handout's spoken examples (pupper_bt/data/spoken_cases.csv).
LAB = {case.command: list(case.expected) for case in load_cases(SPOKEN_CASES)}

HELD_OUT = {
    "Move backward.": ["MOVE_BACKWARD"],
    "Wave.": ["WAVE"],
    "Turn right and stand up.": ["TURN_RIGHT", "STAND"],
    "Sit down and wave.": ["SIT", "WAVE"],
    "Please stand up.": ["STAND"],
    "Go forward then turn right.": ["MOVE_FORWARD", "TURN_RIGHT"],
    "Stand up and say hello.": ["STAND", "WAVE"],
    "Move back.": ["MOVE_BACKWARD"],
    "Turn right and sit down.": ["TURN_RIGHT", "SIT"],
}

SHAPES = ("clip", "4 s")


def words(text: str) -> list[str]:
    return re.findall(r"[a-z0-9']+", text.lower())


def word_errors(reference: str, hypothesis: str) -> tuple[int, int]:
    """(edit distance in words, reference length)."""
    ref, hyp = words(reference), words(hypothesis)
    row = list(range(len(hyp) + 1))
    for i, r in enumerate(ref, 1):
        prev, row[0] = row[0], i
        for j, h in enumerate(hyp, 1):
            prev, row[j] = row[j], min(row[j] + 1, row[j - 1] + 1, prev + (r != h))
    return row[-1], len(ref)


def as_recording(clip: AudioClip, seconds: float = 4.0, lead_s: float = 0.5) -> AudioClip:
    lead = np.zeros(int(lead_s * clip.sample_rate_hz), dtype=np.float32)
    samples = np.concatenate([lead, clip.samples])
    samples = np.pad(samples, (0, max(0, int(seconds * clip.sample_rate_hz) - len(samples))))
    return AudioClip(samples=samples, source=clip.source + " (4 s)", source_rate_hz=clip.source_rate_hz,
                     source_channels=clip.source_channels)


@dataclass
class Row:
    voice: str
    phrase: str
    expected: list[str]
    shape: str
    bias: bool
    transcript: Transcript
    commands: list[str]

    @property
    def correct(self) -> bool:
        return self.commands == self.expected


def commands_for(parser: RuleParser, transcript: Transcript) -> list[str]:
    if not transcript.understood:
        return ["STOP"]
    return sanitize_commands(parser.respond(transcript.text)).names


def noise_clips(seconds: float = 4.0, rate_hz: int = 16000) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(11)
    n = int(seconds * rate_hz)
    t = np.arange(n) / rate_hz
    brown = np.cumsum(rng.normal(size=n))
    brown -= np.linspace(brown[0], brown[-1], n)
    return {
        "white": 0.3 * rng.normal(size=n), "white-soft": 0.03 * rng.normal(size=n),
        "brown": 0.3 * brown / np.max(np.abs(brown)), "hum-50Hz": 0.3 * np.sin(2 * np.pi * 50 * t),
        "tone-1kHz": 0.3 * np.sin(2 * np.pi * 1000 * t), "clicks": np.where(rng.random(n) < 0.001, 0.9, 0.0),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--voices", default=",".join(VOICES))
    ap.add_argument("--model", default=None, help="whisper model (default: bundled tiny.en)")
    ap.add_argument("--no-held-out", action="store_true")
    ap.add_argument("--loads", type=int, default=3, help="model loads to time")
    args = ap.parse_args()
    if shutil.which("espeak-ng") is None:
        sys.exit("espeak-ng is not installed: sudo apt install espeak-ng")
    voices = [v for v in args.voices.split(",") if v]
    sets = {"lab": LAB} if args.no_held_out else {"lab": LAB, "held-out": HELD_OUT}
    clock = MonotonicClock()

    started = clock.now()
    import faster_whisper  # noqa: F401  (import cost is paid once per process, before the first load)

    import_s = clock.now() - started
    loads = [Transcriber(model=args.model, clock=clock).load().load_s for _ in range(max(1, args.loads))]
    transcriber = Transcriber(model=args.model, clock=clock).load()
    parser = RuleParser()

    rows: dict[str, list[Row]] = {name: [] for name in sets}
    with tempfile.TemporaryDirectory(prefix="bench_speech_") as tmp:
        for set_name, phrases in sets.items():
            for voice in voices:
                for index, (phrase, expected) in enumerate(phrases.items()):
                    path = Path(tmp) / f"{set_name}_{voice}_{index}.wav"
                    subprocess.run(["espeak-ng", "-v", voice, "-w", str(path), phrase], check=True)
                    clip = load_audio(path)
                    for shape, audio in (("clip", clip), ("4 s", as_recording(clip))):
                        for bias in (False, True):
                            t = transcriber.transcribe(audio, vocabulary_bias=bias)
                            rows[set_name].append(Row(voice, phrase, expected, shape, bias, t, commands_for(parser, t)))
        noise = {}
        no_vad = Transcriber(model=args.model, clock=clock, detect_speech=False)
        for kind, samples in noise_clips().items():
            clip = AudioClip(np.clip(samples, -1, 1).astype(np.float32), kind, 16000, 1)
            noise[kind] = [transcriber.transcribe(clip, vocabulary_bias=b) for b in (False, True)]
            noise[kind].append(no_vad.transcribe(clip))

    print(f"## Speech benchmark ({transcriber.model_label}, {len(voices)} voices: {', '.join(voices)})\n")
    print(f"- import faster_whisper: {import_s:.2f} s; model load: median {statistics.median(loads):.2f} s "
          f"(min {min(loads):.2f}, max {max(loads):.2f}, {len(loads)} loads)")
    print("\n| set | shape | prompt | WER | command accuracy | understood | RTF (sum) | median time per clip |")
    print("|---|---|---|---|---|---|---|---|")
    for set_name, items in rows.items():
        for shape in SHAPES:
            for bias in (False, True):
                sel = [r for r in items if r.shape == shape and r.bias == bias]
                errors = [word_errors(r.phrase, r.transcript.text) for r in sel]
                wer = sum(e for e, _ in errors) / sum(n for _, n in errors)
                ok = sum(r.correct for r in sel)
                understood = sum(r.transcript.understood for r in sel)
                rtf = sum(r.transcript.transcribe_s for r in sel) / sum(r.transcript.duration_s for r in sel)
                median_s = statistics.median(r.transcript.transcribe_s for r in sel)
                print(f"| {set_name} | {shape} | {'yes' if bias else 'no'} | {wer:.3f} | {ok}/{len(sel)} "
                      f"({100 * ok / len(sel):.0f}%) | {understood}/{len(sel)} | {rtf:.3f} | {median_s:.2f} s |")

    print("\n### Command accuracy per voice (prompt on)\n")
    print("| set | shape | " + " | ".join(voices) + " |")
    print("|---|---|" + "---|" * len(voices))
    for set_name, items in rows.items():
        for shape in SHAPES:
            cells = []
            for voice in voices:
                sel = [r for r in items if r.shape == shape and r.bias and r.voice == voice]
                cells.append(f"{sum(r.correct for r in sel)}/{len(sel)}")
            print(f"| {set_name} | {shape} | " + " | ".join(cells) + " |")

    print("\n### Mistakes with the prompt on\n")
    for set_name, items in rows.items():
        for r in items:
            if r.bias and not r.correct:
                print(f"- {set_name}, {r.shape}, {r.voice}: {r.phrase!r} heard {r.transcript.text!r} "
                      f"(confidence {r.transcript.confidence:.2f}{', ' + r.transcript.problem if r.transcript.problem else ''})"
                      f" -> {' '.join(r.commands)}")

    print("\n### What the lab's examples were heard as (prompt on, clip)\n")
    for phrase in LAB:
        heard = sorted({r.transcript.text for r in rows["lab"] if r.bias and r.shape == "clip" and r.phrase == phrase})
        print(f"- {phrase!r}: " + ", ".join(repr(h) for h in heard))

    correct_conf = [r.transcript.confidence for items in rows.values() for r in items
                    if r.bias and r.correct and r.transcript.understood and r.expected != ["STOP"]]
    print("\n### Confidence and noise\n")
    if correct_conf:
        print(f"- prompt on, correct non-STOP transcripts: confidence min {min(correct_conf):.2f}, "
              f"median {statistics.median(correct_conf):.2f}")
    for kind, (plain, biased, unguarded) in noise.items():
        print(f"- noise {kind}: plain {plain.text!r} ({plain.problem}); prompt {biased.text!r} ({biased.problem}); "
              f"prompt without the speech check {unguarded.text!r} "
              f"({'UNDERSTOOD' if unguarded.understood else unguarded.problem}, confidence {unguarded.confidence:.2f})")
    fooled = [k for k, ts in noise.items() if any(t.understood for t in ts[:2])]
    unguarded = [k for k, ts in noise.items() if ts[2].understood]
    print(f"- noise clips understood as speech: {len(fooled)}/{len(noise)} {fooled or ''}; "
          f"without the speech check: {len(unguarded)}/{len(noise)} {unguarded or ''}")


if __name__ == "__main__":
    main()
