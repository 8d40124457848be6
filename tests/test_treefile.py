"""Tree files: validation, expansion, and committed renders that must not drift."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pupper_bt import FakeClock, MockBackend, TreeFileError, build_tree
from pupper_bt.render import dot_source
from pupper_bt.treefile import TreeFile, load_tree, save_tree

TREES = sorted((Path(__file__).resolve().parent.parent / "trees").glob("*.json"))


def test_there_are_at_least_three_trees():
    assert len(TREES) >= 3


@pytest.mark.parametrize("path", TREES, ids=lambda p: p.stem)
def test_committed_render_matches_the_tree(path):
    tree = load_tree(path)
    assert tree.name == path.stem
    clock = FakeClock()
    root = build_tree(tree.plan(), backend=MockBackend(clock=clock, echo=None), clock=clock, name=tree.name)
    committed = path.with_suffix(".dot").read_text(encoding="utf-8")
    assert dot_source(root) == committed, (
        f"{path.with_suffix('.dot')} is stale: regenerate with "
        f"python -m pupper_bt.run --tree {path.relative_to(path.parent.parent)} --dry-run "
        f"--render {path.with_suffix('.dot').relative_to(path.parent.parent)}"
    )


def test_repeat_expands_in_order():
    tree = TreeFile.model_validate(
        {"name": "t", "steps": ["STAND", {"repeat": 2, "steps": ["WAVE", {"repeat": 2, "steps": ["SIT"]}]}]})
    assert [c.value for c in tree.commands()] == ["STAND", "WAVE", "SIT", "SIT", "WAVE", "SIT", "SIT"]


def write(tmp_path, data):
    path = tmp_path / "t.json"
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


@pytest.mark.parametrize("data,match", [
    ({"name": "t", "steps": ["BACKFLIP"]}, r"steps\.0"),
    ({"name": "t", "steps": []}, "steps"),
    ({"name": "t", "steps": ["SIT"], "run": "rm -rf /"}, "run"),
    ({"name": "../etc", "steps": ["SIT"]}, "name"),
    ({"name": "t", "steps": [{"repeat": 99, "steps": ["SIT"]}]}, "repeat"),
    ({"name": "t", "steps": [{"repeat": 16, "steps": [{"repeat": 16, "steps": ["SIT"]}]}]}, "more than 64"),
    ({"format": "other/2", "name": "t", "steps": ["SIT"]}, "format"),
    ("{not json", "not valid JSON"),
])
def test_invalid_trees_name_the_problem(tmp_path, data, match):
    with pytest.raises(TreeFileError, match=match):
        load_tree(write(tmp_path, data))


def test_missing_file(tmp_path):
    with pytest.raises(TreeFileError, match="not found"):
        load_tree(tmp_path / "nope.json")


def test_save_then_load_round_trips(tmp_path):
    tree = load_tree(TREES[0])
    assert load_tree(save_tree(tree, tmp_path / "copy.json")) == tree
