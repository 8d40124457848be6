"""Print every optional-dependency group in pyproject.toml, comma-separated (for setup.sh all)."""

import tomllib
from pathlib import Path

data = tomllib.loads((Path(__file__).resolve().parent.parent / "pyproject.toml").read_text())
print(",".join(sorted(data["project"].get("optional-dependencies", {}))))
