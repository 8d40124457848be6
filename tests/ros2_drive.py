"""Stand-in for ``python -m pupper_bt.run --backend ros2`` until the CLI lands: the same path.

``python tests/ros2_drive.py --text "move forward" [--namespace NS] [--timeout S] [--config F]``
builds the backend with ``make_backend("ros2", clock=MonotonicClock(), ...)``, connects, compiles
the text with the lab's mock parser, runs it on the Executive, closes the backend, and prints one
JSON object. SIGTERM is turned into KeyboardInterrupt in the main thread, as the CLI will do, so
the Executive pre-empts the plan and the robot is stopped. Exit: 0 success, 1 failure or error,
130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys

from pupper_bt.backends import make_backend
from pupper_bt.clock import MonotonicClock
from pupper_bt.commands import load_config
from pupper_bt.compiler import LanguageToTree
from pupper_bt.errors import PupperError
from pupper_bt.executive import Executive
from pupper_bt.parsers import MockParser


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--text", required=True)
    parser.add_argument("--namespace", default="")
    parser.add_argument("--timeout", type=float, default=5.0)
    parser.add_argument("--config", default=None)
    parser.add_argument("--listeners", type=int, default=1,
                        help="test harness: also wait until this many subscribers (the simulator "
                             "and a probe) hear /cmd_vel, so the probe hears the whole stream")
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, _interrupt)
    clock = MonotonicClock()
    config = load_config(args.config)
    backend = make_backend("ros2", clock=clock, config=config, namespace=args.namespace,
                           subscriber_timeout_s=args.timeout)
    try:
        try:
            backend.connect()
            deadline = clock.now() + args.timeout
            while backend.bridge.listener_count() < args.listeners:
                if clock.now() > deadline:
                    raise PupperError(f"fewer than {args.listeners} listeners on /cmd_vel")
                clock.sleep(0.01)
        except PupperError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
        compiled = LanguageToTree(parser=MockParser(), backend=backend, clock=clock,
                                  config=config).compile(args.text)
        print(json.dumps({"connected": True, "t": clock.now(),
                          "twists_before_plan": backend.bridge.published_twists}), flush=True)
        report = Executive(backend=backend, clock=clock).run(compiled.root)
    except KeyboardInterrupt:
        print("interrupted: robot stopped", file=sys.stderr)
        return 130
    finally:
        backend.close()
    print(json.dumps({
        "commands": compiled.plan.names, "status": report.status, "events": list(report.events),
        **backend.describe(),
    }), flush=True)
    return 0 if report.ok else 1


if __name__ == "__main__":
    sys.exit(main())
