"""Tree files: hand-written routines (``trees/*.json``), validated before anything runs.

The format is deliberately a flat list of steps, where a step is a command name or a repeat block::

    {"format": "pupper_bt.tree/1", "name": "square_walk", "description": "walk a square",
     "steps": ["STAND", {"repeat": 4, "steps": ["MOVE_FORWARD", "TURN_LEFT"]}, "SIT"]}

It expands to a plan of allowed commands and compiles with the same ``build_tree()`` as language
does, and it obeys the same limits as a spoken command: the config's ``max_commands`` and motion
budget (``max_travel_m``, ``max_rotation_rad``), so a tree file can do nothing a spoken command
could not. (:data:`MAX_TREE_COMMANDS` only bounds the expansion of a hostile file.)
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Literal, Union

from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag

from .commands import Command, CommandConfig, load_config
from .errors import InputError, TreeFileError
from .jsonfile import load_model
from .sanitize import Plan

__all__ = ["TreeFile", "Repeat", "load_tree", "save_tree", "tree_path", "example_trees",
           "MAX_TREE_COMMANDS", "TREE_FORMAT"]

TREE_FORMAT = "pupper_bt.tree/1"
MAX_TREE_COMMANDS = 64


class Repeat(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", defer_build=True)

    repeat: int = Field(ge=1, le=16)
    steps: list["Step"] = Field(min_length=1)


def _step_kind(value: object) -> str:
    # Tell pydantic which branch a step is, so its error names the real problem
    # (a bad repeat count) rather than "not a command name".
    return "repeat" if isinstance(value, (dict, Repeat)) else "command"


Step = Annotated[
    Union[Annotated[Command, Tag("command")], Annotated[Repeat, Tag("repeat")]],
    Discriminator(_step_kind),
]
# No Repeat.model_rebuild() here: "Step" is resolved from this module when Repeat is first used
# (defer_build), so importing the module (the CLI's --tree help does) builds no schema.


class TreeFile(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", defer_build=True)

    format: Literal["pupper_bt.tree/1"] = TREE_FORMAT
    name: str = Field(pattern=r"^[A-Za-z0-9_\-]{1,64}$")
    description: str = ""
    steps: list[Step] = Field(min_length=1)

    def commands(self) -> tuple[Command, ...]:
        out: list[Command] = []

        def expand(steps: list) -> None:
            for step in steps:
                if isinstance(step, Repeat):
                    for _ in range(step.repeat):
                        expand(step.steps)
                else:
                    out.append(step)
                if len(out) > MAX_TREE_COMMANDS:
                    raise TreeFileError(
                        f"tree {self.name!r} expands to more than {MAX_TREE_COMMANDS} commands: "
                        "lower its repeat counts"
                    )

        expand(self.steps)
        return tuple(out)

    def plan(self) -> Plan:
        return Plan(self.commands())


def _first_disallowed(steps: list, config: CommandConfig, where: str) -> str | None:
    for index, step in enumerate(steps):
        if isinstance(step, Repeat):
            found = _first_disallowed(step.steps, config, f"{where}.{index}.steps")
            if found:
                return found
        elif not config.is_enabled(step):
            return f"field {where}.{index}: {config.refusal(step.value)}"
    return None


def load_tree(path: str | Path, *, config: CommandConfig | None = None) -> TreeFile:
    """Read and validate a tree file; TreeFileError names the file and the offending field.

    Every step must be a command ``config`` (the packaged one when None) enables, and the plan it
    expands to must keep the config's limits (max_commands, the motion budget), as text does.
    """
    tree = load_model(Path(path), TreeFile, error=TreeFileError, what="tree file",
                      hint="see trees/ for examples")
    config = config if config is not None else load_config()
    problem = _first_disallowed(tree.steps, config, "steps")
    if problem:
        raise TreeFileError(f"tree file {path}: {problem}")
    problem = config.plan_problem(tree.commands())  # expansion limits are part of validity
    if problem:
        raise TreeFileError(f"tree file {path}: {problem}: lower its repeat counts, or raise the "
                            "limit in the commands config")
    return tree


_TREES_DIR = Path(__file__).with_name("trees")


def example_trees() -> list[str]:
    """The names of the tree files packaged with pupper_bt (``--tree greeting``)."""
    return sorted(p.stem for p in _TREES_DIR.glob("*.json"))


def tree_path(value: Path) -> Path:
    """``value`` as given if it exists (or looks like a path), else the packaged example by name."""
    if value.exists() or value.suffix or len(value.parts) > 1:
        return value
    packaged = _TREES_DIR / f"{value.name}.json"
    if packaged.is_file():
        return packaged
    raise InputError(f"no tree file {value} and no packaged example called {value.name!r}: "
                     f"give a path, or one of {', '.join(example_trees())}")


def save_tree(tree: TreeFile, path: str | Path) -> Path:
    path = Path(path)
    path.write_text(json.dumps(tree.model_dump(mode="json"), indent=2) + "\n", encoding="utf-8")
    return path
