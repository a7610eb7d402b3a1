import dataclasses
import io
import json
import re
import tracemalloc
import zipfile
from pathlib import Path

import numpy as np
import open3d as o3d
import pytest

import entromap.io
from entromap import VoxelMap
from entromap.io.atomic import staging_prefix


@pytest.fixture
def wall_map():
    m = VoxelMap(0.1, 128, ((0, 0, 0), (2, 2, 1)))
    rng = np.random.default_rng(0)
    pts = np.column_stack([np.full(800, 1.55), rng.uniform(0, 2, 800), rng.uniform(0, 1, 800)])
    for _ in range(3):
        m.integrate(pts, [0.1, 1.0, 0.5])
    return m


def test_save_load_round_trip_is_lossless(wall_map, tmp_path):
    path = tmp_path / "map.npz"
    wall_map.save(path)
    back = VoxelMap.load(path)
    assert back.voxel_size == wall_map.voxel_size and back.bins == wall_map.bins
    np.testing.assert_array_equal(back.bounds, wall_map.bounds)
    np.testing.assert_array_equal(back.observed_indices(), wall_map.observed_indices())
    np.testing.assert_array_equal(back.observed_entropies(), wall_map.observed_entropies())
    assert back.entropy() == wall_map.entropy()
    assert [p.name for p in tmp_path.iterdir()] == ["map.npz"]      # no temporary left behind


def test_a_version_1_file_with_byte_counts_still_loads(wall_map, tmp_path):
    wall_map.save(tmp_path / "map.npz")
    old = dataclasses.replace(wall_map.model, count_cap=255)
    _rewrite(tmp_path / "map.npz", tmp_path / "v1.npz", header=_header(wall_map, version=1, model=dataclasses.asdict(old)),
             counts=_npy(wall_map.observed_counts().astype(np.uint8)))
    back = VoxelMap.load(tmp_path / "v1.npz")
    assert back.model.count_cap == 255
    np.testing.assert_array_equal(back.observed_counts(), wall_map.observed_counts())
    _rewrite(tmp_path / "map.npz", tmp_path / "v3.npz", header=_header(wall_map, version=3))
    with pytest.raises(ValueError, match="map format version 3, this entromap reads 1 and 2"):
        VoxelMap.load(tmp_path / "v3.npz")


def test_load_rejects_foreign_and_corrupt_files(tmp_path):
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, a=np.arange(3))
    with pytest.raises(ValueError, match="not an entromap map file"):
        VoxelMap.load(foreign)
    text = tmp_path / "text.npz"
    text.write_text("hello")
    with pytest.raises(ValueError, match="not an entromap map file"):
        VoxelMap.load(text)
    with pytest.raises(ValueError, match="does not exist"):
        VoxelMap.load(tmp_path / "missing.npz")


def test_truncated_file_is_rejected(wall_map, tmp_path):
    path = tmp_path / "map.npz"
    wall_map.save(path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError):
        VoxelMap.load(path)


def test_ply_mesh_and_point_cloud_read_back_by_open3d(wall_map, tmp_path):
    n = len(wall_map.occupied_centres())
    assert n > 0
    entromap.io.export(wall_map, tmp_path / "map.ply")
    mesh = o3d.io.read_triangle_mesh(str(tmp_path / "map.ply"))
    assert len(mesh.triangles) == 12 * n
    assert mesh.has_vertex_colors()
    entromap.io.write_ply(wall_map, tmp_path / "pts.ply", mesh=False)
    cloud = o3d.io.read_point_cloud(str(tmp_path / "pts.ply"))
    np.testing.assert_allclose(np.sort(np.asarray(cloud.points), axis=0),
                               np.sort(wall_map.occupied_centres(), axis=0))


def test_vrml_parses_with_right_counts(wall_map, tmp_path):
    path = tmp_path / "map.wrl"
    entromap.io.export(wall_map, path, color_by="entropy")
    text = path.read_text()
    assert text.startswith("#VRML V2.0 utf8")
    assert "IndexedFaceSet" in text
    n = len(wall_map.occupied_centres())
    points = re.search(r"point \[\n(.*?)\]", text, re.S).group(1)
    coords = np.array([list(map(float, p.split())) for p in points.strip().strip(",").split(",\n")])
    faces = re.search(r"coordIndex \[\n(.*?)\]", text, re.S).group(1)
    idx = np.array([int(v) for v in re.findall(r"-?\d+", faces)]).reshape(-1, 4)
    assert coords.shape == (8 * n, 3)
    assert idx.shape == (12 * n, 4) and np.all(idx[:, 3] == -1)
    assert idx[:, :3].max() == 8 * n - 1


def test_unknown_export_extension_writes_nothing(wall_map, tmp_path):
    with pytest.raises(ValueError, match="unknown extension"):
        entromap.io.export(wall_map, tmp_path / "map.obj")
    assert list(tmp_path.iterdir()) == []


def test_export_into_missing_folder_is_a_clear_error(wall_map, tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        entromap.io.export(wall_map, tmp_path / "nope" / "map.ply")


# -- a damaged or hostile map file: a one-line ValueError, read within stated memory ------------------------------

def _npy(array=None, *, dtype=None, shape=None, data=b""):
    """A member's bytes: an array, or a bare .npy header declaring ``dtype`` and ``shape`` followed by ``data``."""
    buf = io.BytesIO()
    if array is not None:
        np.lib.format.write_array(buf, np.asarray(array), allow_pickle=True)
        return buf.getvalue()
    np.lib.format.write_array_header_1_0(buf, {"descr": np.lib.format.dtype_to_descr(np.dtype(dtype)),
                                              "fortran_order": False, "shape": shape})
    return buf.getvalue() + data


def _rewrite(src, dst, **members):
    """Copy map file ``src`` to ``dst`` with some ``<name>.npy`` members replaced by the given bytes."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            name = info.filename[:-4]
            zout.writestr(info.filename, members.pop(name) if name in members else zin.read(info))
        for name, data in members.items():
            zout.writestr(f"{name}.npy", data)


def _header(m, **changes):
    from entromap.io.native import FORMAT, VERSION
    head = {"format": FORMAT, "version": VERSION, "voxel_size": m.voxel_size, "bins": m.bins,
            "bounds": m.bounds.tolist(), "model": dataclasses.asdict(m.model), **changes}
    return _npy(np.frombuffer(json.dumps(head).encode(), dtype=np.uint8))


DAMAGED = {
    "keys outside the bounds": (
        lambda m: {"keys": _npy(np.concatenate([m.arrays()["keys"], [m.arrays()["keys"][-1] + 10 ** 9]])),
                   "counts": _npy(np.vstack([m.observed_counts(), np.uint8([[1, 0]])]))},
        "outside the map's bounds"),
    "negative counts": (lambda m: {"counts": _npy(m.observed_counts().astype(np.int64) - 16)}, "expected uint16"),
    "counts above count_cap": (lambda m: {"header": _header(m, model={**dataclasses.asdict(m.model), "count_cap": 3}),
                                          "counts": _npy(np.full_like(m.observed_counts(), 9))}, "count_cap"),
    "declared shape of 1e12": (lambda m: {"keys": _npy(dtype=np.int64, shape=(10 ** 12,), data=b"\0" * 64)},
                               "declares 1000000000000 rows"),
    "shape larger than the member": (lambda m: {"keys": _npy(dtype=np.int64, shape=(len(m) + 5,),
                                                             data=m.arrays()["keys"].tobytes())},
                                     "its archive member holds"),
    "bins = 1e9": (lambda m: {"header": _header(m, bins=10 ** 9)}, "bins must be an integer in"),
    "voxel size a string": (lambda m: {"header": _header(m, voxel_size="big")}, "bad header"),
    "object array": (lambda m: {"keys": _npy(np.array([1, "x"], dtype=object))}, "expected int64"),
    "fortran counts": (lambda m: {"counts": _npy(np.asfortranarray(m.observed_counts()))}, "expected uint16"),
    "no counts": (lambda m: {"counts": None}, "no 'counts' array"),
    "header not JSON": (lambda m: {"header": _npy(np.frombuffer(b"{nope", dtype=np.uint8))}, "header"),
}


@pytest.mark.parametrize("case", sorted(DAMAGED))
def test_damaged_map_file_is_a_value_error_naming_the_problem(wall_map, tmp_path, case):
    make, message = DAMAGED[case]
    wall_map.save(tmp_path / "good.npz")
    members = {k: v for k, v in make(wall_map).items()}
    if members.get("counts", b"") is None:      # drop the member altogether
        with zipfile.ZipFile(tmp_path / "good.npz") as zin, zipfile.ZipFile(tmp_path / "bad.npz", "w") as zout:
            for info in zin.infolist():
                if info.filename != "counts.npy":
                    zout.writestr(info.filename, zin.read(info))
    else:
        _rewrite(tmp_path / "good.npz", tmp_path / "bad.npz", **members)
    with pytest.raises(ValueError, match=re.escape(message)) as err:
        VoxelMap.load(tmp_path / "bad.npz")
    assert str(tmp_path / "bad.npz") in str(err.value)


@pytest.mark.parametrize("content", [b"", b"\x93NUMPY", "npy"], ids=["empty", "npy magic", "npy renamed"])
def test_files_that_are_not_archives_are_value_errors(tmp_path, content):
    path = tmp_path / "map.npz"
    if content == "npy":
        np.save(tmp_path / "a.npy", np.arange(10))
        (tmp_path / "a.npy").rename(path)
    else:
        path.write_bytes(content)
    with pytest.raises(ValueError, match="not an entromap map file"):
        VoxelMap.load(path)


def test_zip_bomb_is_refused_before_it_is_inflated(wall_map, tmp_path):
    """80 MB of keys deflate to ~80 kB; the bounds hold 4000 voxels, so the file is refused unread."""
    wall_map.save(tmp_path / "good.npz")
    _rewrite(tmp_path / "good.npz", tmp_path / "bomb.npz", keys=_npy(np.zeros(10_000_000, dtype=np.int64)))
    assert (tmp_path / "bomb.npz").stat().st_size < 1_000_000
    tracemalloc.start()
    try:
        with pytest.raises(ValueError, match="more than the 4000 the map can hold"):
            VoxelMap.load(tmp_path / "bomb.npz")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 5_000_000


@pytest.mark.parametrize("content", [b"", b"garbage", b"PK\x03\x04" + b"\0" * 40])
def test_info_and_export_of_a_damaged_file_print_one_line(tmp_path, content):
    from click.testing import CliRunner

    from cli.main import main

    (tmp_path / "map.npz").write_bytes(content)
    for args in (["info", str(tmp_path / "map.npz")], ["export", str(tmp_path / "map.npz"), str(tmp_path / "o.ply")]):
        result = CliRunner().invoke(main, args)
        assert result.exit_code == 1 and isinstance(result.exception, SystemExit)
        assert result.output.startswith("Error: ") and "not an entromap map file" in result.output
    assert not (tmp_path / "o.ply").exists()


# -- an empty map is a valid map (item 3) --------------------------------------------------------------------

@pytest.mark.parametrize("name, mesh", [("map.ply", True), ("pts.ply", False), ("map.wrl", True)])
def test_map_without_occupied_voxels_exports_a_valid_empty_file(tmp_path, name, mesh):
    m = VoxelMap(0.1, 128, ((0, 0, 0), (1, 1, 1)))
    m.integrate([[0.95, 0.5, 0.5]], [0.05, 0.5, 0.5])     # free voxels and one weak hit: nothing above 0.9
    path = tmp_path / name
    if name == "pts.ply":
        entromap.io.write_ply(m, path, threshold=0.9, mesh=False)
    else:
        entromap.io.export(m, path, threshold=0.9)
    if name.endswith(".ply"):
        head = path.read_bytes().split(b"end_header\n")
        assert head[1] == b"" and b"element vertex 0" in head[0] and head[0].startswith(b"ply\n")
        geom = o3d.io.read_triangle_mesh(str(path)) if mesh else o3d.io.read_point_cloud(str(path))
        assert len(geom.vertices if mesh else geom.points) == 0
    else:
        assert "# entromap: 0 occupied voxels (E[C] > 0.9)" in path.read_text()


def test_export_command_writes_an_empty_map(tmp_path):
    from click.testing import CliRunner

    from cli.main import main

    VoxelMap(0.1, 128, ((0, 0, 0), (1, 1, 1))).save(tmp_path / "map.npz")
    result = CliRunner().invoke(main, ["export", str(tmp_path / "map.npz"), str(tmp_path / "out.ply"),
                                       "--threshold", "1"])
    assert result.exit_code == 0, result.output
    assert "wrote 0 voxels" in result.output and (tmp_path / "out.ply").stat().st_size > 0


# -- staging files of killed writers are cleaned on the next write (item 10) -----------------------------------

KILLED_WRITER = """
import os, signal, sys, tempfile
from pathlib import Path
from entromap.io.atomic import atomic_path, staging_prefix
folder = Path(sys.argv[1])
stage = Path(tempfile.mkdtemp(prefix=staging_prefix(folder / "mission"), dir=folder))   # as write_outputs does
(stage / "map.npz").write_bytes(b"x" * 1000)
with atomic_path(folder / "map.npz") as tmp:
    tmp.write_bytes(b"half")
    os.kill(os.getpid(), signal.SIGKILL)
"""


def test_staging_left_by_a_killed_writer_is_removed_by_the_next_write(tmp_path):
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-c", KILLED_WRITER, str(tmp_path)], cwd=Path(__file__).parents[2])
    assert proc.returncode == -9
    left = sorted(p.name for p in tmp_path.iterdir())
    assert len(left) == 2 and all(".partial-" in name for name in left)     # one folder, one file
    mine = tmp_path / f"{staging_prefix(tmp_path / 'other')}live"           # a live writer's: must stay
    mine.write_text("in progress")
    m = VoxelMap(0.1, 128, ((0, 0, 0), (1, 1, 1)))
    m.save(tmp_path / "next.npz")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["next.npz", mine.name])
