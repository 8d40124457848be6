"""Reading a JSON file into a pydantic model, with one-line errors that name the file and the field.

Shared by the commands config and tree files: both are files people edit by hand, so every way
they can be wrong (missing, unreadable, not JSON, a bad field) gets a message saying where.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from .errors import PupperError

__all__ = ["load_model", "load_checked", "loads_bounded", "JsonTooDeep", "MAX_JSON_DEPTH"]

M = TypeVar("M", bound=BaseModel)

# Far deeper than any config, tree file or model answer needs; shallow enough that nothing that
# walks the data afterwards (pydantic, the tree builder) can hit Python's recursion limit.
MAX_JSON_DEPTH = 64


class JsonTooDeep(ValueError):
    """JSON nested deeper than :data:`MAX_JSON_DEPTH` (a ValueError, like other bad JSON)."""


def _depth(value: Any) -> int:
    """Nesting depth of parsed JSON (``[]`` is 1), without recursion."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, level = stack.pop()
        if isinstance(item, (list, dict)):
            deepest = max(deepest, level)
            children = item.values() if isinstance(item, dict) else item
            stack.extend((child, level + 1) for child in children if isinstance(child, (list, dict)))
    return deepest


def loads_bounded(text: str | bytes, *, max_depth: int = MAX_JSON_DEPTH) -> Any:
    """``json.loads(text)``, or JsonTooDeep if it nests deeper than ``max_depth`` (never a
    RecursionError, however deep the input)."""
    try:
        value = json.loads(text)
    except RecursionError as exc:
        raise JsonTooDeep(f"JSON nested too deeply (more than {max_depth} levels)") from exc
    if isinstance(value, (list, dict)) and _depth(value) > max_depth:
        raise JsonTooDeep(f"JSON nested too deeply (more than {max_depth} levels)")
    return value


def load_model(path: Path, model: type[M], *, error: type[PupperError], what: str, hint: str,
               content: bytes | None = None) -> M:
    """``model`` validated from the JSON in ``path``; ``error`` (with ``what`` and ``hint``) if not.
    ``content``: the file's bytes when the caller has read them already (the same bytes it keys a
    cache on), so the file is not read a second time."""
    try:
        text = content.decode("utf-8") if content is not None else path.read_text(encoding="utf-8")
        data = loads_bounded(text)
    except JsonTooDeep as exc:
        raise error(f"{what} {path} nests more than {MAX_JSON_DEPTH} levels deep: {hint}") from exc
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
    except RecursionError as exc:  # a validator that walks the data recursively
        raise error(f"{what} {path} nests too deeply: {hint}") from exc
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "(top level)"
        more = f" (+{exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
        raise error(f"{what} {path}: field {where}: {first['msg']}{more}") from exc


def load_checked(path: Path, model: type[M], *, error: type[PupperError], what: str, hint: str,
                 code: tuple[str, ...]) -> M:
    """:func:`load_model`, through the user's cache (:mod:`pupper_bt.cache`): a file whose bytes
    were validated before by the same code (``code``: the ``__file__`` of the modules whose
    validators check it; this one and pydantic's version count too) is read back, not checked
    again (pydantic builds every model's schema for that: a third of a CLI start). The bytes read
    here are both the ones validated and the ones the entry is keyed on."""
    import hashlib

    import pydantic_core

    from .cache import cached, source_bytes

    try:
        content = path.read_bytes()
    except OSError:  # load_model says what is wrong, in its words
        return load_model(path, model, error=error, what=what, hint=hint)
    where = hashlib.sha256(str(path.resolve()).encode("utf-8")).hexdigest()[:12]
    return cached(f"{model.__name__.lower()}-{where}", key=(
        content, str(path), source_bytes(*code, __file__), pydantic_core.__version__),
        build=lambda: load_model(path, model, error=error, what=what, hint=hint, content=content))
