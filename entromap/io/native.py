"""The native map file: one versioned ``.npz`` holding the voxel store losslessly."""
from __future__ import annotations

import json
import zipfile
from dataclasses import asdict
from pathlib import Path

import numpy as np

from entromap.io.atomic import atomic_path

FORMAT = "entromap-voxelmap"
VERSION = 1


def save_map(m, path) -> None:
    """Write ``m`` to ``path`` (``.npz``) atomically."""
    header = {
        "format": FORMAT, "version": VERSION, "voxel_size": m.voxel_size, "bins": m.bins,
        "bounds": None if m.bounds is None else m.bounds.tolist(), "model": asdict(m.model),
    }
    with atomic_path(path, suffix=".npz") as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8),
                                keys=m._keys, counts=m._counts)


def load_map(path):
    """Read a map file written by :func:`save_map`; a foreign or corrupt file raises ValueError."""
    from entromap.map import VoxelMap
    from entromap.sensor_model import SensorModel

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"map file {path} does not exist")
    try:
        with np.load(path, allow_pickle=False) as data:
            header = json.loads(bytes(data["header"]).decode())
            keys = np.array(data["keys"], dtype=np.int64)
            counts = np.array(data["counts"], dtype=np.uint8)
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path} is not an entromap map file ({exc.__class__.__name__}: {exc})") from exc
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise ValueError(f"{path} is not an entromap map file (format {header.get('format') if isinstance(header, dict) else None!r})")
    if header.get("version") != VERSION:
        raise ValueError(f"{path} has map format version {header.get('version')}, this entromap reads {VERSION}")
    if keys.ndim != 1 or counts.shape != (len(keys), 2) or np.any(np.diff(keys) <= 0):
        raise ValueError(f"{path} is corrupt: voxel keys and counts do not match")
    try:
        m = VoxelMap(header["voxel_size"], header["bins"], header["bounds"], SensorModel(**header["model"]))
    except (KeyError, TypeError) as exc:
        raise ValueError(f"{path} is corrupt: bad header ({exc})") from exc
    m._keys, m._counts = keys, counts
    return m
