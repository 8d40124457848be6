"""The mock backend: prints what a robot would do, exactly as the lab's KarelPupper(mode="mock")."""

from __future__ import annotations

from typing import Callable

from ..clock import Clock
from ..commands import Command, CommandConfig, CommandSpec
from .base import BaseBackend

__all__ = ["MockBackend", "MOCK_PREFIX"]

MOCK_PREFIX = "[MOCK PUPPER]"


class MockBackend(BaseBackend):
    """Prints ``[MOCK PUPPER] move forward`` and friends; records every action in ``events``.

    ``echo`` receives each line (default ``print``; pass ``None`` to stay silent, or a list's
    ``append`` to capture). Printing is this backend's whole job, so it is the one place in the
    library that writes to stdout.
    """

    name = "mock"

    def __init__(
        self,
        *,
        clock: Clock,
        config: CommandConfig | None = None,
        echo: Callable[[str], None] | None = print,
    ) -> None:
        super().__init__(clock=clock, config=config)
        self._echo = echo

    def _say(self, what: str) -> None:
        if self._echo is not None:
            self._echo(f"{MOCK_PREFIX} {what}")

    def _send_start(self, command: Command, spec: CommandSpec) -> None:
        self._say(command.spoken)

    def _send_stop(self) -> None:
        self._say("stop")
