"""Rendering: dot text without Graphviz, real Graphviz for svg/png, the unicode tree."""

from __future__ import annotations

import shutil
import subprocess

import pytest
from py_trees.common import Status

from pupper_bt import Executive, InputError, build_tree
from pupper_bt.render import dot_source, render, unicode_tree
from tests.fakes import NeverFinishes

needs_dot = pytest.mark.skipif(shutil.which("dot") is None and not __import__("os").environ.get("CI"),
                               reason="Graphviz not installed (the project set-up installs it)")


@pytest.fixture
def root(backend, clock):
    return build_tree(["STAND", "MOVE_FORWARD", "TURN_LEFT", "WAVE", "SIT"], backend=backend, clock=clock)


def test_dot_names_every_command_and_its_fallback(root):
    text = dot_source(root)
    for name in ("STAND", "MOVE_FORWARD", "TURN_LEFT", "WAVE", "SIT"):
        assert f'label="{name}\\n' in text
    assert text.count("STOP (fallback)") == 5
    assert text == dot_source(root)                    # deterministic: committed renders compare


def test_dot_escapes_hostile_names(clock, backend):
    root = build_tree(["SIT"], backend=backend, clock=clock, name='evil" ] ; n0 -> n0 [label="x')
    text = dot_source(root)
    assert 'digraph "evil\\" ] ; n0 -> n0 [label=\\"x"' in text


@needs_dot
def test_graphviz_accepts_the_dot(root, tmp_path):
    path = tmp_path / "plan.dot"
    render(root, path)
    result = subprocess.run(["dot", "-Tsvg", str(path)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "<svg" in result.stdout and "MOVE_FORWARD" in result.stdout


@needs_dot
@pytest.mark.parametrize("suffix,magic", [(".svg", b"<?xml"), (".png", b"\x89PNG")])
def test_svg_and_png(root, tmp_path, suffix, magic):
    written = render(root, tmp_path / f"plan{suffix}")
    assert [p.suffix for p in written] == [".dot", suffix]
    assert written[1].read_bytes().startswith(magic)


def test_without_graphviz_the_dot_is_still_written(root, tmp_path, monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(InputError, match="apt-get install graphviz"):
        render(root, tmp_path / "plan.png")
    assert (tmp_path / "plan.dot").read_text().startswith("digraph")


def test_bad_suffix_is_refused(root, tmp_path):
    with pytest.raises(InputError, match=r"\.dot, \.svg or \.png"):
        render(root, tmp_path / "plan.jpg")


def test_status_colours_after_a_failed_run(clock, lines):
    backend = NeverFinishes(clock=clock, echo=lines.append)
    root = build_tree(["SIT", "WAVE"], backend=backend, clock=clock)
    Executive(backend=backend, clock=clock).run(root)
    text = dot_source(root, show_status=True)
    assert 'fillcolor="lightcoral"' in text           # SIT failed
    assert 'fillcolor="palegreen"' in text            # its STOP fallback succeeded


def test_unicode_tree_shows_status(root, clock):
    root.tick_once()
    text = unicode_tree(root, show_status=True)
    assert "STAND" in text and "SIT" in text
    assert root.children[0].children[0].status == Status.RUNNING
