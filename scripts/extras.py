"""Print every optional-dependency group in pyproject.toml, comma-separated (for setup.sh all)."""

import re
from pathlib import Path

text = (Path(__file__).resolve().parent.parent / "pyproject.toml").read_text()
try:
    import tomllib  # Python 3.11+

    names = tomllib.loads(text)["project"].get("optional-dependencies", {})
except ImportError:  # Python 3.10: the section is simple "name = [...]" lines
    section = text.split("[project.optional-dependencies]", 1)[1].split("\n[", 1)[0]
    names = re.findall(r"^([A-Za-z0-9_-]+)\s*=", section, flags=re.M)
print(",".join(sorted(names)))
