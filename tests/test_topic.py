"""python -m pupper_bt.topic: YAML message strings onto real message classes, and its errors.

Against the simulator over real DDS: tests/test_llm_pupper_sim.py.
"""

from __future__ import annotations

import pytest

pytest.importorskip("rclpy")
pytest.importorskip("geometry_msgs.msg")

from pupper_bt.errors import InputError  # noqa: E402
from pupper_bt.ros2.topic_msg import (  # noqa: E402
    fill_message, message_class, message_to_yaml, parse_values, type_name,
)
from pupper_bt.topic import main  # noqa: E402

HANDOUT_FORWARD = "{linear: {x: 0.2, y: 0.0, z: 0.0}, angular: {x: 0.0, y: 0.0, z: 0.0}}"
HANDOUT_TURN = "{linear: {x: 0.0, y: 0.0, z: 0.0}, angular: {x: 0.0, y: 0.0, z: 0.8}}"


def build(type_: str, values: str):
    return fill_message(message_class(type_)(), parse_values(values))


def test_the_handouts_twists_and_strings_fill_real_messages():
    forward = build("geometry_msgs/msg/Twist", HANDOUT_FORWARD)
    assert (forward.linear.x, forward.angular.z) == (0.2, 0.0)
    turn = build("geometry_msgs/msg/Twist", HANDOUT_TURN)
    assert (turn.linear.x, turn.angular.z) == (0.0, 0.8)
    for word in ("STOP", "SIT"):
        assert build("std_msgs/msg/String", "{data: '%s'}" % word).data == word


def test_integers_for_doubles_partial_messages_and_the_short_type_name():
    twist = build("geometry_msgs/Twist", "{linear: {x: 1}}")
    assert twist.linear.x == 1.0 and isinstance(twist.linear.x, float) and twist.angular.z == 0.0
    assert type_name(type(twist)) == "geometry_msgs/msg/Twist"
    assert build("std_msgs/msg/String", "").data == ""


def test_sequences_of_messages_and_integer_fields():
    marker = build("visualization_msgs/msg/Marker",
                   "{id: 3, ns: pupper, points: [{x: 1.0}, {y: 2}], header: {frame_id: odom}}")
    assert marker.id == 3 and marker.ns == "pupper" and marker.header.frame_id == "odom"
    assert [(p.x, p.y) for p in marker.points] == [(1.0, 0.0), (0.0, 2.0)]


def test_yaml_out_reads_back_in():
    marker = build("visualization_msgs/msg/Marker", "{id: 7, pose: {position: {x: 0.5}}, "
                                                    "points: [{z: 1.5}], text: hello}")
    again = fill_message(message_class("visualization_msgs/msg/Marker")(),
                         parse_values(message_to_yaml(marker)))
    assert again == marker
    assert message_to_yaml(build("geometry_msgs/msg/Pose2D", "{x: 0.2}")) == \
        "x: 0.2\ny: 0.0\ntheta: 0.0"


@pytest.mark.parametrize("type_, values, expected", [
    ("geometry_msgs/msg/Twist", "{linear: {w: 1.0}}", "unknown field 'w' in linear: its fields are x, y, z"),
    ("geometry_msgs/msg/Twist", "{speed: 1.0}", "unknown field 'speed' in geometry_msgs/msg/Twist"),
    ("geometry_msgs/msg/Twist", "{linear: {x: fast}}", "linear.x is a double: give a number"),
    ("geometry_msgs/msg/Twist", "{linear: 0.2}", "linear is a geometry_msgs/Vector3 message"),
    ("geometry_msgs/msg/Twist", "{linear: {x: .inf}}", "give a finite number"),
    ("geometry_msgs/msg/Twist", "{linear: {x: 0.2}", "is not valid YAML"),
    ("geometry_msgs/msg/Twist", "[1, 2]", "must be a YAML mapping of fields"),
    ("visualization_msgs/msg/Marker", "{id: 2.5}", "id is an integer (int32): give a whole number"),
    ("visualization_msgs/msg/Marker", "{id: 99999999999}", "bad value 99999999999 for id (int32)"),
    ("visualization_msgs/msg/Marker", "{points: {x: 1}}", "points is a list"),
    ("geometry_msgs/msg/Twis", "{}", "geometry_msgs/msg has no Twis"),
    ("nosuch_msgs/msg/Twist", "{}", "no message package 'nosuch_msgs' is installed"),
    ("Twist", "{}", "write it as package/msg/Name"),
])
def test_bad_types_fields_and_values_are_one_line_errors(type_, values, expected):
    with pytest.raises(InputError) as caught:
        build(type_, values)
    message = str(caught.value)
    assert expected in message and "\n" not in message


def test_the_cli_refuses_bad_input_in_one_line_before_ros_starts(capsys):
    code = main(["pub", "--once", "/cmd_vel", "geometry_msgs/msg/Twist", "{linear: {q: 1}}"])
    captured = capsys.readouterr()
    assert code == 2 and captured.out == ""
    assert captured.err.strip().splitlines() == [
        "error: unknown field 'q' in linear: its fields are x, y, z"]
    assert main(["pub", "--rate", "0", "/cmd_vel", "geometry_msgs/msg/Twist"]) == 2
    assert "--rate must be between 0 and 1000 Hz" in capsys.readouterr().err


def test_echo_without_a_publisher_says_what_to_start(capsys, monkeypatch):
    from tests.test_ros2_integration import ros_env

    for key, value in ros_env().items():
        if key.startswith("ROS_"):
            monkeypatch.setenv(key, value)
    code = main(["echo", "/pupper/nothing_here", "--wait-s", "0.3"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith("error: no publisher on /pupper/nothing_here after 0.3 s")


def test_every_topic_command_in_the_readmes_parses_and_builds_its_message():
    import re
    import shlex

    from pupper_bt.topic import build_arg_parser
    from tests.conftest import ROOT

    found = 0
    for readme in (ROOT / "README.md", ROOT / "llm_lab" / "README.md"):
        for line in readme.read_text(encoding="utf-8").splitlines():
            match = re.search(r"(?:python -m pupper_bt\.topic|ros2 topic) (pub .*|echo .*|list(?: .*)?)$",
                              line.split("  #")[0].strip().strip("`|"))
            if not match or "..." in match[1]:
                continue
            args = build_arg_parser().parse_args(shlex.split(match[1].split("`")[0]))
            if args.verb == "pub":
                build(args.message_type, args.values)
            found += 1
    assert found >= 6
