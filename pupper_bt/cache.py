"""A per-user cache of data derived from the packaged files, so a start-up does not derive it again.

Reading ``grammar.yaml`` (a YAML parse and its checks) and compiling the grammar into an automaton
cost more than the rest of a ``--dry-run --text`` run together; their results depend only on
the file's bytes, on the code that derives them and on a few caller-given inputs. :func:`cached`
keeps such a result in ``$PUPPER_BT_CACHE`` (default ``$XDG_CACHE_HOME/pupper_bt``, i.e.
``~/.cache/pupper_bt``), one file per name.

The cache is never trusted blindly: a file holds the key it was made for (a hash of every input,
including the source of the deriving modules, the package version and the Python version) and
a hash of its payload; a file that is missing, unreadable, not the user's own, writable by
others, stale or corrupt is ignored and the value is derived again (and the file rewritten,
atomically: a reader never sees half a file). A cache that cannot be written (read-only home) is
no error: the value is derived per process, as without a cache. ``PUPPER_BT_CACHE=off``
turns it off (the benches' cold figures; the tests point it at a temporary directory).
"""

from __future__ import annotations

import gc
import hashlib
import logging
import os
import pickle
import sys
import tempfile
from pathlib import Path
from typing import Callable, Iterable, TypeVar

__all__ = ["CACHE_ENV", "cache_dir", "cached", "source_bytes"]

log = logging.getLogger("pupper_bt")

#: The environment variable naming the cache directory ("off": no cache).
CACHE_ENV = "PUPPER_BT_CACHE"
_FORMAT = b"pupper_bt.cache/1"
_DIGEST_HEX = 64  # sha256
T = TypeVar("T")


def cache_dir() -> Path | None:
    """``$PUPPER_BT_CACHE``, else ``$XDG_CACHE_HOME/pupper_bt`` (~/.cache); None when it is "off"."""
    explicit = os.environ.get(CACHE_ENV)
    if explicit == "off":
        return None
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "pupper_bt"


def source_bytes(*module_files: str) -> bytes:
    """The source of the modules that derive a cached value (their ``__file__``): part of its key,
    so a change to the code is a new key even when the package version stays the same."""
    return b"\0".join(Path(name).read_bytes() for name in module_files)


def _key(parts: Iterable[bytes | str]) -> bytes:
    from . import __version__

    digest = hashlib.sha256(_FORMAT)
    for part in (__version__, sys.version, str(pickle.HIGHEST_PROTOCOL), *parts):
        data = part.encode("utf-8") if isinstance(part, str) else part
        digest.update(len(data).to_bytes(8, "little"))  # length-prefixed: no two inputs run together
        digest.update(data)
    return digest.hexdigest().encode("ascii")


def cached(name: str, *, key: Iterable[bytes | str], build: Callable[[], T]) -> T:
    """``build()``'s value, from the cache file ``name`` when it was made for the same ``key``
    (every input of ``build``, as bytes or text); otherwise built, stored and returned.

    The value must be picklable and must not depend on anything outside ``key``. Never raises
    for the cache's sake: any problem with the file means the value is built (and logged at
    debug level, or info for a file that was there but could not be used).
    """
    folder = cache_dir()
    if folder is None:
        return build()
    wanted = _key(key)
    path = folder / f"{name}.pickle"
    value = _load(path, wanted)
    if value is not _MISSING:
        return value  # type: ignore[return-value]
    value = build()
    _store(path, wanted, value)
    return value


_MISSING = object()


def _load(path: Path, wanted: bytes) -> object:
    try:
        with open(path, "rb") as f:
            info = os.fstat(f.fileno())
            data = f.read()
    except FileNotFoundError:
        log.debug("cache %s: none yet, building it", path)
        return _MISSING
    except OSError as exc:
        log.info("cache %s unreadable (%s): building the value instead", path, exc)
        return _MISSING
    # Unpickling runs code, so only a file of this user's that nobody else may write is read.
    if (hasattr(os, "getuid") and info.st_uid != os.getuid()) or info.st_mode & 0o022:
        log.info("cache %s is not this user's own or is writable by others: ignored", path)
        return _MISSING
    header, _, payload = data.partition(b"\n")
    if header[:_DIGEST_HEX] != wanted:
        log.debug("cache %s is stale (its inputs changed): rebuilding it", path)
        return _MISSING
    if header[_DIGEST_HEX:] != hashlib.sha256(payload).hexdigest().encode("ascii"):
        log.info("cache %s is corrupt (its payload does not match its hash): rebuilding it", path)
        return _MISSING
    enabled = gc.isenabled()
    gc.disable()  # tens of thousands of small containers: the collector would run over them often
    try:
        return pickle.loads(payload)
    except Exception as exc:  # noqa: BLE001 - any unpickling failure means: derive it again
        log.info("cache %s cannot be read back (%s): rebuilding it", path, exc)
        return _MISSING
    finally:
        if enabled:
            gc.enable()


def _store(path: Path, wanted: bytes, value: object) -> None:
    try:
        payload = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
        path.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(wanted + hashlib.sha256(payload).hexdigest().encode("ascii") + b"\n" + payload)
            os.replace(tmp, path)  # atomic: a concurrent reader sees the old file or the new one
        except BaseException:
            os.unlink(tmp)
            raise
    except (OSError, pickle.PicklingError, TypeError, AttributeError) as exc:
        log.debug("cache %s not written (%s): the value is derived per process", path, exc)
