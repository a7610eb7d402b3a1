"""OctoMap .bt / .ot export and import through the octomap-python binding, read back by the binding itself."""
from __future__ import annotations

import sys

import numpy as np
import pytest
from click.testing import CliRunner

import entromap.io
from cli.main import main
from entromap import VoxelMap
from entromap.io.octomap import COVERAGE_TOLERANCE, EXTRA_HINT, counts_for_coverage
from entromap.sensor_model import SensorModel
from room_maps import wall_and_floor_map

octomap = pytest.importorskip("octomap", reason="the octomap extra (octomap-python) is not installed")


@pytest.fixture(scope="module")
def room_map():
    m = wall_and_floor_map()
    assert len(m) > 10_000 and len(m.occupied_centres()) > 500
    return m


def _centres(m):
    return m.grid.centre(m.observed_indices())


def test_bt_read_by_the_binding_agrees_on_observed_voxels(room_map, tmp_path):
    path = tmp_path / "map.bt"
    entromap.io.export(room_map, path, threshold=0.5)
    tree = octomap.OcTree(0.1)
    assert tree.readBinary(str(path).encode())           # the reader octovis uses
    labels = tree.getLabels(_centres(room_map))
    occupied = room_map.observed_coverage() > 0.5
    assert np.mean(labels >= 0) == 1.0                    # every observed voxel is known
    assert np.mean((labels == 1) == occupied) >= 0.999
    unobserved = np.array([[3.95, 3.95, 1.95], [0.05, 3.95, 1.95]])
    assert not room_map.dense_observed([39, 39, 19], [40, 40, 20]).any()
    assert tree.getLabels(unobserved)[0] == -1            # unknown stays unknown
    assert tree.getNumLeafNodes() < len(room_map)         # the binding pruned the free space


def test_bt_threshold_moves_voxels_between_occupied_and_free(room_map, tmp_path):
    entromap.io.export(room_map, tmp_path / "hi.bt", threshold=0.9)
    tree = octomap.OcTree(0.1)
    assert tree.readBinary(str(tmp_path / "hi.bt").encode())
    labels = tree.getLabels(_centres(room_map))
    np.testing.assert_array_equal(labels == 1, room_map.observed_coverage() > 0.9)


def test_bt_and_ot_import_keep_every_class_and_ot_keeps_coverage(room_map, tmp_path):
    # a .bt holds the map's own occupied voxels (the sensor model's rule), an .ot every E[C]
    for name, occupied in (("map.bt", room_map.occupied()), ("map.ot", room_map.observed_coverage() > 0.5)):
        entromap.io.export(room_map, tmp_path / name)
        back = VoxelMap.from_octomap(tmp_path / name, bounds=room_map.bounds)
        np.testing.assert_array_equal(back.observed_indices(), room_map.observed_indices())
        np.testing.assert_array_equal(back.observed_coverage() > 0.5, occupied)
    # .ot carries E[C]: back within the tolerance wherever the count cap can reach it
    err = np.abs(back.observed_coverage() - room_map.observed_coverage())
    assert np.quantile(err, 0.999) <= COVERAGE_TOLERANCE + 1e-9
    assert abs(back.entropy() - room_map.entropy()) / room_map.entropy() < 0.05


def test_ot_is_a_full_tree_with_probabilities_and_optional_colours(room_map, tmp_path):
    entromap.io.export(room_map, tmp_path / "plain.ot")
    entromap.io.export(room_map, tmp_path / "color.ot", color_by="entropy")
    plain = octomap.OcTree.read(str(tmp_path / "plain.ot").encode())
    probs = {tuple(np.round(leaf.getCoordinate(), 3)): leaf.getOccupancy() for leaf in plain.begin_leafs()}
    c = _centres(room_map)
    got = np.array([probs[tuple(np.round(p, 3))] for p in c[:500]])
    np.testing.assert_allclose(got, room_map.observed_coverage()[:500], atol=1e-5)
    colored = octomap.ColorOcTree.read(str(tmp_path / "color.ot").encode())
    colours = {leaf.getColor() for leaf in colored.begin_leafs()}
    assert len(colours) > 5 and (255, 255, 255) not in colours
    back = VoxelMap.from_octomap(tmp_path / "color.ot")
    assert len(back) == len(room_map)


def test_pruned_leaves_are_expanded_to_their_voxels(tmp_path):
    tree = octomap.OcTree(0.1)
    block = np.array([[x, y, z] for x in (0.05, 0.15) for y in (0.05, 0.15) for z in (0.05, 0.15)])
    tree.updateNodes(block, False)                           # eight free siblings collapse into one leaf
    tree.updateNode(np.array([1.05, 0.05, 0.05]), True)
    assert tree.writeBinary(str(tmp_path / "t.bt").encode())
    back = VoxelMap.from_octomap(tmp_path / "t.bt")
    assert len(back) == 9
    np.testing.assert_array_equal(back.expected_coverage(block) < 0.5, True)
    assert back.expected_coverage([[1.05, 0.05, 0.05]])[0] > 0.9


@pytest.mark.parametrize("cap", [255, SensorModel().count_cap])
def test_counts_for_coverage_is_the_broadest_pdf_with_that_mean(cap):
    m = VoxelMap(0.1, model=SensorModel(count_cap=cap))
    table = m.model.tables(m.bins)[1]
    p = np.array([0.2, 0.4999, 0.5001, 0.65, 0.971, 0.1192, 0.9999])
    counts = counts_for_coverage(m.model, m.bins, p).astype(int)
    e = table[counts[:, 0], counts[:, 1]]
    np.testing.assert_array_equal(e > 0.5, p > 0.5)
    assert np.all(np.abs(e[:-1] - p[:-1]) <= COVERAGE_TOLERANCE)
    if table[cap, 0] < 0.9999 - COVERAGE_TOLERANCE:        # beyond reach: the nearest pair
        assert e[-1] == table[cap, 0]
    else:
        assert abs(e[-1] - 0.9999) <= COVERAGE_TOLERANCE
    for (h, f), target in zip(counts[:-1], p[:-1]):        # no pair with fewer observations is as close
        for n in range(1, h + f):
            hh = np.arange(n + 1)
            close = np.abs(table[hh, n - hh] - target) <= COVERAGE_TOLERANCE
            assert not np.any(close & ((table[hh, n - hh] > 0.5) == (target > 0.5)))


@pytest.fixture
def bad_files(room_map, tmp_path):
    entromap.io.export(room_map, tmp_path / "good.bt")
    entromap.io.export(room_map, tmp_path / "good.ot")
    good_bt, good_ot = (tmp_path / "good.bt").read_bytes(), (tmp_path / "good.ot").read_bytes()
    rng = np.random.default_rng(1)
    files = {
        "truncated.bt": good_bt[: len(good_bt) * 2 // 3],
        "truncated.ot": good_ot[: len(good_ot) // 2],
        "random.bt": rng.bytes(5000),
        "magic.bt": b"# Octomap Octree binary fi1e\n" + good_bt.split(b"\n", 1)[1],
        "bigsize.bt": good_bt.replace(b"\nsize ", b"\nsize 9", 1),
        "bigsize.ot": good_ot.replace(b"\nsize ", b"\nsize 9", 1),
        "noheader.ot": good_ot[:40],
    }
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    (tmp_path / "folder.bt").mkdir()
    return tmp_path, [*files, "folder.bt"]


def test_bad_octomap_files_give_one_line_errors_and_write_nothing(bad_files):
    d, names = bad_files
    for name in names:
        res = CliRunner().invoke(main, ["import", str(d / name), str(d / "out.npz")])
        assert res.exit_code == 1, (name, res.output)
        lines = res.output.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("Error:") and name in lines[0], (name, res.output)
        assert not (d / "out.npz").exists()
        assert not [p for p in d.iterdir() if p.name.startswith(".out.npz")]


def test_import_and_export_commands_round_trip(room_map, tmp_path):
    room_map.save(tmp_path / "map.npz")
    r = CliRunner().invoke(main, ["export", str(tmp_path / "map.npz"), str(tmp_path / "map.ot")])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(main, ["import", str(tmp_path / "map.ot"), str(tmp_path / "back.npz"),
                                  "--bounds", "0,0,0,4,4,2"])
    assert r.exit_code == 0, r.output
    back = VoxelMap.load(tmp_path / "back.npz")
    np.testing.assert_array_equal(back.bounds, room_map.bounds)
    np.testing.assert_array_equal(back.observed_coverage() > 0.5, room_map.observed_coverage() > 0.5)
    r = CliRunner().invoke(main, ["import", str(tmp_path / "map.ot"), str(tmp_path / "b.npz"), "--bounds", "1,2"])
    assert r.exit_code == 2 and "--bounds" in r.output


def test_missing_binding_names_the_extra(room_map, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "octomap", None)    # what Python does when the package is absent
    with pytest.raises(ValueError, match=r"entromap\[octomap\]"):
        entromap.io.export(room_map, tmp_path / "map.bt")
    assert "entromap[octomap]" in EXTRA_HINT and not (tmp_path / "map.bt").exists()
