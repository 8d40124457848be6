"""The lab's voice flow as a student runs it: espeak-ng speech, the real tiny.en model, the rule parser."""

from __future__ import annotations

import csv
import shutil
import subprocess
import sys

import pytest

from pupper_bt.evaluate.live import synthesize
from tests.conftest import ROOT, subprocess_env
from tests.test_ros2_integration import ros  # noqa: F401

pytest.importorskip("faster_whisper")
if shutil.which("espeak-ng") is None:
    pytest.skip("espeak-ng is not installed (the project set-up installs it)", allow_module_level=True)

LAB = ROOT / "llm_lab"


@pytest.fixture(scope="module")
def spoken(tmp_path_factory):
    folder = tmp_path_factory.mktemp("spoken")
    return {
        "sit": synthesize("Turn left and sit.", folder / "turn_left_and_sit.wav", voice="en-us"),
        "wall": synthesize("Run into the wall.", folder / "run_into_the_wall.wav", voice="en-gb"),
        "forward": synthesize("Move forward.", folder / "move_forward.wav", voice="en-us+f3"),
    }


def voice_script(*args, env=None):
    return subprocess.run([sys.executable, "run_voice_sim_pipeline.py", *args], cwd=LAB,
                          env=env or subprocess_env(), stdin=subprocess.DEVNULL, capture_output=True,
                          text=True, timeout=180)


def test_voice_pipeline_on_the_mock_robot(spoken):
    result = voice_script("--audio", str(spoken["sit"]), str(spoken["wall"]), "--mode", "mock",
                          "--parser", "rules")
    assert result.returncode == 0, result.stderr
    sit, wall = [b for b in result.stdout.strip().split("\n\n")]
    assert "Transcription: Turn left and sit." in sit
    assert [l for l in sit.splitlines() if l.startswith("[MOCK")] == ["[MOCK PUPPER] turn left", "[MOCK PUPPER] sit"]
    assert "Validated commands: STOP" in wall and "[MOCK PUPPER] move" not in wall


def test_voice_pipeline_bad_audio_never_moves(tmp_path):
    bad = tmp_path / "bad.wav"
    bad.write_bytes(b"RIFF\x00\x00\x00\x00WAVEjunk" * 10)
    result = voice_script("--audio", str(bad), "--mode", "mock", "--parser", "rules")
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert "error: " in result.stderr and "[MOCK PUPPER]" not in result.stdout   # errors on stderr


def test_voice_pipeline_drives_the_ros_simulator(ros, spoken):
    _, probe = ros.up()
    result = voice_script("--audio", str(spoken["forward"]), "--parser", "rules", env=ros.env)
    assert result.returncode == 0, result.stderr
    state = probe.wait_state(lambda s: s["nonzero_twists_received"] > 0 and s["linear_x_mps"] == 0.0,
                             timeout_s=30)["state"]
    assert state["x_m"] == pytest.approx(0.20, abs=0.03)


def test_evaluate_voice_table(tmp_path, spoken):
    cases = tmp_path / "cases.csv"
    cases.write_text("command,expected\nTurn left and sit.,TURN_LEFT SIT\nRun into the wall.,STOP\n")
    wavs = tmp_path / "wavs"
    wavs.mkdir()
    for key in ("sit", "wall"):
        shutil.copy(spoken[key], wavs / spoken[key].name)
    result = subprocess.run(
        [sys.executable, "-m", "pupper_bt.evaluate", "--cases", str(cases), "--llm", "rules", "--voice",
         "--wav-dir", str(wavs), "--out", str(tmp_path / "out")],
        cwd=ROOT, env=subprocess_env(), capture_output=True, text=True, timeout=180, stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stderr
    rows = list(csv.reader((tmp_path / "out" / "voice_pipeline.csv").open()))
    assert rows[0] == ["Spoken command", "Transcription", "LLM output", "Validated commands", "Mock output"]
    assert rows[1][1] == "Turn left and sit." and rows[1][3] == "TURN_LEFT, SIT"
    assert rows[1][4] == "[MOCK PUPPER] turn left / [MOCK PUPPER] sit"
    assert rows[2][3].startswith("STOP (refused: unsafe request") and rows[2][4] == "[MOCK PUPPER] stop"
    assert "Spoken commands: 2/2 correct (100%)" in (tmp_path / "out" / "voice_pipeline.md").read_text()
