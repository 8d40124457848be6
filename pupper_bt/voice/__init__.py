"""Live voice: listen continuously, act when speech ends, and stop at once on a spoken "stop".

- :mod:`.source`: the AudioSource seam (microphone, or a WAV streamed in real time);
- :mod:`.vad`: Silero voice activity, chunk by chunk;
- :mod:`.endpoint`: where utterances start and end;
- :mod:`.spotter`: the stop-word fast path (a short-context Whisper decode);
- :mod:`.runner`: the plan in its own thread;
- :mod:`.listener`: the loop that ties them together;
- :mod:`.cli`: ``python -m pupper_bt.run --listen``.

Importing this package imports numpy; faster-whisper, onnxruntime and sounddevice load on first use.
"""

from .endpoint import Endpointer, SpeechStarted, SpotRequest, Utterance
from .listener import ListenOptions, Listener, strip_wake_word
from .runner import PlanRunner
from .source import AudioSource, MicrophoneSource, WavStreamSource
from .spotter import STOP_WORDS, Spot, StopWordSpotter, stop_word_in
from .vad import StreamingVad

__all__ = [
    "AudioSource",
    "Endpointer",
    "ListenOptions",
    "Listener",
    "MicrophoneSource",
    "PlanRunner",
    "STOP_WORDS",
    "SpeechStarted",
    "Spot",
    "SpotRequest",
    "StopWordSpotter",
    "StreamingVad",
    "Utterance",
    "WavStreamSource",
    "stop_word_in",
    "strip_wake_word",
]
