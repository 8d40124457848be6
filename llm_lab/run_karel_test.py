"""Step 1 of the lab: check the high-level Pupper API in mock mode.

    python3 run_karel_test.py
    [MOCK PUPPER] stand
    [MOCK PUPPER] move forward
    [MOCK PUPPER] turn left
    [MOCK PUPPER] wave
    [MOCK PUPPER] sit
    [MOCK PUPPER] stop
"""

import sys

from _lab import run_safely
from karel_pupper import KarelPupper


def main():
    robot = KarelPupper(mode="mock")

    def body():
        # A command removed from commands_config.json stops the test here with one line.
        for step in (robot.stand, robot.move_forward, robot.turn_left, robot.wave, robot.sit, robot.stop):
            if not step().ok:
                return 1
        return 0

    return run_safely(robot, body)


if __name__ == "__main__":
    sys.exit(main())
