"""The collision solids of a URDF file: a small parser of ``<link>``, ``<joint>`` and ``<collision>``.

Used for the worlds' URDF objects and for the Scout's own footprint; joints are
taken at their zero position.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from entromap.io.o3d import open3d
from labsim.assets import resolve_reference
from labsim.solids import Solid
from labsim.transforms import transform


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
    mesh = open3d().io.read_triangle_mesh(str(mesh_path))
    vertices, triangles = np.asarray(mesh.vertices), np.asarray(mesh.triangles)
    if len(triangles) == 0:
        raise ValueError(f"{urdf_path}: mesh file {mesh_path} holds no triangles")
    if not mesh.is_watertight():
        raise ValueError(f"{urdf_path}: mesh file {mesh_path} is not closed (watertight); "
                         "its inside, and so the ground truth, is undefined")
    return vertices.copy(), triangles.copy()
