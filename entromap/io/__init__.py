"""File formats of entromap maps: native ``.npz``, PLY (Open3D) and VRML 2.0."""
from __future__ import annotations

from pathlib import Path

from entromap.io.ply import write_ply
from entromap.io.vrml import write_vrml

EXPORTERS = {".ply": write_ply, ".wrl": write_vrml, ".vrml": write_vrml}


def export(m, path, threshold: float = 0.5, color_by: str = "coverage") -> None:
    """Export the occupied voxels (E[C] > threshold) of map ``m``; the format follows the extension."""
    ext = Path(path).suffix.lower()
    if ext not in EXPORTERS:
        raise ValueError(f"cannot export to {path}: unknown extension {ext!r} (use one of {', '.join(EXPORTERS)})")
    EXPORTERS[ext](m, path, threshold=threshold, color_by=color_by)


__all__ = ["export", "write_ply", "write_vrml", "EXPORTERS"]
