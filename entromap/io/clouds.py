"""Point clouds with sensor poses, to integrate into a map: PLY / PCD files listed in a manifest, and
OctoMap's scan-graph text format.

* **Manifest** (``.toml`` or ``.csv``): one entry per cloud file (PLY or PCD, read by Open3D) with
  the sensor pose ``x, y, z`` (m) and ``roll, pitch, yaw`` (rad, rotation Rz(yaw)·Ry(pitch)·Rx(roll),
  OctoMap's convention); file paths are relative to the manifest. ``frame`` is ``"sensor"`` (the
  default: the points are in the sensor frame and the pose moves them into the world) or
  ``"world"`` (the points are in the world frame already; the pose gives the ray origin)::

      # scans.toml                                  # scans.csv
      [[scan]]                                      file,x,y,z,roll,pitch,yaw
      file = "scan0.ply"                            scan0.ply,0,0,1.2,0,0,0
      x = 0.0, y = 0.0, z = 1.2                     scan1.pcd,1,0,1.2,0,0,1.57
      roll = 0.0, pitch = 0.0, yaw = 0.0

* **Scan graph** (any other extension): ``NODE x y z roll pitch yaw`` starts a scan, and each
  following ``x y z`` line is one of its points in the sensor frame, as OctoMap's ``log2graph``
  reads and ``graph2tree`` integrates.

Every reader checks what it reads: a bad file raises a ValueError naming the file and, where
there is one, the line.
"""
from __future__ import annotations

import csv
import io
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Sequence

import numpy as np

from entromap.io.files import read_text, regular_file
from entromap.io.o3d import open3d
from entromap.validate import one_of

if TYPE_CHECKING:
    from entromap.map import VoxelMap

CLOUD_EXTENSIONS = (".ply", ".pcd")
MANIFEST_EXTENSIONS = (".toml", ".csv")
POSE_FIELDS = ("x", "y", "z", "roll", "pitch", "yaw")
FRAMES = ("sensor", "world")
"""What a manifest entry's points are given in (``frame``)."""
_PLY_SIZES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2, "uint16": 2,
              "int": 4, "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4, "double": 8, "float64": 8}
_HEADER_LIMIT = 1 << 16


@dataclass(frozen=True)
class ScanSource:
    """One scan to integrate: where it comes from (``file`` or ``file:line``) and how to load it."""

    label: str
    load: Callable[[], tuple[np.ndarray, np.ndarray]]
    """Returns the end points (N, 3) in the world frame and the sensor origin (3,)."""


def scan_sources(path: str | os.PathLike) -> list[ScanSource]:
    """The scans a manifest or a scan-graph file holds (a scan graph is parsed here, cloud files on load)."""
    path = regular_file(path, "scan file")     # a scan graph may be large: only manifests are bounded
    ext = path.suffix.lower()
    if ext in CLOUD_EXTENSIONS:
        raise ValueError(f"{path}: a {ext} cloud needs a pose: list it in a manifest (.toml or .csv) with "
                         f"{', '.join(POSE_FIELDS)}")
    if ext in MANIFEST_EXTENSIONS:
        return _manifest(path)
    return _scan_graph(path)


def rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rz(yaw) · Ry(pitch) · Rx(roll), the rotation of OctoMap's ``pose6d``."""
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _to_world(points: np.ndarray, pose6d) -> tuple[np.ndarray, np.ndarray]:
    origin = np.array(pose6d[:3], dtype=np.float64)
    return points @ rotation(*pose6d[3:]).T + origin, origin


# -- scan graph -----------------------------------------------------------------------
def _scan_graph(path: Path) -> list[ScanSource]:
    try:
        lines = path.read_text(encoding="ascii").splitlines()
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not a scan-graph text file (byte {exc.start} is not ASCII)") from None
    nodes = [i for i, line in enumerate(lines) if line.lstrip().startswith("NODE")]
    first = next((i for i, line in enumerate(lines) if line.strip() and not line.lstrip().startswith("#")), None)
    if first is None:
        raise ValueError(f"{path}: no NODE in this scan-graph file")
    if not nodes or first < nodes[0]:
        raise ValueError(f"{path}:{first + 1}: not a scan-graph file (expected 'NODE x y z roll pitch yaw' "
                         f"before the points, got {lines[first].strip()[:40]!r})")
    scans = []
    for a, b in zip(nodes, nodes[1:] + [len(lines)]):
        pose6d = _numbers(path, a + 1, lines[a].split()[1:], 6, "NODE x y z roll pitch yaw")
        pts = _points(path, lines, a + 1, b)
        if not len(pts):
            raise ValueError(f"{path}:{a + 1}: NODE has no points")
        world, origin = _to_world(pts, pose6d)
        scans.append(ScanSource(f"{path}:{a + 1}", lambda w=world, o=origin: (w, o)))
    return scans


def _points(path: Path, lines, a: int, b: int) -> np.ndarray:
    """The ``x y z`` rows of lines [a, b): parsed in C, and line by line only to name a bad line."""
    if not any(line.strip() and not line.lstrip().startswith("#") for line in lines[a:b]):
        return np.empty((0, 3))
    try:
        pts = np.loadtxt(lines[a:b], comments="#", ndmin=2)
        if pts.shape[1] == 3 and np.isfinite(pts).all():
            return pts
    except ValueError:
        pass
    for i in range(a, b):
        parts = lines[i].split()
        if parts and not parts[0].startswith("#"):
            _numbers(path, i + 1, parts, 3, "a point 'x y z'")
    raise ValueError(f"{path}:{a + 1}: the points after this NODE do not parse")


def _numbers(path: Path, lineno: int, parts, n: int, what: str) -> list[float]:
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        vals = []
    if len(vals) != n or not all(np.isfinite(vals)):
        raise ValueError(f"{path}:{lineno}: expected {what} ({n} finite numbers), got {' '.join(parts)[:60]!r}")
    return vals


# -- manifests --------------------------------------------------------------------------
def _manifest(path: Path) -> list[ScanSource]:
    if path.suffix.lower() == ".toml":
        entries = _toml_entries(path)
    else:
        entries = _csv_entries(path)
    if not entries:
        raise ValueError(f"{path}: the manifest lists no scans")
    return [_manifest_scan(path, lineno, entry) for lineno, entry in entries]


def _toml_entries(path: Path):
    try:
        text = read_text(path, "manifest")
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not a TOML manifest ({exc})") from None
    scans = data.get("scan")
    if not isinstance(scans, list) or set(data) != {"scan"}:
        raise ValueError(f"{path}:1: a TOML manifest is a list of [[scan]] tables and nothing else")
    heads = [i for i, line in enumerate(text.splitlines(), start=1) if line.strip().startswith("[[scan]]")]
    return list(zip(heads + [1] * (len(scans) - len(heads)), scans))


def _csv_entries(path: Path):
    text = read_text(path, "CSV manifest")
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or [c.strip() for c in rows[0][:7]] != ["file", *POSE_FIELDS]:
        raise ValueError(f"{path}:1: a CSV manifest starts with the header file,{','.join(POSE_FIELDS)}[,frame]")
    header = [c.strip() for c in rows[0]]
    out = []
    for lineno, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise ValueError(f"{path}:{lineno}: expected {len(header)} fields, got {len(row)}")
        out.append((lineno, dict(zip(header, (c.strip() for c in row)))))
    return out


def _manifest_scan(path: Path, lineno: int, entry) -> ScanSource:
    where = f"{path}:{lineno}"
    if not isinstance(entry, dict):
        raise ValueError(f"{where}: a scan entry must be a table")
    unknown = set(entry) - {"file", "frame", *POSE_FIELDS}
    if unknown:
        raise ValueError(f"{where}: unknown field(s) {', '.join(sorted(unknown))}")
    name = entry.get("file")
    if not isinstance(name, str) or not name:
        raise ValueError(f"{where}: 'file' must name a .ply or .pcd file")
    pose6d = []
    for f in POSE_FIELDS:
        try:
            val = float(entry[f])
        except KeyError:
            raise ValueError(f"{where}: missing field {f!r}") from None
        except (TypeError, ValueError):
            raise ValueError(f"{where}: {f} must be a number, got {entry[f]!r}") from None
        if not np.isfinite(val):
            raise ValueError(f"{where}: {f} must be finite, got {entry[f]!r}")
        pose6d.append(val)
    frame = entry.get("frame", "sensor") or "sensor"
    one_of(f"{where}: frame", frame, FRAMES)
    cloud = (path.parent / name)
    if cloud.suffix.lower() not in CLOUD_EXTENSIONS:
        raise ValueError(f"{where}: {name} is not a .ply or .pcd file")
    regular_file(cloud, f"{where}: cloud file")

    def load():
        pts = read_cloud(cloud)
        return (pts, np.array(pose6d[:3])) if frame == "world" else _to_world(pts, pose6d)

    return ScanSource(str(cloud), load)


# -- PLY / PCD ------------------------------------------------------------------------------
def read_cloud(path: str | os.PathLike) -> np.ndarray:
    """The points (N, 3) of a PLY or PCD file, read by Open3D once its header and size are checked."""
    o3d = open3d()

    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path} is a folder, not a point cloud")
    ext = path.suffix.lower()
    data = path.read_bytes()
    n = _check_ply(path, data) if ext == ".ply" else _check_pcd(path, data)
    cloud = o3d.io.read_point_cloud(str(path), format=ext[1:], remove_nan_points=False,
                                    remove_infinite_points=False)
    pts = np.asarray(cloud.points, dtype=np.float64)
    if len(pts) != n:
        raise ValueError(f"{path}: declares {n} points but Open3D read {len(pts)}")
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        raise ValueError(f"{path}: point {int(np.argmax(bad))} (of {n}) is not finite")
    return pts


def _header(path: Path, data: bytes, end_marker: bytes, what: str) -> tuple[list[str], int]:
    """Header lines (text) and the byte offset where the data begins."""
    end = data.find(end_marker, 0, _HEADER_LIMIT)
    if end < 0:
        raise ValueError(f"{path}: not a {what} file (no {end_marker.strip().decode()!r} line in its header)")
    try:
        lines = data[:end].decode("ascii").splitlines()
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a {what} file (its header is not ASCII)") from None
    return lines, end + len(end_marker)


def _check_ply(path: Path, data: bytes) -> int:
    if not data.startswith((b"ply\n", b"ply\r\n")):
        raise ValueError(f"{path}:1: not a PLY file (it does not start with 'ply')")
    lines, start = _header(path, data, b"end_header\n", "PLY")
    fmt, elements = None, []          # elements: [name, count, bytes of the scalar properties, their names]
    for lineno, line in enumerate(lines[1:], start=2):
        parts = line.split()
        if not parts or parts[0] in ("comment", "obj_info"):
            continue
        if parts[0] == "format" and len(parts) == 3 and parts[1] in ("ascii", "binary_little_endian",
                                                                     "binary_big_endian"):
            fmt = parts[1]
        elif parts[0] == "element" and len(parts) == 3 and parts[2].isdigit():
            elements.append([parts[1], int(parts[2]), 0, []])
        elif parts[0] == "property" and elements and len(parts) == 3 and parts[1] in _PLY_SIZES:
            elements[-1][2] += _PLY_SIZES[parts[1]]
            elements[-1][3].append(parts[2])
        elif parts[0] == "property" and elements and len(parts) == 5 and parts[1] == "list":
            pass                          # variable length: the size check below is a lower bound
        else:
            raise ValueError(f"{path}:{lineno}: bad PLY header line {line[:60]!r}")
    vertex = next((e for e in elements if e[0] == "vertex"), None)
    if fmt is None or vertex is None or not {"x", "y", "z"} <= set(vertex[3]):
        raise ValueError(f"{path}: PLY header needs a format line and a vertex element with x, y, z")
    body = len(data) - start
    if fmt == "ascii":
        tokens = len(data[start:].split())
        need = sum(e[1] * len(e[3]) for e in elements)
        if tokens < need:
            raise ValueError(f"{path}: declares {vertex[1]} points but its ASCII data holds only {tokens} numbers")
    else:
        need = sum(e[1] * e[2] for e in elements)
        if body < need:
            raise ValueError(f"{path}: declares {vertex[1]} points ({need} bytes) but holds {body} bytes of data")
    return vertex[1]


def _check_pcd(path: Path, data: bytes) -> int:
    end = data.find(b"\nDATA ", 0, _HEADER_LIMIT)
    if end < 0 or not data.startswith((b"#", b"VERSION", b"FIELDS")):
        raise ValueError(f"{path}:1: not a PCD file (no VERSION / FIELDS / DATA header)")
    stop = data.find(b"\n", end + 1)
    if stop < 0:
        raise ValueError(f"{path}: PCD header ends without its DATA line's newline (truncated)")
    fields = {}
    for lineno, line in enumerate(data[:stop].decode("ascii", "replace").splitlines(), start=1):
        parts = line.split()
        if parts and not parts[0].startswith("#"):
            fields[parts[0]] = (lineno, parts[1:])
    try:
        names = fields["FIELDS"][1]
        sizes = [int(v) for v in fields["SIZE"][1]]
        counts = [int(v) for v in fields["COUNT"][1]] if "COUNT" in fields else [1] * len(names)
        n = int(fields["POINTS"][1][0]) if "POINTS" in fields else (
            int(fields["WIDTH"][1][0]) * int(fields["HEIGHT"][1][0]))
        mode = fields["DATA"][1][0]
    except (KeyError, IndexError, ValueError) as exc:
        raise ValueError(f"{path}: bad PCD header (FIELDS, SIZE, POINTS and DATA are needed: {exc})") from None
    if not {"x", "y", "z"} <= set(names) or len(sizes) != len(names) or len(counts) != len(names) or n < 0:
        raise ValueError(f"{path}:{fields['FIELDS'][0]}: PCD fields must include x, y, z with a SIZE and COUNT each")
    record = sum(s * c for s, c in zip(sizes, counts))
    body = data[stop + 1:]
    if mode == "ascii":
        if len(body.splitlines()) < n:
            raise ValueError(f"{path}: declares {n} points but has {len(body.splitlines())} data lines")
    elif mode == "binary":
        if len(body) < n * record:
            raise ValueError(f"{path}: declares {n} points ({n * record} bytes) but holds {len(body)} bytes of data")
    elif mode == "binary_compressed":
        sizes_hdr = np.frombuffer(body[:8], dtype="<u4") if len(body) >= 8 else np.zeros(0)
        if len(sizes_hdr) != 2 or len(body) < 8 + int(sizes_hdr[0]) or int(sizes_hdr[1]) != n * record:
            raise ValueError(f"{path}: compressed PCD data is truncated or does not match {n} points")
    else:
        raise ValueError(f"{path}:{fields['DATA'][0]}: unknown PCD DATA mode {mode!r}")
    return n


def integrate_scans(m: VoxelMap, sources: Sequence[ScanSource], max_range: float | None = None,
                    on_scan: Callable[[ScanSource, int], None] | None = None) -> int:
    """Load each scan and integrate it into map ``m`` (rays from its origin); returns the points used.

    ``on_scan(source, n_points)`` is called after each. A bad scan raises ValueError naming its
    source; the map is then partly updated, so callers write nothing (the command line does not).
    """
    total = 0
    for src in sources:
        pts, origin = src.load()
        try:
            m.integrate(pts, origin, max_range)
        except ValueError as exc:
            raise ValueError(f"{src.label}: {exc}") from None
        total += len(pts)
        if on_scan:
            on_scan(src, len(pts))
    return total
