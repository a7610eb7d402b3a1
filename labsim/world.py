"""World files: the mapped volume, its static objects and the robots' start poses.

A world is a TOML file in ``assets/worlds`` (load it by name) or anywhere
(load it by path). Lengths are in metres, angles in radians. Top-level keys
come before the first table::

    name = "lab"                        # optional, default: the file's stem
    description = "..."                 # optional
    bounds = [[0.0, 0.0, 0.0], [4.1, 4.4, 0.7]]   # the mapped volume, min and max corner
    texture_scale_m = 1.0               # optional: a texture repeats every this many metres

    [room]                              # optional: floor (top at z = 0) and four walls
    wall_height = 1.0                   # standing just outside the bounds' xy rectangle
    wall_thickness = 0.1
    floor_texture = "floor"             # optional textures and colours
    wall_texture = "wall"
    floor_color = [0.75, 0.72, 0.68]
    wall_color = [0.85, 0.85, 0.82]

    [[objects]]                         # any number of static objects
    type = "box"                        # "box" | "cylinder" | "urdf"
    name = "crate"                      # optional, unique; default "<type>_<n>"
    size = [0.6, 0.4, 0.45]             # box: full edge lengths
    # radius = 0.2, height = 0.8        # cylinder (axis along the object's z)
    # path = "urdf/table.urdf"          # urdf: relative to the world file; scale = 1.0
    position = [0.5, 3.9, 0.225]        # box/cylinder: centre; urdf: root link frame
    rpy = [0.0, 0.0, 0.3]               # optional roll, pitch, yaw
    texture = "crate"                   # optional: shipped texture name or a PNG path
    color = [0.7, 0.62, 0.5]            # optional RGB(A) tint in [0, 1]
    texture_scale_m = 0.5               # optional, overrides the world's

    [[starts]]                          # robot i starts at starts[i]; at least one
    x = 0.5
    y = 0.5
    yaw = 0.785

    [entrance]                          # optional: where a team enters (deploy mode "entrance"):
    x = 0.4                             # a pose just inside a door or an edge, facing in;
    y = 2.2                             # default: the first start pose
    yaw = 0.0

Colours must be unsaturated (HSV saturation at most 0.5) so that the coloured
markers on the robots stay the only saturated things the ceiling camera sees.
Default textures: ``crate`` for boxes, ``plastic`` for cylinders and ``wood``
for every link of a URDF object (a URDF object's colour, when given, replaces
its links' material colours).

Everything is checked when the file is loaded, before any simulation starts: a
ValueError names the file, the field and the problem (malformed TOML, unknown
keys, wrong types, bounds without volume, missing URDF, mesh or texture files,
start poses or the entrance outside the bounds, inside an obstacle, or start poses
overlapping each other).

A loaded world becomes PyBullet bodies through :meth:`WorldSpec.spawn`
(:mod:`labsim.spawn`, with the textured meshes of :mod:`labsim.meshes`).
"""
from __future__ import annotations

import colorsys
import copy
import math
import os
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from entromap.io.files import read_text
from entromap.validate import did_you_mean, is_real, shorten
from labsim.assets import WORLD_DIR, list_worlds, resolve_reference
from labsim.clearance import ClearanceMap
from labsim.groundtruth import GroundTruth, compute_ground_truth
from labsim.solids import Solid
from labsim.textures import texture_path
from labsim.transforms import transform
from labsim.urdf import urdf_solids

FLOOR_THICKNESS_M = 0.05
MAX_COLOR_SATURATION = 0.5
CLEARANCE_RESOLUTION_M = 0.01
"""Cell edge of the floor clearance raster the platform drives by, m."""

_TOP_KEYS = {"name", "description", "bounds", "texture_scale_m", "room", "objects", "starts", "entrance"}
_ROOM_KEYS = {"wall_height", "wall_thickness", "floor_texture", "wall_texture", "floor_color", "wall_color"}
_COMMON_KEYS = {"type", "name", "position", "rpy", "texture", "color", "texture_scale_m"}
_OBJECT_KEYS = {"box": _COMMON_KEYS | {"size"},
                "cylinder": _COMMON_KEYS | {"radius", "height"},
                "urdf": _COMMON_KEYS | {"path", "scale"}}
_DEFAULT_TEXTURE = {"box": "crate", "cylinder": "plastic", "urdf": "wood"}
_IDENTIFIER = re.compile(r"[A-Za-z0-9_-]{1,64}")
MAX_OBJECTS = 1000
"""Most [[objects]] a world may list: loading and ray casting grow with the count (20 000 boxes took 133 s)."""


@dataclass(frozen=True, eq=False)
class ObjectSpec:
    """One static object. ``size`` is (x, y, z) for a box and (r, r, height) for a cylinder."""

    kind: str
    name: str
    position: np.ndarray
    rpy: np.ndarray
    size: np.ndarray | None = None
    path: Path | None = None
    scale: float = 1.0
    texture: Path | None = None
    color: tuple | None = None
    texture_scale_m: float = 1.0

    def pose(self) -> np.ndarray:
        """4x4 world-from-object transform."""
        return transform(self.position, self.rpy)

    def solids(self) -> list[Solid]:
        """The object's collision solids in the world frame."""
        if self.kind == "urdf":
            return urdf_solids(self.path, self.pose(), self.scale, self.name)
        return [Solid(self.kind, self.pose(), self.size, self.name)]


@dataclass(eq=False)
class WorldSpec:
    """A validated world file; build it with :func:`load_world`.

    Attributes
    ----------
    name, path, description
    bounds : (2, 3) float array
        The mapped volume (m).
    objects : list of ObjectSpec
        Every static object, the room's floor (named ``floor``) and walls first.
    starts : list of (x, y, yaw)
        Start base poses of the robots (m, m, rad).
    entrance : (x, y, yaw)
        Where a team enters the world, facing in (m, m, rad): the file's ``[entrance]``, else ``starts[0]``.
    """

    name: str
    path: Path
    bounds: np.ndarray
    objects: list[ObjectSpec]
    starts: list[tuple[float, float, float]]
    description: str = ""
    raw: dict = field(default_factory=dict, repr=False)
    _solids: list[Solid] = field(default_factory=list, repr=False)
    entrance: tuple[float, float, float] | None = None

    def to_dict(self) -> dict:
        """The file's parsed content, ready for ``tomli_w.dump``.

        ``name`` is filled in, and file references (URDF paths, PNG textures) are
        made absolute, so the dumped world loads from any folder.
        """
        out = copy.deepcopy(self.raw)
        out["name"] = self.name
        for entry in out.get("objects", []):
            if "path" in entry:
                entry["path"] = str((self.path.parent / entry["path"]).resolve())
            if str(entry.get("texture", "")).lower().endswith(".png"):
                entry["texture"] = str((self.path.parent / entry["texture"]).resolve())
        for key in ("floor_texture", "wall_texture"):
            value = out.get("room", {}).get(key, "")
            if str(value).lower().endswith(".png"):
                out["room"][key] = str((self.path.parent / value).resolve())
        return out

    def solids(self) -> list[Solid]:
        """Every collision solid of the world, in the world frame."""
        return list(self._solids)

    def ground_truth(self, voxel_size: float, occupied_share: float = 0.5) -> GroundTruth:
        """Voxel coverage of the mapped volume, from the world's geometry (see labsim.groundtruth)."""
        return compute_ground_truth(self._solids, self.bounds, voxel_size, occupied_share)

    def clearance_map(self, robot_height: float, resolution_m: float = CLEARANCE_RESOLUTION_M) -> ClearanceMap:
        """Floor clearance for a robot whose body spans heights 0 to ``robot_height`` (m)."""
        # Start just above the floor's top face, which every wheel touches.
        return ClearanceMap(self._solids, self.bounds, (0.005, robot_height), resolution_m)

    def start_problem(self, x: float, y: float, radius: float, height: float) -> str | None:
        """Why a round robot standing at (x, y) would be invalid, or None when it is not.

        The robot is a vertical cylinder of ``radius`` from the floor to ``height``;
        it must lie within the bounds' xy rectangle and touch no solid.
        """
        lo, hi = self.bounds
        if x - radius < lo[0] or x + radius > hi[0] or y - radius < lo[1] or y + radius > hi[1]:
            return (f"a robot of radius {radius:g} m at ({x:g}, {y:g}) is not inside the bounds' "
                    f"xy rectangle {lo[:2].tolist()}..{hi[:2].tolist()}")
        pts = _cylinder_samples(x, y, radius, height)
        pmin, pmax = pts.min(axis=0), pts.max(axis=0)
        for solid in self._solids:
            box = solid.aabb()
            if np.any(box[1] < pmin) or np.any(box[0] > pmax):
                continue
            if solid.contains(pts).any():
                return f"a robot at ({x:g}, {y:g}) would be inside obstacle {solid.name!r}"
        return None

    def spawn(self, client: int) -> dict[str, int]:
        """Create every static object in a PyBullet client; return body ids by object name."""
        from labsim.spawn import spawn_world   # only simulations pay for importing PyBullet
        return spawn_world(self, client)


def load_world(name_or_path: str | os.PathLike, robot_radius: float | None = None, robot_height: float | None = None) -> WorldSpec:
    """Read and validate a world by name (``"lab"``) or by path to a ``.toml`` file.

    ``robot_radius`` and ``robot_height`` (m) size the robots whose start poses
    are checked; they default to the Scout's footprint from its URDF.
    """
    path = Path(name_or_path)
    if path.suffix != ".toml" and not os.path.isfile(path):     # a name (isfile is False for one too long)
        if str(name_or_path) not in list_worlds():
            raise ValueError(f"unknown world {shorten(name_or_path)!r}{did_you_mean(str(name_or_path), list_worlds())}; "
                             f"shipped worlds: {list_worlds()}")
        path = WORLD_DIR / f"{name_or_path}.toml"
    text = read_text(path, "world file")
    if robot_radius is None or robot_height is None:
        from labsim.robot import scout_footprint
        radius, height = scout_footprint()
        robot_radius = radius if robot_radius is None else robot_radius
        robot_height = height if robot_height is None else robot_height
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: malformed TOML: {exc}") from exc
    return _Parser(path).world(raw, float(robot_radius), float(robot_height))


class _Parser:
    """Turns the TOML dict into a WorldSpec; every error names the file and field."""

    def __init__(self, path: Path):
        self.path = path.resolve()

    def fail(self, where: str, problem: str):
        raise ValueError(f"{self.path}: {where}: {problem}")

    def world(self, raw: dict, robot_radius: float, robot_height: float) -> WorldSpec:
        self.keys(raw, _TOP_KEYS, "top level")
        if "bounds" not in raw:
            self.fail("bounds", "missing (the mapped volume [[x0, y0, z0], [x1, y1, z1]])")
        bounds = self.bounds(raw["bounds"])
        name = raw.get("name", self.path.stem)
        description = raw.get("description", "")
        for key, value in (("name", name), ("description", description)):
            if not isinstance(value, str):
                self.fail(key, f"must be a string, got {value!r}")
        if not _IDENTIFIER.fullmatch(name):   # it names output folders: no path separators or dots
            self.fail("name", f"must be letters, digits, '-' and '_' (at most 64), got {shorten(name)!r}")
        scale = self.positive(raw.get("texture_scale_m", 1.0), "texture_scale_m")
        objects = []
        if "room" in raw:
            objects += self.room(raw["room"], bounds, scale)
        entries = raw.get("objects", [])
        if not isinstance(entries, list):
            self.fail("objects", "must be an array of tables ([[objects]])")
        if len(entries) > MAX_OBJECTS:
            self.fail("objects", f"{len(entries)} objects, more than the {MAX_OBJECTS} a world may hold "
                                 "(each one is a PyBullet body and a ground-truth solid)")
        for i, entry in enumerate(entries):
            objects.append(self.object(entry, i, scale, bounds))
        seen = set()
        for obj in objects:
            if obj.name in seen:
                self.fail("objects", f"two objects are named {obj.name!r}")
            seen.add(obj.name)
        solids = [s for obj in objects for s in self.solids(obj)]
        spec = WorldSpec(name, self.path, bounds, objects, [], description, raw, solids)
        spec.starts = self.starts(raw.get("starts"), spec, robot_radius, robot_height)
        spec.entrance = self.pose(raw["entrance"], "entrance", spec, robot_radius, robot_height) \
            if "entrance" in raw else spec.starts[0]
        return spec

    def keys(self, table, allowed: set, where: str):
        if not isinstance(table, dict):
            self.fail(where, f"must be a table, got {table!r}")
        unknown = sorted(set(table) - allowed)
        if unknown:
            self.fail(where, f"unknown key(s) {', '.join(k + did_you_mean(k, allowed) for k in unknown)}; "
                             f"allowed: {sorted(allowed)}")

    def number(self, value, where: str) -> float:
        if not is_real(value):
            self.fail(where, f"must be a finite number, got {value!r}")
        return float(value)

    def positive(self, value, where: str) -> float:
        x = self.number(value, where)
        if x <= 0:
            self.fail(where, f"must be positive, got {value!r}")
        return x

    def vector(self, value, n: int, where: str, positive: bool = False) -> np.ndarray:
        if not isinstance(value, list) or len(value) != n:
            self.fail(where, f"must be a list of {n} numbers, got {value!r}")
        check = self.positive if positive else self.number
        return np.array([check(v, f"{where}[{i}]") for i, v in enumerate(value)])

    def bounds(self, value) -> np.ndarray:
        if not isinstance(value, list) or len(value) != 2:
            self.fail("bounds", f"must be [[x0, y0, z0], [x1, y1, z1]], got {value!r}")
        b = np.stack([self.vector(value[0], 3, "bounds[0]"), self.vector(value[1], 3, "bounds[1]")])
        if np.any(b[1] <= b[0]):
            self.fail("bounds", f"must have positive size on every axis, got {b.tolist()}")
        return b

    def texture(self, value, where: str) -> Path:
        if not isinstance(value, str) or not value:
            self.fail(where, f"must be a texture name or a PNG path, got {value!r}")
        if value.lower().endswith(".png"):
            path = self.reference(value, where)
            if not path.is_file():
                self.fail(where, f"texture file {value!r} does not exist ({path})")
            return path
        try:
            return texture_path(value)
        except ValueError as exc:
            self.fail(where, str(exc))

    def reference(self, name: str, where: str) -> Path:
        try:
            return resolve_reference(self.path.parent, name)
        except ValueError as exc:
            self.fail(where, str(exc))

    def color(self, value, where: str) -> tuple:
        if not isinstance(value, list) or len(value) not in (3, 4):
            self.fail(where, f"must be [r, g, b] or [r, g, b, a] in [0, 1], got {value!r}")
        rgba = [self.number(v, f"{where}[{i}]") for i, v in enumerate(value)] + [1.0] * (4 - len(value))
        if not all(0.0 <= c <= 1.0 for c in rgba):
            self.fail(where, f"components must be in [0, 1], got {value!r}")
        saturation = colorsys.rgb_to_hsv(*rgba[:3])[1]
        if saturation > MAX_COLOR_SATURATION:
            self.fail(where, f"saturation {saturation:.2f} exceeds {MAX_COLOR_SATURATION} "
                             "(saturated colours are reserved for the robots' markers)")
        return tuple(rgba)

    def room(self, table, bounds: np.ndarray, scale: float) -> list[ObjectSpec]:
        self.keys(table, _ROOM_KEYS, "room")
        height = self.positive(table.get("wall_height", 1.0), "room.wall_height")
        t = self.positive(table.get("wall_thickness", 0.1), "room.wall_thickness")
        floor_tex = self.texture(table.get("floor_texture", "floor"), "room.floor_texture")
        wall_tex = self.texture(table.get("wall_texture", "wall"), "room.wall_texture")
        floor_rgb = self.color(table.get("floor_color", [0.75, 0.72, 0.68]), "room.floor_color")
        wall_rgb = self.color(table.get("wall_color", [0.85, 0.85, 0.82]), "room.wall_color")
        (x0, y0, _), (x1, y1, _) = bounds
        cx, cy, lx, ly = (x0 + x1) / 2, (y0 + y1) / 2, x1 - x0, y1 - y0
        zero = np.zeros(3)

        def box(name, centre, size, tex, rgb):
            return ObjectSpec("box", name, np.array(centre, float), zero, np.array(size, float),
                              texture=tex, color=rgb, texture_scale_m=scale)

        return [box("floor", (cx, cy, -FLOOR_THICKNESS_M / 2), (lx + 2 * t, ly + 2 * t, FLOOR_THICKNESS_M),
                    floor_tex, floor_rgb),
                box("wall_x0", (x0 - t / 2, cy, height / 2), (t, ly + 2 * t, height), wall_tex, wall_rgb),
                box("wall_x1", (x1 + t / 2, cy, height / 2), (t, ly + 2 * t, height), wall_tex, wall_rgb),
                box("wall_y0", (cx, y0 - t / 2, height / 2), (lx, t, height), wall_tex, wall_rgb),
                box("wall_y1", (cx, y1 + t / 2, height / 2), (lx, t, height), wall_tex, wall_rgb)]

    def object(self, table, i: int, scale: float, bounds: np.ndarray) -> ObjectSpec:
        where = f"objects[{i}]"
        if not isinstance(table, dict):
            self.fail(where, f"must be a table, got {table!r}")
        kind = table.get("type")
        if kind not in _OBJECT_KEYS:
            self.fail(f"{where}.type", f"must be one of {sorted(_OBJECT_KEYS)}, got {kind!r}")
        name = table.get("name", f"{kind}_{i}")
        if not isinstance(name, str) or not name:
            self.fail(f"{where}.name", f"must be a non-empty string, got {name!r}")
        where = f"objects[{i}] ({name})"
        self.keys(table, _OBJECT_KEYS[kind], where)
        if "position" not in table:
            self.fail(where, "missing key 'position'")
        position = self.vector(table["position"], 3, f"{where}.position")
        if np.any(position[:2] < bounds[0, :2]) or np.any(position[:2] > bounds[1, :2]):
            self.fail(f"{where}.position", f"{position.tolist()} lies outside the bounds' x-y extent "
                                           f"{bounds[:, :2].tolist()}")
        rpy = self.vector(table.get("rpy", [0.0, 0.0, 0.0]), 3, f"{where}.rpy")
        default_tex = _DEFAULT_TEXTURE[kind]
        tex_name = table.get("texture", default_tex)
        texture = None if tex_name is None else self.texture(tex_name, f"{where}.texture")
        color = self.color(table["color"], f"{where}.color") if "color" in table else None
        tex_scale = self.positive(table.get("texture_scale_m", scale), f"{where}.texture_scale_m")
        common = dict(kind=kind, name=name, position=position, rpy=rpy, texture=texture, color=color,
                      texture_scale_m=tex_scale)
        for key in {"box": ["size"], "cylinder": ["radius", "height"], "urdf": ["path"]}[kind]:
            if key not in table:
                self.fail(where, f"missing key {key!r}")
        if kind == "box":
            return ObjectSpec(size=self.vector(table["size"], 3, f"{where}.size", positive=True), **common)
        if kind == "cylinder":
            r = self.positive(table["radius"], f"{where}.radius")
            return ObjectSpec(size=np.array([r, r, self.positive(table["height"], f"{where}.height")]), **common)
        rel = table["path"]
        if not isinstance(rel, str) or not rel:
            self.fail(f"{where}.path", f"must be a path string, got {rel!r}")
        path = self.reference(rel, f"{where}.path")
        if not path.is_file():
            self.fail(f"{where}.path", f"URDF file {rel!r} does not exist ({path})")
        return ObjectSpec(path=path, scale=self.positive(table.get("scale", 1.0), f"{where}.scale"), **common)

    def solids(self, obj: ObjectSpec) -> list[Solid]:
        try:
            return obj.solids()
        except ValueError as exc:
            self.fail(f"object {obj.name!r}", str(exc))

    def starts(self, entries, spec: WorldSpec, radius: float, height: float) -> list[tuple[float, float, float]]:
        if not isinstance(entries, list) or not entries:
            self.fail("starts", "at least one start pose ([[starts]] with x, y, yaw) is required")
        starts = []
        for i, entry in enumerate(entries):
            where = f"starts[{i}]"
            start = self.pose(entry, where, spec, radius, height)
            for j, other in enumerate(starts):
                gap = math.hypot(start[0] - other[0], start[1] - other[1])
                if gap < 2 * radius:
                    self.fail(where, f"overlaps starts[{j}]: centres {gap:.3f} m apart, robots need "
                                     f"{2 * radius:.3f} m (radius {radius:g} m)")
            starts.append(start)
        return starts


    def pose(self, entry, where: str, spec: WorldSpec, radius: float, height: float) -> tuple[float, float, float]:
        """A robot's base pose (x, y, yaw) from its table, where a robot of that size stands free."""
        self.keys(entry, {"x", "y", "yaw"}, where)
        for key in ("x", "y"):
            if key not in entry:
                self.fail(where, f"missing key {key!r}")
        pose = (self.number(entry["x"], f"{where}.x"), self.number(entry["y"], f"{where}.y"),
                self.number(entry.get("yaw", 0.0), f"{where}.yaw"))
        problem = spec.start_problem(pose[0], pose[1], radius, height)
        if problem:
            self.fail(where, problem)
        return pose


def _cylinder_samples(x: float, y: float, radius: float, height: float, spacing: float = 0.015) -> np.ndarray:
    """Points filling a vertical cylinder (its rim included) from just above the floor to ``height``."""
    g = np.arange(-radius, radius + 1e-9, spacing)
    gx, gy = np.meshgrid(g, g, indexing="ij")
    disc = np.stack([gx.ravel(), gy.ravel()], axis=1)
    disc = disc[np.hypot(disc[:, 0], disc[:, 1]) <= radius]
    angles = np.linspace(0.0, 2 * np.pi, 72, endpoint=False)
    disc = np.concatenate([disc, radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)])
    zs = np.linspace(0.005, height, max(2, math.ceil(height / spacing) + 1))
    pts = np.empty((len(zs), len(disc), 3))
    pts[:, :, 0] = x + disc[:, 0]
    pts[:, :, 1] = y + disc[:, 1]
    pts[:, :, 2] = zs[:, None]
    return pts.reshape(-1, 3)
