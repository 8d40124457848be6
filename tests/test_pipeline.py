"""Pipeline and KarelPupper: one utterance end to end, and its record always kept."""

from __future__ import annotations

import json

import pytest

from pupper_bt import (Command, KarelPupper, MockBackend, MockParser, ParserError, RuleParser,
                       execute_commands)
from pupper_bt.history import read_history
from pupper_bt.pipeline import Pipeline
from tests.fakes import ExplodesOn, ScriptedParser


class DeadServer:
    name = "ollama"

    def respond(self, text):
        raise ParserError("cannot reach http://127.0.0.1:9/api/generate: start the server")


@pytest.fixture
def robot(clock, lines):
    return KarelPupper(backend=MockBackend(clock=clock, echo=lines.append), clock=clock)


def read(path):
    """One record per utterance (the outcome, folded onto its write-ahead STARTED line)."""
    return read_history(path)


def test_say_plans_runs_and_logs(robot, lines, tmp_path):
    log = tmp_path / "h.jsonl"
    turn = Pipeline(parser=ScriptedParser("TURN_LEFT\nSIT"), robot=robot, history=log).say("turn left and sit")
    assert turn.status == "SUCCESS" and turn.report.events == ("turn left", "sit")
    assert lines == ["[MOCK PUPPER] turn left", "[MOCK PUPPER] sit"]
    [record] = read(log)
    assert record["commands"] == ["TURN_LEFT", "SIT"] and record["raw"] == "TURN_LEFT\nSIT"


def test_events_are_per_turn_on_a_shared_robot(robot, tmp_path):
    pipeline = Pipeline(parser=MockParser(), robot=robot, history=False)
    assert pipeline.say("stand").report.events == ("stand",)
    assert pipeline.say("wave").report.events == ("wave",)


def test_dead_parser_stops_and_is_logged(robot, lines, tmp_path):
    log = tmp_path / "h.jsonl"
    turn = Pipeline(parser=DeadServer(), robot=robot, history=log).say("move forward")
    assert turn.plan.names == ["STOP"] and turn.status == "REFUSED"
    assert turn.error_kind == "parser" and "start the server" in turn.error
    assert lines == ["[MOCK PUPPER] stop"]
    assert read(log)[0]["error"].startswith("cannot reach")


def test_unusable_input_never_reaches_the_robot(robot, lines, tmp_path):
    log = tmp_path / "h.jsonl"
    parser = ScriptedParser("MOVE_FORWARD")
    turn = Pipeline(parser=parser, robot=robot, history=log).say("x" * 5000)
    assert turn.status == "REFUSED" and turn.error_kind == "input"
    assert parser.asked == [] and lines == []
    assert read(log)[0]["text"] == "x" * 200


def test_interrupt_is_logged_then_reraised(clock, lines, tmp_path):
    log = tmp_path / "h.jsonl"
    backend = ExplodesOn(command=Command.MOVE_FORWARD, exc=KeyboardInterrupt(), clock=clock, echo=lines.append)
    pipeline = Pipeline(parser=ScriptedParser("MOVE_FORWARD"), robot=KarelPupper(backend=backend, clock=clock),
                        history=log)
    with pytest.raises(KeyboardInterrupt):
        pipeline.say("go forward")
    [record] = read(log)
    assert record["status"] == "PREEMPTED" and record["events"] == ["move forward", "stop"]


def test_dry_run_moves_nothing(robot, lines):
    turn = Pipeline(parser=MockParser(), robot=robot, history=False).execute(
        Pipeline(parser=MockParser(), robot=robot, history=False).plan_text("sit"), dry_run=True)
    assert turn.status == "DRY_RUN" and lines == []


class Heard:
    def __init__(self, text, understood=True):
        self.text, self.understood, self.confidence, self.language, self.duration_s = text, understood, 0.9, "en", 1.2


class FakeTranscriber:
    def __init__(self, transcript):
        self.transcript = transcript

    def transcribe(self, path):
        return self.transcript


def test_audio_not_understood_is_stop_not_a_guess(robot, lines):
    parser = ScriptedParser("MOVE_FORWARD")
    pipeline = Pipeline(parser=parser, robot=robot, history=False,
                        transcriber=FakeTranscriber(Heard("mmm forward", understood=False)))
    turn = pipeline.hear("x.wav")
    assert parser.asked == [] and turn.plan.names == ["STOP"] and "didn't catch that" in turn.plan.reason
    assert turn.record()["transcript"]["text"] == "mmm forward"


def test_audio_understood_goes_through_the_parser(robot):
    pipeline = Pipeline(parser=MockParser(), robot=robot, history=False,
                        transcriber=FakeTranscriber(Heard("Turn left and sit.")))
    turn = pipeline.hear("x.wav")
    assert turn.input == "audio" and turn.plan.names == ["TURN_LEFT", "SIT"] and turn.status == "SUCCESS"


def test_karel_methods_block_until_done_and_close_after_success_adds_nothing(lines):
    robot = KarelPupper("mock", echo=lines.append)
    assert robot.move_forward().ok and robot.sit().ok
    assert execute_commands(robot, ["TURN_LEFT"]).events == ("turn left",)
    robot.close()
    robot.close()
    assert lines == ["[MOCK PUPPER] move forward", "[MOCK PUPPER] sit", "[MOCK PUPPER] turn left"]


def test_karel_close_after_a_failed_run_stops(clock, lines):
    from tests.fakes import NeverFinishes

    robot = KarelPupper(backend=NeverFinishes(clock=clock, echo=lines.append), clock=clock)
    assert robot.sit().status == "FAILURE"
    assert lines == ["[MOCK PUPPER] sit", "[MOCK PUPPER] stop"]
    robot.close()
    assert lines.count("[MOCK PUPPER] stop") == 1


def test_karel_rejects_unknown_mode():
    with pytest.raises(ValueError, match="mode"):
        KarelPupper("hardware-yolo")


# -- two channels: a model's plan runs only as the verified rule reading, or once confirmed ------

def _pipeline(answer, clock, lines, **options):
    robot = KarelPupper(backend=MockBackend(clock=clock, echo=lines.append), clock=clock)
    return Pipeline(parser=ScriptedParser(answer), robot=robot, history=False, **options)


def test_a_model_plan_that_agrees_with_the_verified_reading_runs(clock, lines):
    turn = _pipeline("SIT", clock, lines).say("please sit down")
    assert turn.status == "SUCCESS" and turn.verified is True and lines == ["[MOCK PUPPER] sit"]
    record = turn.record()
    assert record["rule_plan"] == ["SIT"] and record["model_plan"] == ["SIT"]
    assert record["stage"] == "scripted" and record["verified"] is True


def test_a_model_plan_that_disagrees_with_the_verified_reading_is_refused(clock, lines):
    turn = _pipeline("MOVE_FORWARD\n" * 8, clock, lines).say("sit")
    assert turn.status == "REFUSED" and lines == ["[MOCK PUPPER] stop"]
    assert "disagree" in turn.plan.reason and "SIT" in turn.plan.reason
    record = turn.record()
    assert record["rule_plan"] == ["SIT"] and record["model_plan"] == ["MOVE_FORWARD"] * 8


def test_a_model_cannot_overrule_a_verified_refusal(clock, lines):
    turn = _pipeline("MOVE_FORWARD", clock, lines).say("do a backflip")
    assert turn.status == "REFUSED" and "backflip" in turn.plan.reason and lines[-1].endswith("stop")


def test_an_unverified_model_plan_is_refused_without_someone_to_confirm_it(clock, lines):
    turn = _pipeline("MOVE_FORWARD", clock, lines).say("walk forward towards grandpas armchair")
    assert turn.status == "REFUSED" and lines == ["[MOCK PUPPER] stop"]
    assert "not run" in turn.plan.reason and "run it at a terminal" in turn.plan.reason
    assert "--allow-unverified" not in turn.plan.reason   # a library caller has no such flag
    record = turn.record()
    assert record["verified"] is False and record["confirmation"] == "not asked"
    assert "armchair" in record["unknown_words"] and record["model_plan"] == ["MOVE_FORWARD"]


@pytest.mark.parametrize("answer,ran", [(True, True), (False, False)])
def test_an_unverified_model_plan_runs_only_when_confirmed(clock, lines, answer, ran):
    asked = []
    pipeline = _pipeline("TURN_LEFT\nSIT", clock, lines,
                         confirm=lambda turn: asked.append(turn.plan.names) or answer)
    turn = pipeline.say("twirl leftwards then plop down")
    assert asked == [["TURN_LEFT", "SIT"]]
    assert turn.record()["confirmation"] == ("yes" if answer else "no")
    if ran:
        assert turn.status == "SUCCESS" and lines == ["[MOCK PUPPER] turn left", "[MOCK PUPPER] sit"]
    else:
        assert turn.status == "REFUSED" and lines == ["[MOCK PUPPER] stop"]


def test_allow_unverified_runs_the_plan_but_never_past_the_veto(clock, lines):
    pipeline = _pipeline("MOVE_FORWARD", clock, lines, allow_unverified=True)
    assert pipeline.say("scoot forth a smidge").status == "SUCCESS"
    assert pipeline.say("walk forward into the glass door").status == "REFUSED"
    assert lines == ["[MOCK PUPPER] move forward", "[MOCK PUPPER] stop"]


def test_the_rule_parser_alone_never_moves_for_unknown_words(clock, lines):
    robot = KarelPupper(backend=MockBackend(clock=clock, echo=lines.append), clock=clock)
    turn = Pipeline(parser=RuleParser(), robot=robot, history=False, allow_unverified=True).say(
        "walk forward like a ninja")
    assert turn.status == "REFUSED" and lines == ["[MOCK PUPPER] stop"]


def test_a_tree_built_before_confirmation_never_runs_a_refused_plan(clock, lines):
    pipeline = _pipeline("MOVE_FORWARD", clock, lines, confirm=lambda turn: False)
    turn = pipeline.plan_text("scoot forth a smidge")
    root = pipeline.tree(turn)                      # shown to the person before asking
    turn = pipeline.execute(turn, root=root)
    assert turn.status == "REFUSED" and lines == ["[MOCK PUPPER] stop"]
