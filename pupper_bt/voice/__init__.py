"""Live voice: listen continuously, act when speech ends, and stop at once on a spoken "stop".

- :mod:`.source`: the AudioSource seam (microphone, or a WAV streamed in real time);
- :mod:`.vad`: Silero voice activity, chunk by chunk;
- :mod:`.endpoint`: where utterances start and end;
- :mod:`.spotter`: the stop-word fast path (a short-context Whisper decode);
- :mod:`.runner`: the plan in its own thread;
- :mod:`.options`: what a listener is told (wake word, push-to-talk, command age);
- :mod:`.listener`: the loop that ties them together;
- :mod:`.cli`: ``python -m pupper_bt.run --listen``.

Names load on first access (PEP 562), so run.py can add the flags without numpy; faster-whisper, onnxruntime and sounddevice load on first use.
"""

_WHERE = {
    "Endpointer": "endpoint",
    "Pause": "endpoint",
    "SpeechStarted": "endpoint",
    "SpotRequest": "endpoint",
    "Utterance": "endpoint",
    "ListenOptions": "options",
    "Listener": "listener",
    "strip_wake_word": "heard",
    "PlanRunner": "runner",
    "AudioSource": "source",
    "MicrophoneSource": "source",
    "WavStreamSource": "source",
    "stop_phrases": "spotter",
    "Spot": "spotter",
    "StopWordSpotter": "spotter",
    "stop_word_in": "spotter",
    "StreamingVad": "vad",
}


def __getattr__(name: str):
    if name in _WHERE:
        import importlib

        value = getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'pupper_bt.voice' has no attribute {name!r}")


__all__ = [
    "AudioSource",
    "Endpointer",
    "ListenOptions",
    "Listener",
    "MicrophoneSource",
    "Pause",
    "PlanRunner",
    "SpeechStarted",
    "Spot",
    "SpotRequest",
    "StopWordSpotter",
    "StreamingVad",
    "Utterance",
    "WavStreamSource",
    "stop_phrases",
    "stop_word_in",
    "strip_wake_word",
]
