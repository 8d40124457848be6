"""The "Simulator behavior" column: built from the simulator's own segments and counters, with a
path plot per row; --backend sim in process, --backend ros2 from the real simulator node."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from pupper_bt.evaluate.live import describe_change
from pupper_bt.kinematics import KinematicModel

from tests.conftest import ROOT, subprocess_env
from tests.test_ros2_integration import ros  # noqa: F401  (the fixture: a simulator per test)

NAMES = {(0.2, 0.0): "MOVE_FORWARD", (0.0, 0.8): "TURN_LEFT", (0.0, -0.8): "TURN_RIGHT",
         (-0.2, 0.0): "MOVE_BACKWARD"}


def state(model: KinematicModel, t: float) -> dict:
    return {**model.pose(t).to_dict(), **model.counts()}


def motion(model: KinematicModel, v: float, w: float, start: float, duration: float) -> float:
    """(v, w) re-sent every 0.1 s, as a bridge does, then zero."""
    for i in range(round(duration / 0.1)):
        model.command_velocity(linear_x_mps=v, angular_z_radps=w, now_s=start + 0.1 * i)
    model.command_velocity(linear_x_mps=0.0, angular_z_radps=0.0, now_s=start + duration)
    return start + duration


def test_a_forward_step_after_a_turn_is_forward_for_the_robot_whatever_the_world_says():
    model = KinematicModel(start_s=0.0, motion_names=NAMES)
    t = motion(model, 0.0, 0.8, 0.0, 1.0)
    t = motion(model, 0.0, 0.8, t, 1.0)
    t = motion(model, 0.0, 0.8, t, 1.0)          # facing 2.4 rad: "forward" is -x in the world
    before = state(model, t)
    t = motion(model, 0.2, 0.0, t, 1.0)
    text = describe_change(before, state(model, t), model.segments(after=before["segments_total"]))
    assert text.startswith("MOVE_FORWARD: forward +0.20 m, left +0.00 m, turn +0.00 rad; pose x -0.15 m")


def test_a_right_turn_reads_minus_0_80_not_plus_5_48():
    model = KinematicModel(start_s=0.0, motion_names=NAMES)
    before = state(model, 0.0)
    t = motion(model, 0.0, -0.8, 0.0, 1.0)
    text = describe_change(before, state(model, t), model.segments())
    assert text == "TURN_RIGHT: forward +0.00 m, left +0.00 m, turn -0.80 rad; theta -0.80 rad"


def test_sitting_ignores_velocity_and_the_column_says_so():
    model = KinematicModel(start_s=0.0, motion_names=NAMES)
    model.high_level("SIT", now_s=0.0)
    before = state(model, 0.0)
    t = motion(model, 0.2, 0.0, 0.0, 1.0)
    assert describe_change(before, state(model, t), model.segments(after=1)) == \
        "MOVE_FORWARD ignored: sitting"


def test_received_is_never_truncated_after_twenty_commands():
    model = KinematicModel(start_s=0.0)
    for i in range(25):
        model.high_level("STAND", now_s=float(i))
    before = state(model, 25.0)
    model.high_level("SIT", now_s=25.0)
    after = state(model, 25.0)
    assert describe_change(before, after, model.segments(after=25)) == \
        "received SIT; state STAND -> SIT; no motion received"
    # A simulator that sends no segments: the counters still name what arrived.
    assert describe_change(before, after) == "received SIT; state STAND -> SIT; no motion received"


def test_wave_is_reported_as_a_gesture_that_ended():
    model = KinematicModel(start_s=0.0)
    before = state(model, 0.0)
    model.high_level("WAVE", now_s=0.0)
    after = state(model, 2.0)
    assert describe_change(before, after, model.segments()) == \
        "received WAVE (2.0 s gesture); no motion received"


CASES = ("command,expected\nMove forward.,MOVE_FORWARD\nTurn left.,TURN_LEFT\n"
         "Sit down.,SIT\nMove forward.,MOVE_FORWARD\n")


def evaluate(tmp_path, backend: str, env=None) -> tuple[dict[str, str], list[str]]:
    cases = tmp_path / "cases.csv"
    cases.write_text(CASES)
    out = tmp_path / backend
    result = subprocess.run(
        [sys.executable, "-m", "pupper_bt.evaluate", "--cases", str(cases), "--llm", "rules",
         "--backend", backend, "--out", str(out)], cwd=ROOT, env=env or subprocess_env(),
        capture_output=True, text=True, timeout=180, stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stderr
    # the table rows, after the header that names the parser, model, server, backend and date
    lines = [l for l in (out / "simulator_pipeline.md").read_text().splitlines() if l.startswith("|")][2:]
    cells = [line.split(" | ")[-1].rstrip(" |") for line in lines]
    for cell in cells:
        link = re.search(r"\[path\]\((plots/[a-z0-9_]+\.svg)\)", cell)
        assert link and (out / link[1]).is_file(), cell
    return dict(zip([line.split(" | ")[0].lstrip("| ") for line in lines], cells)), cells


def test_evaluate_backend_sim_builds_the_column_and_one_plot_per_row(tmp_path):
    from tests.test_plot import svg_paths

    _, cells = evaluate(tmp_path, "sim")
    assert cells[0].startswith("MOVE_FORWARD: forward +0.20 m, left +0.00 m, turn +0.00 rad; "
                               "pose x +0.20 m, y +0.00 m")
    assert cells[1].startswith("TURN_LEFT: forward +0.00 m, left +0.00 m, turn +0.80 rad; theta +0.80 rad")
    assert cells[2].startswith("received SIT; state STAND -> SIT; no motion received")
    # The second "Move forward." finds the robot sitting: no STAND nobody planned is sent, and
    # the row says the motion was ignored (issue 18.1).
    assert cells[3].startswith("(sitting from the row before: motion is ignored until a STAND) "
                               "MOVE_FORWARD ignored: sitting")
    for name, drawn in (("1_move_forward", 1), ("2_turn_left", 1), ("3_sit_down", 0),
                        ("4_move_forward", 0)):
        plot = tmp_path / "sim" / "plots" / f"{name}.svg"
        assert len([k for k in svg_paths(plot) if k.startswith("segment-")]) == drawn, name


def test_evaluate_backend_ros2_agrees_with_backend_sim(ros, tmp_path):  # noqa: F811
    ros.up()
    _, sim_cells = evaluate(tmp_path, "sim")
    _, ros_cells = evaluate(tmp_path, "ros2", env=ros.env)
    numbers = re.compile(r"[+-]\d+\.\d+")
    for sim_cell, ros_cell in zip(sim_cells, ros_cells):
        words = lambda cell: numbers.sub("N", cell.split(" ([path]")[0])  # noqa: E731
        assert words(ros_cell) == words(sim_cell)
        for a, b in zip(numbers.findall(sim_cell), numbers.findall(ros_cell)):
            # across processes one late simulator callback is 50 ms of motion: 0.01 m or 0.04 rad
            assert float(b) == pytest.approx(float(a), abs=0.08), (sim_cell, ros_cell)
