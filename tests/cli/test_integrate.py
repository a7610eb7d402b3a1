"""`entromap integrate`: PLY/PCD clouds (written by Open3D) with manifests, OctoMap scan graphs, bad files."""
from __future__ import annotations

import numpy as np
import open3d as o3d
import pytest
from click.testing import CliRunner

from cli.main import main
from entromap import VoxelMap
from entromap.io.clouds import read_cloud, rotation, scan_sources

POSES = [(0.5, 0.2, 1.0, 0.0, 0.0, 0.0), (1.0, 1.5, 1.2, 0.05, 0.2, 1.3)]


def _local_cloud(rng, n=2000):
    """A wall 3 m ahead of the sensor and a floor 1 m below it, in the sensor frame."""
    wall = np.column_stack([np.full(n, 3.0), rng.uniform(-1, 1, n), rng.uniform(-0.9, 0.5, n)])
    floor = np.column_stack([rng.uniform(0.5, 2.5, n), rng.uniform(-1, 1, n), np.full(n, -1.0)])
    return np.vstack([wall, floor])


def _write(path, pts, **kw):
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
    assert o3d.io.write_point_cloud(str(path), pc, **kw)


@pytest.fixture
def scans(tmp_path):
    rng = np.random.default_rng(3)
    local = [_local_cloud(rng) for _ in POSES]
    _write(tmp_path / "s0.ply", local[0])
    _write(tmp_path / "s1.pcd", local[1])
    (tmp_path / "scans.csv").write_text("file,x,y,z,roll,pitch,yaw\n" + "".join(
        f"{name},{','.join(map(str, pose))}\n" for name, pose in zip(("s0.ply", "s1.pcd"), POSES)))
    (tmp_path / "scans.toml").write_text("".join(
        f'[[scan]]\nfile = "{name}"\n' + "".join(f"{k} = {v}\n" for k, v in zip(("x", "y", "z", "roll", "pitch", "yaw"), pose))
        for name, pose in zip(("s0.ply", "s1.pcd"), POSES)))
    with open(tmp_path / "scans.graph.txt", "w") as fh:
        for pose, pts in zip(POSES, local):
            fh.write("NODE " + " ".join(map(str, pose)) + "\n")
            np.savetxt(fh, pts, fmt="%.9f")
    reference = VoxelMap(0.1)
    for pose, pts in zip(POSES, local):
        R = rotation(*pose[3:])
        reference.integrate(pts @ R.T + np.array(pose[:3]), pose[:3])
    return tmp_path, reference


def test_rotation_follows_octomaps_pose6d():
    np.testing.assert_allclose(rotation(0, 0, np.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(rotation(0, 0.3, 0) @ [1, 0, 0], [np.cos(0.3), 0, -np.sin(0.3)], atol=1e-12)
    np.testing.assert_allclose(rotation(np.pi / 2, 0, 0) @ [0, 1, 0], [0, 0, 1], atol=1e-12)


@pytest.mark.parametrize("source", ["scans.csv", "scans.toml", "scans.graph.txt"])
def test_every_input_gives_the_map_of_the_same_rays(scans, source):
    d, reference = scans
    res = CliRunner().invoke(main, ["integrate", str(d / source), "--out", str(d / "map.npz"), "--quiet"])
    assert res.exit_code == 0, res.output
    assert "2 scans, 8000 points" in res.output and "bytes/voxel" in res.output and "peak memory" in res.output
    m = VoxelMap.load(d / "map.npz")
    tol = 1e-6 if source.endswith("txt") else 0     # the text format rounds points to 1e-9 m
    np.testing.assert_array_equal(m.observed_indices(), reference.observed_indices())
    np.testing.assert_allclose(m.observed_coverage(), reference.observed_coverage(), atol=tol)


def test_options_bound_and_cut_the_rays(scans):
    d, reference = scans
    res = CliRunner().invoke(main, ["integrate", str(d / "scans.csv"), "--out", str(d / "m.npz"), "--quiet",
                                    "--voxel-size", "0.2", "--max-range", "2.0", "--bounds", "0,0,0,3,3,2"])
    assert res.exit_code == 0, res.output
    m = VoxelMap.load(d / "m.npz")
    assert m.voxel_size == 0.2 and m.bounds.tolist() == [[0, 0, 0], [3, 3, 2]]
    assert len(m.occupied_centres()) < len(reference.occupied_centres()) / 3     # most walls are out of range


def test_world_frame_entries_are_not_moved(tmp_path):
    pts = _local_cloud(np.random.default_rng(0)) + [1.0, 2.0, 1.0]
    _write(tmp_path / "w.ply", pts, write_ascii=True)
    (tmp_path / "m.csv").write_text("file,x,y,z,roll,pitch,yaw,frame\nw.ply,1,2,1,0,0,2.0,world\n")
    (src,) = scan_sources(tmp_path / "m.csv")
    got, origin = src.load()
    np.testing.assert_allclose(got, pts, atol=1e-5)     # Open3D writes ASCII with 6 significant digits
    np.testing.assert_array_equal(origin, [1, 2, 1])


def _bad_inputs(d):
    """name -> (file contents or None for a folder, text expected in the one-line error)."""
    good_ply = (d / "s0.ply").read_bytes()
    good_pcd = (d / "s1.pcd").read_bytes()
    rng = np.random.default_rng(0)
    return {
        "trunc.ply": (good_ply[: len(good_ply) // 2], "bytes of data"),
        "random.ply": (rng.bytes(3000), "not a PLY file"),
        "magic.ply": (b"plx" + good_ply[3:], "not a PLY file"),
        "bigsize.ply": (good_ply.replace(b"element vertex 4000", b"element vertex 9000"), "9000 points"),
        "trunc.pcd": (good_pcd[: len(good_pcd) // 2], "bytes of data"),
        "random.pcd": (rng.bytes(3000), "not a PCD file"),
        "bigsize.pcd": (good_pcd.replace(b"POINTS 4000", b"POINTS 9000"), "9000 points"),
        "folder.ply": (None, "folder"),
    }


def test_bad_cloud_files_in_a_manifest_are_named_with_the_line(scans):
    d, _ = scans
    for name, (data, message) in _bad_inputs(d).items():
        if data is None:
            (d / name).mkdir()
        else:
            (d / name).write_bytes(data)
        (d / "bad.csv").write_text(f"file,x,y,z,roll,pitch,yaw\ns0.ply,0,0,1,0,0,0\n{name},0,0,1,0,0,0\n")
        res = CliRunner().invoke(main, ["integrate", str(d / "bad.csv"), "--out", str(d / "out.npz"), "--quiet"])
        assert res.exit_code == 1, (name, res.output)
        lines = res.output.strip().splitlines()
        assert len(lines) == 1 and name in lines[0] and message in lines[0], (name, res.output)
        assert not (d / "out.npz").exists() and not list(d.glob(".out.npz*"))


@pytest.mark.parametrize("name, text, message", [
    ("g.txt", "NODE 0 0 1 0 0 0\n1 2 3\n1 2\n", "g.txt:3: expected a point"),
    ("g2.txt", "1 2 3\n", "g2.txt:1: not a scan-graph file"),
    ("g3.txt", "NODE 0 0 1 0 0\n1 2 3\n", "g3.txt:1: expected NODE"),
    ("g4.txt", "NODE 0 0 1 0 0 0\nNODE 0 0 1 0 0 0\n1 2 3\n", "g4.txt:1: NODE has no points"),
    ("g5.txt", "NODE 0 0 1 0 0 0\n1 nan 3\n", "g5.txt:2: expected a point"),
    ("m.csv", "file,x,y,z,roll,pitch,yaw\ns0.ply,0,0,1,0,0\n", "m.csv:2: expected 7 fields"),
    ("m2.csv", "name,x,y\n", "m2.csv:1: a CSV manifest starts with"),
    ("m3.csv", "file,x,y,z,roll,pitch,yaw\ns0.ply,0,0,one,0,0,0\n", "m3.csv:2: z must be a number"),
    ("m4.toml", '[[scan]]\nfile = "s0.ply"\nx = 0\n\n[[scan]]\nfile = "s1.pcd"\nx = 1\ny = 0\n',
     "m4.toml:1: missing field 'y'"),
    ("m5.toml", '[[scan]]\nfile = "s0.ply"\nx = 0\ny = 0\nz = 1\nroll = 0\npitch = 0\nyaw = 0\n'
                '[[scan]]\nfile = "nope.ply"\nx = 0\ny = 0\nz = 1\nroll = 0\npitch = 0\nyaw = 0\n',
     "m5.toml:9: cloud file"),
    ("m6.toml", "[[scan]\n", "not a TOML manifest"),
    ("s0.ply", None, "needs a pose"),
])
def test_bad_manifests_and_scan_graphs_name_file_and_line(scans, name, text, message):
    d, _ = scans
    if text is not None:
        (d / name).write_text(text)
    res = CliRunner().invoke(main, ["integrate", str(d / name), "--out", str(d / "out.npz"), "--quiet"])
    assert res.exit_code == 1, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], res.output
    assert not (d / "out.npz").exists()


def test_a_folder_or_missing_file_is_an_error(scans):
    d, _ = scans
    for arg in (str(d), str(d / "missing.graph")):
        res = CliRunner().invoke(main, ["integrate", arg, "--out", str(d / "out.npz")])
        assert res.exit_code == 1 and len(res.output.strip().splitlines()) == 1, res.output


def test_read_cloud_checks_binary_compressed_pcd(tmp_path):
    pts = _local_cloud(np.random.default_rng(1))
    _write(tmp_path / "c.pcd", pts, compressed=True)
    np.testing.assert_allclose(read_cloud(tmp_path / "c.pcd"), pts, atol=1e-6)
    data = (tmp_path / "c.pcd").read_bytes()
    (tmp_path / "t.pcd").write_bytes(data[: len(data) - 100])
    with pytest.raises(ValueError, match="truncated"):
        read_cloud(tmp_path / "t.pcd")
