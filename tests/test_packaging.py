"""Packaging: the wheel carries the example trees and the licence, the CLI names itself, and the
small things a first user trips over (render without Graphviz, evaluate's warning, --record)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import pupper_bt
from tests.conftest import ROOT, run_cli, subprocess_env

TREES = ("greeting", "sit_stay", "square_walk")


def test_the_cli_finds_packaged_trees_by_name(tmp_path):
    for name in TREES:
        result = run_cli("--tree", name, "--dry-run", "--json", "--no-history", cwd=tmp_path)
        assert result.returncode == 0, result.stderr
        assert json.loads(result.stdout)["tree"] == name
    missing = run_cli("--tree", "nosuch", "--no-history", cwd=tmp_path)
    assert missing.returncode == 2 and missing.stderr.count("\n") == 1
    assert "greeting" in missing.stderr and "square_walk" in missing.stderr


def test_the_repository_trees_folder_is_the_packaged_one():
    assert (ROOT / "trees").resolve() == (ROOT / "pupper_bt" / "trees").resolve()
    assert {p.stem for p in (ROOT / "trees").glob("*.json")} == set(TREES)


def test_license_is_mit_as_pyproject_says():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License") and "pupper_bt contributors" in text
    assert 'license = "MIT"' in (ROOT / "pyproject.toml").read_text()


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    result = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-q", "-w", str(out)],
        capture_output=True, text=True, timeout=600)
    if result.returncode != 0:
        if re.search(r"No matching distribution|Could not fetch|NewConnectionError|Network",
                     result.stderr):
            pytest.skip("pip cannot fetch the build backend (no package index reachable)")
        raise AssertionError(result.stderr)
    [built] = out.glob("pupper_bt-*.whl")
    return built


def test_the_wheel_ships_trees_and_license(wheel, tmp_path):
    names = zipfile.ZipFile(wheel).namelist()
    for name in TREES:
        assert f"pupper_bt/trees/{name}.json" in names and f"pupper_bt/trees/{name}.dot" in names
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    # The emulator's robot facts and animation stand-ins (python -m pupper_bt.emulator).
    assert "pupper_bt/emulator/pupper_v3.json" in names
    assert ("pupper_bt/emulator/animations/stand_sit_stand_recording_2025-09-03_12-46-36_0.csv"
            in names)
    # Installed from the wheel alone, far from the checkout, `--tree greeting` runs.
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(target), str(wheel)], check=True, capture_output=True, timeout=300)
    env = subprocess_env()
    env["PYTHONPATH"] = str(target)
    result = subprocess.run([sys.executable, "-m", "pupper_bt.run", "--tree", "greeting", "-q",
                             "--no-history"], capture_output=True, text=True, cwd=tmp_path,
                            env=env, timeout=60, stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stderr
    assert "[MOCK PUPPER] wave" in result.stdout


def test_help_shows_the_programs_own_name(tmp_path):
    # What pip writes for a console script: a file named pupper-bt calling pupper_bt.run:main.
    script = tmp_path / "pupper-bt"
    script.write_text("import sys\nfrom pupper_bt.run import main\nsys.exit(main())\n")
    result = subprocess.run([sys.executable, str(script), "--help"], capture_output=True,
                            text=True, env=subprocess_env(), timeout=60)
    assert result.returncode == 0 and result.stdout.startswith("usage: pupper-bt ")
    assert 'example: pupper-bt --text "turn left and sit"' in result.stdout
    assert run_cli("--help").stdout.startswith("usage: python -m pupper_bt.run ")


def test_render_svg_without_graphviz_fails_before_anything_moves(tmp_path):
    env = subprocess_env(PATH=str(tmp_path))  # no `dot` anywhere on it
    log = tmp_path / "h.jsonl"
    result = run_cli("--text", "move forward", "--parser", "rules", "--render",
                     str(tmp_path / "x.svg"), "--history", str(log), env=env)
    assert result.returncode == 2
    assert "[MOCK PUPPER]" not in result.stdout and "Graphviz" in result.stderr
    assert result.stderr.count("\n") == 1
    assert not (tmp_path / "x.svg").exists()
    assert [json.loads(l)["status"] for l in log.read_text().splitlines()] == ["REFUSED"]


def test_evaluate_runs_as_a_module_without_runtime_warning():
    result = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-m",
                             "pupper_bt.evaluate", "--help"], capture_output=True, text=True,
                            cwd=ROOT, env=subprocess_env(), timeout=60)
    assert result.returncode == 0, result.stderr
    assert "RuntimeWarning" not in result.stderr
    assert pupper_bt.evaluate.text_table  # the tables, still reachable as pupper_bt.evaluate


def test_the_readmes_make_backend_example_works_as_written():
    readme = (ROOT / "README.md").read_text()
    calls = re.findall(r"# or (make_backend\([^\n]*\))", readme)
    assert calls, "the README shows make_backend"
    namespace: dict = {}
    exec("from pupper_bt import *", namespace)
    for call in calls:
        backend = eval(call, namespace)  # constructing connects nothing (no side effects)
        assert backend.name in ("ros2", "sim", "mock")


FAKE_SOUNDDEVICE = '''
"""A stand-in for the sounddevice module: a microphone that hears silence."""
import numpy as np
class PortAudioError(Exception):
    pass
def query_devices(device=None, kind=None):
    return {"name": "fake mic", "default_samplerate": 16000.0, "max_input_channels": 1}
def check_input_settings(**kw):
    pass
def rec(frames, samplerate=None, channels=1, dtype=None, device=None):
    return np.zeros((frames, channels), dtype=np.int16)
def wait():
    pass
def stop():
    pass
'''


def test_record_says_where_the_wav_went(tmp_path):
    pytest.importorskip("faster_whisper")
    (tmp_path / "sounddevice.py").write_text(FAKE_SOUNDDEVICE)
    env = subprocess_env(TMPDIR=str(tmp_path))
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path), env["PYTHONPATH"]])
    result = run_cli("--record", "1", "--parser", "rules", "--no-history", env=env, timeout=300)
    match = re.search(r"^recorded (\S+\.wav)", result.stderr, flags=re.M)
    assert match, result.stderr
    assert Path(match[1]).is_file() and Path(match[1]).parent == tmp_path
    assert f"--audio {match[1]}" in result.stderr


def test_real_llm_response_without_ollama_is_one_line(tmp_path):
    dead = "http://127.0.0.1:9/api/generate"
    result = subprocess.run(
        [sys.executable, "-c", "from real_llm import real_llm_response\nreal_llm_response('sit')"],
        capture_output=True, text=True, cwd=ROOT / "llm_lab", timeout=60,
        env=subprocess_env(OLLAMA_URL=dead), stdin=subprocess.DEVNULL)
    assert result.returncode == 1
    assert "Traceback" not in result.stderr and result.stderr.count("\n") == 1
    assert result.stderr.startswith("error: Ollama at")
