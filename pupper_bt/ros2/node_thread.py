"""An rclpy node on a private context, spun by its own executor thread.

Why a thread: the tick loop must never wait on ROS (a service answer, a discovery, a slow DDS
write), so the simulator bridge and the real robot's link each keep their node in a thread of its
own and only publish or read state from the caller's side. Both need the same lifecycle, so it is
here once: start (context, node, what the owner builds on it, executor, thread), whether it still
spins, and a bounded teardown that never raises on a cleanup path.

The owner's ``close`` is registered at interpreter exit when the node starts and dropped by
:meth:`NodeThread.release`: a forgotten close still sends the zero velocity, and an rclpy context
still alive at exit would abort the process as Fast DDS's threads are destroyed still running.
"""

from __future__ import annotations

import atexit
import logging
import threading
from typing import Any, Callable

from .runtime import import_rclpy, init_context, shutdown_context, stop_spinning

__all__ = ["NodeThread"]

log = logging.getLogger("pupper_bt")


class NodeThread:
    """One node, its context, its executor and the thread that spins it (see the module doc)."""

    def __init__(self, *, node_name: str, who: str, namespace: str = "",
                 spin_timeout_s: float = 0.1) -> None:
        self._node_name = node_name
        self._namespace = namespace
        self._who = who  # names this node in log lines: "ros2 bridge", "pupper-v3"
        self._spin_timeout_s = spin_timeout_s
        self._context: Any = None
        self._executor: Any = None
        self._thread: threading.Thread | None = None
        self._spinning = threading.Event()
        self._at_exit: Callable[[], None] | None = None
        self.node: Any = None

    @property
    def is_open(self) -> bool:
        return self.node is not None

    @property
    def alive(self) -> bool:
        """The thread still spins (False after stop, or if rclpy died under it)."""
        return self._thread is not None and self._thread.is_alive() and self._spinning.is_set()

    def start(self, build: Callable[[Any], None], *, at_exit: Callable[[], None]) -> None:
        """Make the node, let ``build(node)`` add its publishers, timers and subscriptions, then
        spin it. Anything ``build`` raises is re-raised after a teardown (nothing is left
        running), for the owner to translate into its own error."""
        import_rclpy()
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node

        self._context = init_context()
        try:
            self.node = Node(self._node_name, namespace=self._namespace or None,
                             context=self._context)
            build(self.node)
            self._executor = SingleThreadedExecutor(context=self._context)
            self._executor.add_node(self.node)
        except Exception:
            self.stop()
            raise
        self._spinning.set()
        self._thread = threading.Thread(target=self._spin, name=f"pupper_bt-{self._who}",
                                        daemon=True)
        self._thread.start()
        self._at_exit = at_exit
        atexit.register(at_exit)

    def stop(self) -> None:
        """End the loop, join it (bounded), destroy the executor, node and context; never raises."""
        thread, self._thread = self._thread, None
        try:
            stop_spinning(spinning=self._spinning, thread=thread, executor=self._executor,
                          node=self.node, context=self._context, who=self._who)
        finally:
            self._executor = self.node = self._context = None

    def release(self) -> None:
        """After the owner's close: shut down a context an interrupted close left behind and drop
        the exit hook (only now: a close cut short by Ctrl+C runs again at exit)."""
        shutdown_context(self._context)
        self._context = None
        if self._at_exit is not None:
            try:
                atexit.unregister(self._at_exit)
            except Exception:
                log.debug("%s: atexit.unregister failed", self._who, exc_info=True)
            self._at_exit = None

    def _spin(self) -> None:
        try:
            while self._spinning.is_set() and self._context.ok():
                self._executor.spin_once(timeout_sec=self._spin_timeout_s)
        except Exception as exc:  # ExternalShutdownException, a context torn down under us
            if self._spinning.is_set():
                log.warning("%s: executor stopped: %s", self._who, exc)
        finally:
            self._spinning.clear()
