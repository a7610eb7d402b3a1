import json
import subprocess
import sys
from pathlib import Path

import click
import numpy as np
import pytest
from click.testing import CliRunner

from cli.main import compare, main, mission
from entromap import VoxelMap
from labsim.experiments.sweep import default_grid
from labsim.mission.config import MissionConfig
from labsim.mission.reachable import REACHABLE_FRACTION
from labsim.mission.runner import WALL_CLOCK_FIELDS
from labsim.mission.summary_schema import problems


def _option_help(command) -> dict[str, str]:
    """Each option's help text as ``--help`` shows it, by option name."""
    ctx = click.Context(command, info_name=command.name)
    return {p.opts[0]: p.get_help_record(ctx)[1] for p in command.params if isinstance(p, click.Option)}


def test_the_help_shows_the_defaults_of_the_configuration_and_the_grid():
    cfg, grid, full = MissionConfig(), default_grid(), default_grid(full=True)
    shown = _option_help(mission)
    for option, value in [("--world", cfg.world), ("--robots", cfg.robots), ("--strategy", cfg.strategy),
                          ("--sensor", cfg.sensor), ("--seed", cfg.seed), ("--max-time", f"{cfg.max_time_s:g}"),
                          ("--deploy", f"the config's, {cfg.deploy.mode}")]:
        assert f"[default: {value}]" in shown[option], option
    words = " ".join(CliRunner().invoke(main, ["mission", "--help"]).output.split())
    assert f"Simulated time limit in seconds. [default: {cfg.max_time_s:g}]" in words
    shown = _option_help(compare)
    assert f"[default: {','.join(map(str, grid.robots))}; with --full {','.join(map(str, full.robots))}]" \
        in shown["--robots"]
    assert f"[default: {grid.seeds}; with --full {full.seeds}]" in shown["--seeds"]
    assert f"[default: {cfg.stop_entropy_fraction:g}, the default stop fraction" in shown["--fraction"]
    assert "{" not in "".join(_option_help(mission).values()) + "".join(shown.values())


def _guide_defaults(page: str) -> dict[str, str]:
    """The default column of a guide page's option table, by option name."""
    rows = [line.split(" | ") for line in (Path(__file__).resolve().parents[2] / "docs" / "guide" / page)
            .read_text().splitlines() if line.startswith("| `--")]
    return {row[0].strip("| `").split()[0].rstrip("`"): row[1].replace("`", "") for row in rows}


def test_the_guides_option_tables_give_the_same_defaults():
    cfg, grid, full = MissionConfig(), default_grid(), default_grid(full=True)
    shown = _guide_defaults("missions.md")
    assert {k: shown[k] for k in ("--world", "--robots", "--strategy", "--sensor", "--seed", "--deploy", "--max-time")} \
        == {"--world": cfg.world, "--robots": str(cfg.robots), "--strategy": cfg.strategy, "--sensor": cfg.sensor,
            "--seed": str(cfg.seed), "--deploy": f"the config's ({cfg.deploy.mode})", "--max-time": f"{cfg.max_time_s:g}"}
    shown = _guide_defaults("compare.md")
    teams = [",".join(map(str, g.robots)) for g in (grid, full)]
    assert shown["--robots"] == f"{teams[0]} (--full: {teams[1]})"
    assert shown["--seeds"] == f"{grid.seeds} (--full: {full.seeds})"
    assert shown["--fraction"] == f"{cfg.stop_entropy_fraction:g}"


def test_world_help_lists_every_shipped_world():
    shipped = sorted(p.stem for p in (Path(__file__).resolve().parents[2] / "assets" / "worlds").glob("*.toml"))
    assert "box" in shipped and len(shipped) >= 6
    for command in ("mission", "compare"):
        words = " ".join(CliRunner().invoke(main, [command, "--help"]).output.split())    # unwrapped
        assert f"--world TEXT World name ({', '.join(shipped)})" in words


@pytest.fixture(scope="module")
def mission_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("m") / "run"
    result = CliRunner().invoke(main, ["mission", "--sensor", "raycast", "--max-time", "300", "--out", str(out),
                                       "--seed", "3"])
    assert result.exit_code == 0, result.output
    return out


@pytest.mark.slow
def test_mission_writes_every_output(mission_dir):
    names = {p.name for p in mission_dir.iterdir()}
    assert {"summary.json", "entropy.csv", "config.toml", "map.npz", "map.ply", "map.wrl", "entropy.png",
            "mission.png", "robot0_map.npz", "robot1_map.npz"} <= names
    assert not any(n.startswith(".") for n in names)


@pytest.mark.slow
def test_summary_has_exactly_the_declared_fields_and_types(mission_dir):
    s = json.loads((mission_dir / "summary.json").read_text())
    cfg = MissionConfig()
    assert problems(s, 2, cfg.report_fractions, cfg.free_volume_fraction, REACHABLE_FRACTION) == []
    assert s["robots"] == 2 and s["seed"] == 3 and s["sensor"] == "raycast" and s["world"] == "lab"
    assert set(s["time_to_entropy_fraction_s"]) >= {"0.5", "0.3"}
    assert s["messages"]["0"]["viewpoint"]["bytes"] > 0
    assert 0 < s["accuracy"]["occupied_precision"] <= 1


@pytest.mark.slow
def test_outputs_load_back(mission_dir):
    m = VoxelMap.load(mission_dir / "map.npz")
    s = json.loads((mission_dir / "summary.json").read_text())
    assert m.entropy() == pytest.approx(s["final_entropy_bits"])
    import open3d as o3d
    mesh = o3d.io.read_triangle_mesh(str(mission_dir / "map.ply"))
    assert len(mesh.triangles) == 12 * len(m.occupied_centres())
    rows = np.loadtxt(mission_dir / "entropy.csv", delimiter=",", skiprows=1)
    assert rows.shape[1] == 4 and rows[0, 1] == pytest.approx(s["initial_entropy_bits"])
    assert (mission_dir / "map.wrl").read_text().startswith("#VRML V2.0 utf8")


@pytest.mark.slow
def test_config_toml_reruns_the_same_mission(mission_dir, tmp_path):
    out = tmp_path / "again"
    result = CliRunner().invoke(main, ["mission", "--config", str(mission_dir / "config.toml"), "--out", str(out),
                                       "--quiet"])
    assert result.exit_code == 0, result.output
    a = json.loads((mission_dir / "summary.json").read_text())
    b = json.loads((out / "summary.json").read_text())
    for key in WALL_CLOCK_FIELDS:
        a.pop(key), b.pop(key)
    assert a == b


@pytest.mark.slow
def test_info_and_export(mission_dir, tmp_path):
    runner = CliRunner()
    result = runner.invoke(main, ["info", str(mission_dir / "map.npz")])
    assert result.exit_code == 0 and "voxel size    0.1 m" in result.output and "entropy" in result.output
    result = runner.invoke(main, ["export", str(mission_dir / "map.npz"), str(tmp_path / "m.wrl"), "--color-by", "entropy"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "m.wrl").exists()


@pytest.mark.parametrize("args, message", [
    (["--robots", "0"], "Invalid value for '--robots'"),
    (["--strategy", "random"], "Invalid value for '--strategy'"),
    (["--sensor", "lidar"], "Invalid value for '--sensor'"),
    (["--world", "atlantis"], "atlantis"),
    (["--max-time", "-5"], "Invalid value for '--max-time'"),
    (["--seed", "-1"], "Invalid value for '--seed'"),
    (["--deploy", "door"], "Invalid value for '--deploy'"),
])
def test_bad_mission_options_fail_without_output(tmp_path, args, message):
    out = tmp_path / "run"
    result = CliRunner().invoke(main, ["mission", "--out", str(out), *args])
    assert result.exit_code != 0
    assert message in result.output
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, message", [
    (["mission", "--strategy", "coordinatd"], "'coordinatd' (did you mean 'coordinated'"),
    (["mission", "--sensor", "raycats"], "'raycats' (did you mean 'raycast'?)"),
    (["mission", "--robts", "2"], "Did you mean"),          # click's own, for options
    (["export", "--color-by", "entrpy", "m.npz", "o.ply"], "(did you mean 'entropy'?)"),
    (["compare", "--strategies", "coordinated,uncordinated"], "uncordinated (did you mean 'uncoordinated'"),
])
def test_mistyped_names_get_the_closest_one(tmp_path, args, message):
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 2 and message in result.output, result.output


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


def test_choices_are_the_libraries_names_loaded_only_when_needed():
    from entromap.explore.selection import STRATEGIES
    from entromap.io.mesh import COLOR_BY
    from labsim.mission.config import DEPLOY_MODES, SENSORS

    words = " ".join(CliRunner().invoke(main, ["mission", "--help"]).output.split())
    assert f"--strategy [{'|'.join(STRATEGIES)}]" in words and f"--sensor [{'|'.join(SENSORS)}]" in words
    for command in ("mission", "compare"):
        words = " ".join(CliRunner().invoke(main, [command, "--help"]).output.split())
        assert f"--deploy [{'|'.join(DEPLOY_MODES)}]" in words
    words = " ".join(CliRunner().invoke(main, ["export", "--help"]).output.split())
    assert f"--color-by [{'|'.join(COLOR_BY)}]" in words
    light = subprocess.run([sys.executable, "-c", "import sys, cli.main; print(sorted(m for m in sys.modules "
                            "if m.startswith(('entromap', 'labsim.mission', 'pybullet', 'numpy'))))"],
                           capture_output=True, text=True, check=True)
    # `entromap --help` starts without the libraries: only the package roots that keep NumPy's kernels
    assert light.stdout.strip() == "['entromap', 'entromap.determinism', 'entromap.lazy']"


# -- one-line errors before the mission, and outputs of every mission -------------------------------------

QUICK = ["mission", "--world", "box", "--sensor", "raycast", "--max-time", "20", "--quiet"]

ONE_LINE = {
    "robots 5 in box": ([], "--robots 5", "robots = 5, but world 'box'"),
    "robots 15 at box's entrance": ([], "--robots 15 --deploy entrance",
                                    "robots = 15 do not fit at world 'box''s entrance"),
    "robots 37": ("[deploy]\nmode = 'entrance'\n", "--robots 37", "unique for at most 36 robots"),
    "bins 0": ("bins = 0\n", "", "bins must be an integer in [2, 1024]"),
    "bins 1": ("bins = 1\n", "", "bins must be an integer in [2, 1024]"),
    "voxel inf": ("voxel_size_m = inf\n", "", "voxel_size_m must be a finite number > 0"),
    "voxel 10": ("voxel_size_m = 10.0\n", "", "voxel_size_m = 10 does not suit world 'box'"),
    "max range 0": ("[agent]\nmax_range_m = 0.0\n", "", "AgentParams.max_range_m must be"),
    "max range -1": ("[agent]\nmax_range_m = -1.0\n", "", "AgentParams.max_range_m must be"),
    "noise nan": ("[localization]\nnoise_xy_m = nan\n", "", "localization.noise_xy_m must be"),
    "noise inf": ("[localization]\nnoise_yaw_rad = inf\n", "", "localization.noise_yaw_rad must be"),
    "fault noise": ("[[faults]]\nrobot = 0\nnoise_xy_m = -0.1\n", "", "faults (robot 0).noise_xy_m must be"),
    "jitter 100": ("start_jitter_m = 100.0\n", "", "no collision-free pose within 100.0 m"),
    "out in /proc": ("", "--out /proc/entromap-out", "cannot write into /proc"),
}


@pytest.mark.parametrize("case", sorted(ONE_LINE))
def test_mission_problems_are_one_line_errors_before_any_output(tmp_path, monkeypatch, case):
    toml, extra, message = ONE_LINE[case]
    monkeypatch.chdir(tmp_path)
    args = [*QUICK, *extra.split()]
    if toml:
        (tmp_path / "c.toml").write_text(toml)
        args += ["--config", str(tmp_path / "c.toml")]
    if "--out" not in args:
        args += ["--out", str(tmp_path / "out")]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 1 and isinstance(result.exception, SystemExit), result.output
    assert message in result.output and "Traceback" not in result.output
    assert [p.name for p in tmp_path.iterdir()] == (["c.toml"] if toml else [])


def test_world_name_cannot_steer_the_output_folder(tmp_path, monkeypatch):
    from pathlib import Path

    box = (Path(__file__).parents[2] / "assets" / "worlds" / "box.toml").read_text()
    world = tmp_path / "evil.toml"
    world.write_text(box.replace('name = "box"', 'name = "../../../elsewhere/EVIL"'))
    (tmp_path / "deep" / "er").mkdir(parents=True)
    monkeypatch.chdir(tmp_path / "deep" / "er")
    result = CliRunner().invoke(main, ["mission", "--world", str(world), "--sensor", "raycast", "--max-time", "10",
                                       "--quiet"])
    assert result.exit_code == 1 and "name: must be letters, digits" in result.output
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["deep", "er", "evil.toml"]


@pytest.mark.slow
@pytest.mark.parametrize("toml", ["acquire_clearance_m = 100.0\n",
                                  "robots = 2\n[[faults]]\nrobot = 0\nfail_at_s = 0.0\n"
                                  "[[faults]]\nrobot = 1\nfail_at_s = 0.0\n"],
                         ids=["never acquires", "both robots fail at t = 0"])
def test_mission_whose_map_is_empty_writes_every_output(tmp_path, toml):
    (tmp_path / "c.toml").write_text(toml)
    out = tmp_path / "run"
    result = CliRunner().invoke(main, [*QUICK, "--config", str(tmp_path / "c.toml"), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert len(VoxelMap.load(out / "map.npz").occupied_centres()) == 0
    for name in ("summary.json", "entropy.csv", "config.toml", "map.npz", "map.ply", "map.wrl", "entropy.png",
                 "mission.png", "robot0_map.npz"):
        assert (out / name).stat().st_size > 0, name
    import open3d as o3d
    assert len(o3d.io.read_triangle_mesh(str(out / "map.ply")).vertices) == 0
