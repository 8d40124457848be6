"""The lab's last step, on the (emulated) real robot, run as the lab README says to run it:
``python3 run_sim_llm_pipeline.py --mode real --parser rules`` (type: stand up / walk forward / sit
down) and ``python3 run_voice_sim_pipeline.py --mode real ...`` from inside llm_lab/, at a terminal.

The terminal is a real one: the script's stdin, stdout and stderr are one pty that is its
controlling terminal, so it reads the y/N the way it would from a person, and a typed Ctrl+C is the
kernel's SIGINT. Each answer is typed only once the question is on the screen. The robot is
``python -m pupper_bt.emulator`` in its own process over DDS (tests/emulator_fixture.py); what is
asserted is what the emulator observed (its state topic: controllers, pose, the Twist the walking
controller holds, the animations played), never how long anything took. Every wait is bounded
(60 s or more where a script must load the speech model at load 8 on 2 cores).
"""

from __future__ import annotations

import fcntl
import os
import pty
import re
import shutil
import signal
import subprocess
import sys
import termios
import threading

import pytest

from pupper_bt.clock import MonotonicClock
from tests.conftest import ROOT
from tests.emulator_fixture import emulator  # noqa: F401

CLOCK = MonotonicClock()
LAB = ROOT / "llm_lab"
OURS = "/llm_cmd_vel"
SIT_ANIMATION = "stand_sit_stand_recording_2025-09-03_12-46-36_0"
ZERO = [0.0, 0.0, 0.0]
WAIT_S = 60.0
# A script's start (rclpy, the robot's discovery) and the voice script's model load, at load 8.
START_S = 120.0
ASK = "[y/N]"
PROMPT = "Command> "


def _controlling_terminal() -> None:  # in the child, after setsid(): fd 0 (the pty) becomes its tty
    fcntl.ioctl(0, termios.TIOCSCTTY, 0)


class Terminal:
    """A lab script run from a shell: ``python3 SCRIPT ARGS`` in llm_lab/ with the pty as its
    terminal. ``expect`` waits for text on the screen, ``type`` types a line, ``ctrl_c`` presses it."""

    def __init__(self, script: str, *args: str, env: dict[str, str]) -> None:
        master, slave = pty.openpty()
        self._master = master
        self.popen = subprocess.Popen([sys.executable, script, *args], cwd=LAB, env=env,
                                      stdin=slave, stdout=slave, stderr=slave,
                                      start_new_session=True, preexec_fn=_controlling_terminal)
        os.close(slave)
        self._screen = ""
        self._seen = 0  # how much of the screen expect() has consumed
        self._changed = threading.Condition()
        self._closed = False  # the script's side of the terminal is gone (it exited)
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        while True:
            try:
                chunk = os.read(self._master, 4096)
            except OSError:  # the script exited and closed its side
                chunk = b""
            with self._changed:
                if not chunk:
                    self._closed = True
                    self._changed.notify_all()
                    return
                self._screen += chunk.decode("utf-8", "replace").replace("\r\n", "\n")
                self._changed.notify_all()

    @property
    def screen(self) -> str:
        with self._changed:
            return self._screen

    def expect(self, text: str, timeout_s: float = WAIT_S) -> str:
        """Wait until ``text`` appears after what was expected before; the screen up to its end."""
        deadline = CLOCK.now() + timeout_s
        with self._changed:
            while True:
                found = self._screen.find(text, self._seen)
                if found >= 0:
                    shown = self._screen[self._seen:found + len(text)]
                    self._seen = found + len(text)
                    return shown
                remaining = deadline - CLOCK.now()
                if remaining <= 0 or self._closed:
                    raise AssertionError(f"{text!r} not on the screen within {timeout_s} s "
                                         f"(exit {self.popen.poll()}); the screen:\n{self._screen[-4000:]}")
                self._changed.wait(min(remaining, 0.5))

    def type(self, line: str) -> None:
        os.write(self._master, (line + "\n").encode())

    def ctrl_c(self) -> None:
        os.write(self._master, b"\x03")  # the line discipline turns it into SIGINT for the script

    def finish(self, timeout_s: float = WAIT_S) -> int:
        try:
            return self.popen.wait(timeout=timeout_s)
        finally:
            self.close()

    def close(self) -> None:
        if self._master < 0:
            return
        if self.popen.poll() is None:
            os.killpg(self.popen.pid, signal.SIGKILL)
            self.popen.wait(timeout=10)
        with self._changed:  # let the reader see the end of the output before the pty goes
            self._changed.wait_for(lambda: self._closed, timeout=10)
        os.close(self._master)
        self._master = -1


@pytest.fixture
def robot(emulator, tmp_path):  # noqa: F811 - the fixture, imported above
    """The emulated Pupper v3 and the environment a student's shell would have next to it."""
    run = emulator()
    env = dict(run.env, PUPPER_BT_HISTORY=str(tmp_path / "history.jsonl"), TERM="dumb")
    env.pop("PYTHONPATH", None)  # from llm_lab/ the scripts find pupper_bt themselves
    run.lab_env = env
    terminals: list[Terminal] = []

    def start(script: str, *args: str) -> Terminal:
        terminal = Terminal(script, *args, env=env)
        terminals.append(terminal)
        return terminal

    run.terminal = start
    yield run
    for terminal in terminals:
        terminal.close()


def fresh(run) -> dict:
    """A state the emulator published after this call: what it observed up to now."""
    return run.wait_state(lambda s: True, timeout_s=WAIT_S)


def moved_nothing(state: dict) -> None:
    assert state["switch_calls"] == 0 and state["animations_started"] == 0, state
    # Only the broadcasters (state readers, active from start) are on: no walking, no animation.
    active = {name for name, value in state["controllers"].items() if value == "active"}
    assert active <= {"imu_sensor_broadcaster", "joint_state_broadcaster"}, active
    assert state["x_m"] == 0.0 and state["theta_rad"] == 0.0
    assert state["held_command"] in (None, ZERO) and state["last_cmd_vel"] in (None, ZERO)


def walking_with_ours(state: dict) -> bool:
    return state.get("active_source") == OURS and state.get("linear_x_mps", 0.0) > 0.3


def test_typed_commands_drive_the_robot_after_each_yes(robot):
    lab = robot.terminal("run_sim_llm_pipeline.py", "--mode", "real", "--parser", "rules")
    lab.expect(PROMPT, START_S)
    lab.type("stand up")
    asked = lab.expect(ASK)
    assert "On the real robot: STAND - travel 0.00 m, rotation 0.00 rad" in asked
    assert robot.state()["switch_calls"] == 0  # nothing happens before the yes
    lab.type("y")
    lab.expect(PROMPT)
    stood = fresh(robot)
    assert stood["controllers"]["neural_controller"] == "active"
    assert stood["recent_switches"][-1]["activate"] == ["neural_controller"]

    lab.type("walk forward")
    assert "On the real robot: MOVE_FORWARD - travel 0.40 m" in lab.expect(ASK)
    lab.type("y")
    shown = lab.expect(PROMPT)
    assert "Validated commands: MOVE_FORWARD" in shown
    walked = robot.wait_state(lambda s: s["held_command"] == ZERO and s["active_source"] == "none",
                              timeout_s=WAIT_S)
    assert walked["x_m"] > 0.2 and abs(walked["y_m"]) < 0.05
    # The walking controller was given the profile's forward speed through the mux, then zero.
    assert 0.4 in [round(m["vx"], 2) for m in robot.wire("cmd_vel")]
    assert walked["last_cmd_vel"] == ZERO

    lab.type("sit down")
    assert "On the real robot: SIT" in lab.expect(ASK)
    lab.type("y")
    assert "Validated commands: SIT" in lab.expect(PROMPT)
    sat = fresh(robot)
    assert [a["name"] for a in sat["recent_animations"]] == [SIT_ANIMATION]
    lab.type("quit")
    assert lab.finish() == 0, lab.screen


def test_a_no_moves_nothing(robot):
    lab = robot.terminal("run_sim_llm_pipeline.py", "--mode", "real", "--parser", "rules")
    lab.expect(PROMPT, START_S)
    lab.type("stand up and walk forward")
    assert "On the real robot: STAND, MOVE_FORWARD - travel 0.40 m" in lab.expect(ASK)
    lab.type("n")
    shown = lab.expect(PROMPT)
    assert "Validated commands: STOP" in shown and "not confirmed (STAND, MOVE_FORWARD)" in shown
    moved_nothing(fresh(robot))
    lab.type("quit")
    assert lab.finish() == 0, lab.screen
    moved_nothing(fresh(robot))


@pytest.mark.parametrize("stdin", ["devnull", "piped yes"])
def test_without_a_terminal_the_script_refuses_in_one_line_and_nothing_moves(robot, stdin):
    result = subprocess.run(
        [sys.executable, "run_sim_llm_pipeline.py", "--mode", "real", "--parser", "rules", "stand up"],
        cwd=LAB, env=robot.lab_env, capture_output=True, text=True, timeout=START_S,
        **({"stdin": subprocess.DEVNULL} if stdin == "devnull" else {"input": "y\n"}))
    assert result.returncode == 2
    assert result.stderr.splitlines() == [
        "error: the real robot runs only with a person at the terminal to confirm each plan "
        "(stdin is not a terminal): run it interactively"]
    assert "Validated commands" not in result.stdout
    state = fresh(robot)
    moved_nothing(state)
    assert state["list_calls"] == 0  # it did not even look for the robot


def test_ctrl_c_mid_walk_stops_the_robot(robot):
    lab = robot.terminal("run_sim_llm_pipeline.py", "--mode", "real", "--parser", "rules")
    lab.expect(PROMPT, START_S)
    lab.type("stand up and walk forward three times")
    lab.expect(ASK)
    lab.type("y")
    robot.wait_state(walking_with_ours, timeout_s=WAIT_S * 1.5)
    lab.ctrl_c()
    # Our own zero Twist reaches the controller while our input still holds the mux: the script
    # stopped the robot, it did not leave it to the mux's timeout.
    stopped = robot.wait_state(lambda s: s["held_command"] == ZERO, timeout_s=WAIT_S)
    assert stopped["active_source"] == OURS and stopped["last_cmd_vel"] == ZERO
    lab.expect("interrupted: the robot was stopped")
    assert lab.finish() == 130, lab.screen
    assert fresh(robot)["held_command"] == ZERO


# -- the handout's last step: voice on the real robot --------------------------------------------

def _voice_available() -> str | None:
    try:
        import faster_whisper  # noqa: F401
    except ImportError:
        return "faster_whisper is not installed"
    if shutil.which("espeak-ng") is None:
        return "espeak-ng is not installed (the project set-up installs it)"
    return None


@pytest.fixture(scope="module")
def spoken(tmp_path_factory):
    reason = _voice_available()
    if reason:
        pytest.skip(reason)
    from pupper_bt.evaluate.live import synthesize

    folder = tmp_path_factory.mktemp("spoken_real")
    return {
        "stand": synthesize("Stand up.", folder / "stand_up.wav", voice="en-us"),
        "forward": synthesize("Move forward.", folder / "move_forward.wav", voice="en-us+f3"),
        "sit": synthesize("Turn left and sit.", folder / "turn_left_and_sit.wav", voice="en-us"),
        "wall": synthesize("Run into the wall.", folder / "run_into_the_wall.wav", voice="en-gb"),
    }


def test_spoken_commands_drive_the_robot_after_each_yes(robot, spoken):
    # The README's `--record 4` is the microphone, which this machine lacks: the same script with
    # the recordings a student would make of the handout's spoken commands.
    lab = robot.terminal("run_voice_sim_pipeline.py", "--mode", "real", "--parser", "rules", "--audio",
                         *(str(spoken[k]) for k in ("stand", "forward", "sit", "wall")))
    asked = lab.expect(ASK, START_S)
    assert "Transcription: Stand up." in asked and "On the real robot: STAND -" in asked
    lab.type("y")
    asked = lab.expect(ASK, WAIT_S)
    assert "Transcription: Move forward." in asked and "On the real robot: MOVE_FORWARD -" in asked
    assert fresh(robot)["controllers"]["neural_controller"] == "active"
    lab.type("y")
    asked = lab.expect(ASK, WAIT_S)
    assert "Transcription: Turn left and sit." in asked
    assert "On the real robot: TURN_LEFT, SIT - travel 0.00 m" in asked
    walked = fresh(robot)
    assert walked["x_m"] > 0.2 and walked["held_command"] == ZERO
    lab.type("y")
    # Run into the wall: STOP, which is not asked about (stopping is always allowed). tiny.en hears
    # this en-gb voice's "wall" as "world" with the robot's vocabulary: STOP either way.
    shown = lab.expect("Validated commands: STOP", WAIT_S)
    assert "Transcription: Run into the w" in shown and ASK not in shown
    assert lab.finish(WAIT_S) == 0, lab.screen
    state = fresh(robot)
    assert state["theta_rad"] > 0.5  # turned left
    assert [a["name"] for a in state["recent_animations"]] == [SIT_ANIMATION]
    # SIT's animation took the legs from the walking controller; the last Twist it got was zero.
    assert state["last_cmd_vel"] == ZERO and state["x_m"] > 0.2
    assert re.search(r"Validated commands: TURN_LEFT, SIT\n", lab.screen)


def test_spoken_command_refused_with_no_moves_nothing(robot, spoken):
    lab = robot.terminal("run_voice_sim_pipeline.py", "--mode", "real", "--parser", "rules",
                         "--audio", str(spoken["stand"]))
    lab.expect(ASK, START_S)
    lab.type("n")
    assert "Validated commands: STOP" in lab.expect("Validated commands: STOP", WAIT_S)
    assert lab.finish(WAIT_S) == 0, lab.screen
    moved_nothing(fresh(robot))


def test_the_voice_script_without_a_terminal_refuses_and_nothing_moves(robot, spoken):
    result = subprocess.run(
        [sys.executable, "run_voice_sim_pipeline.py", "--mode", "real", "--parser", "rules",
         "--audio", str(spoken["stand"])], cwd=LAB, env=robot.lab_env, stdin=subprocess.DEVNULL,
        capture_output=True, text=True, timeout=START_S)
    assert result.returncode == 2
    assert result.stderr.splitlines() == [
        "error: the real robot runs only with a person at the terminal to confirm each plan "
        "(stdin is not a terminal): run it interactively"]
    moved_nothing(fresh(robot))


# -- karel_pupper.py on the robot: the handout's robot.stand(), robot.move_forward(), ... ------------

# What a student runs to try the real backend of karel_pupper.py, from llm_lab/.
KAREL = """
from karel_pupper import KarelPupper
robot = KarelPupper(mode="real")
for step in (robot.stand, robot.move_forward, robot.turn_left, robot.sit, robot.stop):
    print(f"{step.__name__}: {step().status}")
robot.close()
"""


def test_karel_pupper_methods_ask_before_each_plan(robot):
    lab = robot.terminal("-c", KAREL)
    assert "On the real robot: STAND -" in lab.expect(ASK, START_S)
    lab.type("y")
    assert "stand: SUCCESS" in lab.expect(ASK)
    assert fresh(robot)["controllers"]["neural_controller"] == "active"
    lab.type("y")
    assert "move_forward: SUCCESS" in lab.expect(ASK)
    lab.type("n")  # TURN_LEFT: not confirmed, so it runs STOP and is not reported done
    assert "turn_left: FAILURE" in lab.expect(ASK)
    lab.type("y")
    shown = lab.expect("stop: SUCCESS")
    assert "sit: SUCCESS" in shown and ASK not in shown  # a bare STOP is never asked about
    assert lab.finish() == 0, lab.screen
    state = fresh(robot)
    assert state["x_m"] > 0.2 and abs(state["theta_rad"]) < 0.05  # walked, did not turn
    assert [a["name"] for a in state["recent_animations"]] == [SIT_ANIMATION]
    assert state["held_command"] in (None, ZERO)


def test_karel_pupper_without_a_terminal_refuses_and_nothing_moves(robot):
    result = subprocess.run([sys.executable, "-c", KAREL], cwd=LAB, env=robot.lab_env,
                            stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=START_S)
    assert result.returncode != 0 and "stand:" not in result.stdout
    assert result.stderr.splitlines() == [
        "error: the real robot runs only with a person at the terminal to confirm each plan "
        "(stdin is not a terminal): run it interactively"]
    state = fresh(robot)
    moved_nothing(state)
    assert state["list_calls"] == 0


def _microphone_playing(folder, speech):
    """A HOME whose ~/.asoundrc makes ALSA's default capture device read ``speech`` (ALSA's file
    plugin, raw 16 kHz mono s16 after 0.5 s of silence, padded to 5 s): sounddevice and PortAudio
    record from the "microphone" for real, and it says what a student would say into it."""
    pytest.importorskip("sounddevice")
    if shutil.which("sox") is None:
        pytest.skip("sox is not installed (the project set-up installs it)")
    raw = folder / "microphone.raw"
    subprocess.run(["sox", str(speech), "-r", "16000", "-c", "1", "-b", "16", "-e", "signed-integer",
                    "-t", "raw", str(raw), "pad", "0.5", "5"], check=True, timeout=60)
    (folder / ".asoundrc").write_text(
        'pcm.!default { type asym; playback.pcm "null"; capture.pcm "microphone" }\n'
        'pcm.microphone { type file; slave.pcm "null"; file "/dev/null"; '
        f'infile "{raw}"; format "raw" }}\n')
    return folder


def test_record_repeat_on_the_robot_as_the_readme_says(robot, spoken, tmp_path):
    # The README's command, word for word; only the sound card is a recording.
    robot.lab_env["HOME"] = str(_microphone_playing(tmp_path, spoken["stand"]))
    lab = robot.terminal("run_voice_sim_pipeline.py", "--mode", "real", "--record", "4", "--repeat",
                         "--parser", "rules")
    asked = lab.expect(ASK, START_S)
    assert "Transcription: Stand up." in asked and "On the real robot: STAND -" in asked
    lab.type("y")
    assert "Validated commands: STAND" in lab.expect("Audio: ", WAIT_S)  # recording again
    stood = fresh(robot)
    assert stood["controllers"]["neural_controller"] == "active" and stood["switch_calls"] == 1
    lab.ctrl_c()  # how --repeat ends
    lab.expect("interrupted: the robot was stopped", WAIT_S)
    assert lab.finish() == 130, lab.screen
    state = fresh(robot)
    assert state["x_m"] == 0.0 and state["held_command"] in (None, ZERO)
    assert state["switch_calls"] == 1 and state["animations_started"] == 0


def test_no_robot_in_sight_is_said_before_anything_is_asked(tmp_path):
    from tests.emulator_fixture import emulator_env

    pytest.importorskip("rclpy")
    env = dict(emulator_env(), PUPPER_BT_HISTORY=str(tmp_path / "history.jsonl"), TERM="dumb")
    env.pop("PYTHONPATH", None)
    lab = Terminal("run_sim_llm_pipeline.py", "--mode", "real", "--parser", "rules", env=env)
    try:
        shown = lab.expect("error: no Pupper v3 visible on ROS_DOMAIN_ID=", START_S)
        assert PROMPT not in shown and ASK not in shown  # before the first command is typed
        assert lab.finish() == 2, lab.screen
    finally:
        lab.close()
