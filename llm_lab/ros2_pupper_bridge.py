"""The ROS 2 bridge: the only code that publishes robot commands. The LLM never does.

    LLM output -> sanitize_commands() -> KarelPupper(mode="sim") -> this bridge -> ROS 2 topics

It is pupper_bt's Ros2Backend. The command mapping (from commands_config.json):

    MOVE_FORWARD  -> /cmd_vel linear.x  =  0.20      TURN_LEFT  -> /cmd_vel angular.z =  0.80
    MOVE_BACKWARD -> /cmd_vel linear.x  = -0.20      TURN_RIGHT -> /cmd_vel angular.z = -0.80
    SIT, STAND, WAVE -> /pupper/high_level_command   STOP -> zero velocity + "STOP"

While a motion runs the Twist is re-published at 20 Hz; zero velocity goes out at its end, on STOP,
on Ctrl+C and on exit. Try it by hand with the simulator running (`python -m pupper_bt.sim`):

    python3 ros2_pupper_bridge.py MOVE_FORWARD TURN_LEFT SIT

The names still go through sanitize_commands(): anything else makes the plan STOP; and the plan
keeps the config's limits (max_commands, the motion budget) as every plan does.
"""

import sys

import _pupper_path  # noqa: F401
from pupper_bt import Pipeline, Ros2Backend, sanitize_commands

from _lab import run_safely
from karel_pupper import KarelPupper

__all__ = ["Ros2Backend", "main"]


def main(argv):
    robot = KarelPupper(mode="sim")
    # Names typed by a person, not a parser's answer: checked for form, then planned like a tree
    # file (the same limits as every plan).
    pipeline = Pipeline(parser=None, robot=robot)
    turn = pipeline.plan_commands(sanitize_commands(argv, config=robot.config), name="bridge",
                                  input="bridge")
    plan = turn.plan
    print("Validated commands:", ", ".join(plan.names) + (f"  (refused: {plan.reason})" if plan.refused else ""))
    if plan.refused:
        print(f"refused: {plan.reason}", file=sys.stderr)

    def body():
        done = pipeline.execute(turn)
        report = done.report
        print("Sent:", ", ".join(report.events), f"({report.status})")
        return 0 if report.ok and not plan.refused else 1

    return run_safely(robot, body)

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
