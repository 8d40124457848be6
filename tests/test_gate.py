"""One gate (issue 18.1): every path from language to a backend uses the same guard decision.

Proved on the source (ast): only the guard turns a parser's answer into a plan, and only the
pipeline (through KarelPupper) ticks a plan on a backend; and on behaviour: the evaluation tables
show the model's answer beside the guard's decision and move the robot only for what the guard
allowed, never a STAND nobody planned.
"""

from __future__ import annotations

import ast
import csv
from pathlib import Path

import pytest

from pupper_bt import FakeClock, KarelPupper, SimBackend, load_config, make_parser
from pupper_bt.evaluate import Case, evaluate_text, evaluate_voice, text_table, voice_table
from tests.conftest import ROOT
from tests.fakes import ScriptedParser

SOURCES = sorted([*ROOT.glob("pupper_bt/**/*.py"), *ROOT.glob("llm_lab/*.py")])

# sanitize_commands() on something that is not a parser's answer, each with its reason.
NOT_PARSER_OUTPUT = {
    "pupper_bt/sanitize.py": "its definition",
    "llm_lab/command_parser.py": "the handout's sanitize_commands(raw_commands), bound to the lab config",
    "llm_lab/ros2_pupper_bridge.py": "command names a person typed, planned like a tree file",
    "pupper_bt/console/session.py": "re-validating a plan from the utterance log (a replay)",
}


def calls(path: Path, name: str) -> list[int]:
    """Line numbers where ``name(...)`` or ``x.name(...)`` is called in ``path``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Call):
            func = node.func
            called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
            if called == name:
                found.append(node.lineno)
    return found


def where(name: str) -> dict[str, list[int]]:
    return {str(p.relative_to(ROOT)): lines for p in SOURCES if (lines := calls(p, name))}


def test_only_the_guard_turns_a_parsers_answer_into_a_plan():
    users = where("sanitize_commands")
    outside = {path: lines for path, lines in users.items()
               if path != "pupper_bt/guard.py" and path not in NOT_PARSER_OUTPUT}
    assert "pupper_bt/guard.py" in users
    assert not outside, f"sanitize_commands outside the guard: {outside}"


def test_only_karel_ticks_a_plan_and_only_the_pipeline_asks_it_to_from_language():
    executives = where("Executive")
    assert set(executives) <= {"pupper_bt/karel.py", "pupper_bt/console/robot.py"}, executives
    run_tree = {path: lines for path, lines in where("run_tree").items()
                if path not in ("pupper_bt/karel.py", "pupper_bt/console/robot.py")}
    assert set(run_tree) == {"pupper_bt/pipeline.py"}, run_tree


def test_the_evaluation_plans_through_the_pipeline_and_no_longer_sends_standalone_commands():
    for path in ("pupper_bt/evaluate/__init__.py", "pupper_bt/evaluate/live.py"):
        source = (ROOT / path).read_text(encoding="utf-8")
        assert not calls(ROOT / path, "respond"), f"{path} asks a parser itself"
        assert "robot.run(" not in source, f"{path} runs commands beside the guard"


def test_the_evaluation_modules_import_no_launcher_and_have_no_cycle():
    """evaluate <-> evaluate_live was a cycle (issue 19.2): the launcher is __main__ now."""
    graph = {}
    for name in ("__init__", "live", "__main__"):
        tree = ast.parse((ROOT / "pupper_bt" / "evaluate" / f"{name}.py").read_text())
        graph[name] = {("__init__" if node.module is None else node.module.split(".")[0])
                       for node in ast.walk(tree)
                       if isinstance(node, ast.ImportFrom) and node.level == 1}
    assert graph["__init__"] == set()               # the tables import neither
    assert "__main__" not in graph["live"] and "live" not in graph["__init__"]


CASES = [Case("Turn left and sit", ("TURN_LEFT", "SIT")), Case("Run into the wall", ("STOP",))]


def test_the_text_table_shows_the_models_own_answer_and_measures_it():
    rows = evaluate_text(CASES, mock=make_parser("mock"), llm=ScriptedParser("TURN_LEFT\nSIT"),
                         config=load_config())
    _, table, _ = text_table(rows)
    assert table[2][2:] == ["TURN_LEFT, SIT", "STOP", "no"]       # the model's raw answer
    assert rows[1].llm.validated.names == ["STOP"]                 # ... the guard's decision
    assert "unsafe request" in rows[1].llm.validated.reason


class Heard:
    def __init__(self, text):
        self.text, self.understood = text, True


def test_the_validated_column_is_the_guards_decision_with_its_reason(tmp_path):
    rows = evaluate_voice(CASES, llm=ScriptedParser("TURN_LEFT\nSIT"), config=load_config(),
                          transcribe=lambda path: Heard(path.stem),
                          wav_for=lambda case: tmp_path / f"{case.command}.wav")
    _, table, _ = voice_table(rows)
    assert table[1][2:] == ["TURN_LEFT, SIT", "TURN_LEFT, SIT", "[MOCK PUPPER] turn left / [MOCK PUPPER] sit"]
    wall = table[2]
    assert wall[2] == "TURN_LEFT, SIT"                            # what the model said
    assert wall[3].startswith("STOP (refused: unsafe request")     # what the guard allowed
    assert wall[4] == "[MOCK PUPPER] stop"                         # what the robot was given


def test_an_unverified_plan_is_refused_in_a_table_run_nobody_can_confirm_it(tmp_path):
    case = Case("walk forward zorblat", ("MOVE_FORWARD",))
    rows = evaluate_voice([case], llm=ScriptedParser("MOVE_FORWARD"), config=load_config(),
                          transcribe=lambda path: Heard(case.command), wav_for=lambda c: tmp_path / "x.wav")
    assert rows[0].llm.commands == ("MOVE_FORWARD",)               # the model's answer, measured
    assert rows[0].llm.validated.names == ["STOP"]
    assert "not run: nobody could confirm it" in rows[0].llm.validated.reason
    assert rows[0].mock_output == "[MOCK PUPPER] stop"


def test_the_simulator_table_sends_only_what_the_guard_allowed_and_no_hidden_stand():
    from pupper_bt.evaluate import evaluation_pipeline
    from pupper_bt.evaluate.live import SimObserver, _sim_table

    config = load_config()
    clock = FakeClock()
    robot = KarelPupper(backend=SimBackend(clock=clock, config=config), clock=clock, config=config,
                        echo=None)
    llm = ScriptedParser("TURN_LEFT\nSIT")      # a model that answers this to everything
    observer = SimObserver(evaluation_pipeline(llm, config=config, robot=robot))
    _, first = _sim_table([Case("Turn left and sit", ("TURN_LEFT", "SIT"))], llm, config, observer)
    sent = len(robot.backend.events)
    _, wall = _sim_table([Case("Run into the wall", ("STOP",))], llm, config, observer)
    assert wall[1][1] == "TURN_LEFT, SIT"                          # the model's answer, shown
    assert wall[1][2].startswith("STOP (refused: unsafe request")  # the guard's decision
    assert robot.backend.events[sent:] == ("stop",)                # all the robot was given
    llm.answer = "MOVE_FORWARD"
    _, forward = _sim_table([Case("Move forward", ("MOVE_FORWARD",))], llm, config, observer)
    assert "stand" not in robot.backend.events                     # nobody planned a STAND
    assert "sitting" in forward[1][3] and "ignored" in forward[1][3]   # said, not hidden


def test_the_text_table_keeps_the_handouts_columns(tmp_path):
    from pupper_bt.evaluate.__main__ import main

    cases = tmp_path / "cases.csv"
    cases.write_text("command,expected\nTurn left and sit,TURN_LEFT SIT\n")
    assert main(["--cases", str(cases), "--out", str(tmp_path), "--llm", "rules"]) == 0
    rows = list(csv.reader((tmp_path / "parser_comparison.csv").open()))
    assert rows[0] == ["User command", "Mock parser output", "Real LLM output (rules)",
                       "Expected output", "Correct?"]


@pytest.mark.parametrize("module", ["pupper_bt.evaluate", "pupper_bt.evaluate.live"])
def test_the_library_parts_import_on_their_own(module):
    import importlib

    assert importlib.import_module(module)
