"""The closed solids a world is the union of: boxes, cylinders, spheres and closed meshes, each with a pose.

They come from the world file's primitives and from the ``<collision>``
elements of its URDF objects (:mod:`labsim.urdf`), never from PyBullet, so the
ground truth built from them does not depend on the simulator it scores.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from entromap.io.o3d import open3d
from entromap.validate import one_of

SHAPES = ("box", "cylinder", "sphere", "mesh")


@dataclass(eq=False)
class Solid:
    """One closed solid of the world, centred on its own frame.

    Parameters
    ----------
    shape : {"box", "cylinder", "sphere", "mesh"}
    pose : (4, 4) array
        World-from-solid transform. A cylinder's axis is the solid frame's z axis.
    size : (3,) array
        Box: full edge lengths; cylinder: (radius, radius, length); sphere:
        (radius, radius, radius); mesh: per-axis scale of its vertices (m).
    name : str
        Which object the solid belongs to (for error messages).
    vertices, triangles : arrays, mesh only
        The closed triangle mesh, in the solid frame before scaling.
    """

    shape: str
    pose: np.ndarray
    size: np.ndarray
    name: str = ""
    vertices: np.ndarray | None = None
    triangles: np.ndarray | None = None
    _scene: object = field(default=None, repr=False)

    def __post_init__(self):
        one_of(f"solid {self.name!r}: shape", self.shape, SHAPES)
        self.pose = np.asarray(self.pose, dtype=np.float64)
        self.size = np.asarray(self.size, dtype=np.float64)
        if self.pose.shape != (4, 4) or self.size.shape != (3,) or np.any(self.size <= 0):
            raise ValueError(f"solid {self.name!r}: needs a 4x4 pose and three positive sizes")
        if self.shape == "mesh" and (self.vertices is None or self.triangles is None):
            raise ValueError(f"solid {self.name!r}: a mesh needs vertices and triangles")

    def contains(self, points) -> np.ndarray:
        """Which world points ``(N, 3)`` lie inside the solid (boundary included)."""
        pts = np.asarray(points, dtype=np.float64)
        local = (pts - self.pose[:3, 3]) @ self.pose[:3, :3]
        if self.shape == "box":
            return np.all(np.abs(local) <= self.size / 2, axis=1)
        if self.shape == "cylinder":
            r, length = self.size[0], self.size[2]
            return (local[:, 0] ** 2 + local[:, 1] ** 2 <= r * r) & (np.abs(local[:, 2]) <= length / 2)
        if self.shape == "sphere":
            return np.einsum("ij,ij->i", local, local) <= self.size[0] ** 2
        return self._mesh_contains(local / self.size)

    def contains_grid(self, xs, ys, zs) -> np.ndarray:
        """:meth:`contains` of the points of a regular grid, ``(len(xs), len(ys), len(zs))`` bool.

        An unrotated box is tested axis by axis (the same arithmetic as :meth:`contains`, since
        the identity rotation leaves every coordinate exact), any other solid point by point."""
        if self.shape == "box" and np.array_equal(self.pose[:3, :3], np.eye(3)):
            half, t = self.size / 2, self.pose[:3, 3]
            inside = [np.abs(np.asarray(v, dtype=np.float64) - t[a]) <= half[a] for a, v in enumerate((xs, ys, zs))]
            return inside[0][:, None, None] & inside[1][None, :, None] & inside[2][None, None, :]
        grid = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), axis=-1)
        return self.contains(grid.reshape(-1, 3)).reshape(grid.shape[:3])

    def aabb(self) -> np.ndarray:
        """Axis-aligned bounds ``(2, 3)`` of the solid in the world frame."""
        R, t = self.pose[:3, :3], self.pose[:3, 3]
        if self.shape == "mesh":
            world = (self.vertices * self.size) @ R.T + t
            return np.stack([world.min(axis=0), world.max(axis=0)])
        if self.shape == "cylinder":
            # Extent of a disc of radius r with normal n along axis i: r * sqrt(1 - n_i²).
            r, axis = self.size[0], R[:, 2]
            half = r * np.sqrt(np.clip(1.0 - axis ** 2, 0.0, 1.0)) + np.abs(axis) * self.size[2] / 2
        elif self.shape == "sphere":
            half = np.full(3, self.size[0])
        else:
            half = np.abs(R) @ (self.size / 2)
        return np.stack([t - half, t + half])

    def _mesh_contains(self, local: np.ndarray) -> np.ndarray:
        o3d = open3d()      # only worlds with meshes pay for importing Open3D
        if self._scene is None:
            mesh = o3d.t.geometry.TriangleMesh()
            mesh.vertex.positions = o3d.core.Tensor(self.vertices.astype(np.float32))
            mesh.triangle.indices = o3d.core.Tensor(self.triangles.astype(np.int32))
            self._scene = o3d.t.geometry.RaycastingScene()
            self._scene.add_triangles(mesh)
        occupancy = self._scene.compute_occupancy(o3d.core.Tensor(local.astype(np.float32)))
        return occupancy.numpy() > 0.5
