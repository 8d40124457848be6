"""Stop-word channels compared on the same windows: Whisper's short decode vs pocketsphinx keywords.

    python bench/bench_stopwords.py [--pin] [--noise-s 60] [--kws-base 0 --kws-per-phone -6]

Each stop phrase of the commands config's STOP command ("stop", "halt", "freeze", "wait", "hold
on", ...) plus "Pupper stop", in 7 espeak-ng voices, is run through the listener's own Silero VAD
and Endpointer; every window the endpointer asks to be checked (at the first pause, and every
0.5 s of continuous speech) goes to each channel. A phrase is a hit for a channel when any of its
windows is; the listener's full-window second look (Whisper on a 30 s window at the utterance's
end) is counted separately, since it costs ~0.5 s. False alarms: windows with a stop word in
``noise_s`` of espeak-ng reading ordinary paragraphs (the same voices), per channel.

``--pin``: run on one core (as ``taskset -c 0``) with a CPU burner on the other, as a stand-in for
a Pi-class machine. Prints markdown, with the load average.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # measure this checkout

from bench.pinning import conditions, pinned  # noqa: E402
from pupper_bt.audio import load_audio  # noqa: E402
from pupper_bt.speech import Transcriber  # noqa: E402
from pupper_bt.voice import Endpointer, SpotRequest, StreamingVad, Utterance  # noqa: E402
from bench.pocketsphinx_spotter import KeywordSpotter  # noqa: E402
from pupper_bt.voice.spotter import StopWordSpotter, stop_phrases  # noqa: E402

VOICES = ("en-us", "en-gb", "en-us+f3", "en-gb-scotland", "en-029", "en-gb-x-rp", "en-us-nyc")
PARAGRAPHS = (
    "Yesterday I went to the library to return some books, and on the way back I bought bread.",
    "The meeting moved to Thursday afternoon because half of the team was travelling this week.",
    "My grandmother grows tomatoes and beans in her garden, and she always gives us too many.",
    "If the weather stays nice we could walk along the river and have lunch near the bridge.",
    "The new software update changed the menus, so it took me a while to find the settings.",
    "He turned the page, read the last chapter slowly, and then sat quietly by the window.",
)
RATE = 16000


def speak(folder: Path, text: str, voice: str) -> np.ndarray:
    path = folder / f"{abs(hash((text, voice)))}.wav"
    subprocess.run(["espeak-ng", "-v", voice, "-w", str(path), text], check=True, capture_output=True)
    return load_audio(path).samples


def windows(samples: np.ndarray, vad: StreamingVad) -> tuple[list[SpotRequest], list[Utterance]]:
    """The windows the listener would check, and the utterances, for a stream of ``samples``."""
    vad.reset()
    endpointer = Endpointer()
    stream = np.concatenate([samples, np.zeros(RATE, dtype=np.float32)])
    stream = np.pad(stream, (0, -len(stream) % 512))
    requests, utterances = [], []
    for i in range(0, len(stream), 512):
        chunk = stream[i:i + 512]
        for event in endpointer.push(chunk, vad.probability(chunk)):
            if isinstance(event, SpotRequest):
                requests.append(event)
            elif isinstance(event, Utterance):
                utterances.append(event)
    return requests, utterances


def pct(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))] if values else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pin", action="store_true", help="one core, a CPU burner on the other")
    ap.add_argument("--noise-s", type=float, default=60.0)
    ap.add_argument("--kws-base", type=float, default=None)
    ap.add_argument("--kws-per-phone", type=float, default=None)
    ap.add_argument("--voices", default=",".join(VOICES))
    args = ap.parse_args()
    voices = [v for v in args.voices.split(",") if v]
    with pinned(args.pin):
        run(args, voices)


def run(args, voices) -> None:
    transcriber = Transcriber().load()
    phrases = stop_phrases()
    whisper = StopWordSpotter(transcriber=transcriber, phrases=phrases).load()
    options = {}
    if args.kws_base is not None or args.kws_per_phone is not None:
        from bench import pocketsphinx_spotter as keyword

        options["threshold_log10"] = (keyword.THRESHOLD_LOG10_BASE if args.kws_base is None else args.kws_base,
                                      keyword.THRESHOLD_LOG10_PER_PHONE if args.kws_per_phone is None
                                      else args.kws_per_phone)
    kws = KeywordSpotter(phrases=phrases, **options).load()
    vad = StreamingVad().load()
    noise = (np.random.default_rng(0).standard_normal(RATE) * 0.003).astype(np.float32)
    whisper.spot(noise), kws.spot(noise)  # first decodes are slow: not part of the figures
    said = list(dict.fromkeys([*phrases, "Pupper stop"]))
    hits = {"whisper": [], "whisper+second look": [], "pocketsphinx": [], "either": []}
    times = {"whisper": [], "pocketsphinx": []}
    misses = {k: [] for k in hits}
    with tempfile.TemporaryDirectory(prefix="bench_stopwords_") as tmp:
        folder = Path(tmp)
        for voice in voices:
            for phrase in said:
                samples = np.concatenate([np.zeros(RATE // 2, np.float32), speak(folder, phrase, voice)])
                requests, utterances = windows(samples, vad)
                found = {"whisper": False, "pocketsphinx": False}
                for request in requests:
                    for name, channel in (("whisper", whisper), ("pocketsphinx", kws)):
                        spot = channel.spot(request.samples)
                        times[name].append(spot.decode_s)
                        found[name] = found[name] or spot.stop_word is not None
                second = found["whisper"] or any(
                    whisper.spot(u.samples, full_window=True).stop_word is not None for u in utterances)
                label = f"{phrase} ({voice})"
                for name, ok in (("whisper", found["whisper"]), ("whisper+second look", second),
                                 ("pocketsphinx", found["pocketsphinx"]),
                                 ("either", found["whisper"] or found["pocketsphinx"])):
                    hits[name].append(ok)
                    if not ok:
                        misses[name].append(label)
        # ordinary speech
        parts, total, i = [], 0.0, 0
        while total < args.noise_s:
            speech = speak(folder, PARAGRAPHS[i % len(PARAGRAPHS)], voices[i % len(voices)])
            parts += [speech, np.zeros(int(0.7 * RATE), np.float32)]
            total += len(speech) / RATE + 0.7
            i += 1
        requests, _ = windows(np.concatenate(parts), vad)
        alarms = {"whisper": [], "pocketsphinx": []}
        for request in requests:
            for name, channel in (("whisper", whisper), ("pocketsphinx", kws)):
                spot = channel.spot(request.samples)
                if spot.stop_word is not None:
                    alarms[name].append(spot.first_sentence or spot.text)

    print("## Stop-word channels (`python bench/bench_stopwords.py" + (" --pin" if args.pin else "") + "`)\n")
    print(f"{conditions(args.pin)}; {len(said)} phrases x {len(voices)} voices ({', '.join(voices)}); "
          f"keyword thresholds {', '.join(f'{p} {t:.0e}' for p, t in kws.keywords.items())}.\n")
    print("| channel | hits | per window median / p90 | false alarms in %.0f s of speech (%d windows) |"
          % (total, len(requests)))
    print("|---|---|---|---|")
    for name, got in hits.items():
        base = name.split("+")[0] if name != "either" else None
        t = times.get(base) if base in times else None
        timing = f"{statistics.median(t) * 1000:.0f} / {pct(t, 0.9) * 1000:.0f} ms" if t else "-"
        fa = (str(len(alarms[base])) if base in alarms and name == base else
              str(len(alarms["whisper"]) + len(alarms["pocketsphinx"])) + " (sum)" if name == "either" else "-")
        print(f"| {name} | {sum(got)}/{len(got)} | {timing} | {fa} |")
    print()
    for name, missed in misses.items():
        print(f"- missed by {name}: {', '.join(missed) or 'none'}")
    for name, heard in alarms.items():
        print(f"- {name} false alarms: {', '.join(repr(h) for h in heard) or 'none'}")


if __name__ == "__main__":
    main()
