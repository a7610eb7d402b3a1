"""PLY export through Open3D: occupied voxels as a point cloud or a coloured cube mesh."""
from __future__ import annotations

import os
from typing import TYPE_CHECKING

from entromap.io.atomic import atomic_path
from entromap.io.mesh import cube_mesh, occupied_voxels

if TYPE_CHECKING:
    from entromap.map import VoxelMap

_PROPERTIES = ("property double x\nproperty double y\nproperty double z\n"
               "property uchar red\nproperty uchar green\nproperty uchar blue\n")


def write_ply(m: VoxelMap, path: str | os.PathLike, threshold: float = 0.5, color_by: str = "coverage", mesh: bool = True) -> None:
    """Write the voxels with E[C] > ``threshold`` as cubes (``mesh``) or voxel-centre points.

    A map with no such voxel is a valid map: it gets a valid PLY with no vertices
    (Open3D refuses to write one, so its header is written here, in Open3D's layout).
    """
    import open3d as o3d       # most of a second to import: loaded by the writers alone

    centres, colors = occupied_voxels(m, threshold, color_by)
    with atomic_path(path, suffix=".ply") as tmp:
        if len(centres) == 0:
            faces = "element face 0\nproperty list uchar uint vertex_indices\n" if mesh else ""
            tmp.write_bytes(f"ply\nformat binary_little_endian 1.0\nelement vertex 0\n{_PROPERTIES}{faces}"
                            f"end_header\n".encode())
            return
        if mesh:
            v, t, c = cube_mesh(centres, colors, m.voxel_size)
            geom = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(v), o3d.utility.Vector3iVector(t))
            geom.vertex_colors = o3d.utility.Vector3dVector(c)
            ok = o3d.io.write_triangle_mesh(str(tmp), geom, write_ascii=False)
        else:
            geom = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(centres))
            geom.colors = o3d.utility.Vector3dVector(colors)
            ok = o3d.io.write_point_cloud(str(tmp), geom, write_ascii=False)
        if not ok:
            raise ValueError(f"Open3D could not write {path}")
