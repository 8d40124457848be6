"""Every hint names only flags the running program accepts (issue 18.2).

For each program a person runs, the ``--flags`` named in the messages of every module it can
import (its static import closure, lazy imports included; docstrings and argparse help left out)
must be flags that program's own ``--help`` lists. A library message that any program can print
therefore names settings every program has (an environment variable, a config field), and a front
end that has a flag for it adds the flag itself.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import pytest

from tests.conftest import ROOT, subprocess_env

FLAG = re.compile(r"(?<![\w-])--[a-z][a-z0-9]*(?:-[a-z0-9]+)*")
LAB = ROOT / "llm_lab"
# Calls whose strings are a parser's own help text, or a hint the running program's flags decide
# (pupper_bt.hints.flag_hint): not checked here (test_flag_hint_names_only_declared_flags is).
_SKIPPED_CALLS = {"add_argument", "add_argument_group", "add_mutually_exclusive_group",
                  "ArgumentParser", "add_parser", "flag_hint"}
# A `quoted command` is another program's invocation (`python -m pupper_bt.sim --namespace X`).
_QUOTED = re.compile(r"`[^`]*`")
# Flags that are not this project's (pip's, ROS 2's, Python's own), named in install hints.
FOREIGN = {"--system-site-packages", "--ros-args", "--upgrade", "--packages-select"}

# (file, flag): a flag named on purpose although the running program may lack it, and why.
NAMED_ON_PURPOSE = {
    ("pupper_bt/ros2/bridge.py", "--namespace"):
        "fills in the `python -m pupper_bt.sim --namespace X` command the message quotes",
}
# (file, flag): still to fix in a file another part owns (the fix named), so the check is visible.
PENDING: dict[tuple[str, str], str] = {}

# (program, how to start it, its entry module) -- a program without argparse lists its flags.
PROGRAMS = {
    "pupper_bt.run": ([sys.executable, "-m", "pupper_bt.run"], ROOT / "pupper_bt" / "run.py", None),
    "pupper_bt.console": ([sys.executable, "-m", "pupper_bt.console"],
                          ROOT / "pupper_bt" / "console" / "__main__.py", None),
    "pupper_bt.evaluate": ([sys.executable, "-m", "pupper_bt.evaluate"],
                           ROOT / "pupper_bt" / "evaluate" / "__main__.py", None),
    "run_mock_pipeline.py": ([sys.executable, "run_mock_pipeline.py"], LAB / "run_mock_pipeline.py", None),
    "run_sim_llm_pipeline.py": ([sys.executable, "run_sim_llm_pipeline.py"],
                                LAB / "run_sim_llm_pipeline.py", None),
    "run_voice_sim_pipeline.py": ([sys.executable, "run_voice_sim_pipeline.py"],
                                  LAB / "run_voice_sim_pipeline.py", None),
    "run_evaluation.py": ([sys.executable, "run_evaluation.py"], LAB / "run_evaluation.py", None),
    "real_llm.py": (None, LAB / "real_llm.py", {"--verbose"}),
    "ros2_pupper_bridge.py": (None, LAB / "ros2_pupper_bridge.py", set()),
    "run_karel_test.py": (None, LAB / "run_karel_test.py", set()),
}


def _module_path(name: str) -> Path | None:
    """The source file of module ``name`` in this repository (package or lab), or None."""
    parts = name.split(".")
    if parts[0] == "pupper_bt":
        base = ROOT.joinpath(*parts)
        for candidate in (base.with_suffix(".py"), base / "__init__.py"):
            if candidate.is_file():
                return candidate
        return None
    candidate = LAB / f"{name}.py"
    return candidate if len(parts) == 1 and candidate.is_file() else None


def _module_name(path: Path) -> str:
    if path.parent == LAB:
        return path.stem
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


@lru_cache(maxsize=None)
def _lazy_names(package: str) -> dict[str, str]:
    """``{name: module}`` for the names a package's ``__getattr__`` imports on first use (its
    ``{"Listener": "listener", ...}`` table), so ``from pupper_bt.voice import Listener`` counts."""
    init = _module_path(package)
    if init is None or init.name != "__init__.py":
        return {}
    found = {}
    for node in ast.walk(ast.parse(init.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values):
                if isinstance(key, ast.Constant) and isinstance(value, ast.Constant) and \
                        isinstance(value.value, str) and _module_path(f"{package}.{value.value}"):
                    found[key.value] = f"{package}.{value.value}"
                # pupper_bt's own table is the other way round: {"module": ("Name", ...)}
                elif isinstance(key, ast.Constant) and isinstance(value, ast.Tuple) and \
                        isinstance(key.value, str) and _module_path(f"{package}.{key.value}"):
                    for name in value.elts:
                        if isinstance(name, ast.Constant) and isinstance(name.value, str):
                            found[name.value] = f"{package}.{key.value}"
    return found


@lru_cache(maxsize=None)
def _imports(path: Path) -> frozenset[Path]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = _module_name(path)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    found: set[Path] = set()
    for node in ast.walk(tree):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
            # `import pupper_bt` and then `pupper_bt.Transcriber`: any lazy name may be used
            names += [m for alias in node.names for m in _lazy_names(alias.name).values()]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            names = [module] + [f"{module}.{alias.name}" for alias in node.names]
            for alias in node.names:
                target = module
                while alias.name in (table := _lazy_names(target)):  # a lazy name, maybe twice over
                    target = table[alias.name]
                    names.append(target)
        for name in names:
            target = _module_path(name)
            if target is not None:
                found.add(target)
            if name.startswith("pupper_bt."):  # importing a submodule runs its packages too
                for i in range(1, name.count(".")):
                    parent = _module_path(".".join(name.split(".")[: i + 1]))
                    if parent is not None:
                        found.add(parent)
    return frozenset(found)


def closure(entry: Path) -> set[Path]:
    seen, todo = set(), [entry]
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        todo.extend(_imports(path) - seen)
    return seen


def _docstrings(tree: ast.AST) -> set[int]:
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            body = getattr(node, "body", [])
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                ids.add(id(body[0].value))
    return ids


def _help_strings(tree: ast.AST) -> set[int]:
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
            if name in _SKIPPED_CALLS:
                ids.update(id(n) for n in ast.walk(node))
    return ids


@lru_cache(maxsize=None)
def flags_named(path: Path) -> frozenset[tuple[str, int]]:
    """(flag, line) for every --flag in a message string of ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = _docstrings(tree) | _help_strings(tree)
    found = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.JoinedStr):  # an f-string is one message: its parts together
            skip.update(id(part) for part in node.values)
            text = "".join(part.value if isinstance(part, ast.Constant) else "{}" for part in node.values)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            text = node.value
        else:
            continue
        found.update((flag, node.lineno) for flag in FLAG.findall(_QUOTED.sub("", text)))
    return frozenset((flag, line) for flag, line in found if flag not in FOREIGN)


@lru_cache(maxsize=None)
def accepted(program: str) -> frozenset[str]:
    argv, _, fixed = PROGRAMS[program]
    if argv is None:
        return frozenset(fixed) | {"--help"}
    env = subprocess_env()
    env.pop("PYTHONPATH") if argv[1].endswith(".py") else None
    result = subprocess.run([*argv, "--help"], cwd=LAB if argv[1].endswith(".py") else ROOT,
                            env=env, capture_output=True, text=True, timeout=120,
                            stdin=subprocess.DEVNULL)
    assert result.returncode == 0, (program, result.stderr)
    return frozenset(FLAG.findall(result.stdout))


@pytest.mark.parametrize("program", sorted(PROGRAMS))
def test_every_flag_a_program_can_name_is_one_it_accepts(program):
    entry = PROGRAMS[program][1]
    known = accepted(program)
    wrong = sorted(f"{path.relative_to(ROOT)}:{line} names {flag}"
                   for path in closure(entry) for flag, line in flags_named(path)
                   if flag not in known
                   and (str(path.relative_to(ROOT)), flag) not in {**NAMED_ON_PURPOSE, **PENDING})
    assert not wrong, f"{program} accepts none of: " + "; ".join(wrong)


def test_flag_hint_names_only_declared_flags():
    import argparse

    from pupper_bt import hints

    before = hints.accepted_flags()
    try:
        parser = argparse.ArgumentParser()
        parser.add_argument("--parser")
        hints.accept_flags(parser)
        assert hints.flag_hint("--parser", ", or use --parser rules") == ", or use --parser rules"
        assert hints.flag_hint("--llm-url", " (or --llm-url)", "") == ""
    finally:
        hints._accepted = before


def test_the_check_sees_the_modules_and_flags_it_should():
    """The closure follows relative, absolute, lazy and lab-local imports; help text is skipped."""
    run = closure(PROGRAMS["pupper_bt.run"][1])
    assert ROOT / "pupper_bt" / "pipeline.py" in run and ROOT / "pupper_bt" / "speech.py" in run
    lab = closure(LAB / "run_voice_sim_pipeline.py")
    assert LAB / "_lab.py" in lab and ROOT / "pupper_bt" / "speech.py" in lab
    assert any(flag == "--render" for flag, _ in flags_named(ROOT / "pupper_bt" / "run.py"))
    assert not any(flag == "--parser" for flag, _ in flags_named(ROOT / "pupper_bt" / "guard.py"))
    assert "--allow-unverified" in accepted("pupper_bt.run")
    assert "--allow-unverified" not in accepted("run_sim_llm_pipeline.py")


def test_the_cli_names_its_own_flags_in_a_library_message(tmp_path):
    """The utterance log's message names --history / --no-history in the CLI, which has them."""
    from tests.conftest import run_cli

    result = run_cli("--text", "sit", "--history", str(tmp_path))    # a directory: unusable
    assert result.returncode == 2 and "--no-history" in result.stderr
    assert "--history" in result.stderr and result.stderr.count("\n") == 1
