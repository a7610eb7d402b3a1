import re

import numpy as np
import open3d as o3d
import pytest

import entromap.io
from entromap import VoxelMap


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
    n = len(wall_map.occupied_centers())
    assert n > 0
    entromap.io.export(wall_map, tmp_path / "map.ply")
    mesh = o3d.io.read_triangle_mesh(str(tmp_path / "map.ply"))
    assert len(mesh.triangles) == 12 * n
    assert mesh.has_vertex_colors()
    entromap.io.write_ply(wall_map, tmp_path / "pts.ply", mesh=False)
    cloud = o3d.io.read_point_cloud(str(tmp_path / "pts.ply"))
    np.testing.assert_allclose(np.sort(np.asarray(cloud.points), axis=0),
                               np.sort(wall_map.occupied_centers(), axis=0))


def test_vrml_parses_with_right_counts(wall_map, tmp_path):
    path = tmp_path / "map.wrl"
    entromap.io.export(wall_map, path, color_by="entropy")
    text = path.read_text()
    assert text.startswith("#VRML V2.0 utf8")
    assert "IndexedFaceSet" in text
    n = len(wall_map.occupied_centers())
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
