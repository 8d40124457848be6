"""Backends: the only code that moves the robot. ``mock`` prints, ``sim`` simulates in-process,
``ros2`` drives the ROS 2 simulator,
``pupper-v3`` a real Pupper v3 through its own interface (controllers, mux, animations). Heavy ones are imported lazily by :func:`make_backend`."""

from __future__ import annotations

from typing import Any

from ..clock import Clock
from ..commands import CommandConfig
from ..errors import BackendError
from .base import ActionState, Backend, BaseBackend, Progress
from .mock import MockBackend

__all__ = [
    "ActionState", "Backend", "BaseBackend", "Progress", "MockBackend", "BACKENDS", "make_backend",
]

BACKENDS = ("mock", "sim", "ros2", "pupper-v3")


def make_backend(
    name: str, *, clock: Clock, config: CommandConfig | None = None, **options: Any
) -> Backend:
    """Build the backend called ``name`` (one of BACKENDS). Nothing is connected yet."""
    if name == "mock":
        return MockBackend(clock=clock, config=config, **options)
    if name == "sim":
        from .sim import SimBackend

        return SimBackend(clock=clock, config=config, **options)
    if name == "ros2":
        from .ros2 import Ros2Backend

        return Ros2Backend(clock=clock, config=config, **options)
    if name == "pupper-v3":
        from .pupper_v3 import PupperV3Backend

        return PupperV3Backend(clock=clock, config=config, **options)
    raise BackendError(f"unknown backend {name!r}: choose one of {', '.join(BACKENDS)}")
