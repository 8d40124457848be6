"""Ros2Backend and the simulator entry point without DDS traffic: construction, errors, isolation.

The traffic itself is tested across processes in test_ros2_integration.py.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from pupper_bt import BackendError, Command, FakeClock
from pupper_bt.backends import make_backend
from pupper_bt.ros2.runtime import DDS_PROFILE_PATH, normalise_namespace, resolve_topic
from tests.conftest import ROOT, subprocess_env


def run_python(code: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60, cwd=ROOT, env=subprocess_env(**env))


@pytest.mark.parametrize("given, expected", [
    ("", ""), (None, ""), ("pupper2", "/pupper2"), ("/pupper2/", "/pupper2"), ("lab/dog_1", "/lab/dog_1"),
])
def test_namespaces_are_normalised(given, expected):
    assert normalise_namespace(given) == expected


@pytest.mark.parametrize("bad", ["2pupper", "pup per", "a//b", "pupper-2", "ü"])
def test_bad_namespaces_are_refused_with_what_to_do(bad):
    with pytest.raises(BackendError, match="invalid ROS namespace .* use letters"):
        normalise_namespace(bad)


def test_topics_resolve_under_the_namespace():
    assert resolve_topic("", "cmd_vel") == "/cmd_vel"
    assert resolve_topic("pupper2", "pupper/high_level_command") == "/pupper2/pupper/high_level_command"
    assert resolve_topic("pupper2", "/absolute") == "/absolute"


def test_construction_imports_no_rclpy_and_touches_nothing():
    # A fresh interpreter: building the backend (and the whole library) must not load rclpy.
    result = run_python(
        "import sys, pupper_bt, pupper_bt.behaviours, pupper_bt.executive\n"
        "from pupper_bt.backends import make_backend\n"
        "from pupper_bt.clock import FakeClock\n"
        "b = make_backend('ros2', clock=FakeClock(), namespace='pupper2')\n"
        "assert not b.bridge.is_open\n"
        "print('rclpy' in sys.modules, b.bridge.cmd_vel_topic)\n"
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["False", "/pupper2/cmd_vel"]


def test_missing_rclpy_is_a_backend_error_with_the_install_hint():
    # rclpy cannot be uninstalled from the shared venv; blocking its import is the narrowest fake.
    result = run_python(
        "import sys; sys.modules['rclpy'] = None\n"
        "from pupper_bt.backends import make_backend\n"
        "from pupper_bt.clock import MonotonicClock\n"
        "from pupper_bt.errors import BackendError\n"
        "b = make_backend('ros2', clock=MonotonicClock())\n"
        "try:\n"
        "    b.connect()\n"
        "except BackendError as exc:\n"
        "    print(exc)\n"
    )
    assert result.returncode == 0, result.stderr
    assert "rclpy is not installed" in result.stdout and "pupper_bt[ros2]" in result.stdout


def test_commands_before_connect_fail_and_stop_is_still_safe(clock):
    backend = make_backend("ros2", clock=clock)
    with pytest.raises(BackendError, match="call connect\\(\\) first"):
        backend.start(Command.MOVE_FORWARD)
    backend.stop()  # never raises, even with no node
    backend.close()
    assert backend.events == ("move forward", "stop")


def test_a_plan_on_an_unconnected_backend_fails_cleanly():
    from pupper_bt import Executive, LanguageToTree, MockParser

    clock = FakeClock()
    backend = make_backend("ros2", clock=clock)
    compiled = LanguageToTree(parser=MockParser(), backend=backend, clock=clock).compile("sit")
    report = Executive(backend=backend, clock=clock).run(compiled.root)
    assert report.status == "FAILURE" and "connect() first" in report.reason


@pytest.mark.parametrize("options, message", [
    ({"republish_hz": 5.0}, "too slow"),
    ({"subscriber_timeout_s": 0}, "must be positive"),
    ({"namespace": "9lives"}, "invalid ROS namespace"),
])
def test_bad_options_are_refused_at_construction(clock, options, message):
    with pytest.raises(BackendError, match=message):
        make_backend("ros2", clock=clock, **options)


def test_rclpy_runs_without_its_signal_handlers():
    # With rclpy's handlers, SIGINT would shut the context down before the stop could be sent.
    pytest.importorskip("rclpy")
    result = run_python(
        "import signal\n"
        "from pupper_bt.ros2.runtime import init_context\n"
        "before = signal.getsignal(signal.SIGINT)\n"
        "ctx = init_context()\n"
        "print(signal.getsignal(signal.SIGINT) is before, ctx.ok())\n"
        "ctx.shutdown()\n",
        ROS_DOMAIN_ID="99", ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["True", "True"]


def test_the_dds_profile_is_used_only_when_the_user_chose_none():
    code = ("import os\nfrom pupper_bt.ros2.runtime import use_dds_profile\n"
            "print(use_dds_profile(), os.environ.get('FASTRTPS_DEFAULT_PROFILES_FILE'))\n")
    env = subprocess_env()
    env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
    env.pop("FASTDDS_DEFAULT_PROFILES_FILE", None)
    chosen = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60, cwd=ROOT, env=env)
    assert chosen.stdout.split() == ["True", str(DDS_PROFILE_PATH)]
    mine = run_python(code, FASTRTPS_DEFAULT_PROFILES_FILE="/etc/my_profile.xml")
    assert mine.stdout.split() == ["False", "/etc/my_profile.xml"]
    cyclone = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             timeout=60, cwd=ROOT, env={**env, "RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"})
    assert cyclone.stdout.split() == ["False", "None"]


def test_sim_rejects_a_bad_rate_with_usage_error():
    result = subprocess.run([sys.executable, "-m", "pupper_bt.sim", "--rate", "0"],
                            capture_output=True, text=True, timeout=60, cwd=ROOT,
                            env=subprocess_env())
    assert result.returncode == 2 and "--rate must be between" in result.stderr


def test_sim_bad_namespace_is_one_line_error():
    result = subprocess.run([sys.executable, "-m", "pupper_bt.sim", "--namespace", "9x"],
                            capture_output=True, text=True, timeout=60, cwd=ROOT,
                            env=subprocess_env())
    assert result.returncode == 2
    assert result.stderr.strip().startswith("error: invalid ROS namespace")
    assert len(result.stderr.strip().splitlines()) == 1


def test_no_listener_message_names_the_namespace_to_start_the_sim_with():
    from pupper_bt.ros2.bridge import NO_LISTENER_MESSAGE

    plain = NO_LISTENER_MESSAGE.format(topic="/cmd_vel", namespace_hint="")
    assert plain.startswith(
        "no simulator or robot is listening on /cmd_vel: start `python -m pupper_bt.sim`")
    spaced = NO_LISTENER_MESSAGE.format(topic="/pupper2/cmd_vel", namespace_hint=" --namespace pupper2")
    assert "start `python -m pupper_bt.sim --namespace pupper2`" in spaced
