"""The handout's own venv, step by step (issue 11, item 7), in a fresh virtual environment.

    cd llm_lab; python3 -m venv --system-site-packages .venv
    python -m pip install requests sounddevice scipy faster-whisper

After exactly that, every lab script says in one line what to install (never a traceback); after
``python -m pip install -r requirements.txt`` (what llm_lab/README.md says) the scripts run.
pip installs from this machine's index/cache; when it cannot reach any, the test skips saying so.
SLOW: a few minutes on 2 cores (faster-whisper pulls ctranslate2 and onnxruntime).
"""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

from tests.conftest import ROOT

HANDOUT_PACKAGES = ["requests", "sounddevice", "scipy", "faster-whisper"]
SCRIPTS = ["run_karel_test.py", "run_mock_pipeline.py", "run_sim_llm_pipeline.py",
           "run_voice_sim_pipeline.py", "run_evaluation.py", "real_llm.py", "ros2_pupper_bridge.py",
           "command_parser.py", "mock_llm.py", "karel_pupper.py", "karel_commander.py"]


def pip(venv_python, *args, cwd):
    return subprocess.run([str(venv_python), "-m", "pip", "install", "-q", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=900)


@pytest.fixture(scope="module")
def lab_checkout(tmp_path_factory):
    """A copy of the repository as a student has it (no venvs, no build output)."""
    root = tmp_path_factory.mktemp("lab") / "lab_9_fall_2025"
    shutil.copytree(ROOT, root, ignore=shutil.ignore_patterns(
        ".venv", ".git", "build", "install", "log", "*.egg-info", "__pycache__", ".pytest_cache", "outputs"))
    return root


def test_the_handouts_venv_then_requirements(lab_checkout):
    lab = lab_checkout / "llm_lab"
    venv = lab / ".venv"
    # sys._base_executable: the interpreter a student's `python3` is, not this test venv's.
    base = getattr(sys, "_base_executable", sys.executable)
    subprocess.run([base, "-m", "venv", "--system-site-packages", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    step = pip(python, *HANDOUT_PACKAGES, cwd=lab)
    if step.returncode != 0:
        if "No matching distribution" in step.stderr or "Could not find" in step.stderr or \
                "Failed to establish" in step.stderr:
            pytest.skip(f"pip cannot reach an index for the handout's packages: {step.stderr.strip()[-200:]}")
        pytest.fail(step.stderr[-2000:])
    importable = subprocess.run([str(python), "-c", "import pydantic, py_trees"], capture_output=True)
    for script in SCRIPTS:
        result = subprocess.run([str(python), script], cwd=lab, capture_output=True, text=True,
                                timeout=120, stdin=subprocess.DEVNULL)
        if importable.returncode != 0:   # the gap the handout's list leaves: one line, exit 2
            assert result.returncode == 2, (script, result.stderr)
            assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr, (script, result.stderr)
            assert "pip install -r requirements.txt" in result.stderr and "lacks" in result.stderr

    step = pip(python, "-r", "requirements.txt", cwd=lab)
    assert step.returncode == 0, step.stderr[-2000:]
    result = subprocess.run([str(python), "run_karel_test.py"], cwd=lab, capture_output=True, text=True,
                            timeout=120, stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[0] == "[MOCK PUPPER] stand"
    result = subprocess.run([str(python), "run_mock_pipeline.py", "Turn left and sit"], cwd=lab,
                            capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
    assert "Validated commands: TURN_LEFT, SIT" in result.stdout, result.stderr
    # The speech model comes with requirements.txt (the voice extra): no --whisper-model needed.
    found = subprocess.run([str(python), "-c", "from pupper_bt.speech import resolve_model; "
                            "print(resolve_model()[1])"], cwd=lab, capture_output=True, text=True,
                           timeout=120, stdin=subprocess.DEVNULL)
    assert found.returncode == 0 and "tiny.en (bundled" in found.stdout, found.stderr
