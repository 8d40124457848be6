"""Backends: the only code that moves the robot. ``mock`` prints, ``sim`` simulates in-process,
``ros2`` publishes to ROS 2 topics. Heavy ones are imported lazily by :func:`make_backend`."""

from __future__ import annotations

from .base import ActionState, Backend, BaseBackend, Progress
from .mock import MockBackend

__all__ = ["ActionState", "Backend", "BaseBackend", "Progress", "MockBackend", "BACKENDS"]

BACKENDS = ("mock", "sim", "ros2")
