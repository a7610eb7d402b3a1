"""Input files are checked before they are opened: regular files only, bounded, a byte-order mark accepted."""
import os

import pytest
from click.testing import CliRunner

from cli.main import main
from entromap import VoxelMap
from entromap.io.clouds import scan_sources
from entromap.io.files import distinct_output, read_text, regular_file
from labsim.mission.config import load_config


@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "pipe.toml"
    os.mkfifo(path)
    return path


def test_devices_and_fifos_are_refused_before_they_are_opened(fifo):
    """/dev/zero would be read until memory runs out, a FIFO with no writer blocks for ever."""
    for path in ("/dev/zero", fifo):
        with pytest.raises(ValueError, match="is not a regular file"):
            load_config(path)
    with pytest.raises(ValueError, match="is not a regular file"):
        VoxelMap.load("/dev/zero")
    result = CliRunner().invoke(main, ["info", "/dev/zero"])
    assert result.exit_code == 1 and "does not exist" not in result.output and "not a regular file" in result.output


def test_a_text_file_larger_than_the_limit_is_refused_unread(tmp_path):
    big = tmp_path / "big.toml"
    with open(big, "wb") as fh:
        fh.truncate(1 << 20)                      # sparse: nothing is written, the size is what counts
    with pytest.raises(ValueError, match=r"holds 1048576 bytes, more than the 1000 read"):
        read_text(big, "config file", max_bytes=1000)
    with pytest.raises(ValueError, match="is a folder"):
        regular_file(tmp_path, "config file")


def test_a_csv_manifest_with_a_byte_order_mark_is_read(tmp_path):
    """Spreadsheets save CSV as UTF-8 with a BOM."""
    (tmp_path / "s.ply").write_text("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                    "property float z\nend_header\n1 0 0\n")
    (tmp_path / "m.csv").write_bytes("file,x,y,z,roll,pitch,yaw\ns.ply,0,0,0,0,0,0\n".encode("utf-8-sig"))
    (src,) = scan_sources(tmp_path / "m.csv")
    points, origin = src.load()
    assert points.tolist() == [[1.0, 0.0, 0.0]] and origin.tolist() == [0.0, 0.0, 0.0]


def test_an_output_that_is_also_an_input_is_refused(tmp_path):
    graph = tmp_path / "g.txt"
    graph.write_text("NODE 0 0 0 0 0 0\n1 0 0\n")
    before = graph.read_bytes()
    result = CliRunner().invoke(main, ["integrate", str(graph), "--out", str(graph), "--quiet"])
    assert result.exit_code == 1 and "is also an input" in result.output, result.output
    assert graph.read_bytes() == before
    os.symlink(graph, tmp_path / "link.npz")             # the same file under another name
    with pytest.raises(ValueError, match="is also an input"):
        distinct_output(tmp_path / "link.npz", [graph])
    distinct_output(tmp_path / "new.npz", [graph])
