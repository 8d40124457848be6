"""``python -m pupper_bt.marker``: the RViz marker node alone (see :mod:`pupper_bt.ros2.marker_node`)."""

from __future__ import annotations

from .ros2.launch import marker_main as main

if __name__ == "__main__":
    raise SystemExit(main())
