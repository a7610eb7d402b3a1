"""VRML 2.0 export: occupied voxels as one IndexedFaceSet with per-vertex colours."""
from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from entromap.io.atomic import atomic_path
from entromap.io.mesh import cube_mesh, occupied_rule, occupied_voxels

if TYPE_CHECKING:
    from entromap.map import VoxelMap


def write_vrml(m: VoxelMap, path: str | os.PathLike, threshold: float | None = None, color_by: str = "coverage") -> None:
    """Write the occupied voxels (:meth:`VoxelMap.occupied`) as a VRML97 cube mesh (MeshLab reads it)."""
    centres, colors = occupied_voxels(m, threshold, color_by)
    v, t, c = cube_mesh(centres, colors, m.voxel_size)
    with atomic_path(path, suffix=".wrl") as tmp:
        with open(tmp, "w", encoding="ascii") as fh:
            fh.write("#VRML V2.0 utf8\n")
            fh.write(f"# entromap: {len(centres)} occupied voxels ({occupied_rule(m, threshold)}), edge {m.voxel_size} m\n")
            fh.write("Shape {\n  appearance Appearance { material Material { } }\n")
            fh.write("  geometry IndexedFaceSet {\n    solid FALSE\n    colorPerVertex TRUE\n")
            fh.write("    coord Coordinate { point [\n")
            np.savetxt(fh, v, fmt="%.5f", delimiter=" ", newline=",\n")
            fh.write("    ] }\n    color Color { color [\n")
            np.savetxt(fh, c, fmt="%.4f", delimiter=" ", newline=",\n")
            fh.write("    ] }\n    coordIndex [\n")
            np.savetxt(fh, np.column_stack([t, -np.ones(len(t), dtype=int)]), fmt="%d", delimiter=", ", newline=",\n")
            fh.write("    ]\n  }\n}\n")
