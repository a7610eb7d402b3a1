"""The native map file: one versioned ``.npz`` holding the voxel store losslessly."""
from __future__ import annotations

import json
import os
import struct
import tokenize
import zipfile
import zlib
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from entromap.io.atomic import WriteError, atomic_path
from entromap.io.files import regular_file
from entromap.sensor_model import COUNT_DTYPE

if TYPE_CHECKING:
    from entromap.map import VoxelMap

FORMAT = "entromap-voxelmap"
VERSION = 2
COUNTS_DTYPE = {1: np.uint8, 2: COUNT_DTYPE}
"""The counts' storage by format version: version 1 (counts of at most 255) stays readable."""


def save_map(m: VoxelMap, path: str | os.PathLike) -> None:
    """Write ``m`` to ``path`` (``.npz``) atomically."""
    with atomic_path(path, suffix=".npz", verify=check_archive) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **map_arrays(m))


def check_archive(tmp, path) -> None:
    """Raise :class:`WriteError` unless ``tmp`` (to become ``path``) is a whole zip archive: its
    directory, written last, is read back."""
    try:
        with zipfile.ZipFile(tmp) as archive:
            archive.infolist()
    except _ZIP_ERRORS as exc:
        raise WriteError(path, f"the archive was not written whole ({exc})") from None


def map_arrays(m: VoxelMap, prefix: str = "") -> dict[str, np.ndarray]:
    """The members of a map file, named ``prefix + header|keys|counts`` (several maps can share one archive,
    each read back by :func:`load_map` with its prefix); keys and counts are :meth:`VoxelMap.arrays`."""
    header = {
        "format": FORMAT, "version": VERSION, "voxel_size": m.voxel_size, "bins": m.bins,
        "bounds": None if m.bounds is None else m.bounds.tolist(), "model": asdict(m.model),
    }
    members = {f"{prefix}header": np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)}
    members.update((prefix + name, array) for name, array in m.arrays().items())
    return members


MAX_LOAD_VOXELS = 1 << 27
"""Most voxels a map file may hold (1.3 GB of keys and counts): a file declaring more is refused
before anything is read, so a damaged or hostile file never costs more than that."""
MAX_HEADER_BYTES = 1 << 16
_MEMBERS = {"header": (np.uint8, 1), "keys": (np.int64, 1), "counts": (COUNTS_DTYPE[VERSION], 2), "": (np.uint8, 1)}
_ZIP_ERRORS = (OSError, EOFError, ValueError, RuntimeError, NotImplementedError, zipfile.BadZipFile,
               zipfile.LargeZipFile, zlib.error, struct.error)


class _Corrupt(ValueError):
    """A problem this module found itself (its message is final), as opposed to one the zip reader raised."""


def load_map(path: str | os.PathLike, prefix: str = "") -> VoxelMap:
    """Read a map file written by :func:`save_map` (or the map of :func:`map_arrays` members with ``prefix``);
    a foreign or corrupt file raises ValueError.

    Every size is checked against the header and the archive's member sizes
    before it is read, and every field against the header; nothing is unpickled.
    """
    from entromap.map import VoxelMap
    from entromap.sensor_model import SensorModel

    path = regular_file(path, "map file")
    try:
        with zipfile.ZipFile(path) as archive:
            header = _read_header(path, archive, prefix)
            try:
                m = VoxelMap(header["voxel_size"], header["bins"], header["bounds"], SensorModel(**header["model"]))
            except (KeyError, TypeError, ValueError) as exc:
                raise _Corrupt(f"{path} is corrupt: bad header ({type(exc).__name__}: {exc})") from None
            limit = MAX_LOAD_VOXELS if m.bounds is None else min(MAX_LOAD_VOXELS, m.grid.n_voxels)
            keys = _read_member(path, archive, "keys", limit, prefix)
            counts = _read_member(path, archive, "counts", limit, prefix, COUNTS_DTYPE[header["version"]])
    except _Corrupt:
        raise
    except _ZIP_ERRORS as exc:
        raise _Corrupt(f"{path} is not an entromap map file ({type(exc).__name__}: {exc})") from None
    try:
        return VoxelMap.from_arrays(keys, counts, m.voxel_size, m.bins, m.bounds, m.model)
    except ValueError as exc:
        raise _Corrupt(f"{path} is corrupt: {exc}") from None


def read_bytes(path, name: str, max_bytes: int) -> bytes:
    """The bytes of the 1-D uint8 member ``name`` of an ``.npz`` archive (beside a map's members, say),
    checked like a map's members before it is read; ValueError naming the file otherwise."""
    path = regular_file(path, "archive")
    try:
        with zipfile.ZipFile(path) as archive:
            return _read_member(path, archive, "", max_bytes, name).tobytes()
    except _Corrupt:
        raise
    except _ZIP_ERRORS as exc:
        raise _Corrupt(f"{path} is not a readable archive ({type(exc).__name__}: {exc})") from None


def _read_header(path: Path, archive: zipfile.ZipFile, prefix: str) -> dict:
    raw = _read_member(path, archive, "header", MAX_HEADER_BYTES, prefix)
    try:
        header = json.loads(raw.tobytes().decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _Corrupt(f"{path} is not an entromap map file (header: {exc})") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        fmt = header.get("format") if isinstance(header, dict) else None
        raise _Corrupt(f"{path} is not an entromap map file (format {fmt!r})")
    version = header.get("version")
    if type(version) is not int or version not in COUNTS_DTYPE:
        raise _Corrupt(f"{path} has map format version {header.get('version')!r}, this entromap reads "
                       f"{' and '.join(map(str, COUNTS_DTYPE))}")
    return header


def _read_member(path: Path, archive: zipfile.ZipFile, kind: str, max_rows: int, prefix: str = "",
                 dtype=None) -> np.ndarray:
    """One ``.npy`` member ``prefix + kind``, after checking its dtype (``dtype``, else that of ``kind``) and
    shape against the limit and its declared size."""
    default, ndim = _MEMBERS[kind]
    dtype = default if dtype is None else dtype
    name = prefix + kind
    try:
        info = archive.getinfo(f"{name}.npy")
    except KeyError:
        raise _Corrupt(f"{path} is not an entromap map file (no {name!r} array)") from None
    with archive.open(info) as fh:
        try:   # numpy parses the header's dict literal with tokenize and ast: any of their errors
            version = np.lib.format.read_magic(fh)
            read = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
            shape, fortran, found = read(fh)
        except (ValueError, TypeError, KeyError, SyntaxError, tokenize.TokenError) as exc:
            raise _Corrupt(f"{path} is corrupt: {name!r} has a bad .npy header ({type(exc).__name__}: {exc})") from None
        want = (2,) if ndim == 2 else ()
        if found != np.dtype(dtype).newbyteorder("<") or fortran or len(shape) != ndim or tuple(shape[1:]) != want:
            raise _Corrupt(f"{path} is corrupt: {name!r} is {found} of shape {shape}{' in Fortran order' * fortran}, "
                             f"expected {np.dtype(dtype)} of shape (n{', 2' if ndim == 2 else ''}) in C order")
        if shape[0] > max_rows:
            raise _Corrupt(f"{path} is corrupt: {name!r} declares {shape[0]} rows, more than the "
                             f"{max_rows} the map can hold")
        nbytes = int(np.prod(shape)) * np.dtype(dtype).itemsize
        if info.file_size != fh.tell() + nbytes:
            raise _Corrupt(f"{path} is corrupt: {name!r} declares {nbytes} bytes of data, its archive member "
                             f"holds {info.file_size - fh.tell()}")
        data = fh.read(nbytes)
        if len(data) != nbytes:
            raise _Corrupt(f"{path} is corrupt: {name!r} is truncated")
    return np.frombuffer(data, dtype=found).reshape(shape).astype(dtype)
