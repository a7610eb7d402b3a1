"""A tiny sweep through the process pool and through a local Ray instance."""
import json

import pytest
from click.testing import CliRunner

from cli.main import main
from labsim.experiments.report import flatten, summary_table, team_percent
from labsim.experiments.sweep import RunKey, plan, run_sweep
from labsim.mission.config import MissionConfig

BASE = MissionConfig(sensor="raycast", max_time_s=300.0, stop_entropy_fraction=0.88)


def strip(records):
    out = []
    for r in records:
        r = json.loads(json.dumps(r))
        r.get("summary", {}).pop("wall_time_s", None)
        out.append(r)
    return out


@pytest.fixture(scope="module")
def pool_records(tmp_path_factory):
    runs = plan(BASE, ["coordinated"], [1, 2], 2)
    return strip(run_sweep(runs, tmp_path_factory.mktemp("pool"), workers=2))


def test_pool_sweep_runs_every_combination(pool_records):
    keys = [(r["strategy"], r["robots"], r["seed"]) for r in pool_records]
    assert keys == [("coordinated", 1, 0), ("coordinated", 1, 1), ("coordinated", 2, 0), ("coordinated", 2, 1)]
    assert all(r["status"] == "ok" for r in pool_records)
    rows = [flatten(r, [0.9, 0.85]) for r in pool_records]
    assert all(r["time_to_0.9_s"] for r in rows)
    table = summary_table(rows, 0.9)
    assert "coordinated" in table and "% of one robot" in table
    assert team_percent(rows, 0.9)[("coordinated", 2)][2] == 2


def test_serial_and_pool_give_the_same_results(pool_records, tmp_path):
    runs = plan(BASE, ["coordinated"], [1, 2], 2)
    assert strip(run_sweep(runs, tmp_path, workers=1)) == pool_records


@pytest.mark.slow
def test_ray_gives_the_same_results(pool_records, tmp_path):
    pytest.importorskip("ray")
    runs = plan(BASE, ["coordinated"], [1, 2], 2)
    assert strip(run_sweep(runs, tmp_path, ray_address="local")) == pool_records


def test_failed_run_is_recorded_and_the_sweep_goes_on(tmp_path):
    good = plan(BASE, ["coordinated"], [1], 1)
    bad = [(RunKey("coordinated", 1, 99), {**good[0][1], "world": str(tmp_path / "missing.toml")})]
    records = run_sweep(bad + good, tmp_path, workers=1)
    assert records[0]["status"] == "failed" and "missing.toml" in records[0]["error"]
    assert records[1]["status"] == "ok"


def test_resumed_sweep_skips_finished_runs(tmp_path):
    runs = plan(BASE, ["coordinated"], [1], 2)
    run_sweep(runs[:1], tmp_path, workers=1)
    ran = []
    run_sweep(runs, tmp_path, workers=1, on_record=lambda key, rec: ran.append(key.name))
    assert ran == ["coordinated-1r-s1"]
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == ["coordinated-1r-s0.json", "coordinated-1r-s1.json"]


@pytest.mark.parametrize("args, message", [
    (["--strategies", "coordinated,random"], "unknown strategy random"),
    (["--seeds", "0"], "Invalid value for '--seeds'"),
    (["--robots", "1,x"], "comma-separated integers"),
    (["--robots", "0"], "team sizes must be >= 1"),
])
def test_bad_compare_options_give_a_one_line_error(tmp_path, args, message):
    result = CliRunner().invoke(main, ["compare", "--out", str(tmp_path / "c"), *args])
    assert result.exit_code == 2
    assert message in result.output
    assert not (tmp_path / "c").exists()


def test_compare_command_writes_tables_and_plots(tmp_path):
    out = tmp_path / "c"
    result = CliRunner().invoke(main, ["compare", "--robots", "1,2", "--strategies", "coordinated,uncoordinated",
                                       "--seeds", "1", "--max-time", "300", "--fraction", "0.9", "--workers", "2",
                                       "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "paper: 62.4%" in result.output and "paper: 72.1%" in result.output
    for name in ("compare.json", "compare.csv", "entropy.png", "time_to_fraction.png", "speedup.png"):
        assert (out / name).exists(), name
    header = (out / "compare.csv").read_text().splitlines()[0].split(",")
    for col in ("strategy", "robots", "seed", "time_to_0.3_s", "time_to_0.9_s", "overlap_rate", "workload_cv",
                "occupied_precision", "path_length_mean_m", "bytes", "wall_time_s"):
        assert col in header, col
    doc = json.loads((out / "compare.json").read_text())
    assert len(doc["runs"]) == 4 and doc["fraction"] == 0.9
