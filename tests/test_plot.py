"""--plot: the path as an SVG (parsed back here) or PNG, from the simulator's segments."""

from __future__ import annotations

import json
import math
import re
import xml.etree.ElementTree as ET

import pytest

from pupper_bt.clock import FakeClock
from pupper_bt.kinematics import KinematicModel

from tests.conftest import run_cli

pytest.importorskip("matplotlib")

SVG = "{http://www.w3.org/2000/svg}"


def svg_paths(path) -> dict[str, list[tuple[float, float]]]:
    """{group id: the points of its first path} for the groups the plot names."""
    out = {}
    for group in ET.parse(path).iter(SVG + "g"):
        gid = group.get("id", "")
        if re.match(r"^(segment-\d+|start-pose|end-pose)$", gid):
            d = next(group.iter(SVG + "path")).get("d")
            nums = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", d)]
            out[gid] = list(zip(nums[0::2], nums[1::2]))
    return out


def svg_texts(path) -> list[str]:
    return ["".join(t.itertext()) for t in ET.parse(path).iter(SVG + "text")]


def test_cli_sim_plot_holds_one_path_per_motion_ending_where_the_robot_ended(tmp_path):
    out = tmp_path / "path.svg"
    result = run_cli("--text", "move forward, turn left, move forward", "--backend", "sim",
                     "--parser", "rules", "--no-history", "--json", "--plot", str(out))
    assert result.returncode == 0, result.stderr
    assert f"plot written to {out}" in result.stderr
    pose = json.loads(result.stdout)["pose"]
    paths = svg_paths(out)
    segments = sorted(k for k in paths if k.startswith("segment-"))
    assert segments == ["segment-1", "segment-2", "segment-3"]
    first, turn, last = (paths[k] for k in segments)
    # Continuous: each motion starts where the previous one ended (the turn is on the spot).
    assert first[-1] == pytest.approx(turn[0]) and turn[-1] == pytest.approx(last[0])
    assert turn[0] == pytest.approx(turn[-1])
    # Scale from the first motion (0.20 m along +x); SVG y grows downwards.
    scale = (first[-1][0] - first[0][0]) / 0.20
    assert first[-1][1] == pytest.approx(first[0][1])
    end_x = (last[-1][0] - first[0][0]) / scale
    end_y = -(last[-1][1] - first[0][1]) / scale
    assert end_x == pytest.approx(pose["x_m"], abs=1e-3)
    assert end_y == pytest.approx(pose["y_m"], abs=1e-3)
    assert end_x == pytest.approx(0.2 + 0.2 * math.cos(0.8), abs=1e-3)
    # The last motion points along the final heading, 0.8 rad.
    (x0, y0), (x1, y1) = last[0], last[-1]
    assert math.atan2(-(y1 - y0), x1 - x0) == pytest.approx(0.8, abs=1e-3)
    texts = svg_texts(out)
    for label in ("1 MOVE_FORWARD", "2 TURN_LEFT", "3 MOVE_FORWARD"):
        assert label in texts, texts
    assert "start-pose" in paths and "end-pose" in paths


def test_an_ignored_motion_is_labelled_where_it_happened_and_draws_no_path(tmp_path):
    clock = FakeClock()
    model = KinematicModel(start_s=0.0, motion_names={(0.2, 0.0): "MOVE_FORWARD"})
    model.high_level("SIT", now_s=0.0)
    model.command_velocity(linear_x_mps=0.2, angular_z_radps=0.0, now_s=0.0)
    clock.advance(1.0)
    from pupper_bt.plot import plot_path

    out = plot_path(model.segments(now_s=1.0), tmp_path / "sit.svg")
    texts = svg_texts(out)
    assert "1 SIT" in texts and "2 MOVE_FORWARD (ignored: sitting)" in texts
    assert not [k for k in svg_paths(out) if k.startswith("segment-")]


def test_png_is_a_png(tmp_path):
    out = tmp_path / "path.png"
    result = run_cli("--text", "turn right", "--backend", "sim", "--parser", "rules",
                     "--no-history", "-q", "--plot", str(out))
    assert result.returncode == 0, result.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args, message", [
    (["--backend", "sim", "--plot", "path.pdf"], "use a .svg or .png file name"),
    (["--backend", "mock", "--plot", "path.svg"], "--plot needs --backend sim or ros2"),
])
def test_a_bad_plot_request_is_one_line_and_nothing_moves(tmp_path, args, message):
    args = [a if not a.startswith("path") else str(tmp_path / a) for a in args]
    result = run_cli("--text", "move forward", "--parser", "rules", "--no-history", *args)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [f"error: {result.stderr.strip()[7:]}"]
    assert message in result.stderr
    assert "[MOCK PUPPER]" not in result.stdout and "pose x" not in result.stdout
    assert not list(tmp_path.iterdir())


def test_dry_run_draws_nothing(tmp_path):
    out = tmp_path / "path.svg"
    result = run_cli("--text", "move forward", "--backend", "sim", "--parser", "rules",
                     "--no-history", "--dry-run", "--plot", str(out))
    assert result.returncode == 0, result.stderr
    assert not out.exists()


def test_the_plot_of_the_same_run_is_the_same_file(tmp_path):
    a, b = tmp_path / "a.svg", tmp_path / "b.svg"
    for out in (a, b):
        assert run_cli("--text", "move forward and turn left", "--backend", "sim", "--parser",
                       "rules", "--no-history", "-q", "--plot", str(out)).returncode == 0
    assert a.read_bytes() == b.read_bytes()


def test_cli_ros2_plot_is_drawn_from_the_real_simulators_segments(tmp_path):
    pytest.importorskip("rclpy")
    from tests.test_ros2_integration import Proc, ros_env
    import subprocess
    import sys

    from tests.conftest import ROOT

    env = ros_env()
    sim = Proc([sys.executable, "-m", "pupper_bt.sim", "--no-marker"], env)
    out = tmp_path / "ros2.svg"
    try:
        sim.wait_line(lambda l: l.startswith("pose"))
        # Something already happened on this simulator: the plot shows this run only.
        first = subprocess.run([sys.executable, "-m", "pupper_bt.run", "--backend", "ros2",
                                "--parser", "rules", "--no-history", "-q", "--text", "turn right"],
                               cwd=ROOT, env=env, capture_output=True, text=True, timeout=120,
                               stdin=subprocess.DEVNULL)
        assert first.returncode == 0, first.stderr
        result = subprocess.run([sys.executable, "-m", "pupper_bt.run", "--backend", "ros2",
                                 "--parser", "rules", "--no-history", "--json", "--plot", str(out),
                                 "--text", "move forward and turn left"], cwd=ROOT, env=env,
                                capture_output=True, text=True, timeout=120,
                                stdin=subprocess.DEVNULL)
    finally:
        sim.end()
    assert result.returncode == 0, result.stderr
    state = json.loads(result.stdout)["ros2"]["sim_state"]
    paths = svg_paths(out)
    segments = sorted(k for k in paths if k.startswith("segment-"))
    assert len(segments) == 2, segments             # not the earlier turn right
    forward, turn = (paths[k] for k in segments)
    texts = svg_texts(out)
    assert any(t.endswith(" MOVE_FORWARD") for t in texts) and any(t.endswith(" TURN_LEFT") for t in texts)
    # The forward step starts facing -0.8 rad (after the earlier turn right).
    (x0, y0), (x1, y1) = forward[0], forward[-1]
    assert math.atan2(-(y1 - y0), x1 - x0) == pytest.approx(-0.8, abs=0.12)
    assert turn[0] == pytest.approx(turn[-1]) and turn[0] == pytest.approx(forward[-1])
    assert state["theta_rad"] == pytest.approx(0.0, abs=0.2)


def test_ros2_plot_without_a_simulator_fails_before_anything_moves(tmp_path):
    """A real robot listens on /cmd_vel but reports nothing to draw from: one line, no motion."""
    pytest.importorskip("rclpy")
    import subprocess
    import sys

    from tests.conftest import ROOT
    from tests.test_ros2_integration import Proc, ros_env

    env = ros_env()
    robot = Proc([sys.executable, "-m", "pupper_bt.topic", "echo", "/cmd_vel",
                  "geometry_msgs/msg/Twist"], env)   # stands in for the robot's subscriber
    out = tmp_path / "robot.svg"
    try:
        result = subprocess.run([sys.executable, "-m", "pupper_bt.run", "--backend", "ros2",
                                 "--parser", "rules", "--no-history", "--plot", str(out),
                                 "--text", "move forward"], cwd=ROOT, env=env,
                                capture_output=True, text=True, timeout=120,
                                stdin=subprocess.DEVNULL)
    finally:
        robot.end()
    assert result.returncode == 2, result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert errors == [result.stderr.strip().splitlines()[-1]] and len(errors) == 1
    assert "no simulator report on /pupper/sim_state" in errors[0]
    heard = [line for _, line in robot.drain()]
    assert "x: 0.2" not in heard and not out.exists()
