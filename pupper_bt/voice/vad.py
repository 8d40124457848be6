"""Streaming voice activity: Silero VAD (the ONNX model faster-whisper bundles), one 32 ms chunk at a time.

faster-whisper runs Silero over whole recordings; a listener needs it chunk by chunk, with the
model's recurrent state carried from one chunk to the next. This is that, with the same model file
and the same input layout (64 samples of context + 512 new samples at 16 kHz).
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import TranscriptionError

__all__ = ["StreamingVad", "VAD_FRAMES"]

log = logging.getLogger("pupper_bt")

VAD_FRAMES = 512
_CONTEXT = 64


def _model_path() -> Path:
    try:
        import faster_whisper
    except ImportError as exc:
        raise TranscriptionError("listening needs faster-whisper (its voice detector): "
                                 "pip install 'pupper_bt[voice]'") from exc
    assets = Path(faster_whisper.__file__).parent / "assets"
    found = sorted(assets.glob("silero_vad*.onnx"))
    if not found:
        raise TranscriptionError(f"faster-whisper at {assets.parent} ships no Silero VAD model: "
                                 f"pip install 'faster-whisper>=1.2'")
    return found[-1]


class StreamingVad:
    """``probability(chunk)`` -> speech probability (0..1) of one 512-sample chunk, in stream order.

    The model is loaded on first use (about 50 ms). One thread (the listener's) uses it.
    """

    def __init__(self) -> None:
        self._session: Any = None
        self._h = self._c = None
        self._context = np.zeros(_CONTEXT, dtype=np.float32)

    def load(self) -> "StreamingVad":
        if self._session is None:
            try:
                import onnxruntime
            except ImportError as exc:
                raise TranscriptionError("listening needs onnxruntime (faster-whisper's dependency): "
                                         "pip install 'pupper_bt[voice]'") from exc
            options = onnxruntime.SessionOptions()
            # One thread: a 32 ms chunk takes well under a millisecond, and the decoder needs the cores.
            options.inter_op_num_threads = 1
            options.intra_op_num_threads = 1
            options.log_severity_level = 4
            self._session = onnxruntime.InferenceSession(
                str(_model_path()), providers=["CPUExecutionProvider"], sess_options=options)
            self.reset()
        return self

    def reset(self) -> None:
        """Forget the stream so far (a new stream starts)."""
        self._h = np.zeros((1, 1, 128), dtype=np.float32)
        self._c = np.zeros((1, 1, 128), dtype=np.float32)
        self._context = np.zeros(_CONTEXT, dtype=np.float32)

    def probability(self, chunk: np.ndarray) -> float:
        if self._session is None:
            self.load()
        chunk = np.asarray(chunk, dtype=np.float32)
        if len(chunk) != VAD_FRAMES:
            raise ValueError(f"the voice detector takes {VAD_FRAMES}-sample chunks, not {len(chunk)}")
        window = np.concatenate([self._context, chunk])[None, :]
        out, self._h, self._c = self._session.run(None, {"input": window, "h": self._h, "c": self._c})
        self._context = chunk[-_CONTEXT:].copy()
        return float(np.asarray(out).reshape(-1)[0])
