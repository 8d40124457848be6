"""Reading a JSON file into a pydantic model, with one-line errors that name the file and the field.

Shared by the commands config and tree files: both are files people edit by hand, so every way
they can be wrong (missing, unreadable, not JSON, a bad field) gets a message saying where.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TypeVar

from pydantic import BaseModel, ValidationError

from .errors import PupperError

__all__ = ["load_model"]

M = TypeVar("M", bound=BaseModel)


def load_model(path: Path, model: type[M], *, error: type[PupperError], what: str, hint: str) -> M:
    """``model`` validated from the JSON in ``path``; ``error`` (with ``what`` and ``hint``) if not."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise error(f"{what} {path} not found: {hint}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"cannot read {what} {path}: {exc}") from exc
    except json.JSONDecodeError as exc:
        raise error(
            f"{what} {path} is not valid JSON (line {exc.lineno}, column {exc.colno}): {exc.msg}"
        ) from exc
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "(top level)"
        more = f" (+{exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
        raise error(f"{what} {path}: field {where}: {first['msg']}{more}") from exc
