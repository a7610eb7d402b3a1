"""Every write is verified or refused: on a disk that fills, a writer fails and the previous file stays."""
import errno

import numpy as np
import pytest
from click.testing import CliRunner
from hostile import disk_limit
from room_maps import wall_and_floor_map

import entromap.io
from cli.main import main
from entromap import VoxelMap
from entromap.io.atomic import WriteError
from entromap.io.ply import check_whole


@pytest.fixture(scope="module")
def saved_map(tmp_path_factory):
    path = tmp_path_factory.mktemp("map") / "room.npz"
    wall_and_floor_map(scans=2, points=1000).save(path)
    return path


def _staging(folder):
    return [p.name for p in folder.iterdir() if ".partial-" in p.name]


@pytest.mark.parametrize("name", ["out.ply", "out.wrl", "out.npz"])
def test_a_write_the_disk_cuts_short_fails_and_keeps_the_previous_file(saved_map, tmp_path, name):
    m = VoxelMap.load(saved_map)
    out = tmp_path / name
    out.write_bytes(b"the previous file")
    with disk_limit(20_000), pytest.raises(OSError) as caught:
        m.save(out) if name.endswith(".npz") else entromap.io.export(m, out)
    assert caught.value.filename == str(out)                # the file, not its temporary name
    assert out.read_bytes() == b"the previous file" and _staging(tmp_path) == []


def test_export_on_a_full_disk_exits_non_zero_with_one_line(saved_map, tmp_path):
    """Open3D's PLY writer reports success although its writes failed: the read-back of the header and
    the size catch it."""
    out = tmp_path / "map.ply"
    out.write_bytes(b"the previous file")
    with disk_limit(20_000):
        result = CliRunner().invoke(main, ["export", str(saved_map), str(out)])
    assert result.exit_code == 1 and isinstance(result.exception, SystemExit), result.output
    assert result.output.count("\n") == 1 and f"cannot write {out}" in result.output
    assert "wrote" not in result.output and out.read_bytes() == b"the previous file"
    result = CliRunner().invoke(main, ["export", str(saved_map), str(out)])       # room enough: it is written
    assert result.exit_code == 0 and out.stat().st_size > 20_000


def test_a_ply_file_shorter_than_its_header_or_counts_is_refused(saved_map, tmp_path):
    m = VoxelMap.load(saved_map)
    path = tmp_path / "whole.ply"
    entromap.io.export(m, path)
    k = len(m.occupied_centres())
    check_whole(path, path, {"vertex": 8 * k, "face": 12 * k})
    with pytest.raises(WriteError, match="declares"):
        check_whole(path, path, {"vertex": 8 * k + 8, "face": 12 * k + 12})
    cut = tmp_path / "cut.ply"
    cut.write_bytes(path.read_bytes()[:-1])
    with pytest.raises(WriteError, match="holds .* bytes, its header declares") as caught:
        check_whole(cut, path, {"vertex": 8 * k, "face": 12 * k})
    assert caught.value.errno == errno.EIO and caught.value.filename == str(path)


def test_an_empty_map_still_writes_valid_files(tmp_path):
    m = VoxelMap(0.1, 16)
    for name in ("e.ply", "e.wrl"):
        entromap.io.export(m, tmp_path / name)
    m.save(tmp_path / "e.npz")
    assert len(VoxelMap.load(tmp_path / "e.npz")) == 0 and np.all([(tmp_path / n).stat().st_size > 0
                                                                   for n in ("e.ply", "e.wrl")])
