"""Arrays kept between processes: what costs a second to build and milliseconds to read back.

The sensor model's entropy tables (1 024² entries each at the default count cap) are built once
on a machine and read back by every later process, so ``entromap info`` does not rebuild them.
Files live in ``$ENTROMAP_CACHE``, else ``$XDG_CACHE_HOME/entromap``, else ``~/.cache/entromap``;
``ENTROMAP_CACHE=off`` keeps nothing. A file is named by a hash of what built it, is written
under a temporary name and renamed, and is used only when its arrays have the expected shape and
dtype; anything else is rebuilt. Caching is best effort: a folder that cannot be written costs
the build, never an error.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import os
import tempfile
import zipfile
from pathlib import Path
from typing import Callable

import numpy as np

CACHE_ENV = "ENTROMAP_CACHE"


def cache_folder() -> Path | None:
    """Where cached arrays live (None: caching is off)."""
    chosen = os.environ.get(CACHE_ENV)
    if chosen == "off":
        return None
    if chosen:
        return Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "entromap"


def cached_arrays(name: str, key: dict, build: Callable[[], tuple[np.ndarray, ...]],
                  shapes: tuple[tuple[int, ...], ...]) -> tuple[np.ndarray, ...]:
    """``build()``'s float64 arrays of ``shapes``, read from the cache file for ``name`` and ``key`` (a
    JSON-able description of everything they depend on) when it holds them, else built and cached."""
    folder = cache_folder()
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:20]
    path = None if folder is None else folder / f"{name}-{digest}.npz"
    if path is not None:
        found = _read(path, shapes)
        if found is not None:
            return found
    arrays = build()
    if path is not None:
        _write(path, arrays)
    return arrays


def _read(path: Path, shapes) -> tuple[np.ndarray, ...] | None:
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = tuple(archive[f"a{i}"] for i in range(len(shapes)))
    except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile):
        return None
    if any(a.shape != s or a.dtype != np.float64 for a, s in zip(arrays, shapes)):
        return None
    return arrays


def _write(path: Path, arrays) -> None:
    with contextlib.suppress(OSError):
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, **{f"a{i}": a for i, a in enumerate(arrays)})
            os.replace(tmp, path)           # readers see the whole file or none
        finally:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
