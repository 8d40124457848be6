"""Stop signals: SIGINT/SIGTERM/SIGHUP stop the robot even when SIGINT was inherited ignored, and a
burst of them during shutdown neither aborts the process nor loses the record (real processes)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading

import pytest

from pupper_bt.history import read_history
from pupper_bt.signals import StopSignals
from tests.conftest import ROOT, subprocess_env

PLAN = "move forward then turn left then move forward"
BURST = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP) * 7  # 21 signals


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # what `cmd &` from a script leaves behind


def test_first_signal_raises_later_ones_are_recorded():
    previous = signal.signal(signal.SIGUSR1, signal.SIG_IGN)  # inherited ignored
    try:
        guard = StopSignals(signals=(signal.SIGUSR1,)).install()
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGUSR1)
            threading.Event().wait(1.0)  # the handler runs at the next bytecode; never waits 1 s
        assert guard.stopping
        for _ in range(5):
            os.kill(os.getpid(), signal.SIGUSR1)  # while stopping: recorded, not raised
        threading.Event().wait(0.01)
        assert guard.received == ["SIGUSR1"] * 6
        guard.restore()
        assert signal.getsignal(signal.SIGUSR1) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGUSR1, previous)


def _cli(tmp_path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "pupper_bt.run", "--text", PLAN, "--parser", "rules", "--realtime",
         "--history", str(tmp_path / "h.jsonl"), *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True,
        cwd=ROOT, env=subprocess_env(), preexec_fn=_ignore_sigint)


def _wait_moving(proc: subprocess.Popen) -> list[str]:
    seen = []
    for line in proc.stdout:
        seen.append(line)
        if line.startswith("[MOCK PUPPER] move forward"):
            return seen
    raise AssertionError(f"never moved: {proc.stderr.read()}")


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP],
                         ids=["SIGINT", "SIGTERM", "SIGHUP"])
def test_a_signal_stops_the_robot_even_if_sigint_was_inherited_ignored(tmp_path, signum):
    proc = _cli(tmp_path)
    _wait_moving(proc)
    proc.send_signal(signum)
    rest, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert "[MOCK PUPPER] stop" in rest and "turn left" not in rest
    [record] = read_history(tmp_path / "h.jsonl")
    assert record["status"] == "PREEMPTED" and record["events"] == ["move forward", "stop"]


def test_a_burst_of_signals_during_shutdown_keeps_the_stop_and_the_record(tmp_path):
    proc = _cli(tmp_path, "--json")

    def fire() -> None:
        for signum in BURST:
            if proc.poll() is not None:
                return
            proc.send_signal(signum)
            threading.Event().wait(0.003)

    # --json sends the mock's printout to stderr: wait for the motion there.
    for line in proc.stderr:
        if line.startswith("[MOCK PUPPER] move forward"):
            break
    fire()
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "[MOCK PUPPER] stop" in err
    printed = json.loads(out)
    assert printed["status"] == "PREEMPTED" and printed["events"][-1] == "stop"
    assert printed["signals"][0] == "SIGINT"
    assert set(printed["signals"]) <= {"SIGINT", "SIGTERM", "SIGHUP"}
    [record] = read_history(tmp_path / "h.jsonl")
    assert record["id"] == printed["id"] and record["status"] == "PREEMPTED"


def test_a_signal_before_the_plan_exits_130_with_a_record(tmp_path):
    """Stopped while the (slow) language model is asked: nothing moved, still recorded."""
    from tests.fake_llm_server import FakeLLMServer, ollama_generate

    server = FakeLLMServer().start()
    hold = threading.Event()
    try:
        reply = ollama_generate("MOVE_FORWARD")
        reply.hold = hold  # the model "thinks" until the test is over
        server.script("POST", "/api/generate", reply)
        proc = subprocess.Popen(
            [sys.executable, "-m", "pupper_bt.run", "--text", "go", "--parser", "ollama",
             "--llm-url", server.url, "--history", str(tmp_path / "h.jsonl")],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True,
            cwd=ROOT, env=subprocess_env(), preexec_fn=_ignore_sigint)
        for _ in range(200):  # until the request is in (an event, bounded)
            if server.requests:
                break
            threading.Event().wait(0.05)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        hold.set()
        server.close()
    assert proc.returncode == 130, err
    assert "[MOCK PUPPER] move" not in out and "Traceback" not in err
    [record] = read_history(tmp_path / "h.jsonl")
    assert record["status"] == "PREEMPTED" and record["events"] == []
