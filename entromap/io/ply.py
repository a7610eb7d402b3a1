"""PLY export through Open3D: occupied voxels as a point cloud or a coloured cube mesh."""
from __future__ import annotations

import os
from functools import partial
from typing import TYPE_CHECKING

from entromap.io.atomic import WriteError, atomic_path
from entromap.io.mesh import cube_mesh, occupied_voxels
from entromap.io.o3d import open3d

if TYPE_CHECKING:
    from entromap.map import VoxelMap

_SIZES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2, "uint16": 2,
          "int": 4, "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4, "double": 8, "float64": 8}
_PROPERTIES = ("property double x\nproperty double y\nproperty double z\n"
               "property uchar red\nproperty uchar green\nproperty uchar blue\n")


def write_ply(m: VoxelMap, path: str | os.PathLike, threshold: float | None = None, color_by: str = "coverage", mesh: bool = True) -> None:
    """Write the occupied voxels (:meth:`VoxelMap.occupied`) as cubes (``mesh``) or voxel-centre points.

    A map with no such voxel is a valid map: it gets a valid PLY with no vertices
    (Open3D refuses to write one, so its header is written here, in Open3D's layout).
    """
    o3d = open3d()       # most of a second to import: loaded by the writers alone

    centres, colors = occupied_voxels(m, threshold, color_by)
    counts = {"vertex": 8 * len(centres), "face": 12 * len(centres)} if mesh else {"vertex": len(centres)}
    with atomic_path(path, suffix=".ply", verify=partial(check_whole, counts=counts)) as tmp:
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


def check_whole(tmp, path, counts: dict[str, int]) -> None:
    """Raise :class:`WriteError` unless the binary PLY file ``tmp`` (to become ``path``) declares the
    element ``counts`` (faces being triangles) and is exactly as long as its header says."""
    with open(tmp, "rb") as fh:
        head = fh.read(4096)
        size = os.fstat(fh.fileno()).st_size
    end = head.find(b"end_header\n")
    if not head.startswith(b"ply\nformat binary_little_endian 1.0\n") or end < 0:
        raise WriteError(path, "the PLY file has no whole header")
    declared, expected = {}, end + len(b"end_header\n")
    element = None
    for line in head[:end].decode("ascii", "replace").splitlines():
        words = line.split()
        if words[:1] == ["element"]:
            element = words[1]
            declared[element] = int(words[2])
        elif words[:2] == ["property", "list"]:      # a triangle: its vertex count, then three indices
            expected += declared[element] * (_SIZES[words[2]] + 3 * _SIZES[words[3]])
        elif words[:1] == ["property"]:
            expected += declared[element] * _SIZES[words[1]]
    if declared != counts:
        raise WriteError(path, f"the PLY header declares {declared}, {counts} were written")
    if size != expected:
        raise WriteError(path, f"the PLY file holds {size} bytes, its header declares {expected}")
