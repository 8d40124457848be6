"""Test doubles for the narrowest seams: a backend that never finishes, one that raises, a scripted parser."""

from __future__ import annotations

from pupper_bt import ActionState, Command, MockBackend, Progress


class NeverFinishes(MockBackend):
    """A robot that accepts commands but never reports one done (a lost acknowledgement)."""

    def poll(self, command: Command) -> Progress:
        return Progress(ActionState.RUNNING)


class ExplodesOn(MockBackend):
    """A backend whose poll raises ``exc`` while ``command`` runs (a dropped connection, a bug)."""

    def __init__(self, *, command: Command, exc: BaseException, **kwargs) -> None:
        super().__init__(**kwargs)
        self._command = command
        self._exc = exc

    def poll(self, command: Command) -> Progress:
        if command == self._command:
            raise self._exc
        return super().poll(command)


class ScriptedParser:
    """Answers with a fixed raw string and remembers what it was asked."""

    name = "scripted"

    def __init__(self, answer: str) -> None:
        self.answer = answer
        self.asked: list[str] = []

    def respond(self, text: str) -> str:
        self.asked.append(text)
        return self.answer
