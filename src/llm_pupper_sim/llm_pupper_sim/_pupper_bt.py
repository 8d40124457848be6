"""Find pupper_bt for the node scripts, whichever Python colcon wrote into their first line.

colcon from apt writes ``#!/usr/bin/python3``, which cannot import pupper_bt or its dependencies
when they live in the lab's virtualenv (the handout builds first and makes ``llm_lab/.venv``
later). Then the node re-runs itself, same arguments, with the first Python that has pupper_bt:
the active virtualenv (``$VIRTUAL_ENV``), ``<workspace>/llm_lab/.venv`` or ``<workspace>/.venv``,
where <workspace> is the folder ``colcon build`` ran in (four levels above the installed script).
"""

import os
import subprocess
import sys
from pathlib import Path


def _candidates():
    venv = os.environ.get("VIRTUAL_ENV")
    if venv:
        yield Path(venv) / "bin" / "python"
    script = Path(sys.argv[0]).absolute()
    if len(script.parents) > 4:  # <ws>/install/llm_pupper_sim/lib/llm_pupper_sim/<script>
        workspace = script.parents[4]
        yield workspace / "llm_lab" / ".venv" / "bin" / "python"
        yield workspace / ".venv" / "bin" / "python"


# pupper_bt imports its dependencies on first use: the config (pydantic) and rclpy show that the
# nodes can run with this Python, not only that the package is on its path.
_IMPORTS = "import pupper_bt.ros2.launch, pupper_bt.commands, rclpy"


def _has_pupper_bt(python):
    try:
        return subprocess.run([str(python), "-c", _IMPORTS],
                              capture_output=True, timeout=60).returncode == 0
    except (OSError, subprocess.SubprocessError):
        return False


def run(*, sim, marker, prog, module_args):
    """Run the node(s) with pupper_bt, here or re-executed in a Python that has it."""
    try:
        from pupper_bt.ros2.launch import run_nodes
        import pupper_bt.commands  # noqa: F401  (see _IMPORTS)
        import rclpy  # noqa: F401
    except ImportError as exc:
        here = Path(sys.executable).absolute()
        for python in _candidates():
            if python.is_file() and python.absolute() != here and _has_pupper_bt(python):
                sys.stdout.flush()
                os.execv(str(python), [str(python), "-m", *module_args, *sys.argv[1:]])
        print(f"error: pupper_bt is not importable by {sys.executable} ({exc}): activate the "
              f"venv that has it (pip install -e <repository root>) and run this again",
              file=sys.stderr)
        return 2
    return run_nodes(None, sim=sim, marker=marker, prog=prog)
