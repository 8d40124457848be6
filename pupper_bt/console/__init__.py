"""The web console: ``python -m pupper_bt.console``, then open the printed URL.

Type or speak a command in the browser, see the transcript, the parser's answer, the validated
plan and its behaviour tree, press Run (or let verified plans run at once), watch the simulated
Pupper move on a live canvas, and stop it with the STOP button or Escape.

:mod:`.session` holds the state and runs plans in a worker thread (no web framework), on the
robot (a KarelPupper) over the locked backend of :mod:`.robot`;
:mod:`.app` is the FastAPI app; the page is ``static/`` in this package (no build step, no CDN).
FastAPI and uvicorn are imported only by :mod:`.app` and the CLI, never by ``import pupper_bt``.
"""

from __future__ import annotations

from .robot import LockedBackend
from .session import ConsoleError, ConsoleSession, PlanView

__all__ = ["ConsoleError", "ConsoleSession", "LockedBackend", "PlanView"]
