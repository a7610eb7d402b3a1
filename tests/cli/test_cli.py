import json

import numpy as np
import open3d as o3d
import pytest
from click.testing import CliRunner

from cli.main import main
from entromap import VoxelMap

SUMMARY_FIELDS = ["robots", "strategy", "sensor", "seed", "world", "voxel_size_m", "bins", "initial_entropy_bits",
                  "final_entropy_bits", "mission_time_s", "time_to_entropy_fraction_s", "viewpoints", "distance_m",
                  "messages", "accuracy", "stop_reason", "wall_time_s"]


@pytest.fixture(scope="module")
def mission_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("m") / "run"
    result = CliRunner().invoke(main, ["mission", "--sensor", "raycast", "--max-time", "300", "--out", str(out),
                                       "--seed", "3"])
    assert result.exit_code == 0, result.output
    return out


def test_mission_writes_every_output(mission_dir):
    names = {p.name for p in mission_dir.iterdir()}
    assert {"summary.json", "entropy.csv", "config.toml", "map.npz", "map.ply", "map.wrl", "entropy.png",
            "mission.png", "robot0_map.npz", "robot1_map.npz"} <= names
    assert not any(n.startswith(".") for n in names)


def test_summary_has_the_documented_fields(mission_dir):
    s = json.loads((mission_dir / "summary.json").read_text())
    for field in SUMMARY_FIELDS:
        assert field in s, field
    assert s["robots"] == 2 and s["seed"] == 3 and s["sensor"] == "raycast" and s["world"] == "lab"
    assert set(s["time_to_entropy_fraction_s"]) >= {"0.5", "0.3"}
    assert s["messages"]["0"]["viewpoint"]["bytes"] > 0
    assert 0 < s["accuracy"]["occupied_precision"] <= 1


def test_outputs_load_back(mission_dir):
    m = VoxelMap.load(mission_dir / "map.npz")
    s = json.loads((mission_dir / "summary.json").read_text())
    assert m.entropy() == pytest.approx(s["final_entropy_bits"])
    mesh = o3d.io.read_triangle_mesh(str(mission_dir / "map.ply"))
    assert len(mesh.triangles) == 12 * len(m.occupied_centers())
    rows = np.loadtxt(mission_dir / "entropy.csv", delimiter=",", skiprows=1)
    assert rows.shape[1] == 4 and rows[0, 1] == pytest.approx(s["initial_entropy_bits"])
    assert (mission_dir / "map.wrl").read_text().startswith("#VRML V2.0 utf8")


def test_config_toml_reruns_the_same_mission(mission_dir, tmp_path):
    out = tmp_path / "again"
    result = CliRunner().invoke(main, ["mission", "--config", str(mission_dir / "config.toml"), "--out", str(out),
                                       "--quiet"])
    assert result.exit_code == 0, result.output
    a = json.loads((mission_dir / "summary.json").read_text())
    b = json.loads((out / "summary.json").read_text())
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b


def test_info_and_export(mission_dir, tmp_path):
    runner = CliRunner()
    result = runner.invoke(main, ["info", str(mission_dir / "map.npz")])
    assert result.exit_code == 0 and "voxel size    0.1 m" in result.output and "entropy" in result.output
    result = runner.invoke(main, ["export", str(mission_dir / "map.npz"), str(tmp_path / "m.wrl"), "--color-by", "entropy"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "m.wrl").exists()


@pytest.mark.parametrize("args, message", [
    (["--robots", "0"], "Invalid value for '--robots'"),
    (["--strategy", "random"], "unknown strategy"),
    (["--sensor", "lidar"], "Invalid value for '--sensor'"),
    (["--world", "atlantis"], "atlantis"),
    (["--max-time", "-5"], "Invalid value for '--max-time'"),
    (["--seed", "-1"], "Invalid value for '--seed'"),
])
def test_bad_mission_options_fail_without_output(tmp_path, args, message):
    out = tmp_path / "run"
    result = CliRunner().invoke(main, ["mission", "--out", str(out), *args])
    assert result.exit_code != 0
    assert message in result.output
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_bad_config_file_and_busy_out_dir(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("robots = 'two'\n")
    result = CliRunner().invoke(main, ["mission", "--config", str(bad), "--out", str(tmp_path / "o")])
    assert result.exit_code == 1 and "bad.toml" in result.output and "robots" in result.output
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "x").write_text("keep me")
    result = CliRunner().invoke(main, ["mission", "--out", str(busy)])
    assert result.exit_code == 1 and "not empty" in result.output
    assert [p.name for p in busy.iterdir()] == ["x"]


def test_info_and_export_errors(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_text("junk")
    runner = CliRunner()
    result = runner.invoke(main, ["info", str(junk)])
    assert result.exit_code == 1 and "not an entromap map file" in result.output
    result = runner.invoke(main, ["export", str(junk), str(tmp_path / "o.ply")])
    assert result.exit_code == 1 and not (tmp_path / "o.ply").exists()


def test_help_explains_commands():
    result = CliRunner().invoke(main, ["--help"])
    assert result.exit_code == 0
    for cmd in ("mission", "compare", "export", "info"):
        assert cmd in result.output
    result = CliRunner().invoke(main, ["mission", "--help"])
    assert "summary.json" in result.output and "--strategy" in result.output
