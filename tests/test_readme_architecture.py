"""README's architecture table is the map of the code: every module in the tree has its row.

A row names a top-level module in its first column (`errors.py`) and a subpackage as `name/`,
whose modules its second column names in backticks (`sim_node`). A module added without a row,
or a row left for a module that is gone, fails here.
"""

from __future__ import annotations

import re

from tests.conftest import ROOT

PACKAGE = ROOT / "pupper_bt"
ENTRY_ONLY = {"__init__", "__main__"}  # a package's own files: named by the package's row


def _table() -> list[tuple[str, str]]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## Architecture", 1)[1].split("\n## ", 1)[0]
    rows = []
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 2 and not set(cells[0]) <= {"-", " "} and cells[0] != "module":
            rows.append((cells[0], "|".join(cells[1:])))
    return rows


def _named(cell: str) -> set[str]:
    return set(re.findall(r"`([^`]+)`", cell))


def test_every_top_level_module_has_a_row():
    first = set().union(*(_named(module) for module, _ in _table()))
    missing = [p.name for p in sorted(PACKAGE.glob("*.py"))
               if p.stem not in ENTRY_ONLY and p.name not in first]
    assert not missing, f"README's architecture table has no row for {missing}"


def test_every_subpackage_row_names_its_modules():
    rows = {name: concept for module, concept in _table() for name in _named(module)}
    for package in sorted(p for p in PACKAGE.iterdir() if (p / "__init__.py").exists()):
        key = f"{package.name}/"
        assert key in rows, f"README's architecture table has no row for {key}"
        # ros2/interfaces.py has its own row, so a subpackage's modules may be named there too
        said = _named(rows[key]) | {n.split("/", 1)[1].removesuffix(".py")
                                    for n in rows if n.startswith(key) and n != key}
        said = {re.split(r"[ (.]", s, maxsplit=1)[0] for s in said}
        missing = [p.stem for p in sorted(package.glob("*.py"))
                   if p.stem not in ENTRY_ONLY and p.stem not in said]
        assert not missing, f"README's row for {key} does not name {missing}"


def test_no_row_names_a_module_that_is_gone():
    gone = [name for module, _ in _table() for name in _named(module)
            if name.endswith(".py") and not (PACKAGE / name).exists()]
    assert not gone, f"README's architecture table names missing modules {gone}"
