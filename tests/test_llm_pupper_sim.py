"""The lab's ROS 2 package, as the handout builds and uses it (Route B), over real DDS.

``colcon build --packages-select llm_pupper_sim`` runs (colcon and ament_package from PyPI) in a
copy of the repository's ``src/`` so the checkout gets no build/ install/ log/; then the
installed console scripts are started from ``install/llm_pupper_sim/lib/llm_pupper_sim`` (where
``ros2 run`` looks) in the environment ``source install/setup.bash`` makes, and driven with the
handout's own ``ros2 topic`` strings through ``python -m pupper_bt.topic``. ``ros2 launch`` needs
the ``launch`` package, which is not on PyPI: the launch file is imported against a stub of
``launch``/``launch_ros`` that records what it would start.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
import types
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

from tests.conftest import ROOT
from tests.test_ros2_integration import Proc, ros_env

pytest.importorskip("rclpy")
pytest.importorskip("geometry_msgs.msg")

PACKAGE = ROOT / "src" / "llm_pupper_sim"
BIN = Path(sys.executable).parent
STARTED = "Pupper ROS2 simulator started."
LISTENING = "Listening on /cmd_vel and /pupper/high_level_command."
MARKER_STARTED = "Pupper RViz marker node started."
FIRST_POSE = "pose x=0.00, y=0.00, theta=0.00, state=STAND"
FORWARD = "{linear: {x: 0.2, y: 0.0, z: 0.0}, angular: {x: 0.0, y: 0.0, z: 0.0}}"
TURN = "{linear: {x: 0.0, y: 0.0, z: 0.0}, angular: {x: 0.0, y: 0.0, z: 0.8}}"


def colcon() -> str:
    found = shutil.which("colcon", path=f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}")
    if found is None:
        pytest.skip("colcon is not installed: pip install 'pupper_bt[colcon]'")
    return found


@pytest.fixture(scope="module")
def workspace(tmp_path_factory) -> Path:
    """A copy of the repository's src/ built with the handout's command; returns its root."""
    root = tmp_path_factory.mktemp("lab_9_fall_2025")
    shutil.copytree(PACKAGE, root / "src" / "llm_pupper_sim")
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"}
    result = subprocess.run([colcon(), "build", "--packages-select", "llm_pupper_sim"], cwd=root,
                            env=env, capture_output=True, text=True, timeout=300,
                            stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Finished <<< llm_pupper_sim" in result.stdout
    return root


def sourced_env(root: Path) -> dict[str, str]:
    """The environment after ``source install/setup.bash``, in a fresh ROS domain."""
    base = ros_env()
    result = subprocess.run(["bash", "-c", "source install/setup.bash && env -0"], cwd=root,
                            env=base, capture_output=True, timeout=60, check=True)
    env = dict(item.split("=", 1) for item in result.stdout.decode().split("\0") if "=" in item)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])  # this checkout
    return env


def test_colcon_build_makes_the_handouts_workspace(workspace):
    for name in ("build", "install", "log"):
        assert (workspace / name).is_dir(), name
    assert (workspace / "install" / "setup.bash").is_file()
    install = workspace / "install" / "llm_pupper_sim"
    # Where `ros2 run llm_pupper_sim NAME` and `ros2 launch llm_pupper_sim ...` look.
    for script in ("pupper_sim_node", "pupper_marker_node"):
        assert os.access(install / "lib" / "llm_pupper_sim" / script, os.X_OK), script
    assert (install / "share" / "ament_index" / "resource_index" / "packages" / "llm_pupper_sim").is_file()
    assert (install / "share" / "llm_pupper_sim" / "launch" / "pupper_sim.launch.py").is_file()
    assert (install / "share" / "llm_pupper_sim" / "package.xml").is_file()
    env = sourced_env(workspace)
    assert str(install) in env["AMENT_PREFIX_PATH"].split(os.pathsep)


def test_package_xml_is_format_3_with_the_lab_dependencies():
    root = ET.parse(PACKAGE / "package.xml").getroot()
    assert root.get("format") == "3" and root.findtext("name") == "llm_pupper_sim"
    assert {e.text for e in root.iter("exec_depend")} == {
        "rclpy", "geometry_msgs", "std_msgs", "visualization_msgs", "launch_ros"}
    assert root.find("export").findtext("build_type") == "ament_python"
    assert "script_dir=$base/lib/llm_pupper_sim" in (PACKAGE / "setup.cfg").read_text()


def _stub_launch(monkeypatch) -> list[dict]:
    """Stand-ins for ``launch`` and ``launch_ros.actions`` that record the nodes asked for."""
    nodes: list[dict] = []

    class LaunchDescription:
        def __init__(self, entities=()):
            self.entities = list(entities)

    class Node:
        def __init__(self, **kwargs):
            nodes.append(kwargs)

    launch = types.ModuleType("launch")
    launch.LaunchDescription = LaunchDescription
    launch_ros = types.ModuleType("launch_ros")
    actions = types.ModuleType("launch_ros.actions")
    actions.Node = Node
    launch_ros.actions = actions
    for name, module in (("launch", launch), ("launch_ros", launch_ros),
                         ("launch_ros.actions", actions)):
        monkeypatch.setitem(sys.modules, name, module)
    return nodes


def test_the_installed_launch_file_starts_both_installed_executables(workspace, monkeypatch):
    nodes = _stub_launch(monkeypatch)
    share = workspace / "install" / "llm_pupper_sim" / "share" / "llm_pupper_sim"
    spec = importlib.util.spec_from_file_location("pupper_sim_launch", share / "launch" / "pupper_sim.launch.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    assert len(description.entities) == 2
    assert {(n["package"], n["executable"]) for n in nodes} == {
        ("llm_pupper_sim", "pupper_sim_node"), ("llm_pupper_sim", "pupper_marker_node")}
    assert all(n.get("output") == "screen" for n in nodes)  # the handout reads their lines
    lib = workspace / "install" / "llm_pupper_sim" / "lib" / "llm_pupper_sim"
    assert all((lib / n["executable"]).is_file() for n in nodes)


def topic(env, *args: str, timeout_s: float = 30.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pupper_bt.topic", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout_s,
                          stdin=subprocess.DEVNULL)


def last_pose(sim: Proc) -> tuple[float, float, float, str]:
    line = [line for _, line in sim.drain() if line.startswith("pose ")][-1]
    fields = dict(part.split("=") for part in line.removeprefix("pose ").split(", "))
    return float(fields["x"]), float(fields["y"]), float(fields["theta"]), fields["state"]


def test_the_handouts_manual_tests_on_the_installed_nodes(workspace):
    env = sourced_env(workspace)
    lib = workspace / "install" / "llm_pupper_sim" / "lib" / "llm_pupper_sim"
    sim = Proc([str(lib / "pupper_sim_node")], env)
    marker = Proc([str(lib / "pupper_marker_node")], env)
    try:
        assert sim.wait_line(lambda l: l.strip() != "")[1] == STARTED
        assert sim.wait_line(lambda l: l.strip() != "")[1] == LISTENING
        assert sim.wait_line(lambda l: l.strip() != "")[1] == FIRST_POSE
        assert marker.wait_line(lambda l: l.strip() != "")[1] == MARKER_STARTED

        listed = topic(env, "list")
        assert listed.returncode == 0, listed.stderr
        for name in ("/cmd_vel", "/pupper/high_level_command", "/pupper/sim_pose", "/pupper/marker"):
            assert name in listed.stdout.splitlines(), listed.stdout

        # `ros2 topic pub --rate 10 /cmd_vel ...`: let it run for a few seconds, then Ctrl+C.
        # How far it gets depends on how many Twists arrive in time (discovery, a busy machine:
        # a gap over 0.5 s stops the simulator), so it runs until the simulator reports motion
        # and the checks below compare the pose with the simulator's own account of it.
        pub = Proc([sys.executable, "-m", "pupper_bt.topic", "pub", "--rate", "10", "/cmd_vel",
                    "geometry_msgs/msg/Twist", FORWARD], env)
        pub.wait_line(lambda l: l.startswith("publishing #20:"), timeout_s=30)
        sim.wait_line(lambda l: l.startswith("pose x=") and not l.startswith("pose x=0.00"),
                      timeout_s=30)
        pub.end()
        assert pub.popen.returncode == 0, pub.stderr
        stopped = topic(env, "pub", "--once", "/pupper/high_level_command", "std_msgs/msg/String",
                        "{data: 'STOP'}")
        assert stopped.returncode == 0, stopped.stderr
        assert "publishing #1: std_msgs.msg.String(data='STOP')" in stopped.stdout
        sim.wait_line(lambda l: l.endswith("state=STOP"))
        x, y, theta, _ = last_pose(sim)
        assert x > 0.0 and y == 0.0 and theta == 0.0     # straight ahead (how far: see below)

        pub = Proc([sys.executable, "-m", "pupper_bt.topic", "pub", "--rate", "10", "/cmd_vel",
                    "geometry_msgs/msg/Twist", TURN], env)
        pub.wait_line(lambda l: l.startswith("publishing #10:"), timeout_s=30)
        # turning while it still publishes (on a busy machine discovery can take longer than 1 s)
        sim.wait_line(lambda l: l.startswith("pose") and "theta=0.00" not in l, timeout_s=30)
        pub.end()

        echoed = topic(env, "echo", "/pupper/sim_pose", "--once")
        assert echoed.returncode == 0, echoed.stderr
        fields = dict(line.split(": ") for line in echoed.stdout.splitlines() if ": " in line)
        assert float(fields["x"]) == pytest.approx(x, abs=0.006) and float(fields["theta"]) != 0.0
        assert echoed.stdout.rstrip().endswith("---")
        drawn = topic(env, "echo", "/pupper/marker", "--once")
        assert drawn.returncode == 0, drawn.stderr
        assert "frame_id: odom" in drawn.stdout and "ns: pupper" in drawn.stdout

        sat = topic(env, "pub", "--once", "/pupper/high_level_command", "std_msgs/msg/String",
                    "{data: 'SIT'}")
        assert sat.returncode == 0, sat.stderr
        assert sim.wait_line(lambda l: l.endswith("state=SIT"))[1].startswith(f"pose x={x:.2f}")
        # Sitting, the simulator ignores velocity and says so (the handout is silent here).
        sent = topic(env, "pub", "--times", "5", "--rate", "10", "/cmd_vel",
                     "geometry_msgs/msg/Twist", FORWARD)
        assert sent.returncode == 0, sent.stderr
        sim.wait_line(lambda l: l == "ignored: sitting (MOVE_FORWARD); the robot moves only after STAND")
        sat_x = last_pose(sim)[0]
        state = topic(env, "echo", "/pupper/sim_state", "--once")
        data = json.loads(yaml.safe_load(state.stdout.split("\n---")[0])["data"])
        assert data["ignored_sitting"] >= 5 and data["x_m"] == pytest.approx(sat_x, abs=0.006)
        assert data["high_level_counts"] == {"STOP": 1, "SIT": 1}
        # A stall longer than the simulator's 0.5 s staleness splits a motion in two: the
        # account is of commands in order, however many segments each took.
        segments = data["segments"]
        labels = [s["label"] for i, s in enumerate(segments)
                  if i == 0 or (s["label"], s["kind"]) != (segments[i - 1]["label"], segments[i - 1]["kind"])]
        assert labels == ["MOVE_FORWARD", "STOP", "TURN_LEFT", "SIT", "MOVE_FORWARD"], segments
        assert segments[-1]["kind"] == "ignored"
        # The walk: as far as the simulator says it walked, at 0.2 m/s for as long as it saw Twists.
        walked = [s for s in segments if s["label"] == "MOVE_FORWARD" and s["kind"] == "motion"]
        assert sum(s["forward_m"] for s in walked) == pytest.approx(x, abs=0.006)
        assert all(s["forward_m"] == pytest.approx(0.2 * (s["end_s"] - s["start_s"]), abs=1e-6)
                   for s in walked)
    finally:
        for proc in (sim, marker):
            proc.end()
    # Ended by Ctrl+C: 130, as every pupper_bt entry point (the signal reached it, and it stopped)
    assert sim.popen.returncode == 130 and marker.popen.returncode == 130, sim.stderr + marker.stderr


def test_python_m_pupper_bt_sim_prints_all_three_start_lines_and_serves_the_marker():
    env = ros_env()
    sim = Proc([sys.executable, "-m", "pupper_bt.sim"], env)
    try:
        lines = [sim.wait_line(lambda l: l.strip() != "")[1] for _ in range(4)]
        assert lines == [STARTED, LISTENING, MARKER_STARTED, FIRST_POSE]  # as the handout shows
        drawn = topic(env, "echo", "/pupper/marker", "--once")
        assert drawn.returncode == 0 and "frame_id: odom" in drawn.stdout, drawn.stderr
    finally:
        sim.end()


def test_the_simulator_plots_its_session_on_exit(tmp_path):
    env = ros_env()
    out = tmp_path / "session.svg"
    sim = Proc([sys.executable, "-m", "pupper_bt.sim", "--no-marker", "--plot", str(out)], env)
    try:
        sim.wait_line(lambda l: l.startswith("pose"))
        sent = topic(env, "pub", "--times", "10", "--rate", "10", "/cmd_vel",
                     "geometry_msgs/msg/Twist", FORWARD)
        assert sent.returncode == 0, sent.stderr
        sim.wait_line(lambda l: l.startswith("pose x=") and not l.startswith("pose x=0.00"))
        sim.popen.send_signal(signal.SIGINT)   # Ctrl+C: then it draws (matplotlib takes seconds)
        assert sim.popen.wait(timeout=60) == 130, sim.stderr    # Ctrl+C's code, after the plot
        sim._reader.join(timeout=5)
    finally:
        sim.end()
    assert any(line == f"plot written to {out}" for _, line in sim.drain())
    from tests.test_plot import svg_paths, svg_texts

    assert "segment-1" in svg_paths(out) and "1 MOVE_FORWARD" in svg_texts(out)


def test_built_by_a_python_without_pupper_bt_the_node_runs_in_the_labs_venv(workspace):
    """The handout builds with ROS's colcon (``#!/usr/bin/python3``) before it makes
    ``llm_lab/.venv``: the node then re-runs itself with that venv's Python."""
    base = Path(sys.base_prefix) / "bin" / f"python{sys.version_info.major}.{sys.version_info.minor}"
    if Path(sys.base_prefix) == Path(sys.prefix) or not base.is_file():
        pytest.skip("the suite does not run in a virtualenv")
    env = sourced_env(workspace)
    env.pop("VIRTUAL_ENV", None)
    script = workspace / "install" / "llm_pupper_sim" / "lib" / "llm_pupper_sim" / "pupper_marker_node"
    alone = subprocess.run([str(base), str(script)], env=env, capture_output=True, text=True,
                           timeout=60, stdin=subprocess.DEVNULL)
    assert alone.returncode == 2 and alone.stdout == ""
    assert alone.stderr.startswith(f"error: pupper_bt is not importable by {base}")
    assert len(alone.stderr.strip().splitlines()) == 1
    (workspace / "llm_lab").mkdir(exist_ok=True)
    venv = workspace / "llm_lab" / ".venv"
    venv.symlink_to(Path(sys.prefix), target_is_directory=True)
    try:
        sim = Proc([str(base), str(script.with_name("pupper_sim_node"))], env)
        try:
            assert sim.wait_line(lambda l: l.startswith("Pupper"))[1] == STARTED
            assert sim.wait_line(lambda l: l.startswith("Listening"))[1] == LISTENING
            assert sim.wait_line(lambda l: l.startswith("pose"))[1] == FIRST_POSE
        finally:
            sim.end()
        assert sim.popen.returncode == 130, sim.stderr
    finally:
        venv.unlink()
