"""File formats of entromap maps: native ``.npz``, PLY (Open3D), VRML 2.0 and OctoMap ``.bt`` / ``.ot``."""
from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from entromap.io.ply import write_ply
from entromap.io.vrml import write_vrml

if TYPE_CHECKING:
    from entromap.map import VoxelMap


def _write_octomap(m, path, threshold: float | None = None, color_by: str | None = None) -> None:
    from entromap.io.octomap import write_octomap   # the binding is an optional extra
    write_octomap(m, path, threshold=threshold, color_by=color_by)


EXPORTERS = {".ply": write_ply, ".wrl": write_vrml, ".vrml": write_vrml, ".bt": _write_octomap,
             ".ot": _write_octomap}


def export(m: VoxelMap, path: str | os.PathLike, threshold: float | None = None, color_by: str | None = None) -> None:
    """Export the occupied voxels of map ``m`` (:meth:`VoxelMap.occupied`: the sensor model's rule, or
    E[C] > ``threshold``); the format follows the extension.

    Meshes are coloured by ``color_by`` (default coverage); an ``.ot`` tree is a coloured
    ``ColorOcTree`` only when ``color_by`` is given, a plain ``OcTree`` otherwise."""
    ext = Path(path).suffix.lower()
    if ext not in EXPORTERS:
        raise ValueError(f"cannot export to {path}: unknown extension {ext!r} (use one of {', '.join(EXPORTERS)})")
    if ext not in (".bt", ".ot"):
        color_by = color_by or "coverage"
    EXPORTERS[ext](m, path, threshold=threshold, color_by=color_by)


__all__ = ["export", "write_ply", "write_vrml", "EXPORTERS"]
