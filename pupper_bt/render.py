"""Pictures of trees: Graphviz dot text (no Graphviz needed), .svg/.png via ``dot``, and a unicode tree.

The dot text is written here rather than by py_trees' ``render_dot_tree`` because that needs Graphviz
for every format (and crashes on .png without it), and because node ids must be stable so committed
renders can be compared in tests: nodes are numbered in traversal order, never by ``id()``.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import py_trees
from py_trees.common import Status

from .behaviours import CommandAction, StopFallback
from .errors import InputError

__all__ = ["dot_source", "render", "unicode_tree", "graphviz_available"]

_STATUS_COLOUR = {
    Status.SUCCESS: "palegreen",
    Status.FAILURE: "lightcoral",
    Status.RUNNING: "lightskyblue",
}


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _style(node: py_trees.behaviour.Behaviour) -> dict[str, str]:
    if isinstance(node, py_trees.composites.Sequence):
        return {"shape": "box", "label": f"→ {node.name}", "fillcolor": "orange"}
    if isinstance(node, py_trees.composites.Selector):
        return {"shape": "octagon", "label": f"? {node.name}", "fillcolor": "cyan"}
    if isinstance(node, py_trees.decorators.Decorator):
        return {"shape": "ellipse", "label": node.name, "fillcolor": "ghostwhite"}
    if isinstance(node, StopFallback):
        return {"shape": "ellipse", "label": node.name, "fillcolor": "mistyrose"}
    if isinstance(node, CommandAction):
        spec = node.spec
        detail = f"{spec.duration_s:g} s, timeout {spec.timeout_s:g} s"
        return {"shape": "ellipse", "label": f"{node.name}\n{detail}", "fillcolor": "gray90"}
    return {"shape": "ellipse", "label": node.name, "fillcolor": "gray90"}


def dot_source(root: py_trees.behaviour.Behaviour, *, show_status: bool = False) -> str:
    """Graphviz dot text for ``root``; deterministic for a given tree shape.

    With ``show_status`` nodes are coloured by their last status (green success, red failure,
    blue running), which is how a report of a finished run is drawn.
    """
    lines = [
        f"digraph {_quote(root.name)} {{",
        "  graph [fontname=\"Helvetica\", ordering=out, rankdir=TB];",
        "  node [fontname=\"Helvetica\", style=filled, fontsize=11];",
        "  edge [arrowhead=none];",
    ]
    numbering: dict[int, str] = {}

    def visit(node: py_trees.behaviour.Behaviour) -> str:
        node_id = f"n{len(numbering)}"
        numbering[id(node)] = node_id
        style = _style(node)
        if show_status and node.status in _STATUS_COLOUR:
            style["fillcolor"] = _STATUS_COLOUR[node.status]
        attrs = ", ".join(f"{k}={_quote(v)}" for k, v in style.items())
        lines.append(f"  {node_id} [{attrs}];")
        for child in node.children:
            child_id = visit(child)
            lines.append(f"  {node_id} -> {child_id};")
        return node_id

    visit(root)
    lines.append("}")
    return "\n".join(lines) + "\n"


def graphviz_available() -> bool:
    return shutil.which("dot") is not None


def render(
    root: py_trees.behaviour.Behaviour, path: str | Path, *, show_status: bool = False
) -> list[Path]:
    """Write ``root`` to ``path`` (.dot, .svg or .png) and return the files written.

    .svg/.png need Graphviz's ``dot``; without it the .dot text is still written beside the target
    and InputError says how to get the picture.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".dot", ".gv", ".svg", ".png"):
        raise InputError(f"cannot render to {path.name}: use a .dot, .svg or .png path")
    text = dot_source(root, show_status=show_status)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        if suffix in (".dot", ".gv"):
            path.write_text(text, encoding="utf-8")
            return [path]
        dot_path = path.with_suffix(".dot")
        dot_path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror}: choose a writable path") from exc
    if not graphviz_available():
        raise InputError(
            f"wrote {dot_path} but not {path.name}: Graphviz is not installed "
            "(apt-get install graphviz), or render to a .dot path"
        )
    result = subprocess.run(
        ["dot", f"-T{suffix[1:]}", "-o", str(path), str(dot_path)],
        capture_output=True, text=True, timeout=30, check=False,
    )
    if result.returncode != 0:
        raise InputError(f"Graphviz failed on {dot_path}: {result.stderr.strip()[:200]}")
    return [dot_path, path]


def unicode_tree(root: py_trees.behaviour.Behaviour, *, show_status: bool = False) -> str:
    """The tree as indented unicode text for a terminal (py_trees' own display)."""
    return py_trees.display.unicode_tree(root, show_status=show_status).rstrip("\n")
