"""Ground truth from a world's geometry: solids, voxel coverage and floor clearance.

The world is a union of *solids* (boxes, cylinders, spheres and closed meshes,
each with a pose), taken from the world file's primitives and from the
``<collision>`` elements of its URDF objects, and never from PyBullet, so the
ground truth does not depend on the simulator it scores.

* :class:`GroundTruth` holds the **coverage** of every voxel of the mapped
  volume — the share of its volume that obstacles cover, the quantity the
  paper's map estimates (§III: "the portion of the cell which is covered") —
  found by sampling each voxel on a regular sub-grid of ``s³`` points.
* :class:`ClearanceMap` is a 2-D raster of the distance from each floor cell to
  the nearest obstacle in a height band: the swept-circle collision test of a
  round robot driving on the floor.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage

from entromap.geometry import VoxelGrid
from labsim.assets import resolve_reference

SHAPES = ("box", "cylinder", "sphere", "mesh")
MAX_SAMPLE_SPACING_M = 0.0125
"""Coverage is sampled at least this finely (m); a voxel gets ceil(eps / spacing)³ samples."""


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation of URDF's fixed-axis roll-pitch-yaw: ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def transform(position, rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 homogeneous transform from a translation (m) and roll-pitch-yaw (rad)."""
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(*rpy)
    T[:3, 3] = position
    return T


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
        if self.shape not in SHAPES:
            raise ValueError(f"solid {self.name!r}: shape must be one of {SHAPES}, got {self.shape!r}")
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
        import open3d as o3d      # only worlds with meshes pay for importing Open3D
        if self._scene is None:
            mesh = o3d.t.geometry.TriangleMesh()
            mesh.vertex.positions = o3d.core.Tensor(self.vertices.astype(np.float32))
            mesh.triangle.indices = o3d.core.Tensor(self.triangles.astype(np.int32))
            self._scene = o3d.t.geometry.RaycastingScene()
            self._scene.add_triangles(mesh)
        occupancy = self._scene.compute_occupancy(o3d.core.Tensor(local.astype(np.float32)))
        return occupancy.numpy() > 0.5


def urdf_solids(path, pose=None, scale: float = 1.0, name: str = "") -> list[Solid]:
    """The collision solids of a URDF file placed at ``pose`` (4x4, world-from-root link).

    Joints are taken at their zero position; ``scale`` multiplies every length,
    like PyBullet's ``globalScaling``. Mesh filenames are relative to the URDF
    file. Raises ValueError naming the file when it is malformed or names a
    mesh that does not exist.
    """
    path = Path(path)
    pose = np.eye(4) if pose is None else np.asarray(pose, dtype=np.float64)
    label = name or path.stem
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ValueError(f"{path}: cannot read URDF: {exc}") from exc
    if root.tag != "robot":
        raise ValueError(f"{path}: not a URDF file (root element <{root.tag}>, expected <robot>)")
    links = {link.get("name"): link for link in root.findall("link")}
    if not links:
        raise ValueError(f"{path}: URDF has no <link>")
    children: dict[str, list[tuple[str, np.ndarray]]] = {}
    child_names = set()
    for joint in root.findall("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None or parent.get("link") not in links or child.get("link") not in links:
            raise ValueError(f"{path}: joint {joint.get('name')!r} must name an existing parent and child link")
        child_names.add(child.get("link"))
        T = _origin(joint.find("origin"), path, scale)
        children.setdefault(parent.get("link"), []).append((child.get("link"), T))
    roots = [n for n in links if n not in child_names]
    if len(roots) != 1:
        raise ValueError(f"{path}: URDF must have exactly one root link, found {roots}")
    solids: list[Solid] = []
    stack = [(roots[0], pose)]
    while stack:
        link_name, T_link = stack.pop()
        for collision in links[link_name].findall("collision"):
            T = T_link @ _origin(collision.find("origin"), path, scale)
            solids.append(_geometry_solid(collision.find("geometry"), T, path, scale, f"{label}/{link_name}"))
        stack.extend((child, T_link @ T_joint) for child, T_joint in children.get(link_name, []))
    return solids


def _origin(element, path: Path, scale: float) -> np.ndarray:
    if element is None:
        return np.eye(4)
    xyz = _floats(element.get("xyz", "0 0 0"), 3, path, "origin xyz")
    rpy = _floats(element.get("rpy", "0 0 0"), 3, path, "origin rpy")
    return transform(xyz * scale, rpy)


def _floats(text: str, n: int, path: Path, what: str) -> np.ndarray:
    try:
        values = np.array([float(v) for v in text.split()])
    except ValueError:
        values = np.array([])
    if values.shape != (n,) or not np.isfinite(values).all():
        raise ValueError(f"{path}: {what} must be {n} numbers, got {text!r}")
    return values


def _geometry_solid(geometry, T: np.ndarray, path: Path, scale: float, name: str) -> Solid:
    shape = None if geometry is None or len(geometry) == 0 else geometry[0]
    if shape is None:
        raise ValueError(f"{path}: collision of {name!r} has no geometry")
    if shape.tag == "box":
        size = _floats(shape.get("size", ""), 3, path, f"{name} box size") * scale
        return Solid("box", T, size, name)
    if shape.tag == "cylinder":
        r = _floats(shape.get("radius", ""), 1, path, f"{name} cylinder radius")[0] * scale
        length = _floats(shape.get("length", ""), 1, path, f"{name} cylinder length")[0] * scale
        return Solid("cylinder", T, (r, r, length), name)
    if shape.tag == "sphere":
        r = _floats(shape.get("radius", ""), 1, path, f"{name} sphere radius")[0] * scale
        return Solid("sphere", T, (r, r, r), name)
    if shape.tag == "mesh":
        filename = shape.get("filename", "")
        if "://" in filename:
            raise ValueError(f"{path}: mesh {filename!r} of {name!r}: only paths relative to the URDF are supported")
        try:
            mesh_path = resolve_reference(path.parent, filename)
        except ValueError as exc:
            raise ValueError(f"{path}: mesh of {name!r}: {exc}") from None
        if not mesh_path.is_file():
            raise ValueError(f"{path}: mesh file {filename!r} of {name!r} does not exist ({mesh_path})")
        mesh_scale = _floats(shape.get("scale", "1 1 1"), 3, path, f"{name} mesh scale") * scale
        vertices, triangles = _read_mesh(mesh_path, path)
        return Solid("mesh", T, mesh_scale, name, vertices, triangles)
    raise ValueError(f"{path}: collision of {name!r} has unsupported geometry <{shape.tag}>")


def _read_mesh(mesh_path: Path, urdf_path: Path) -> tuple[np.ndarray, np.ndarray]:
    import open3d as o3d
    mesh = o3d.io.read_triangle_mesh(str(mesh_path))
    vertices, triangles = np.asarray(mesh.vertices), np.asarray(mesh.triangles)
    if len(triangles) == 0:
        raise ValueError(f"{urdf_path}: mesh file {mesh_path} holds no triangles")
    if not mesh.is_watertight():
        raise ValueError(f"{urdf_path}: mesh file {mesh_path} is not closed (watertight); "
                         "its inside, and so the ground truth, is undefined")
    return vertices.copy(), triangles.copy()


class GroundTruth:
    """Coverage of every voxel of the mapped volume.

    Attributes
    ----------
    grid : VoxelGrid
        The grid, indexed exactly like ``entromap.geometry.VoxelGrid(voxel_size, bounds)``.
    coverage : float64 array of ``grid.shape``
        Share of each voxel's volume covered by obstacles, in [0, 1]
        (``grid.lo_index`` is element ``[0, 0, 0]``).
    occupied : bool array
        ``coverage >= occupied_share``: at least that share of the voxel is covered.
    free : bool array
        ``coverage == 0``: no sample of the voxel is covered. Voxels that are
        partly but less than ``occupied_share`` covered are neither.
    occupied_volume_m3 : float
        Obstacle volume in the voxels, ``coverage.sum() * voxel_size**3``.
    """

    def __init__(self, grid: VoxelGrid, coverage: np.ndarray, occupied_share: float = 0.5):
        if not 0.0 < occupied_share <= 1.0:
            raise ValueError(f"occupied_share must be in (0, 1], got {occupied_share!r}")
        if coverage.shape != grid.shape:
            raise ValueError(f"coverage shape {coverage.shape} does not match the grid {grid.shape}")
        self.grid = grid
        self.coverage = coverage
        self.occupied_share = float(occupied_share)
        self.occupied = coverage >= occupied_share
        self.free = coverage == 0.0
        self.occupied_volume_m3 = float(coverage.sum() * grid.voxel_size ** 3)

    @property
    def voxel_size(self) -> float:
        return self.grid.voxel_size

    def occupied_centers(self) -> np.ndarray:
        """Centres ``(K, 3)`` of the occupied voxels, in metres."""
        return self.grid.center(np.argwhere(self.occupied) + self.grid.lo_index)

    def coverage_at(self, points) -> np.ndarray:
        """Coverage ``(N,)`` of the voxels holding the points; NaN outside the grid."""
        idx = self.grid.index(np.asarray(points, dtype=np.float64).reshape(-1, 3))
        out = np.full(len(idx), np.nan)
        inside = self.grid.inside(idx)
        local = idx[inside] - self.grid.lo_index
        out[inside] = self.coverage[local[:, 0], local[:, 1], local[:, 2]]
        return out


def compute_ground_truth(solids, bounds, voxel_size: float, occupied_share: float = 0.5,
                         max_spacing_m: float = MAX_SAMPLE_SPACING_M) -> GroundTruth:
    """Sample the union of ``solids`` over the voxels of ``VoxelGrid(voxel_size, bounds)``.

    Each voxel is split into ``s³`` equal cells, ``s = ceil(voxel_size / max_spacing_m)``,
    and its coverage is the share of cell centres inside any solid. The error of
    an obstacle's volume is of the order of its surface area times the spacing,
    and averages out over many voxels.
    """
    grid = VoxelGrid(voxel_size, bounds)
    if not max_spacing_m > 0:
        raise ValueError(f"max_spacing_m must be positive, got {max_spacing_m!r}")
    s = max(1, math.ceil(voxel_size / max_spacing_m - 1e-9))
    h = voxel_size / s
    origin = grid.lo_index * voxel_size
    n_fine = np.array(grid.shape) * s
    axes = [origin[a] + (np.arange(n_fine[a]) + 0.5) * h for a in range(3)]
    covered = np.zeros(tuple(n_fine), dtype=bool)
    for solid in solids:
        box = solid.aabb()
        lo = [np.searchsorted(axes[a], box[0, a], side="left") for a in range(3)]
        hi = [np.searchsorted(axes[a], box[1, a], side="right") for a in range(3)]
        if any(h_ <= l_ for l_, h_ in zip(lo, hi)):
            continue
        sub = np.stack(np.meshgrid(*(axes[a][lo[a]:hi[a]] for a in range(3)), indexing="ij"), axis=-1)
        inside = solid.contains(sub.reshape(-1, 3)).reshape(sub.shape[:3])
        covered[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] |= inside
    shape = grid.shape
    coverage = covered.reshape(shape[0], s, shape[1], s, shape[2], s).mean(axis=(1, 3, 5))
    return GroundTruth(grid, coverage, occupied_share)


class ClearanceMap:
    """Distance (m) from points of the floor plane to the nearest obstacle in a height band.

    A round robot of radius r standing at (x, y) touches nothing when
    ``clearance(x, y) >= r``; checking the samples of a straight path is the
    swept-circle test. Everything outside the ``bounds``' xy rectangle counts
    as obstacle, so robots stay in the mapped volume.

    Parameters
    ----------
    solids : iterable of Solid
    bounds : (2, 3) array
        The mapped volume; its xy rectangle is the drivable area.
    z_range : (float, float)
        Height band (m) that the robot's body occupies; solids wholly above or
        below it (a table top over the robot) are not obstacles.
    resolution_m : float
        Raster cell edge. Distances are exact to about half a cell; a solid
        thinner than a cell may fall between cell centres and be missed (the
        robot's final PyBullet contact check catches those).
    """

    def __init__(self, solids, bounds, z_range, resolution_m: float = 0.01):
        bounds = np.asarray(bounds, dtype=np.float64)
        z0, z1 = float(z_range[0]), float(z_range[1])
        if not resolution_m > 0 or not z1 > z0:
            raise ValueError("ClearanceMap needs resolution_m > 0 and z_range (z0, z1) with z1 > z0")
        self.resolution_m = res = float(resolution_m)
        margin = 2 * res
        self.origin = bounds[0, :2] - margin
        n = np.ceil((bounds[1, :2] - bounds[0, :2] + 2 * margin) / res).astype(int)
        xs = self.origin[0] + (np.arange(n[0]) + 0.5) * res
        ys = self.origin[1] + (np.arange(n[1]) + 0.5) * res
        zs = np.linspace(z0, z1, max(2, math.ceil((z1 - z0) / res) + 1))
        blocked = ~((xs[:, None] > bounds[0, 0]) & (xs[:, None] < bounds[1, 0])
                    & (ys[None, :] > bounds[0, 1]) & (ys[None, :] < bounds[1, 1]))
        for solid in solids:
            box = solid.aabb()
            if box[1, 2] < z0 or box[0, 2] > z1:
                continue
            ix = slice(np.searchsorted(xs, box[0, 0]), np.searchsorted(xs, box[1, 0], side="right"))
            iy = slice(np.searchsorted(ys, box[0, 1]), np.searchsorted(ys, box[1, 1], side="right"))
            if ix.start >= ix.stop or iy.start >= iy.stop:
                continue
            zz = zs[(zs >= box[0, 2]) & (zs <= box[1, 2])]
            if zz.size == 0:    # thinner than the z sampling: test it at its mid-height
                zz = np.array([np.clip((box[0, 2] + box[1, 2]) / 2, z0, z1)])
            pts = np.stack(np.meshgrid(xs[ix], ys[iy], zz, indexing="ij"), axis=-1)
            inside = solid.contains(pts.reshape(-1, 3)).reshape(pts.shape[:3]).any(axis=2)
            blocked[ix, iy] |= inside
        # Distance between cell centres, less half a cell: the obstacle's edge lies
        # somewhere between the last free and the first blocked centre.
        self.distance = np.maximum(ndimage.distance_transform_edt(~blocked, sampling=res) - res / 2, 0.0)
        self.blocked = blocked

    def clearance(self, xy) -> np.ndarray:
        """Clearance ``(N,)`` in metres at floor points ``(N, 2)``, bilinear between cell centres; 0 outside."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        g = (xy - self.origin) / self.resolution_m - 0.5          # continuous cell-centre coordinates
        i0 = np.floor(g).astype(np.int64)
        f = g - i0
        n = np.array(self.distance.shape)
        ok = np.all((i0 >= 0) & (i0 + 1 < n), axis=1)
        out = np.zeros(len(xy))
        i, j, fx, fy = i0[ok, 0], i0[ok, 1], f[ok, 0], f[ok, 1]
        d = self.distance
        out[ok] = ((1 - fx) * (1 - fy) * d[i, j] + fx * (1 - fy) * d[i + 1, j]
                   + (1 - fx) * fy * d[i, j + 1] + fx * fy * d[i + 1, j + 1])
        return out
